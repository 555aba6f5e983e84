"""Stepped ground where a gait is typed or stored: the command line's --step, --stairs,
--ramp and --edge-margin, a robot file's [gait.ground] table, what `quadsym solve`
writes over a crossing, and the commands that refuse stepped ground in one line."""

import json
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import quadsym
from quadsym import cli
from quadsym.cli import build_parser, options
from quadsym.model.robotfile import setup_from_toml, setup_to_toml
from tests.test_cli import csv_columns, csv_metadata, csv_rows, run

ROBOT = quadsym.Robot.paper()
STAIRS = quadsym.Ground.stairs


def parsed_gait(*argv):
    """The gait `quadsym solve` builds from these options (nothing solved)."""
    return options.robot_and_gait(build_parser().parse_args(["solve", *map(str, argv)]))[1]


@pytest.mark.parametrize(
    "argv, ground",
    [
        (["--step", "1.55:0.03"], quadsym.Ground(steps=((1.55, 0.03),))),
        (["--step", "1.55:0.03", "--step", "2.0:-0.03"], quadsym.Ground(steps=((1.55, 0.03), (2.0, -0.03)))),
        (["--step", "2.0:-0.03", "--step", "1.55:0.03"], quadsym.Ground(steps=((1.55, 0.03), (2.0, -0.03)))),
        (["--step=-1:0.03"], quadsym.Ground(steps=((-1.0, 0.03),))),
        (["--stairs", "0.02,0.3,5"], STAIRS(0.02, 0.3, 5)),
        (["--stairs", " 0.02, 0.3, 5, 1.55 "], STAIRS(0.02, 0.3, 5, start=1.55)),
        (["--stairs=-0.02,0.3,3,2"], STAIRS(-0.02, 0.3, 3, start=2.0)),
        (
            ["--stairs", "0.02,0.3,5,1.55", "--ramp", "0.5", "--edge-margin", "0.01"],
            STAIRS(0.02, 0.3, 5, start=1.55, ramp=0.5, edge_margin=0.01),
        ),
        (
            ["--stairs", "0.02,0.3,2,1.5", "--step", "3:-0.04"],
            quadsym.Ground(steps=((1.5, 0.02), (1.8, 0.02), (3.0, -0.04))),
        ),
        (["--step", "1.55:0"], quadsym.Ground(steps=((1.55, 0.0),))),  # flat, bit for bit
    ],
    ids=[
        "step",
        "two-steps",
        "any-order",
        "negative-X",
        "stairs",
        "stairs-start",
        "down",
        "ramp-margin",
        "merged",
        "0",
    ],
)
def test_the_ground_options_build_the_ground_of_the_api(argv, ground):
    assert parsed_gait(*argv) == quadsym.Gait(ground=ground)
    assert parsed_gait(*argv, "--swing-z", "septic").ground == ground


def test_without_ground_options_the_gait_has_no_ground():
    assert parsed_gait().ground is None and parsed_gait() == quadsym.Gait()


