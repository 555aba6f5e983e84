"""The explorer without a browser: its inputs, its numbers against the API's own
(solve, limit_speed, sweep), its messages, robot files and the sweep tab.

The page in a real browser is tests/test_explore_browser.py."""

from __future__ import annotations

import dataclasses
import html
import math
from types import SimpleNamespace

import numpy as np
import panel as pn
import pytest

import quadsym
from quadsym.cli import main
from quadsym.explore.app import Explorer
from quadsym.explore.figures import UNBOUNDED_COLOUR, ForcePlots, MachineViews, force_data, jump_data, machine_data
from quadsym.explore.inputs import GAIT_INPUTS, GROUND_INPUTS, ROBOT_GROUPS, SPLIT_INPUTS, FieldInput
from quadsym.explore.sweeping import SweepJob, sweep_spec
from quadsym.explore.views import design_views
from quadsym.model.gait_fields import GAIT_FIELD_TABLE, GAIT_FIELDS, NUMBER_FIELDS
from quadsym.model.robotfile import setup_from_toml
from quadsym.present.animation import tilted
from quadsym.present.links import SPLIT_DEFAULTS, Design, design_from_query, design_value

SEPTIC = quadsym.Gait(swing_z="septic")


def enter(explorer: Explorer, name: str, text: str, widget: int = 0) -> None:
    explorer.inputs[name].widgets[widget].value = text


def message(explorer: Explorer, name: str) -> str:
    field = explorer.inputs[name]
    if not field.message.visible:
        return ""
    return html.unescape(field.message.object.split(">", 1)[1].rsplit("<", 1)[0])


def test_every_field_of_the_design_has_one_input():
    robot_names = [name for _, names in ROBOT_GROUPS for name in names]
    assert sorted(robot_names) == sorted(f.name for f in dataclasses.fields(quadsym.Robot))
    assert len(robot_names) == len(set(robot_names))
    assert sorted(GAIT_INPUTS) == sorted(GAIT_FIELDS)
    assert set(SPLIT_INPUTS) == set(SPLIT_DEFAULTS)


def test_the_gait_inputs_are_the_gait_field_tables():
    """Each gait input, in the table's order, has the table's label and slider (a typed
    field none), and a degree field is shown in degrees and read back in radians."""
    assert GAIT_INPUTS == tuple(field.name for field in GAIT_FIELD_TABLE)
    for field in GAIT_FIELD_TABLE:
        widget = FieldInput(field.name).widgets[0]
        assert widget.label == field.label, field.name
        is_slider = isinstance(widget, pn.widgets.FloatSlider)
        assert is_slider == (field.slider is not None), field.name
        if is_slider:
            assert (widget.start, widget.end, widget.step) == field.slider, field.name
    for field in GAIT_FIELD_TABLE:
        if field.name in NUMBER_FIELDS:
            start, end, _ = field.slider or (-1.0, 1.0, None)
            shown = (start + 2 * end) / 3  # in the unit shown
            held = math.radians(shown) if field.degrees else shown
            entry = FieldInput(field.name)
            entry.show(held)
            assert float(entry.widgets[0].value) == pytest.approx(shown, rel=1e-15), field.name
            assert entry.read() == pytest.approx(held, rel=1e-15), field.name


def test_the_inputs_show_a_design_and_read_it_back():
    robot = quadsym.Robot.paper().replace(x_A=(0.061, 0.06, -0.06, -0.059), x_stroke=0.3, m=48.5)
    gait = quadsym.Gait(
        v=0.1, clearance=0.04, swing_z=(0.0, 0.0, 16.0, -32.0, 16.0), slope=0.05, duty=0.8, order="B2,B3,B1,B4"
    )
    design = Design(robot, gait, "foot-force", (1.0, 2.5), False)
    explorer = Explorer(design)
    assert explorer.design == design
    for name, field in explorer.inputs.items():
        owner = gait if name in GAIT_INPUTS else robot if name in robot.__dataclass_fields__ else design
        expected = design_value(design, name) if name in GROUND_INPUTS else getattr(owner, name)
        if name in GAIT_FIELDS and GAIT_FIELDS[name].degrees:  # the slider shows degrees
            assert field.read() == pytest.approx(expected, rel=1e-15, abs=1e-18), name
        else:
            assert field.read() == expected, name
    assert explorer.inputs["z_stroke"].widgets[0].value == "inf"
    assert explorer.inputs["slope"].widgets[0].value == pytest.approx(math.degrees(0.05), rel=1e-15)
    explorer.inputs["slope"].widgets[0].value = 10.0
    assert explorer.design.gait.slope == math.radians(10.0)


