import math

import numpy as np
import pytest

import quadsym
from quadsym.dynamics.kinematics import slider_states
from quadsym.model.gait import schedule
from tests.reference import FIRST, SECOND, STENCIL


def test_phase_duration_and_period_paper(robot):
    """Paper statement 1: t1 - t0 = 2 s and tau = 8 s at v = 0.12 m/s."""
    plan = schedule(robot, quadsym.Gait(v=0.12))
    assert plan.T == pytest.approx(2.0, rel=1e-12)
    assert plan.tau == pytest.approx(8.0, rel=1e-12)


def test_stroke_positions_at_t0_and_t1(robot):
    plan = schedule(robot, quadsym.Gait())
    states, support, phase = slider_states(plan, np.array([0.0, plan.T]))
    l, b = robot.l, robot.b
    rear = np.array([b, b, -(b + l), -(b + l)])
    # distance from the rear end of the stroke: l, l/3, 2l/3, 0 at t0 (docs/model.md, "Gait")
    np.testing.assert_allclose(states[0, :, 0] - rear, [l, l / 3, 2 * l / 3, 0.0], atol=1e-15)
    np.testing.assert_allclose(states[1, :, 0] - rear, [2 * l / 3, 0.0, l / 3, l], atol=1e-15)
    # eq 10.2 as corrected in docs/model.md ("Errata"): x_1 = b + l at t0, b + 2l/3 at t1
    assert states[0, 0, 0] == pytest.approx(b + l) and states[1, 0, 0] == pytest.approx(b + 2 * l / 3)
    # the new phase applies at t = t_k: B4 swings in phase 0, B2 in phase 1
    assert phase.tolist() == [0, 1]
    assert support.tolist() == [[True, True, True, False], [True, False, True, True]]


def test_support_legs_move_at_body_speed_over_pantograph_ratio(robot):
    gait = quadsym.Gait(v=0.2)
    plan = schedule(robot, gait)
    states, support, _ = slider_states(plan, np.linspace(0, plan.tau, 101))
    assert np.all(states[:, :, 1][support] == pytest.approx(-0.2 / robot.k))
    assert np.all(states[:, :, 3][support] == robot.z0)
    assert support.sum(axis=1).tolist() == [3] * 101


@pytest.mark.parametrize(
    "gait",
    [
        quadsym.Gait(swing_z="quartic"),
        quadsym.Gait(swing_z="septic"),
        quadsym.Gait(swing_x="quintic"),
        quadsym.Gait(swing_x="quintic", swing_z=(0, 0, 0, 64, -192, 192, -64)),
    ],
    ids=["paper-quartic", "paper-septic", "quintic-quartic", "quintic-custom"],
)
def test_slider_rates_match_finite_differences(robot, gait):
    plan = schedule(robot, gait)
    centres = np.linspace(0.05, plan.tau - 0.05, 37)
    centres = centres[np.abs(centres / plan.T - np.round(centres / plan.T)) > 0.01]
    h = 1e-3
    times = (centres[:, None] + h * STENCIL).ravel()
    states, _, _ = slider_states(plan, times)
    states = states.reshape(centres.size, 5, 4, 6)
    for position, rate, acceleration in ((0, 1, 2), (3, 4, 5)):
        values = states[..., position]
        rate_fd = np.einsum("s,nsl->nl", FIRST, values) / h
        acceleration_fd = np.einsum("s,nsl->nl", SECOND, values) / h**2
        np.testing.assert_allclose(states[:, 2, :, rate], rate_fd, atol=1e-9)
        np.testing.assert_allclose(states[:, 2, :, acceleration], acceleration_fd, atol=1e-6)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(v=0.0), "Gait.v must be > 0"),
        (dict(v=-0.1), "Gait.v must be > 0"),
        (dict(v=float("nan")), "Gait.v must be finite"),
        (dict(clearance=-0.01), "Gait.clearance must be >= 0"),
        (dict(clearance=float("inf")), "Gait.clearance must be finite"),
        (dict(swing_z="cubic"), "Gait.swing_z must be one of quartic, septic or polynomial coefficients"),
        (dict(swing_x="cubic"), "Gait.swing_x must be one of paper, quintic"),
    ],
)
def test_bad_gait_names_the_field(kwargs, message):
    with pytest.raises(ValueError, match=message):
        quadsym.Gait(**kwargs)


def test_the_gait_field_table_is_the_gait_and_every_layer_reads_it():
    """One entry per Gait field, in order; each reaches Gait from its command-line
    option and from a robot file's [gait] table, and the sweepable ones are sweep axes."""
    import dataclasses

    from quadsym.cli import build_parser, options
    from quadsym.model.gait import GAIT_FIELD_TABLE
    from quadsym.model.robotfile import setup_from_toml
    from quadsym.studies.sweep import parse_name

    # every field but the ground, a structured value of its own (quadsym.Ground)
    assert [f.name for f in GAIT_FIELD_TABLE] == [f.name for f in dataclasses.fields(quadsym.Gait)][:-1]
    assert dataclasses.fields(quadsym.Gait)[-1].name == "ground"
    values = {"v": ("0.1", 0.1), "clearance": ("0.04", 0.04), "swing_z": ("septic", "septic")}
    values.update({"a": ("0.01", 0.01), "swing_x": ("quintic", "quintic")})
    values.update(
        {"slope": ("5", math.radians(5.0)), "bank": ("-3", math.radians(-3.0))}
    )  # degrees on the command line
    # (a duty above 3/4 needs a = 0: test_four_feet and test_cli take it apart)
    values.update({"duty": ("0.75", 0.75), "order": ("B1,B3,B2,B4", ("B1", "B3", "B2", "B4"))})
    assert set(values) == {f.name for f in GAIT_FIELD_TABLE}
    argv = ["solve"] + [text for f in GAIT_FIELD_TABLE for text in (f.flag, values[f.name][0])]
    _, gait, _ = options.robot_and_gait(build_parser().parse_args(argv))
    assert {f.name: getattr(gait, f.name) for f in GAIT_FIELD_TABLE} == {k: v[1] for k, v in values.items()}
    toml = "[gait]\n" + "".join(
        f"{name} = {list(value) if isinstance(value, tuple) else value!r}\n".replace("'", '"')
        for name, (_, value) in values.items()
    )
    fields = setup_from_toml(toml, "test.toml")[1]  # as TOML reads them: the order a list
    assert {**fields, "order": tuple(fields["order"])} == {k: v[1] for k, v in values.items()}
    for field in GAIT_FIELD_TABLE:
        if field.sweepable:
            assert parse_name(field.name) == field.name
        else:
            with pytest.raises(ValueError, match="unknown sweep field"):
                parse_name(field.name)