@pytest.mark.parametrize(
    "argv, message",
    [
        (["--step", "1.55"], "--step expects X:RISE (two numbers in metres, e.g. 1.55:0.03), got '1.55'"),
        (["--step", "a:b"], "--step expects X:RISE"),
        (["--step", "1.55:0.03:1"], "--step expects X:RISE"),
        (["--step", "1.55,0.03"], "--step expects X:RISE"),
        (["--step", ""], "--step expects X:RISE"),
        (["--step", "1.55:nan"], "--step: Ground.steps rise must be finite"),
        (["--step", "inf:0.03"], "--step: Ground.steps X must be finite"),
        (["--step", "1:11"], "--step: Ground.steps rise must lie within +-10 m"),
        (["--step", "2e6:0.01"], "--step: Ground.steps X must lie within +-1e+06 m"),
        (["--step", "1.5:0.03", "--step", "1.5:0.02"], "--step: Ground.steps has two edges at X = 1.5 m"),
        (["--step", "1:0.01"] * 1001, "--step: Ground.steps holds 1001 edges; at most 1000"),
        (["--stairs", "0.02,0.3"], "--stairs expects RISE,TREAD,COUNT[,START] (metres, metres, a whole number"),
        (["--stairs", "0.02,0.3,2.5"], "--stairs expects RISE,TREAD,COUNT[,START]"),
        (["--stairs", "0.02,0.3,5,1,2"], "--stairs expects RISE,TREAD,COUNT[,START]"),
        (["--stairs", "0.02;0.3;5"], "--stairs expects RISE,TREAD,COUNT[,START]"),
        (["--stairs", "0.02,0,3"], "--stairs: stairs tread must be > 0"),
        (["--stairs", "0.02,0.3,0"], "--stairs: stairs count must be a whole number from 1 to 1000"),
        (["--stairs", "0.02,0.3,2000"], "--stairs: stairs count must be a whole number from 1 to 1000"),
        (["--stairs", "nan,0.3,3"], "--stairs: stairs rise must be finite"),
        (
            ["--stairs", "0.02,0.3,3,1.5", "--step", "1.5:0.01"],
            "--step and --stairs: Ground.steps has two edges at X = 1.5 m: give one edge with the summed rise",
        ),
        (["--ramp", "0.5"], "--ramp shape stepped ground: give --step or --stairs (or a robot file's [gait.ground])"),
        (["--edge-margin", "0.01"], "--edge-margin shape stepped ground: give --step or --stairs"),
        (["--ramp", "0.5", "--edge-margin", "0.01"], "--ramp and --edge-margin shape stepped ground"),
        (["--step", "1.55:0.03", "--ramp", "wide"], "argument --ramp: invalid float value: 'wide'"),
        (["--step", "1.55:0.03", "--edge-margin", "x"], "argument --edge-margin: invalid float value: 'x'"),
        (["--step", "1.55:0.03", "--ramp", "0"], "--ramp: Ground.ramp must be > 0"),
        (["--step", "1.55:0.03", "--ramp", "inf"], "--ramp: Ground.ramp must be finite"),
        (["--step", "1.55:0.03", "--edge-margin", "-0.01"], "--edge-margin: Ground.edge_margin must be >= 0"),
        (["--step", "1.55:0.03", "--slope", "3"], "Gait.ground with steps needs slope = bank = 0"),
        (["--step", "1.55:0.03", "--a", "0.01"], "Gait.ground with steps needs a constant speed"),
        (["--step"], "argument --step: expected one argument"),
    ],
)
def test_bad_ground_options_are_one_line_naming_the_option(tmp_path, capsys, argv, message):
    out = tmp_path / "out"
    code, _, stderr = run(capsys, "solve", *argv, "--out", out)
    lines = stderr.strip().splitlines()
    assert code == 2 and len(lines) == 1 and lines[0].startswith("quadsym: error: ")
    assert message in lines[0] and len(lines[0]) <= 620
    assert not out.exists()