def test_the_views_are_the_apis_numbers():
    design = Design(gait=SEPTIC)
    views = design_views(design)
    data = force_data(views, "N")
    inside = np.isfinite(data["t"])
    t = data["t"][inside]
    t = t[np.abs(t / views.curves.T - np.round(t / views.curves.T)) > 1e-6]  # off the phase boundaries
    result = quadsym.solve(design.robot, design.gait, t)
    pick = np.isin(data["t"], t)
    for leg, name in enumerate(quadsym.LEGS):
        down = result.support[leg]
        np.testing.assert_allclose(data[name][pick][down], result.N[leg][down], rtol=0, atol=1e-9)
        assert np.all(np.isnan(data[name][pick][~down]))  # a swinging foot has no ground force drawn
    for quantity in ("F_D", "F_A"):
        plotted = force_data(views, quantity)
        np.testing.assert_allclose(plotted["B3"][pick], getattr(result, quantity)[2], rtol=0, atol=1e-9)
    limit = quadsym.limit_speed(design.robot, design.gait)
    assert views.limit == limit
    energy = quadsym.energy(design.robot, design.gait)
    assert views.energy.cost_of_transport == energy.cost_of_transport
    assert [row["peak_force_N"] for row in views.motors] == list(energy.peak_force.ravel())


def test_the_jump_markers_are_solves_just_before_and_at_each_boundary():
    design = Design()
    views = design_views(design)
    T = views.curves.T
    boundaries = np.array([T, 2 * T, 3 * T, 4 * T])
    # A solve 1e-7 T before each boundary and at it (where the new phase applies).
    before = quadsym.solve(design.robot, design.gait, boundaries - 1e-7 * T)
    after = quadsym.solve(design.robot, design.gait, boundaries % (4 * T))
    for quantity in ("F_D", "F_A", "N"):
        jumps = jump_data(views, quantity)
        found = {(leg, round(x / T)) for leg, x in zip(jumps["leg"], jumps["x"])}
        low, high = getattr(before, quantity), getattr(after, quantity)
        if quantity == "N":
            low, high = np.where(before.support, low, 0.0), np.where(after.support, high, 0.0)
        scale = np.abs(np.concatenate(views.curves.values[quantity], axis=1)).max()
        expected = {
            (leg, k + 1)
            for leg in quadsym.LEGS
            for k in range(4)
            if abs(high[quadsym.LEGS.index(leg), k] - low[quadsym.LEGS.index(leg), k]) > 1e-3 * scale
        }
        assert found == expected and expected, quantity
        for leg, x, start, end in zip(jumps["leg"], jumps["x"], jumps["before"], jumps["after"]):
            k, row = round(x / T) - 1, quadsym.LEGS.index(leg)
            assert start == pytest.approx(low[row, k], abs=1e-3) and end == pytest.approx(high[row, k], abs=1e-3)


def test_the_machine_draws_its_support_feet_and_their_forces():
    views = design_views(Design(gait=dataclasses.replace(SEPTIC, duty=0.85)))
    counts = set()
    for i in range(views.frames.t.size):
        data = machine_data(views, i)
        down = views.frames.result.support[:, i]
        counts.add(int(down.sum()))
        assert len(data["polygon"]["x"]) == down.sum()
        assert len(data["arrows"]["x0"]) == down.sum()
        assert data["feet"]["fill"].count("white") == 4 - down.sum()
        legs = [leg for leg in range(4) if down[leg]]
        for k, leg in enumerate(legs):  # on flat ground an arrow is (F, N) scaled
            dx = data["arrows"]["x1"][k] - data["arrows"]["x0"][k]
            dz = data["arrows"]["z1"][k] - data["arrows"]["z0"][k]
            F, N = views.frames.result.F[leg, i], views.frames.result.N[leg, i]
            assert dx * N == pytest.approx(dz * F, abs=1e-12)
    assert counts == {3, 4}  # duty 0.85: three and four feet down