def test_metadata_titles_and_help_follow_the_gait_field_table():
    """A file's '# gait:' line names every field with its unit; a title shows the
    numbers by symbol (a only when nonzero); each option's help gives unit and bounds."""
    from quadsym.cli.options import gait_help
    from quadsym.model.gait import GAIT_FIELD_TABLE

    gait = quadsym.Gait(v=0.1, clearance=0.04, swing_z="septic", a=0.01, swing_x="quintic")
    assert gait.metadata_text == (
        "v = 0.1 m/s, clearance = 0.04 m, swing_z = septic, a = 0.01 m/s^2, swing_x = quintic, "
        "slope = 0.0 rad, bank = 0.0 rad, duty = 0.75, order = B4,B2,B3,B1"
    )
    assert gait.title_text == "v = 0.1 m/s, H = 0.04 m, a = 0.01 m/s^2, x-law quintic, z-law septic"
    assert "a =" not in quadsym.Gait().title_text
    uphill = quadsym.Gait(slope=math.radians(5.0), bank=math.radians(-2.0))
    assert "slope 5 deg, bank -2 deg" in uphill.title_text  # degrees in titles, nothing on flat ground
    for field in GAIT_FIELD_TABLE:
        if field.degrees:  # the command line takes it in degrees
            assert "in degrees (the field is in rad)" in gait_help_text(field.flag)
            continue
        text = gait_help(field.name)
        assert text.startswith(field.description) and f"(default {quadsym.Gait().value_text(field.name)})" in text
        assert (f"[{field.unit}]" in text) == bool(field.unit) and field.bounds in text


def solve_parser():
    from quadsym.cli import build_parser

    return build_parser()._subparsers._group_actions[0].choices["solve"]


def gait_help_text(flag: str) -> str:
    """The --help text of one gait option of quadsym solve."""
    return next(action.help for action in solve_parser()._actions if flag in action.option_strings)


def test_every_field_of_the_table_is_an_option_and_an_explorer_input():
    """Each field is an option of quadsym solve with the table's flag and placeholder
    and an input of the explorer; a degree field given as 5 reaches Gait as radians(5)."""
    from quadsym.cli import build_parser, options
    from quadsym.explore.inputs import GAIT_INPUTS
    from quadsym.model.gait_fields import GAIT_FIELD_TABLE

    solve = solve_parser()
    options_by_flag = {flag: action for action in solve._actions for flag in action.option_strings}
    usage = solve.format_usage()
    for field in GAIT_FIELD_TABLE:
        assert field.flag in options_by_flag, f"{field.flag} is not an option of quadsym solve"
        assert options_by_flag[field.flag].dest == field.name
        if field.metavar is not None:
            assert options_by_flag[field.flag].metavar == field.metavar
            assert f"[{field.flag} {field.metavar}]" in usage
        assert field.name in GAIT_INPUTS, f"{field.name} is not an input of the explorer"
    degree_fields = [field for field in GAIT_FIELD_TABLE if field.degrees]
    assert degree_fields
    for field in degree_fields:
        _, gait, _ = options.robot_and_gait(build_parser().parse_args(["solve", field.flag, "5"]))
        assert getattr(gait, field.name) == math.radians(5.0), field.name


def test_a_title_leaves_out_any_field_a_figure_varies():
    """Sweeps and the energy figure vary gait fields; their subtitles must not show them as fixed."""
    from quadsym.model.gait import GAIT_FIELD_TABLE, LAW_TITLE_WORDS

    gait = quadsym.Gait(v=0.1, clearance=0.04, swing_z="septic", a=0.01, swing_x="quintic", slope=0.1, bank=0.05)
    shown = {
        field.name: f"{field.symbol} " if field.symbol else LAW_TITLE_WORDS[field.name]
        for field in GAIT_FIELD_TABLE
        if field.name not in ("duty", "order")  # shown only where not the paper's (below)
    }
    for name in shown:
        title = gait.title_text_without((name,))
        assert shown[name] not in title
        assert all(text in title for other, text in shown.items() if other != name)
    assert gait.title_text_without(()) == gait.title_text
    assert gait.title_text_without((*shown, "duty", "order")) == ""
    walking = quadsym.Gait(duty=0.85, order=("B1", "B3", "B2", "B4"))
    assert "beta = 0.85" in walking.title_text and "order B1-B3-B2-B4" in walking.title_text
    assert "beta" not in walking.title_text_without(("duty",))
    assert "order" not in walking.title_text_without(("order",))
    assert "beta" not in quadsym.Gait().title_text and "order" not in quadsym.Gait().title_text