@settings(max_examples=40, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(
    option=st.sampled_from(["--step", "--stairs", "--ramp", "--edge-margin"]),
    value=st.one_of(
        st.text(max_size=20),
        st.sampled_from(["1:0.01", "nan:1", "1e400:0", "0.01,0.3,3", "0.01,0.3,3,x", ":", ",,,", "1:-0.01", "\n"]),
    ),
)
def test_ground_option_junk_is_one_line_or_success(tmp_path_factory, capsys, option, value):
    out = tmp_path_factory.mktemp("out") / "out"
    code = cli.main(["solve", f"{option}={value}", "--n", "5", "--out", str(out)])
    captured = capsys.readouterr()
    assert code in (0, 2), captured.err
    if code == 2:
        lines = captured.err.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("quadsym: error: ")
        assert not out.exists() or not any(out.iterdir())
    else:
        assert (out / "solve.csv").exists()


REFUSING = [
    ["limit-speed"],
    ["energy", "--v", "0.05,0.1"],
    ["terrain"],
    ["paper"],
]


@pytest.mark.parametrize("argv", REFUSING, ids=lambda argv: argv[0])
def test_the_commands_that_do_not_take_steps_refuse_them_in_one_line(tmp_path, capsys, argv):
    out = tmp_path / "out"
    code, stdout, stderr = run(capsys, *argv, "--step", "1.55:0.03", "--out", out)
    lines = stderr.strip().splitlines()
    assert code == 2 and len(lines) == 1 and stdout == "", stderr
    assert lines[0] == (
        f"quadsym: error: quadsym {argv[0]} does not take stepped ground (--step, --stairs or a robot file's "
        "[gait.ground]) yet: quadsym steps gives a crossing's forces, limit speed, work and highest step, "
        "quadsym solve its forces"
    )
    assert not out.exists()


def test_sweep_takes_the_stairs_rise_as_an_axis(tmp_path, capsys):
    import csv
    import dataclasses

    out = tmp_path / "out"
    code, stdout, stderr = run(
        capsys, "sweep", "--grid", "rise=0.01,0.025", "--stairs", "0.02,0.3,3,1.6", "--duty", "0.85",
        "--swing-z", "septic", "--clearance", "0.12", "--v", "0.1", "--plot", "peak_F_A", "--out", out,
    )  # fmt: skip
    assert code == 0, stderr
    lines = (out / "sweep.csv").read_text().splitlines()
    rows = list(csv.DictReader(line for line in lines if not line.startswith("#")))
    assert [float(row["rise [m]"]) for row in rows] == [0.01, 0.025]
    gait = quadsym.Gait(v=0.1, swing_z="septic", clearance=0.12, duty=0.85)
    for row in rows:
        assert row["valid"] == "True", row["error"]
        stairs = dataclasses.replace(gait, ground=STAIRS(float(row["rise [m]"]), 0.3, 3, start=1.6))
        assert float(row["v_max [m/s]"]) == pytest.approx(
            quadsym.limit_speed(quadsym.Robot.paper(), stairs).v, rel=1e-12
        )
    assert (out / "sweep_peak_F_A.png").exists()


def test_motors_size_the_climb_over_the_crossings_periods(tmp_path, capsys):
    import csv

    out = tmp_path / "out"
    argv = ["--stairs", "0.02,0.3,5,1.55", "--duty", "0.85", "--swing-z", "septic", "--clearance", "0.08"]
    code, stdout, stderr = run(capsys, "motors", *argv, "--v", "0.1", "--out", out)
    assert code == 0, stderr
    text = (out / "motors.md").read_text()
    robot = quadsym.Robot.paper()
    climb = robot.total_mass * robot.g * 5 * 0.02
    assert "Over the whole periods that cover the crossing" in text and "over the steps" in text
    net = float(text.split("net work of all motors ")[1].split(" J")[0])
    assert net == pytest.approx(climb, rel=1e-6)
    lines = (out / "motors.csv").read_text().splitlines()
    rows = list(csv.DictReader(line for line in lines if not line.startswith("#")))
    assert "positive work [J over the crossing]" in rows[0]
    # the eight motors' net work, row by row, sums to the climb; none does less positive work than net
    net_rows = [float(row["net work [J over the crossing]"]) for row in rows]
    positive_rows = [float(row["positive work [J over the crossing]"]) for row in rows]
    assert len(rows) == 8 and sum(net_rows) == pytest.approx(climb, abs=5e-3)
    assert all(p >= n - 1e-3 for p, n in zip(positive_rows, net_rows))


def test_animate_draws_the_crossing_of_the_options(tmp_path, capsys):
    out = tmp_path / "out"
    code, _, stderr = run(capsys, "animate", "--step", "1.55:0.03", "--swing-z", "septic", "--fps", 2, "--out", out)
    assert code == 0, stderr
    assert (out / "walk.gif").read_bytes()[:3] == b"GIF"


def test_explore_opens_with_the_ground_of_the_options():
    args = build_parser().parse_args(["explore", "--stairs", "0.02,0.3,3", "--ramp", "0.5"])
    assert options.robot_and_gait(args)[1].ground == STAIRS(0.02, 0.3, 3, ramp=0.5)


def test_a_robot_files_steps_are_refused_too_and_flat_ground_is_not(tmp_path, capsys):
    path = tmp_path / "stairs.toml"
    path.write_text("[gait.ground]\nstairs = {rise = 0.02, tread = 0.3, count = 3}\n")
    code, _, stderr = run(capsys, "limit-speed", "--robot", path, "--out", tmp_path / "a")
    assert code == 2 and "quadsym limit-speed does not take stepped ground" in stderr
    # edges of zero rise are flat ground, bit for bit: nothing to refuse
    args = build_parser().parse_args(["limit-speed", "--step", "1.55:0"])
    assert not options.robot_and_gait(args)[1].stepped


def test_plot_takes_no_ground_and_refuses_a_solve_file_in_one_line(tmp_path, capsys):
    code, _, stderr = run(capsys, "plot", tmp_path / "x.csv", "--scalar", "v_max", "--step", "1.55:0.03")
    assert code == 2 and "unrecognized arguments: --step 1.55:0.03" in stderr
    code, _, _ = run(capsys, "solve", "--step", "1.55:0.03", "--swing-z", "septic", "--n", 9, "--out", tmp_path)
    assert code == 0
    code, _, stderr = run(capsys, "plot", tmp_path / "solve.csv", "--scalar", "v_max", "--out", tmp_path / "p")
    lines = stderr.strip().splitlines()
    assert code == 2 and len(lines) == 1 and "is not a sweep file" in lines[0]


# --- quadsym solve over a crossing ------------------------------------------------------

CROSSING = ["--step", "1.55:0.03", "--swing-z", "septic", "--clearance", "0.08", "--n", "201", "--t1", "32"]


@pytest.fixture(scope="module")
def crossing(tmp_path_factory):
    """`quadsym solve` over a 3 cm step, and quadsym.solve of the same gait on the same grid."""
    out = tmp_path_factory.mktemp("crossing")
    code = cli.main(["solve", *CROSSING, "--out", str(out)])
    gait = quadsym.Gait(swing_z="septic", clearance=0.08, ground=quadsym.Ground(steps=((1.55, 0.03),)))
    result = quadsym.solve(ROBOT, gait, np.linspace(0.0, 32.0, 201))
    return code, out, result


def test_solve_over_a_step_gives_the_forces_of_the_api_bit_for_bit(crossing):
    code, out, result = crossing
    assert code == 0
    columns = csv_columns(out / "solve.csv")
    np.testing.assert_array_equal(columns["t"], result.t)
    for quantity in ("N", "F", "F_y", "F_D", "F_A", "P_D", "P_A"):
        for leg, name in enumerate(quadsym.LEGS):
            np.testing.assert_array_equal(columns[f"{quantity}_{name}"], getattr(result, quantity)[leg])
    for leg, name in enumerate(quadsym.LEGS):
        np.testing.assert_array_equal(columns[f"support_{name}"], result.support[leg])
        np.testing.assert_array_equal(columns[f"foot_z_{name}"], result.foot[2, leg])
    np.testing.assert_array_equal(columns["body_height"], result.body_height)
    assert columns["body_height"][-1] == pytest.approx(0.03)  # the body is up the step by t = 32 s
    flat = quadsym.solve(ROBOT, quadsym.Gait(swing_z="septic", clearance=0.08), result.t)
    assert not np.array_equal(columns["N_B1"], flat.N[0])  # the step changes the forces
    assert "# gait: " in "\n".join(csv_metadata(out / "solve.csv"))
    assert any(line.endswith(", ground = steps 1.55:0.03") for line in csv_metadata(out / "solve.csv"))


def test_solve_writes_the_footholds_and_swing_clearances_beside_the_forces(crossing):
    _, out, result = crossing
    rows = csv_rows(out / "footholds.csv")
    assert [row["leg"] for row in rows] == [stance.leg for stance in result.footholds]
    for row, stance in zip(rows, result.footholds):
        assert (float(row["t"]), float(row["X"]), float(row["Z"])) == (stance.t, stance.X, stance.Z)
        assert float(row["edge_distance"]) == abs(stance.X - 1.55)
    assert {float(row["Z"]) for row in rows} == {0.0, 0.03}
    rows = csv_rows(out / "swing_clearance.csv")
    assert len(rows) == len(result.swing_clearance) > 0
    for row, swing in zip(rows, result.swing_clearance):
        assert row["leg"] == swing.leg
        values = [float(row[name]) for name in ("t_lift", "t_land", "clearance", "t_lowest", "X_lowest")]
        np.testing.assert_array_equal(values, list(swing[1:]))  # inf and nan where a swing passes no edge
    assert csv_metadata(out / "footholds.csv")[2] == csv_metadata(out / "solve.csv")[2]  # the gait line


def test_solve_summarises_the_crossing_and_warns_about_edges_and_risers_in_one_line_each(tmp_path, capsys):
    code, stdout, stderr = run(capsys, "solve", *CROSSING, "--out", tmp_path / "a")
    assert code == 0
    assert "ground: steps 1.55:0.03 (total rise +0.03 m)\n" in stdout
    assert "footholds: 20 stances; nearest an edge B2 at X = 1.5 m (t = 4 s), 0.05 m from it\n" in stdout
    assert "swings: 18, 4 over an edge; the lowest clearance 0.00125 m, B2 lifting off at t = 10 s" in stdout
    assert "wrote " in stdout and "footholds.csv" in stdout and "swing_clearance.csv" in stdout
    assert "of an edge" not in stderr and "riser" not in stderr
    # a 4 cm step, a 5 cm quartic swing and a 6 cm edge margin: one line for each kind
    argv = ["--step", "1.55:0.04", "--clearance", "0.05", "--edge-margin", "0.06", "--n", "201", "--t1", "32"]
    code, _, stderr = run(capsys, "solve", *argv, "--out", tmp_path / "b")
    lines = stderr.strip().splitlines()
    assert code == 0 and all(line.startswith("quadsym: warning: ") for line in lines)
    assert sum("within Ground.edge_margin = 0.06 m of an edge" in line for line in lines) == 1
    assert sum("would hit a riser or cut into a tread" in line for line in lines) == 1
    assert "B2 lifting off at t = 10 s, passes 0.018" in stderr


def test_solve_json_and_npz_carry_the_ground_in_their_metadata(tmp_path, capsys):
    argv = ["solve", "--stairs", "0.02,0.3,2,1.55", "--ramp", "0.5", "--swing-z", "septic", "--n", "9"]
    code, _, _ = run(capsys, *argv, "--format", "json", "--out", tmp_path / "j")
    payload = json.loads((tmp_path / "j" / "solve.json").read_text())
    gait_line = next(line for line in payload["metadata"] if line.startswith("gait: "))
    assert code == 0 and gait_line.endswith("ground = steps 1.55:0.02, 1.85:0.02, ramp 0.5 m")
    assert payload["units"]["body_height"] == "m"
    code, _, _ = run(capsys, *argv, "--format", "npz", "--out", tmp_path / "n")
    assert code == 0 and "ground = steps 1.55:0.02" in str(np.load(tmp_path / "n" / "solve.npz")["metadata"])
    assert (tmp_path / "n" / "footholds.csv").exists()


def test_flat_ground_writes_what_it_always_wrote(tmp_path, capsys):
    code, stdout, _ = run(capsys, "solve", "--swing-z", "septic", "--n", 9, "--out", tmp_path)
    assert code == 0 and "footholds" not in stdout and "body_height" not in csv_columns(tmp_path / "solve.csv")
    assert sorted(path.name for path in tmp_path.iterdir()) == ["solve.csv"]


# --- robot files: [gait.ground] ---------------------------------------------------------


def ground_of(text: str):
    fields = setup_from_toml(text, "test.toml")[1]
    return quadsym.Gait(**fields).ground


@pytest.mark.parametrize(
    "text, ground",
    [
        ("[gait.ground]\nsteps = [[1.55, 0.03], [2.0, -0.03]]\n", quadsym.Ground(steps=((1.55, 0.03), (2.0, -0.03)))),
        ("[gait.ground]\nsteps = [[2, 0.03]]\nramp = 0.5\n", quadsym.Ground(steps=((2.0, 0.03),), ramp=0.5)),
        ("[gait.ground]\nstairs = {rise = 0.02, tread = 0.3, count = 5}\n", STAIRS(0.02, 0.3, 5)),
        (
            "[gait.ground]\nstairs = {rise = 0.02, tread = 0.3, count = 5, start = 1.55}\nedge_margin = 0.01\n",
            STAIRS(0.02, 0.3, 5, start=1.55, edge_margin=0.01),
        ),
        (
            "[gait.ground.stairs]\nrise = -0.02\ntread = 0.3\ncount = 2\nstart = 2.0\n",
            STAIRS(-0.02, 0.3, 2, start=2.0),
        ),
        (
            "[gait.ground]\nsteps = [[3.0, -0.04]]\nstairs = {rise = 0.02, tread = 0.3, count = 2, start = 1.5}\n",
            quadsym.Ground(steps=((1.5, 0.02), (1.8, 0.02), (3.0, -0.04))),
        ),
        ("[gait.ground]\n", quadsym.Ground()),
        ("[gait]\nv = 0.1\n", None),
    ],
    ids=["steps", "ramp", "stairs", "stairs-start", "stairs-table", "merged", "empty", "none"],
)
def test_a_robot_files_ground_is_the_api_ground(text, ground):
    assert ground_of(text) == ground


@pytest.mark.parametrize(
    "gait",
    [
        quadsym.Gait(swing_z="septic", clearance=0.08, ground=quadsym.Ground(steps=((1.55, 0.03),))),
        quadsym.Gait(ground=STAIRS(0.02, 0.3, 5, start=1.55, ramp=0.5, edge_margin=0.01)),
        quadsym.Gait(ground=STAIRS(-0.017, 0.29, 7, start=0.1)),  # treads that are not exact in binary
        quadsym.Gait(ground=quadsym.Ground(steps=((-1.0, 0.05), (2.0, -0.1)), edge_margin=0.0)),
        quadsym.Gait(ground=quadsym.Ground()),
        quadsym.Gait(ground=quadsym.Ground(steps=((1.0, 0.0),), ramp=0.3)),
        quadsym.Gait(duty=0.85, order=("B1", "B3", "B2", "B4"), ground=quadsym.Ground(steps=((1.2, 0.02),))),
        quadsym.Gait(),
    ],
    ids=["step", "stairs", "inexact", "down", "empty", "zero-rise", "duty-order", "flat"],
)
def test_a_robot_file_round_trips_the_ground(tmp_path, gait):
    from quadsym.dynamics.split import Split

    path = tmp_path / "design.toml"
    robot = ROBOT.replace(m=60.0)
    path.write_text(setup_to_toml(robot, gait, header="a design", split=Split(mu=0.6)))
    assert quadsym.load_robot(path) == (robot, gait)
    assert quadsym.load_split(path) == Split(mu=0.6)
    assert ("[gait.ground]" in path.read_text()) == (gait.ground is not None)


@pytest.mark.parametrize(
    "text, message",
    [
        (
            "[gait.ground]\nedge_marign = 0.01\n",
            "unknown ground field(s) edge_marign in [gait.ground] (did you mean edge_margin?); "
            "known: steps, stairs, ramp, edge_margin",
        ),
        ("[gait.ground]\nstep = [[1, 0.02]]\n", "unknown ground field(s) step in [gait.ground] (did you mean steps?)"),
        ("[gait.grund]\nsteps = []\n", "unknown gait field(s) grund in [gait] (did you mean ground?)"),
        ("[gait]\nground = 3\n", "'ground' in [gait] must be a table ([gait.ground]) of steps, stairs, ramp"),
        ("[gait.ground]\nsteps = 3\n", "[gait.ground]: steps must be a list of [X, rise] pairs [m], got 3"),
        (
            "[gait.ground]\nsteps = [[1, 0.02, 3]]\n",
            "[gait.ground]: Ground.steps must be a sequence of (X, rise) pairs",
        ),
        ("[gait.ground]\nsteps = [[1, 0.02], [1, 0.01]]\n", "[gait.ground]: Ground.steps has two edges at X = 1 m"),
        ('[gait.ground]\nsteps = [[1, "up"]]\n', "[gait.ground]: Ground.steps rise must be a real number"),
        ("[gait.ground]\nramp = 0\n", "[gait.ground]: Ground.ramp must be > 0"),
        ('[gait.ground]\nedge_margin = "2 cm"\n', "[gait.ground]: Ground.edge_margin must be a real number"),
        ("[gait.ground]\nstairs = [0.02, 0.3, 5]\n", "[gait.ground]: stairs must be a table {rise = .., tread = .."),
        (
            "[gait.ground]\nstairs = {rise = 0.02, treads = 0.3, count = 5}\n",
            "[gait.ground]: stairs has unknown field(s) treads (did you mean tread?); no tread; it takes rise, tread, "
            "count and optionally start",
        ),
        ("[gait.ground]\nstairs = {rise = 0.02, tread = 0.3}\n", "[gait.ground]: stairs has no count"),
        ("[gait.ground]\nstairs = {rise = 0.02, tread = 0.3, count = 2.5}\n", "stairs count must be a whole number"),
        (
            "[gait.ground]\nsteps = [[1.5, 0.01]]\nstairs = {rise = 0.02, tread = 0.3, count = 2, start = 1.5}\n",
            "[gait.ground]: Ground.steps has two edges at X = 1.5 m",
        ),
        ("[gait]\nslope = 0.1\n[gait.ground]\nsteps = [[1, 0.02]]\n", "[gait]: Gait.ground with steps needs slope"),
    ],
)
def test_a_bad_ground_table_is_one_line_naming_the_file(tmp_path, capsys, text, message):
    path = tmp_path / "g.toml"
    path.write_text(text)
    with pytest.raises(ValueError) as error:
        quadsym.load_robot(path)
    assert message in str(error.value) and "\n" not in str(error.value) and "g.toml" in str(error.value)
    code, _, stderr = run(capsys, "solve", "--robot", path, "--out", tmp_path / "out")
    assert code == 2 and stderr.count("\n") == 1 and message in stderr
    assert not (tmp_path / "out").exists()


def test_the_options_override_the_robot_files_ground(tmp_path):
    path = tmp_path / "ground.toml"
    path.write_text("[gait]\nv = 0.1\n[gait.ground]\nsteps = [[1.55, 0.03]]\nramp = 0.5\nedge_margin = 0.01\n")
    robot = str(path)
    from_file = quadsym.Ground(steps=((1.55, 0.03),), ramp=0.5, edge_margin=0.01)
    assert parsed_gait("--robot", robot) == quadsym.Gait(v=0.1, ground=from_file)
    # new edges replace the file's; its ramp and margin stay unless given
    assert parsed_gait("--robot", robot, "--step", "2:0.02").ground == quadsym.Ground(((2.0, 0.02),), 0.5, 0.01)
    assert parsed_gait("--robot", robot, "--stairs", "0.01,0.3,2").ground == STAIRS(0.01, 0.3, 2, 1.5, 0.5, 0.01)
    # --ramp or --edge-margin alone reshape the file's ground
    assert parsed_gait("--robot", robot, "--ramp", "0.4").ground == quadsym.Ground(((1.55, 0.03),), 0.4, 0.01)
    assert parsed_gait("--robot", robot, "--edge-margin", "0").ground == quadsym.Ground(((1.55, 0.03),), 0.5, 0.0)
    assert parsed_gait("--robot", robot, "--v", "0.08").ground == from_file


def test_a_robot_file_with_a_ground_solves_as_the_options_do(tmp_path, capsys):
    path = tmp_path / "step.toml"
    path.write_text('[gait]\nswing_z = "septic"\n[gait.ground]\nsteps = [[1.55, 0.03]]\n')
    code, _, _ = run(capsys, "solve", "--robot", path, "--n", 41, "--t1", 16, "--out", tmp_path / "file")
    assert code == 0
    code, _, _ = run(capsys, "solve", *CROSSING[:4], "--n", 41, "--t1", 16, "--out", tmp_path / "options")
    assert code == 0
    for name in ("solve.csv", "footholds.csv", "swing_clearance.csv"):
        file_rows, option_rows = csv_rows(tmp_path / "file" / name), csv_rows(tmp_path / "options" / name)
        assert file_rows == option_rows and file_rows
    assert math.isfinite(float(csv_columns(tmp_path / "file" / "solve.csv")["body_height"][-1]))


def test_the_readme_documents_the_options_and_its_examples_read_as_it_says():
    import re
    from pathlib import Path

    readme = (Path(__file__).resolve().parent.parent / "README.md").read_text()
    for text in ("`--step X:RISE`", "`--stairs RISE,TREAD,COUNT[,START]`", "`--ramp R`", "`--edge-margin M`"):
        assert text in readme
    section = readme[readme.index("**Stepped ground** on the command line") :]
    commands = re.search(r"```sh\n(.*?)```", section, flags=re.S).group(1).splitlines()
    step, stairs = (options.robot_and_gait(build_parser().parse_args(line.split()[1:]))[1] for line in commands)
    assert step.ground == quadsym.Ground(steps=((1.55, 0.03),)) and step.swing_z == "septic"
    assert stairs.ground == STAIRS(0.02, 0.3, 5, start=1.55)  # the flight of "Steps and stairs"
    toml = re.search(r"```toml\n(.*?)```", section, flags=re.S).group(1)
    ground = quadsym.Ground(
        steps=((1.68, 0.03), (2.16, -0.03), *STAIRS(0.02, 0.48, 5, start=2.64).steps), ramp=0.42, edge_margin=0.02
    )
    assert quadsym.Gait(**setup_from_toml(toml)[1]) == quadsym.Gait(swing_z="septic", clearance=0.08, ground=ground)