def test_a_bad_entry_gets_the_apis_message_and_the_views_stay():
    explorer = Explorer(Design(gait=SEPTIC))
    shown = explorer.views
    enter(explorer, "m", "-1")
    assert message(explorer, "m") == "Robot.m must be > 0, got -1.0"
    assert explorer.views is shown and explorer.design.robot.m == 51.0
    enter(explorer, "m", "abc")
    assert message(explorer, "m") == "m expects a number or comma-separated numbers, got 'abc'"
    enter(explorer, "x_A", "zero", widget=2)
    assert message(explorer, "x_A") == "x_A of B3 expects a number, got 'zero'"
    enter(explorer, "m", "50")
    assert message(explorer, "m") == "" and explorer.design.robot.m == 50.0 and explorer.views is not shown


def test_a_refused_design_keeps_the_last_views_until_it_is_mended():
    explorer = Explorer(Design(gait=SEPTIC))
    shown = explorer.views
    enter(explorer, "x_stroke", "0.01")
    assert "stroke" in message(explorer, "x_stroke") and "0.01" in message(explorer, "x_stroke")
    assert explorer.views is shown
    assert "the views show the last valid design" in explorer.status.object
    enter(explorer, "x_stroke", "inf")
    assert message(explorer, "x_stroke") == ""
    assert explorer.views is not shown and explorer.views.limit == shown.limit


def test_an_accelerating_gait_shows_its_curves_and_says_what_it_cannot():
    explorer = Explorer(Design(gait=SEPTIC))
    enter(explorer, "a", "0.01")
    assert explorer.design.gait.a == 0.01
    assert explorer.views.limit is None and "constant speed" in explorer.summary.object


def test_a_link_opens_its_design_and_names_its_bad_fields():
    query = "swing_z=septic&clearance=0.05&L2=0.42&m=-3&colour=red"
    explorer = Explorer(query=query)
    expected, errors = design_from_query(query)
    assert explorer.design == expected and set(errors) == {"m", "colour"}
    assert message(explorer, "m") == "from the link: Robot.m must be > 0, got -3.0"
    assert "unknown field 'colour'" in html.unescape(explorer.link_message.object) and explorer.link_message.visible
    assert explorer.views.limit == quadsym.limit_speed(expected.robot, expected.gait)


def test_a_robot_file_loads_and_the_download_reads_back():
    design = Design(quadsym.Robot.paper().replace(L2=0.43, y_D=(-0.3, 0.3, -0.3, 0.3)), SEPTIC)
    explorer = Explorer(design)
    text = explorer._toml().getvalue()
    robot, gait_fields = setup_from_toml(text)
    assert robot == design.robot and quadsym.Gait(**gait_fields) == design.gait
    other = Explorer()
    other._load(SimpleNamespace(new=text.encode()))
    assert other.design.robot == design.robot and other.design.gait == design.gait
    assert other.inputs["L2"].read() == 0.43
    other._load(SimpleNamespace(new=b"L2 = -1\n"))
    assert "Robot.L2 must be &gt; 0" in other.upload_message.object  # shown as HTML
    other._load(SimpleNamespace(new=b"\xff\xfe"))
    assert "not UTF-8" in other.upload_message.object
    assert other.design.robot == design.robot  # a bad file changes nothing


