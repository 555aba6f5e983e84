"""Property-based tests: random valid robots and gaits obey the balances; random
junk anywhere gives a ValueError or a valid result, never another exception."""

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

import quadsym
from quadsym import cli
from quadsym.dynamics.criteria import CRITERIA
from quadsym.model.robot import PER_LEG_FIELDS, RANGE_FIELDS, STROKE_FIELDS
from tests.reference import finite_difference_motion, power_balance_residual, whole_robot_residuals

PAPER = quadsym.Robot.paper()
# The fields that shape the dynamics (not the ranges and strokes checked against the motion).
SCALAR_FIELDS = [f.name for f in dataclasses.fields(quadsym.Robot) if f.name not in (*PER_LEG_FIELDS, *RANGE_FIELDS)]
SHAPE_PER_LEG_FIELDS = [name for name in PER_LEG_FIELDS if name not in RANGE_FIELDS]
# Deterministic in CI: the same examples every run.
PHYSICS = settings(
    max_examples=100,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.filter_too_much, HealthCheck.too_slow],
)
JUNK = settings(max_examples=300, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])


@st.composite
def robots(draw):
    """Every field within +-30 % of the paper's robot (per-leg fields leg by leg)."""
    factor = st.floats(0.7, 1.3)
    changes = {name: getattr(PAPER, name) * draw(factor) for name in SCALAR_FIELDS}
    for name in SHAPE_PER_LEG_FIELDS:
        changes[name] = tuple(v * draw(factor) for v in getattr(PAPER, name))
    return PAPER.replace(**changes)


@st.composite
def gaits(draw):
    """Both swing x-laws and named z-laws; constant speed, speeding up (from rest too) or braking."""
    swing = dict(
        swing_x=draw(st.sampled_from(["paper", "quintic"])), swing_z=draw(st.sampled_from(["quartic", "septic"]))
    )
    clearance = draw(st.floats(0.0, 0.12))
    kind = draw(st.sampled_from(["constant", "speeding-up", "braking"]))
    if kind == "constant":
        return quadsym.Gait(v=draw(st.floats(0.02, 0.4)), clearance=clearance, **swing)
    if kind == "speeding-up":
        return quadsym.Gait(v=draw(st.floats(0.0, 0.3)), a=draw(st.floats(0.001, 0.02)), clearance=clearance, **swing)
    return quadsym.Gait(v=draw(st.floats(0.05, 0.3)), a=-draw(st.floats(0.001, 0.01)), clearance=clearance, **swing)


def _solvable(robot, gait):
    """A few interior times of the first four phases, or None where the case is impossible."""
    try:
        plan = quadsym.model.gait.schedule(robot, gait, horizon=0.0)
    except ValueError:
        return None
    inside = np.array([0.13, 0.41, 0.77])
    count = min(4, plan.phase_T.size)
    return np.concatenate([plan.phase_start[k] + inside * plan.phase_T[k] for k in range(count)])


@PHYSICS
@given(robot=robots(), gait=gaits(), criterion=st.sampled_from(list(CRITERIA)), lateral=st.booleans())
def test_random_robots_and_gaits_balance(robot, gait, criterion, lateral):
    t = _solvable(robot, gait)
    assume(t is not None)
    try:
        result = quadsym.solve(robot, gait, t, criterion=criterion, lateral=lateral)
    except ValueError as exc:
        assume("unreachable" not in str(exc) and "degenerate" not in str(exc) and "stops" not in str(exc))
        raise
    for name in ("N", "F", "F_y", "F_D", "F_A", "stability_margin", "min_normal"):
        assert np.all(np.isfinite(getattr(result, name))), name
    motion, _ = finite_difference_motion(robot, gait, t)
    # per-leg power balance, relative to the size of its terms
    for leg in range(4):
        assert np.max(np.abs(power_balance_residual(robot, gait.a, result, motion, leg))) < 1e-7
    # whole robot: sum F and sum M about C vanish, relative to the weight (and weight x size)
    force, moment = whole_robot_residuals(robot, gait.a, result, motion)
    weight = robot.total_mass * robot.g
    checked_force = force if lateral else force[:, [0, 2]]  # without F_y, sum F_y is not among the equations
    assert np.max(np.abs(checked_force)) < 1e-7 * weight
    assert np.max(np.abs(moment)) < 1e-7 * weight * (robot.L1 + robot.L2)


# --- junk ------------------------------------------------------------------------

junk = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(),
    st.integers(min_value=10**300),
    st.floats(),
    st.complex_numbers(),
    st.text(max_size=12),
    st.binary(max_size=8),
    st.lists(st.floats(), max_size=6),
    st.tuples(st.integers(), st.text()),
    st.dictionaries(st.text(max_size=4), st.integers(), max_size=3),
    st.sets(st.integers(), max_size=5),
    st.sampled_from(
        [
            np.array([1 + 1j]),
            np.array(["a"]),
            np.zeros((2, 2)),
            np.ma.masked_array([1.0], [1]),
            np.array([np.datetime64("2026-01-01")]),
            np.float32(0.1),
            np.int64(3),
            np.array([0.06] * 4),
        ]
    ),
)


def _valid_or_value_error(call):
    try:
        return call()
    except ValueError:
        return None


@JUNK
@given(field=st.sampled_from([f.name for f in dataclasses.fields(quadsym.Robot)]), value=junk)
def test_junk_robot_fields(field, value):
    robot = _valid_or_value_error(lambda: PAPER.replace(**{field: value}))
    if robot is not None:
        values = [getattr(robot, f.name) for f in dataclasses.fields(robot) if f.name not in STROKE_FIELDS]
        flat = [v for value in values for v in (value if isinstance(value, tuple) else (value,))]
        assert all(isinstance(v, float) and math.isfinite(v) for v in flat)
        strokes = [getattr(robot, name) for name in STROKE_FIELDS]  # unset: inf
        assert all(isinstance(v, float) and v > 0 and not math.isnan(v) for v in strokes)