def test_the_sweep_job_gives_sweeps_numbers():
    design = Design(gait=SEPTIC)
    spec = sweep_spec("L2", (0.40, 0.50, 3), "h", (0.14, 0.16, 2))
    job = SweepJob(design, spec).start()
    job.join(timeout=600)
    assert job.finished and job.done == 2 and not job.failure
    expected = quadsym.sweep(design.robot, design.gait, {"h": [0.14, 0.16], "L2": [0.40, 0.45, 0.50]})
    np.testing.assert_array_equal(job.values, expected.v_max)
    peaks = SweepJob(design, dataclasses.replace(spec, quantity="peak_power")).start()
    peaks.join(timeout=600)
    np.testing.assert_array_equal(peaks.values, expected.peak_power)


@pytest.mark.parametrize(
    "args, text",
    [
        (("L2", (0.4, 0.5, 3), "L2", (0.1, 0.2, 3)), "must differ"),
        (("x_A", (0.4, 0.5, 3), "h", (0.1, 0.2, 3)), "sweep x field must be one of"),
        (("L2", (0.4, 0.5, 0), "h", (0.1, 0.2, 3)), "points of L2 must be a whole number from 1 to 100"),
        (("L2", (0.4, 0.5, 3), "h", (0.1, math.inf, 3)), "the range of h must be finite"),
    ],
)
def test_a_bad_sweep_is_named(args, text):
    with pytest.raises(ValueError, match=text):
        sweep_spec(*args)


def test_the_sweep_tab_fills_its_map_and_a_click_loads_the_cell():
    explorer = Explorer(Design(gait=SEPTIC))
    explorer.sweep_x_range.value = "0.40, 0.50, 3"
    explorer.sweep_y_range.value = "0.14, 0.16, 2"
    assert explorer.start_sweep()
    explorer.job.join(timeout=600)
    explorer.poll_sweep()
    assert explorer.sweep_progress.value == 100 and "done: 6 of 6" in explorer.sweep_status.object
    cells = explorer.heat.source.data
    expected = quadsym.sweep(quadsym.Robot.paper(), SEPTIC, {"h": [0.14, 0.16], "L2": [0.40, 0.45, 0.50]})
    np.testing.assert_array_equal(cells["value"], expected.v_max.ravel())
    np.testing.assert_array_equal(cells["x"], np.tile([0.40, 0.45, 0.50], 2))
    explorer.heat.source.selected.indices = [4]  # row h = 0.16, column L2 = 0.45
    assert explorer.design.robot.L2 == 0.45 and explorer.design.robot.h == 0.16
    assert explorer.inputs["L2"].read() == 0.45
    assert explorer.views.limit.v == explorer.job.values[1, 1]
    explorer.sweep_x_range.value = "0.4, 0.5"
    assert not explorer.start_sweep()
    assert "expects 'from, to, points'" in html.unescape(explorer.sweep_status.object)


def test_explore_says_which_extra_it_needs(monkeypatch, capsys):
    monkeypatch.setitem(__import__("sys").modules, "panel", None)
    assert main(["explore", "--no-browser"]) == 2
    assert "pip install 'quadsym[explore]'" in capsys.readouterr().err


def test_explore_takes_no_output_directory(capsys):
    from quadsym.cli import build_parser

    explore = build_parser()._subparsers._group_actions[0].choices["explore"]
    assert "--out" not in explore.format_help() and "--threads" in explore.format_help()
    assert main(["explore", "--out", "somewhere"]) == 2
    assert "unrecognized arguments: --out somewhere" in capsys.readouterr().err


def test_explore_refuses_a_bad_port(capsys):
    assert main(["explore", "--no-browser", "--port", "70000"]) == 2
    assert capsys.readouterr().err.strip() == "quadsym: error: --port must be from 0 to 65535, got 70000"


def test_explore_says_when_its_port_is_taken(capsys):
    import socket

    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        assert main(["explore", "--no-browser", "--port", str(port)]) == 2
    error = capsys.readouterr().err.strip()
    assert error.startswith(f"quadsym: error: cannot serve on 127.0.0.1:{port}: ") and error.endswith(
        "choose another port with --port (0: any free one)"
    )


def test_explore_opens_the_design_of_its_options(tmp_path, monkeypatch):
    from quadsym.explore import server

    robot_file = tmp_path / "robot.toml"
    robot_file.write_text("L2 = 0.43\n[gait]\nclearance = 0.04\n")
    opened = {}

    def refuse(design, host, port, auth=None):  # the design the page would open with, then stop there
        opened.update(design=design, host=host, port=port)
        raise KeyboardInterrupt

    monkeypatch.setattr(server, "make_server", refuse)
    argv = ["explore", "--robot", str(robot_file), "--swing-z", "septic", "--criterion", "foot-force", "--port", "0"]
    assert main(argv) == 130
    design = opened["design"]
    assert design.robot == quadsym.Robot.paper().replace(L2=0.43)
    assert design.gait == quadsym.Gait(clearance=0.04, swing_z="septic") and design.criterion == "foot-force"
    assert (opened["host"], opened["port"]) == ("127.0.0.1", 0)


def test_a_design_without_a_limit_speed_says_so():
    from quadsym.explore.app import summary_html
    from quadsym.explore.figures import ForcePlots

    views = design_views(Design(gait=SEPTIC))
    unlimited = dataclasses.replace(
        views, limit=dataclasses.replace(views.limit, v=math.inf, leg="", fraction=math.nan)
    )
    text = summary_html(unlimited)
    assert "no limit speed" in text and "nan %" not in text and "Binds at" not in text
    plots = ForcePlots()
    plots.update(unlimited)
    assert not plots.limits[0].visible and "binds" not in plots.figures[0].title.text


def test_the_sweep_tab_takes_slope_and_bank_in_degrees():
    explorer = Explorer(Design(gait=SEPTIC))
    explorer.sweep_x.value, explorer.sweep_y.value = "slope", "h"
    assert explorer.sweep_x_range.value == "-10, 10, 11"
    explorer.sweep_x_range.value = "-4, 4, 3"
    explorer.sweep_y_range.value = "0.15, 0.15, 1"
    assert explorer.start_sweep()
    explorer.job.join(timeout=600)
    np.testing.assert_array_equal(explorer.job.spec.x_values, np.radians([-4.0, 0.0, 4.0]))
    explorer.poll_sweep()
    np.testing.assert_allclose(explorer.heat.source.data["x"], [-4.0, 0.0, 4.0])
    explorer.heat.source.selected.indices = [2]
    assert explorer.design.gait.slope == math.radians(4.0)


def test_the_limit_slopes_and_friction_ratios_are_the_apis():
    """The summary states the limit slopes up and down at the design's mu; the friction
    ratio figure draws each support foot's |F|/N of a solve, NaN while it swings, and
    marks exactly the points Result.slipping marks, with the mu line."""
    from quadsym.explore.app import slopes_html
    from quadsym.explore.figures import friction_data

    design = Design(gait=dataclasses.replace(SEPTIC, duty=0.85), mu=0.3)
    views = design_views(design)
    up = quadsym.limit_slope(design.robot, design.gait, mu=0.3, direction="up")
    down = quadsym.limit_slope(design.robot, design.gait, mu=0.3, direction="down")
    assert views.slopes == (up, down)
    text = slopes_html(views)
    assert f'data-up="{up.slope!r}"' in text and f"up <b>{abs(up.degrees):.3f}&deg;" in text and "mu = 0.3" in text
    data = friction_data(views)
    lines = data["lines"]
    inside = np.isfinite(lines["t"])
    t = lines["t"][inside]
    result = quadsym.solve(design.robot, design.gait, t, mu=0.3)
    for leg, name in enumerate(quadsym.LEGS):
        drawn, ratio = lines[name][inside], result.mu_required[leg]
        down = result.support[leg]
        np.testing.assert_allclose(drawn[down], np.minimum(ratio[down], data["top"]), rtol=0, atol=1e-12)
        assert np.all(np.isnan(drawn[~down]))
    assert len(data["slipping"]["x"]) == int(result.slipping.sum())
    assert data["top"] >= 0.3  # the mu line is inside the axis
    # a ramp the split cannot hold at mu = 0.05: the slipping points are drawn
    ramp = Design(gait=dataclasses.replace(SEPTIC, duty=0.85, slope=math.radians(5.0)), mu=0.05)
    slipping = design_views(ramp).friction.slipping
    assert slipping.any() and len(friction_data(design_views(ramp))["slipping"]["x"]) == int(slipping.sum())