@JUNK
@given(field=st.sampled_from(["v", "clearance", "swing_z", "swing_x", "a"]), value=junk)
def test_junk_gait_fields(field, value):
    _valid_or_value_error(lambda: quadsym.Gait(**{field: value}))


@JUNK
@given(argument=st.sampled_from(["robot", "gait", "t", "criterion", "stiffness", "lateral"]), value=junk)
def test_junk_solve_arguments(argument, value):
    arguments = dict(
        robot=PAPER,
        gait=quadsym.Gait(),
        t=np.linspace(0.0, 8.0, 5),
        criterion="motor-power",
        stiffness=(1.0, 1.0),
        lateral=False,
    )
    arguments[argument] = value
    result = _valid_or_value_error(lambda: quadsym.solve(**arguments))
    if result is not None:
        for name in ("N", "F", "F_y", "F_D", "F_A", "stability_margin", "min_normal"):
            assert np.all(np.isfinite(getattr(result, name)))


@JUNK
@given(argument=st.sampled_from(["robot", "gait", "lateral"]), value=junk)
def test_junk_limit_speed_arguments(argument, value):
    arguments = dict(robot=PAPER, gait=quadsym.Gait(swing_z="septic"), lateral=False)
    arguments[argument] = value
    result = _valid_or_value_error(lambda: quadsym.limit_speed(**arguments))
    if result is not None:
        assert result.v >= 0.0 and not math.isnan(result.v)


@JUNK
@given(argument=st.sampled_from(["grid", "name", "values", "criterion", "progress", "lateral"]), value=junk)
def test_junk_sweep_arguments(argument, value):
    arguments = dict(robot=PAPER, gait=quadsym.Gait(), grid={"h": [0.15]}, progress=False)
    if argument == "name":
        arguments["grid"] = {value: [0.15]} if isinstance(value, (str, int, float, type(None), bool, bytes)) else {}
    elif argument == "values":
        arguments["grid"] = {"clearance": value}
    else:
        arguments[argument] = value
    result = _valid_or_value_error(lambda: quadsym.sweep(**arguments))
    if result is not None:
        assert np.all(np.isfinite(result.peak_F_A[result.valid]))


# --- the command line ------------------------------------------------------------

OPTIONS = [
    "--v",
    "--clearance",
    "--swing-z",
    "--swing-x",
    "--a",
    "--set",
    "--criterion",
    "--stiffness",
    "--robot",
    "--t0",
    "--t1",
    "--n",
    "--grid",
    "--format",
    "--plot",
]
COMMANDS = ["solve", "limit-speed", "sweep"]


@settings(max_examples=60, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(
    command=st.sampled_from(COMMANDS),
    option=st.sampled_from(OPTIONS),
    value=st.one_of(
        st.text(max_size=20),
        st.sampled_from(["nan", "inf", "-1", "0", "1e400", "[1, 2]", "x=", "m=1e999", "h=0:1:0", "=", "1,2,3", "\n"]),
    ),
)
def test_command_line_junk_is_one_line_or_success(tmp_path_factory, capsys, command, option, value):
    out = tmp_path_factory.mktemp("out") / "out"
    argv = [command, option, value, "--out", str(out)]
    if command == "sweep" and option != "--grid":
        argv += ["--grid", "clearance=0.05"]
    if command == "solve":
        argv += ["--n", "5"] if option != "--n" else []
    code = cli.main(argv)
    captured = capsys.readouterr()
    assert code in (0, 2), captured.err
    if code == 2:
        lines = captured.err.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("quadsym: error: ")
        assert not out.exists() or not any(out.iterdir())
    else:
        assert any(out.iterdir())


@pytest.mark.parametrize(
    "argv",
    [
        ["solve", "--v", "nan"],
        ["solve", "--v", "1e-200"],
        ["paper", "--v", "1e-200"],
        ["solve", "--clearance", "inf"],
        ["solve", "--set", "m=1e999"],
        ["solve", "--set", "m=nan"],
        ["solve", "--set", "x_A=[1, 2, 3, 4, 5]"],
        ["solve", "--set", "m=true"],
        ["solve", "--set", "m='5'"],
        ["solve", "--swing-z", "1,2,x"],
        ["solve", "--swing-z", ""],
        ["solve", "--n", "-3"],
        ["solve", "--t0", "nan"],
        ["solve", "--t1", "inf"],
        ["limit-speed", "--set", "L1=0.01"],
        ["sweep", "--grid", "h=a:b:c"],
        ["sweep", "--grid", "h=1:2:3:4"],
        ["sweep", "--grid", "v=0.1", "--grid", "v=0.2"],
        ["sweep", "--grid", "h=0.15", "--plot", "x"],
        ["solve", "--out"],
        ["solve", "--criterion", "none"],
        ["solve", "--stiffness", "1,-1", "--criterion", "foot-force"],
        ["limit-speed", "--a", "0.1"],
        ["sweep", "--grid", "h=0.15", "--a", "0.1"],
    ],
    ids=str,
)
def test_known_bad_command_lines(tmp_path, capsys, argv):
    out = tmp_path / "out"
    code = cli.main([*argv, "--out", str(out)] if argv[-1] != "--out" else argv)
    lines = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(lines) == 1 and lines[0].startswith("quadsym: error: ")
    assert not out.exists()