def test_unbounded_friction_shows_the_tipping_slopes_and_no_mu_line():
    views = design_views(Design(gait=dataclasses.replace(SEPTIC, duty=0.8)))
    up, down = views.slopes
    assert math.isinf(up.mu) and up.reason == "tipping"
    assert up == quadsym.limit_slope(views.design.robot, views.design.gait, mu=None)
    assert views.friction.mu is None and not views.friction.slipping.any()
    from quadsym.explore.app import slopes_html

    assert "unbounded friction" in slopes_html(views)


def test_a_typed_value_moves_its_slider_and_reaches_the_design():
    explorer = Explorer(Design(gait=SEPTIC))
    slider, typed = explorer.inputs["slope"].widgets
    typed.value = 10.0  # degrees, as the slider; a drag lands on 10.10
    assert slider.value == 10.0 and explorer.design.gait.slope == math.radians(10.0)
    assert explorer.views.design.gait.slope == math.radians(10.0) and not explorer.inputs["slope"].dragged
    assert design_from_query(explorer.history.search) == (Design(gait=explorer.design.gait), {})
    typed.value = 40.0  # beyond the slider's end: the slider reaches it
    assert slider.end == 40.0 and slider.value == 40.0
    explorer.inputs["v"].widgets[0].value = 0.13  # and a drag shows in the box
    assert explorer.inputs["v"].widgets[1].value == 0.13


def test_the_force_plots_span_one_period_and_the_side_view_holds_every_joint():
    for gait in (SEPTIC, quadsym.Gait(swing_z="septic", v=0.136, slope=math.radians(12.0))):
        explorer = Explorer(Design(gait=gait))
        period = 4 * quadsym.solve(quadsym.Robot.paper(), gait, [0.0]).T
        time_range = explorer.forces.time_range
        assert (time_range.start, time_range.end) == (0.0, period)
        assert all(fig.x_range is time_range for fig in explorer.forces.figures)
        # every joint of every frame, turned by the slope as drawn, inside the side view
        side = explorer.machine.side
        points = explorer.views.frames.points
        for name in points:
            x, z = tilted(points[name][0], points[name][2], gait.slope)
            assert side.x_range.start < x.min() and x.max() < side.x_range.end, name
            assert side.y_range.start < z.min() and z.max() < side.y_range.end, name
    feet_x, feet_z = tilted(points["C5"][0], points["C5"][2], gait.slope)
    assert feet_z.min() < -0.25  # on the 12 deg slope the rear feet are far below the body


@pytest.mark.parametrize(
    "host, basic_auth, cookie_secret, insecure, refused",
    [
        ("0.0.0.0", None, None, False, "--host 0.0.0.0 serves the design studio to the network: give --basic-auth"),
        ("192.168.1.5", None, None, False, "--host 192.168.1.5 serves"),
        ("myhost.example", None, None, False, "--host myhost.example serves"),
        ("0.0.0.0", "secret", None, True, "--insecure and --basic-auth contradict each other"),
        ("0.0.0.0", " ", None, False, "--basic-auth must not be empty"),
        ("127.0.0.1", None, "abc", False, "--cookie-secret signs the login of --basic-auth"),
    ],
)
def test_explore_refuses_the_network_without_a_password_or_insecure(host, basic_auth, cookie_secret, insecure, refused):
    from quadsym.cli.explore import access

    with pytest.raises(ValueError, match=refused):
        access(host, basic_auth, cookie_secret, insecure)


def test_explore_serves_the_network_behind_a_password_or_when_told_insecure(capsys):
    from quadsym.cli.explore import access

    for host in ("127.0.0.1", "localhost", "::1", "127.0.0.2"):
        assert access(host, None, None, False) == ({}, "this machine only")
    auth, who = access("0.0.0.0", "secret", None, False)
    assert auth["basic_auth"] == "secret" and len(auth["cookie_secret"]) >= 32 and "password" in who
    assert access("0.0.0.0", "secret", "given", False)[0]["cookie_secret"] == "given"
    assert access("0.0.0.0", None, None, True)[1].startswith("WITHOUT a password (--insecure)")
    assert main(["explore", "--no-browser", "--host", "0.0.0.0", "--port", "0"]) == 2
    error = capsys.readouterr().err.strip()
    assert error == (
        "quadsym: error: --host 0.0.0.0 serves the design studio to the network: "
        "give --basic-auth PASSWORD, or --insecure to serve it without one"
    )


def test_the_heat_map_marks_an_unbounded_cell_apart_from_its_scale():
    explorer = Explorer(Design(gait=SEPTIC))
    values = np.array([[0.5, np.inf], [1.5, np.nan]])
    explorer.heat.show(np.array([0.4, 0.5]), np.array([0.1, 0.2]), values, np.full((2, 2), ""), ("x", "y", "q"))
    assert (explorer.heat.mapper.low, explorer.heat.mapper.high) == (0.5, 1.5)
    assert explorer.heat.mapper.high_color == UNBOUNDED_COLOUR
    assert list(explorer.heat.source.data["shown"]) == ["0.5", "unbounded", "1.5", "invalid"]


# A 3 cm step up and down again (docs/model.md, "Steps and stairs").
STEPS = quadsym.Gait(
    v=0.12, swing_z="septic", clearance=0.08, ground=quadsym.Ground(steps=((1.55, 0.03), (2.0, -0.03)))
)


def quiet(call, *args, **kwargs):
    """A call whose solves over steps warn (footholds near an edge, a touch-down pulled off)."""
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", quadsym.GaitWarning)
        return call(*args, **kwargs)


@pytest.fixture(scope="module")
def stepped_views():
    return quiet(design_views, Design(gait=STEPS))


def test_a_stepped_designs_views_are_the_apis_numbers_over_the_crossing(stepped_views):
    from quadsym.present.animation import crossing_window

    views = stepped_views
    start, periods = crossing_window(views.design.robot, STEPS)
    T = views.curves.T
    assert (views.curves.t[0][0], views.curves.t[-1][-1]) == (start, start + 4 * periods * T) and periods == 4
    # the crossing: the body climbs 3 cm and comes down again within the frames
    height = views.frames.body_height
    assert height[0] == 0.0 and height.max() == pytest.approx(0.03) and height[-1] == pytest.approx(0.0, abs=1e-15)
    data = force_data(views, "N")
    t = data["t"][np.isfinite(data["t"])]
    t = t[np.abs(t / T - np.round(t / T)) > 1e-6]  # off the phase boundaries
    result = quiet(quadsym.solve, views.design.robot, STEPS, t)
    pick = np.isin(data["t"], t)
    for leg, name in enumerate(quadsym.LEGS):
        down = result.support[leg]
        np.testing.assert_allclose(data[name][pick][down], result.N[leg][down], rtol=0, atol=1e-9)
        assert np.all(np.isnan(data[name][pick][~down]))
    for quantity in ("F", "F_D", "F_A"):
        plotted = force_data(views, quantity)
        for leg, name in enumerate(quadsym.LEGS):
            values = getattr(result, quantity)[leg]
            drawn = plotted[name][pick]
            keep = result.support[leg] if quantity == "F" else np.ones(t.size, dtype=bool)
            np.testing.assert_allclose(drawn[keep], values[keep], rtol=0, atol=1e-9)
    # the frames are solve's at their times, with the stepped motion
    frames = views.frames
    again = quiet(quadsym.solve, views.design.robot, STEPS, frames.t)
    np.testing.assert_allclose(frames.result.N, again.N, atol=1e-9)
    np.testing.assert_allclose(frames.points["C5"], again.foot, atol=1e-12)
    assert views.swings[0].start == start and len(views.swings) == 4 * periods
    plots = ForcePlots()
    plots.update(views)
    assert (plots.time_range.start, plots.time_range.end) == (start, start + 4 * periods * T)
    assert sum(band.visible for band in plots.bands["N"]) == 4 * periods


def test_the_side_view_of_a_stepped_design_draws_treads_footholds_and_the_body(stepped_views):
    views, robot = stepped_views, stepped_views.design.robot
    frames, ground = stepped_views.frames, STEPS.ground
    on_step = 0
    for i in range(0, frames.t.size, 5):
        data = machine_data(views, i)
        travel = STEPS.v * frames.t[i]
        assert data["travel"] == travel and data["body_height"] == frames.body_height[i]
        # the body outline at the body's world position and height h + z_b
        assert np.mean(data["body_side"]["x"]) == pytest.approx(travel, abs=1e-12)
        assert np.mean(data["body_side"]["z"]) == pytest.approx(robot.h + frames.body_height[i], abs=1e-12)
        # the ground profile is the treads: horizontal between the edges, risers at them
        X, Z = np.array(data["ground"]["x"]), np.array(data["ground"]["z"])
        assert X.min() < travel - 1.5 and X.max() > travel + 1.5
        for x0, x1, z0 in zip(X[:-1], X[1:], Z[:-1]):
            if x0 != x1:
                assert np.all(ground.tread_height(np.linspace(x0, x1, 7)[1:-1]) == z0)
        assert data["footholds"]["x"] == [s.X for s in frames.result.footholds]
        assert data["footholds"]["z"] == [s.Z for s in frames.result.footholds]
        # each support foot (the fifth point of its leg's chain) stands on its tread
        for leg in range(4):
            if frames.result.support[leg, i]:
                foot_X, foot_Z = data["legs"]["x"][leg][4], data["legs"]["z"][leg][4]
                assert abs(foot_Z - float(ground.tread_height(foot_X))) < 1e-9
                on_step += foot_Z > 0.0
    assert on_step > 0
    machine = MachineViews()
    machine.update(views)
    machine.draw(machine_data(views, 7))
    low, high = machine.side.x_range.start, machine.side.x_range.end
    assert 0.5 * (low + high) == pytest.approx(STEPS.v * frames.t[7], abs=0.5)  # the view follows the body
    assert machine.side.y_range.start < 0.0 and machine.side.y_range.end > robot.h + 0.03


def test_a_stepped_design_says_which_studies_do_not_take_steps_yet():
    from quadsym.explore.app import motor_html
    from quadsym.explore.views import STEPPED_UNAVAILABLE

    query = "swing_z=septic&clearance=0.08&ground=1.55:0.03,2.0:-0.03"
    explorer = quiet(Explorer, query=query)
    assert explorer.design.gait == STEPS and explorer.status_text.startswith("design shown")
    views = explorer.views
    assert views.limit is None and views.energy is None and views.slopes is None and views.motors == []
    line = views.unavailable
    assert line.startswith(STEPPED_UNAVAILABLE) and "t = 0 to 32 s" in line and "\n" not in line
    assert html.escape(line) in explorer.summary.object and "Traceback" not in explorer.summary.object
    assert html.escape(line) in motor_html(views)
    assert explorer.player.end == views.frames.t.size - 1 == 4 * 48 - 1
    assert explorer.inputs["ground"].widgets[0].value == "1.55:0.03, 2.0:-0.03"
    # the page's ground input: a bad entry gets one line; the ramp; an empty box is flat ground
    enter(explorer, "ground", "1.55:0.03, 2.0")
    assert message(explorer, "ground").startswith("ground expects edges X:RISE") and explorer.views is views
    quiet(enter, explorer, "ground", "1.6:0.02")
    quiet(enter, explorer, "ramp", "0.5")
    assert explorer.views.design.gait.ground == quadsym.Ground(((1.6, 0.02),), 0.5)
    assert explorer.status_text.startswith("design shown")
    assert design_from_query(explorer.history.search)[0] == explorer.design
    quiet(enter, explorer, "ramp", "")
    quiet(enter, explorer, "ground", "")
    assert explorer.views.design.gait.ground is None and explorer.views.limit is not None
    assert explorer.player.end == 47 and explorer.status_text.startswith("design shown")
