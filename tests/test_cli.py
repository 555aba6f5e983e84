"""The quadsym command line: outputs, numbers, and one-line errors with no partial files."""

import contextlib
import csv
import dataclasses
import io
import json
import math
import shutil
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

import quadsym
from quadsym import cli
from quadsym.model.robotfile import load_robot, paper_robot_text


def run(capsys, *argv):
    code = cli.main([str(a) for a in argv])
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def csv_metadata(path) -> list[str]:
    """The leading '# ' lines of a CSV file that quadsym wrote."""
    lines = Path(path).read_text().splitlines()
    return [line for line in lines[: next(i for i, line in enumerate(lines) if not line.startswith("#"))]]


def csv_rows(path) -> list[dict]:
    """Rows keyed by column name without its unit ('N_B1 [N]' -> 'N_B1')."""
    with open(path) as handle:
        rows = list(csv.DictReader(line for line in handle if not line.startswith("#")))
    return [{key.split(" [")[0]: value for key, value in row.items()} for row in rows]


def _value(text):
    return {"True": True, "False": False}.get(text, None) if text in ("True", "False") else float(text)


def csv_columns(path) -> dict:
    rows = csv_rows(path)
    return {k: np.array([_value(r[k]) for r in rows]) for k in rows[0]}


def test_shipped_robot_file_is_the_paper_robot():
    assert load_robot(None) == (quadsym.Robot.paper(), quadsym.Gait())
    assert "m10 = 1.42" in paper_robot_text()


def test_robot_file_overrides_only_what_it_names(tmp_path):
    path = tmp_path / "heavy.toml"
    path.write_text('m = 70.0\ny_D = [-0.3, 0.3, -0.3, 0.3]\n\n[gait]\nv = 0.2\nswing_z = "septic"\n')
    robot, gait = quadsym.load_robot(path)
    assert robot.m == 70.0 and robot.y_D == (-0.3, 0.3, -0.3, 0.3) and robot.L1 == 0.15
    assert gait == quadsym.Gait(v=0.2, swing_z="septic")


@pytest.mark.parametrize(
    "argv, files, message",
    [
        (["solve", "--set", "mass=3"], {}, "unknown robot field 'mass'"),
        (["solve", "--set", "m=abc"], {}, "--set m: 'abc' is not a number"),
        (["solve", "--set", "m"], {}, "--set expects NAME=VALUE"),
        (["solve", "--set", "x_A=[1, 2]"], {}, "Robot.x_A must hold 4 numbers"),
        (["solve", "--set", "m=-5"], {}, "Robot.m must be > 0"),
        (["solve", "--set", "L1=0.1"], {}, "unreachable geometry"),
        (["solve", "--v", "0"], {}, "Gait.v must be > 0"),
        (["limit-speed", "--clearance", "-0.01"], {}, "Gait.clearance must be >= 0"),
        (["solve", "--n", "0"], {}, "--n must be at least 1 time point"),
        (["solve", "--t0", "5", "--t1", "1"], {}, "must not be before --t0"),
        (["sweep", "--grid", "h=0.1:0.2:0"], {}, "has 0 points"),
        (["sweep", "--grid", "x_A=0.1"], {}, "per-leg field x_A cannot be swept"),
        (["sweep", "--grid", "h"], {}, "--grid expects NAME=SPEC"),
        (["solve", "--robot", "{dir}/bad.toml"], {"bad.toml": "m = [1"}, "is not valid TOML"),
        (["solve", "--robot", "{dir}/typo.toml"], {"typo.toml": "mass = 1.0"}, "unknown robot field(s) mass"),
        (["solve", "--robot", "{dir}/wrong.toml"], {"wrong.toml": 'm = "heavy"'}, "Robot.m must be a real number"),
        (["solve", "--robot", "{dir}/missing.toml"], {}, "cannot read robot file"),
        (["solve", "--swing-z", "cubic"], {}, "--swing-z expects quartic, septic or polynomial coefficients"),
        (["solve", "--swing-z", "0,0,8,-16,8"], {}, "needs max f = 1"),
        (["limit-speed", "--swing-z", "0,1,-1"], {}, "needs f'(0) = 0"),
        (["paper", "--swing-x", "cubic"], {}, "Gait.swing_x must be one of paper, quintic"),
        (["solve", "--robot", "{dir}/g.toml"], {"g.toml": '[gait]\nswing_z = "cubic"'}, "g.toml [gait]: Gait.swing_z"),
        (["solve", "--robot", "{dir}/g.toml"], {"g.toml": "[gait]\nspeed = 1"}, "unknown gait field(s) speed"),
        (["sweep", "--grid", "swing_z=quartic,cubic"], {}, "Gait.swing_z must be one of"),
        (
            ["solve", "--robot", "{dir}/t.toml"],
            {"t.toml": "[gate]\nv = 0.1"},
            "unknown table(s) [gate] (did you mean [gait]?); a robot file holds robot fields, a [gait] and a "
            "[split] table",
        ),
        (
            ["solve", "--robot", "{dir}/k.toml"],
            {"k.toml": "L_2 = 0.4"},
            "unknown robot field(s) L_2 (did you mean L2?)",
        ),
        (
            ["solve", "--robot", "{dir}/g.toml"],
            {"g.toml": "[gait]\nclearence = 0.1"},
            "unknown gait field(s) clearence in [gait] (did you mean clearance?)",
        ),
        (["solve", "--set", "L_2=0.4"], {}, "unknown robot field 'L_2' (did you mean L2?)"),
        # counts and sizes beyond their bounds, refused before any work
        (["sweep", "--grid", "h=0.1:0.2:1000001"], {}, "--grid h: grid range '0.1:0.2:1000001' has 1,000,001 points"),
        (
            ["sweep", "--grid", "h=0.1:0.2:1000", "--grid", "L2=0.3:0.5:1000", "--grid", "m=40:60:11"],
            {},
            "the sweep grid has 11,000,000 cases; at most 10,000,000 run in one call",
        ),
        (["sweep", "--grid", "h=nan:0.2:3"], {}, "--grid h: grid range 'nan:0.2:3' must start and stop at finite"),
        (["terrain", "--mu", "0:1:1001"], {}, "--mu: grid range '0:1:1001' has 1,001 points; at most 1,000"),
        (["terrain", "--duties", ",".join(["0.8"] * 101)], {}, "hold 101 numbers; at most 100"),
        (["terrain", "--speed-mu", "inf"], {}, "--speed-mu must be a finite number > 0"),
        (["animate", "--fps", "60", "--periods", "20", "--v", "0.01"], {}, "frames; at most 10,000: lower fps or"),
        (["solve", "--robot", "/dev/zero"], {}, "robot file /dev/zero is larger than 1,000,000 bytes"),
        (["solve", "--robot", "{dir}/big.toml"], {"big.toml": "#" * 1_000_001}, "is larger than 1,000,000 bytes"),
    ],
)
def test_bad_input_gives_one_line_and_no_files(tmp_path, capsys, argv, files, message):
    for name, text in files.items():
        (tmp_path / name).write_text(text)
    out = tmp_path / "out"
    code, stdout, stderr = run(capsys, *[a.format(dir=tmp_path) for a in argv], "--out", out)
    assert code == 2
    lines = stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("quadsym: error: ") and message in lines[0]
    assert not out.exists()


@pytest.mark.parametrize("fmt", ["csv", "npz", "json"])
def test_solve_writes_forces_and_derived_quantities(tmp_path, capsys, fmt):
    code, stdout, stderr = run(capsys, "solve", "--t0", 0.5, "--t1", 7.5, "--n", 57, "--format", fmt, "--out", tmp_path)
    assert code == 0 and f"solve.{fmt}" in stdout
    if fmt == "csv":
        columns = csv_columns(tmp_path / "solve.csv")
    elif fmt == "npz":
        columns = dict(np.load(tmp_path / "solve.npz"))
    else:
        columns = {k: np.array(v) for k, v in json.loads((tmp_path / "solve.json").read_text())["columns"].items()}
    t = np.linspace(0.5, 7.5, 57)
    np.testing.assert_allclose(columns["t"], t)
    reference = quadsym.solve(quadsym.Robot.paper(), quadsym.Gait(), t)
    for q in ("N", "F", "F_D", "F_A"):
        for leg, name in enumerate(quadsym.LEGS):
            np.testing.assert_allclose(columns[f"{q}_{name}"], getattr(reference, q)[leg], rtol=1e-12, atol=1e-12)
    np.testing.assert_array_equal(columns["support_B2"], reference.support[1])
    # support feet sit at z = -h; the foot lies on the pantograph line A + k (D - A)
    down = columns["support_B1"].astype(bool)
    np.testing.assert_allclose(columns["foot_z_B1"][down], -0.15, atol=1e-12)
    np.testing.assert_allclose(columns["foot_y_B1"], 4 * -0.28 - 3 * -0.25, atol=1e-12)
    # B1's plane angle is below zero (right front leg points outward-forward)
    assert np.all(columns["phi_B1"] > 330) and np.all(columns["alpha_B1"] < columns["beta_B1"])


def test_solve_warns_in_one_line_when_a_foot_is_pulled_off_or_phi_leaves_its_range(tmp_path, capsys):
    """The paper's quartic law pulls B1 and B2 off the ground just after touch-down
    (v_max = 0): one line says so.  Its leg planes turn 3.2 deg beyond the paper's
    ranges, within the paper robot's 4 deg slack: nothing is said about phi, unless
    the slack is set to 0, and then in one line, with the stroke end's 333.43 deg."""
    code, _, stderr = run(capsys, "solve", "--n", 81, "--out", tmp_path)
    lines = [line for line in stderr.splitlines() if line.startswith("quadsym: warning:")]
    assert code == 0 and len(lines) == 2 and len(stderr.splitlines()) == 2
    assert "normal force of B1, B2 goes below zero (down to -0.7522 N, B1 at t = 0 s)" in lines[0]
    # the friction the split needs: unbounded at the touch-downs at t = 0 and 4 s
    assert "needs |F|/N > 1" in lines[1] and "--mu" in lines[1]
    code, _, stderr = run(capsys, "solve", "--n", 81, "--swing-z", "septic", "--out", tmp_path / "septic")
    assert code == 0 and len(stderr.splitlines()) == 1 and "needs |F|/N > 1" in stderr
    code, _, stderr = run(capsys, "solve", "--n", 81, "--swing-z", "septic", "--mu", 0.6, "--out", tmp_path / "mu")
    assert code == 0 and stderr == ""
    argv = ["solve", "--n", 81, "--swing-z", "septic", "--set", "phi_slack=0", "--out", tmp_path / "strict"]
    code, _, stderr = run(capsys, *argv)
    assert code == 0 and len(stderr.splitlines()) == 2
    assert "B1's leg plane turns to 331.77 deg" in stderr and "beyond its range 335-360 deg" in stderr
    assert "(x_D = 0.12 m) is at 333.43 deg: the range is narrower than the stroke" in stderr
    columns = csv_columns(tmp_path / "strict" / "solve.csv")
    assert not columns["phi_in_range_B1"].all() and columns["phi_B1"].min() < 333.44


def test_limit_speed_command_matches_the_api(tmp_path, capsys):
    code, stdout, _ = run(capsys, "limit-speed", "--swing-z", "septic", "--clearance", 0.05, "--out", tmp_path)
    exact = quadsym.limit_speed(quadsym.Robot.paper(), quadsym.Gait(clearance=0.05, swing_z="septic"))
    record = json.loads((tmp_path / "limit_speed.json").read_text())
    assert code == 0 and record["v_max"] == exact.v and record["leg"] == exact.leg
    assert f"{exact.v:.6g}" in stdout
    margin = csv_columns(tmp_path / "margin.csv")
    assert margin["min_N"].min() > -1e-9 * 911 and (tmp_path / "margin.png").read_bytes()[:4] == b"\x89PNG"
    assert "for duty 0.75, slope 0 deg, bank 0 deg, unbounded friction, total mass 92.88 kg\n" in stdout


def test_limit_speed_says_which_gait_and_robot_its_limit_is_for(tmp_path, capsys):
    argv = ["limit-speed", "--duty", "0.85", "--slope", "3", "--mu", "0.6", "--set", "m=71", "--out", tmp_path]
    code, stdout, _ = run(capsys, *argv)
    robot = quadsym.Robot.paper()
    heavier = dataclasses.replace(robot, m=71.0)
    extra = heavier.total_mass - robot.total_mass
    assert code == 0 and extra == pytest.approx(20.0)
    expected = f"slope 3 deg, bank 0 deg, feet of friction mu = 0.6, total mass {heavier.total_mass:.4g} kg"
    assert f"for duty 0.85, {expected} (+20 kg on the paper's robot)" in stdout


def test_a_limit_slope_prints_its_degrees():
    text = repr(quadsym.limit_slope(quadsym.Robot.paper(), quadsym.Gait(swing_z="septic", duty=0.85), mu=0.5))
    slope = quadsym.limit_slope(quadsym.Robot.paper(), quadsym.Gait(swing_z="septic", duty=0.85), mu=0.5)
    assert f"up {slope.degrees:.4f} deg = {slope.slope:.6g} rad at mu = 0.5" in text and slope.reason in text


def test_sweep_command_writes_every_case_and_a_heat_map(tmp_path, capsys):
    code, stdout, _ = run(
        capsys,
        "sweep",
        "--grid",
        "clearance=0.0:0.1:3",
        "--grid",
        "h=0.14,0.16",
        "--swing-z",
        "septic",
        "--plot",
        "peak_F_A",
        "--out",
        tmp_path,
    )
    assert code == 0 and "swept 6 cases" in stdout
    rows = csv_rows(tmp_path / "sweep.csv")
    assert len(rows) == 6 and list(rows[0])[:2] == ["clearance", "h"]
    case = quadsym.limit_speed(quadsym.Robot.paper().replace(h=0.16), quadsym.Gait(clearance=0.05, swing_z="septic"))
    assert float(rows[3]["v_max"]) == pytest.approx(case.v, rel=1e-12)
    assert (tmp_path / "sweep_peak_F_A.png").exists() and (tmp_path / "sweep_peak_F_A.svg").exists()
    # the gait line holds the base clearance; the file says which fields its rows vary
    assert "# swept: clearance, h (each row's own value; the robot and gait lines give the rest)" in csv_metadata(
        tmp_path / "sweep.csv"
    )


class Terminal(io.StringIO):
    """Captured text that says it is a terminal, as stderr is in an interactive shell."""

    def isatty(self):
        return True


@pytest.fixture(scope="module")
def paper_run(tmp_path_factory):
    """quadsym paper's output directory and what it wrote on a terminal's stderr."""
    out, terminal = tmp_path_factory.mktemp("paper"), Terminal()
    with contextlib.redirect_stderr(terminal):
        assert cli.main(["paper", "--out", str(out)]) == 0
    return out, terminal.getvalue()


@pytest.fixture(scope="module")
def paper_output(paper_run):
    return paper_run[0]


def test_paper_shows_its_progress_on_a_terminal(paper_run):
    from quadsym.cli.paper import PAPER_STEPS

    stderr = paper_run[1]
    assert "paper: 100%" in stderr and f"{PAPER_STEPS}/{PAPER_STEPS} [" in stderr and "step/s" in stderr
    assert f"{PAPER_STEPS + 1}/{PAPER_STEPS}" not in stderr  # every step counted once


def test_paper_command_writes_figures_curves_and_report(paper_output):
    for stem in (
        "figure7_normal_forces",
        "figure8_friction",
        "figure9_horizontal_thrust",
        "figure10_vertical_thrust",
        "limit_speed_vs_clearance",
    ):
        assert (paper_output / f"{stem}.png").read_bytes()[:4] == b"\x89PNG"
        svg = (paper_output / f"{stem}.svg").read_text()
        assert "<svg" in svg and "<dc:date>" not in svg
    report = (paper_output / "report.md").read_text()
    for number, verdict in ((1, "PASS"), (2, "DIFFERS"), (3, "PASS"), (4, "PASS"), (5, "DIFFERS")):
        line = next(l for l in report.splitlines() if l.startswith(f"| {number} |"))
        assert f"**{verdict}**" in line
    assert "0.128" in report and "septic" in report and "quartic" in report
    # statement 3 holds for the friction force; the ratio a foot must supply is said beside it
    third = next(line for line in report.splitlines() if line.startswith("| 3 |"))
    share = float(third.split("exceeds 1 for ")[1].split(" %")[0])
    t = np.linspace(0.0, 8.0, 4001)
    result = quadsym.solve(quadsym.Robot.paper(), quadsym.Gait(), t)
    over = np.where(result.support, result.mu_required, 0.0) > 1.0
    assert share == pytest.approx(100.0 * over.sum() / result.support.sum(), abs=0.2) and "--mu" in third


def test_paper_curves_show_the_jumps(paper_output, robot):
    data = csv_columns(paper_output / "curves.csv")
    t, n_b2 = data["t"], data["N_B2"]
    # both one-sided values at t = tau/4: B2 carries about half the weight, then lifts off
    at = np.flatnonzero(np.isclose(t, 2.0))
    assert at.size == 2 and n_b2[at[0]] > 450.0 and n_b2[at[1]] == 0.0


def test_console_script_is_installed():
    script = shutil.which("quadsym", path=str(Path(sys.executable).parent))
    assert script is not None
    done = subprocess.run([script, "sweep", "--help"], capture_output=True, text=True, check=True)
    assert "examples:" in done.stdout and "--grid" in done.stdout


def test_solve_command_takes_criterion_acceleration_and_margins(tmp_path, capsys):
    code, stdout, _ = run(
        capsys, "solve", "--v", 0, "--a", 0.0075, "--criterion", "friction-ratio", "--n", 33, "--out", tmp_path
    )
    assert code == 0 and "t1" not in stdout
    data = csv_columns(tmp_path / "solve.csv")
    reference = quadsym.solve(
        quadsym.Robot.paper(), quadsym.Gait(v=0.0, a=0.0075), data["t"], criterion="friction-ratio"
    )
    np.testing.assert_allclose(data["F_B1"], reference.F[0], atol=1e-12)
    np.testing.assert_allclose(data["stability_margin"], reference.stability_margin, atol=1e-15)
    mu = data["mu_required_B2"]
    np.testing.assert_array_equal(np.isnan(mu), ~reference.support[1])


@pytest.mark.parametrize(
    "argv, message",
    [
        (["solve", "--criterion", "foot-force", "--stiffness", "1"], "--stiffness expects NORMAL,TANGENTIAL"),
        (["solve", "--v", "0.2", "--a", "-0.01", "--t1", "30"], "the body stops at t = 20 s"),
        (["paper", "--a", "0.01"], "unrecognized arguments: --a 0.01"),
        (["limit-speed", "--a", "0.01"], "unrecognized arguments: --a 0.01"),
    ],
)
def test_more_bad_input(tmp_path, capsys, argv, message):
    out = tmp_path / "out"
    code, _, stderr = run(capsys, *argv, "--out", out)
    assert code == 2 and message in stderr and not out.exists()


def test_paper_report_lists_every_criterion_and_the_start_up(paper_output):
    report = (paper_output / "report.md").read_text()
    for criterion in ("motor-power", "all-motor-power", "actuator-force", "foot-force", "friction-ratio"):
        assert f"| {criterion} |" in report
    assert "Start-up from rest" in report and (paper_output / "startup.png").exists()
    row = next(l for l in report.splitlines() if l.startswith("| friction-ratio |"))
    assert float(row.split("|")[-2]) < 0.02


def test_solve_command_with_lateral_friction(tmp_path, capsys):
    code, _, _ = run(capsys, "solve", "--lateral", "--swing-z", "septic", "--n", 17, "--out", tmp_path)
    assert code == 0
    data = csv_columns(tmp_path / "solve.csv")
    reference = quadsym.solve(quadsym.Robot.paper(), quadsym.Gait(swing_z="septic"), data["t"], lateral=True)
    np.testing.assert_allclose(data["F_y_B3"], reference.F_y[2], atol=1e-12)
    assert np.max(np.abs(data["F_y_B1"])) > 0.1


SEXTIC = "0,0,0,64,-192,192,-64"  # 64 u^3 (1 - u)^3


def test_solve_takes_the_swing_laws_and_records_them(tmp_path, capsys):
    code, _, _ = run(capsys, "solve", "--swing-x", "quintic", "--swing-z", SEXTIC, "--n", 41, "--out", tmp_path)
    assert code == 0
    gait = quadsym.Gait(swing_x="quintic", swing_z=(0, 0, 0, 64, -192, 192, -64))
    data = csv_columns(tmp_path / "solve.csv")
    reference = quadsym.solve(quadsym.Robot.paper(), gait, data["t"])
    np.testing.assert_allclose(data["N_B3"], reference.N[2], atol=1e-12)
    metadata = "\n".join(csv_metadata(tmp_path / "solve.csv"))
    assert f"quadsym {quadsym.__version__}" in metadata
    assert "swing_x = quintic" in metadata and "swing_z = 0,0,0,64,-192,192,-64" in metadata
    assert "robot: the paper's\n" in metadata


def test_a_robot_file_carries_the_gait_and_options_override_it(tmp_path, capsys):
    path = tmp_path / "robot.toml"
    path.write_text('m = 60.0\n[gait]\nv = 0.1\nswing_x = "quintic"\nswing_z = [0, 0, 16, -32, 16]\n')
    code, _, _ = run(capsys, "limit-speed", "--robot", path, "--out", tmp_path / "a")
    record = json.loads((tmp_path / "a" / "limit_speed.json").read_text())
    robot = quadsym.Robot.paper().replace(m=60.0)
    assert code == 0 and record["swing_x"] == "quintic" and record["swing_z"] == [0, 0, 16, -32, 16]
    assert record["v_max"] == quadsym.limit_speed(robot, quadsym.Gait(v=0.1, swing_x="quintic")).v
    code, _, _ = run(capsys, "solve", "--robot", path, "--swing-z", "septic", "--n", 9, "--out", tmp_path / "b")
    data = csv_columns(tmp_path / "b" / "solve.csv")
    reference = quadsym.solve(robot, quadsym.Gait(v=0.1, swing_x="quintic", swing_z="septic"), data["t"])
    assert code == 0 and data["t"][-1] == pytest.approx(reference.tau)
    np.testing.assert_allclose(data["F_A_B1"], reference.F_A[0], atol=1e-12)
    metadata = "\n".join(csv_metadata(tmp_path / "b" / "solve.csv"))
    assert "robot: the paper's with m=60.0" in metadata and "v = 0.1 m/s" in metadata


def test_sweep_grids_over_the_swing_laws_by_name(tmp_path, capsys):
    code, stdout, _ = run(
        capsys, "sweep", "--grid", "swing_z=quartic,septic", "--grid", "swing_x=paper,quintic", "--out", tmp_path
    )
    assert code == 0 and "swept 4 cases" in stdout
    rows = csv_rows(tmp_path / "sweep.csv")
    for row in rows:
        gait = quadsym.Gait(swing_z=row["swing_z"], swing_x=row["swing_x"])
        assert float(row["v_max"]) == quadsym.limit_speed(quadsym.Robot.paper(), gait).v
    assert [(r["swing_z"], r["swing_x"]) for r in rows] == [
        ("quartic", "paper"),
        ("quartic", "quintic"),
        ("septic", "paper"),
        ("septic", "quintic"),
    ]
    assert (tmp_path / "sweep_v_max.png").read_bytes()[:4] == b"\x89PNG"


# --- reliability: one line, exit 2, nothing written ------------------------------------


def _one_line_error(capsys, argv, out):
    code = cli.main([str(a) for a in argv])
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert code == 2, captured.err
    assert len(lines) == 1 and lines[0].startswith("quadsym: error: "), captured.err
    return lines[0]


@pytest.mark.parametrize(
    "argv, message",
    [
        (["solve", "--n", "abc"], "argument --n: invalid int value: 'abc'"),
        (["frobnicate"], "invalid choice: 'frobnicate'"),
        (["sweep"], "the following arguments are required: --grid"),
        (["solve", "--format", "xml"], "argument --format: invalid choice"),
        (["solve", "--set", "m=1\nm5=3"], "the value must be on one line"),
        (["solve", "--set", "m=" + "9" * 400], "Robot.m must be a finite real number"),
        (["solve", "--set", "x_A=[" + ", ".join(["0.1"] * 10000) + "]"], "Robot.x_A must hold 4 numbers"),
        (["solve", "--stiffness", "1," * 10000], "--stiffness expects NORMAL,TANGENTIAL"),
        (["solve", "--t1", "1e15"], "more than 1e+06 gait periods"),
    ],
    ids=["int", "command", "required", "choice", "newline", "huge-int", "huge-list", "huge-stiffness", "time-range"],
)
def test_every_error_is_one_short_line(tmp_path, capsys, argv, message):
    line = _one_line_error(capsys, [*argv, "--out", tmp_path / "out"], tmp_path / "out")
    assert message in line and len(line) <= 620
    assert not (tmp_path / "out").exists()


def test_out_must_be_a_writable_directory(tmp_path, capsys):
    afile = tmp_path / "afile"
    afile.write_text("keep")
    for out, message in (
        (afile, "exists and is not a directory"),
        (afile / "sub", "cannot create the output directory"),
        ("/dev/null", "exists and is not a directory"),
        ("", "--out must name a directory"),
    ):
        line = _one_line_error(capsys, ["solve", "--n", 3, "--out", out], out)
        assert message in line
    assert afile.read_text() == "keep"


def test_interrupt_is_one_line_with_status_130(tmp_path, capsys, monkeypatch):
    def interrupted(args):
        raise KeyboardInterrupt

    monkeypatch.setitem(cli.COMMANDS, "solve", interrupted)
    code = cli.main(["solve", "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 130 and err == ["quadsym: error: interrupted; no file was written"]
    assert not (tmp_path / "out").exists()


def test_a_failed_write_leaves_no_partial_output(tmp_path, capsys):
    """limit-speed writes margin.* and limit_speed.json together or not at all."""
    out = tmp_path / "out"
    (out / "limit_speed.json").mkdir(parents=True)
    line = _one_line_error(capsys, ["limit-speed", "--swing-z", "septic", "--out", out], out)
    assert "limit_speed.json" in line and sorted(p.name for p in out.iterdir()) == ["limit_speed.json"]


def test_a_failed_move_puts_the_previous_files_back(tmp_path, monkeypatch):
    outputs = cli.Outputs()
    for name in ("a.txt", "b.txt", "c.txt"):
        outputs.add(name, "new " + name)
    (tmp_path / "a.txt").write_text("old a")
    real_replace, calls = cli.os.replace, []

    def flaky(source, target):
        calls.append(target)
        if str(target).endswith("c.txt"):
            raise OSError(28, "No space left on device")
        return real_replace(source, target)

    monkeypatch.setattr(cli.os, "replace", flaky)
    with pytest.raises(ValueError, match="No space left on device"):
        outputs.commit(tmp_path)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.txt"] and (tmp_path / "a.txt").read_text() == "old a"


def _strict_json(path):
    def refuse(constant):
        raise AssertionError(f"non-standard JSON constant {constant}")

    return json.loads(Path(path).read_text(), parse_constant=refuse)


def test_json_outputs_are_strict(tmp_path, capsys):
    code, _, _ = run(capsys, "solve", "--format", "json", "--n", 9, "--out", tmp_path)
    data = _strict_json(tmp_path / "solve.json")
    mu = data["columns"]["mu_required_B4"]
    assert code == 0 and mu[0] is None and all(isinstance(v, float) for v in data["columns"]["N_B1"])
    # massless legs: no inertia pulls a foot off, the limit speed is unbounded
    massless = ",".join(f"m{i}=0" for i in range(1, 11)).split(",")
    argv = ["limit-speed", *[a for m in massless for a in ("--set", m)], "--out", tmp_path / "lim"]
    code, stdout, _ = run(capsys, *argv)
    record = _strict_json(tmp_path / "lim" / "limit_speed.json")
    assert code == 0 and record["v_max"] is None and record["v_max_unbounded"] is True and "unbounded" in stdout


def test_robot_files_binary_or_with_a_byte_order_mark(tmp_path, capsys):
    (tmp_path / "binary.toml").write_bytes(b"\xff\xfe\x00m = 1")
    line = _one_line_error(capsys, ["solve", "--robot", tmp_path / "binary.toml", "--out", tmp_path / "o"], None)
    assert "binary.toml is not UTF-8 text" in line
    (tmp_path / "bom.toml").write_bytes("\ufeffm = 60.0\n".encode())
    code, _, _ = run(capsys, "solve", "--robot", tmp_path / "bom.toml", "--n", 3, "--out", tmp_path / "o")
    assert code == 0 and "m=60.0" in "\n".join(csv_metadata(tmp_path / "o" / "solve.csv"))


def test_braking_default_grid_ends_before_the_stop(tmp_path, capsys):
    code, stdout, _ = run(capsys, "solve", "--v", 0.2, "--a", -0.03, "--n", 21, "--out", tmp_path)
    data = csv_columns(tmp_path / "solve.csv")
    plan = quadsym.model.gait.schedule(quadsym.Robot.paper(), quadsym.Gait(v=0.2, a=-0.03))
    assert code == 0 and data["t"][-1] == pytest.approx(plan.phase_start[-1])


def test_limit_speed_and_sweep_honour_lateral_friction(tmp_path, capsys):
    code, _, _ = run(capsys, "limit-speed", "--swing-z", "septic", "--lateral", "--out", tmp_path / "a")
    record = _strict_json(tmp_path / "a" / "limit_speed.json")
    exact = quadsym.limit_speed(quadsym.Robot.paper(), quadsym.Gait(swing_z="septic"), lateral=True)
    assert code == 0 and record["v_max"] == exact.v and record["lateral"] is True
    code, _, _ = run(
        capsys, "sweep", "--grid", "clearance=0.05", "--swing-z", "septic", "--lateral", "--out", tmp_path / "b"
    )
    assert code == 0 and float(csv_rows(tmp_path / "b" / "sweep.csv")[0]["v_max"]) == exact.v


def test_solve_default_grid_of_the_issue_braking_case(tmp_path, capsys):
    code, _, _ = run(capsys, "solve", "--a", -0.02, "--n", 11, "--out", tmp_path)
    assert code == 0 and csv_columns(tmp_path / "solve.csv")["t"][-1] > 0


def test_paper_honours_lateral_friction(tmp_path, capsys):
    code, _, _ = run(capsys, "paper", "--swing-z", "septic", "--lateral", "--out", tmp_path)
    report = (tmp_path / "report.md").read_text()
    exact = quadsym.limit_speed(quadsym.Robot.paper(), quadsym.Gait(swing_z="septic"), lateral=True)
    assert code == 0 and "- options: criterion motor-power, lateral friction" in report
    assert f"v_max = {exact.v:.4g} m/s" in report


def test_motors_command_writes_the_sizing_table(tmp_path, capsys):
    argv = ["motors", "--swing-z", "septic", "--screw-lead", 5, "--efficiency", 0.8, "--out", tmp_path]
    code, stdout, _ = run(capsys, *argv)
    assert code == 0 and "| B1 | horizontal (S_ix) |" in stdout
    rows = csv_rows(tmp_path / "motors.csv")
    work = quadsym.energy(quadsym.Robot.paper(), quadsym.Gait(swing_z="septic"), efficiency=0.8)
    assert len(rows) == 8 and [r["leg"] for r in rows[:2]] == ["B1", "B1"]
    vertical_b3 = rows[5]
    assert float(vertical_b3["peak force"]) == pytest.approx(work.peak_force[2, 1], rel=1e-12)
    # lead screw through an 80 % drive: torque = F lead / (2 pi eta), speed in rpm = v / lead * 60
    assert float(vertical_b3["peak torque"]) == pytest.approx(work.peak_force[2, 1] * 0.005 / (2 * np.pi * 0.8))
    assert float(vertical_b3["peak motor power"]) == pytest.approx(work.peak_power[2, 1] / 0.8, rel=1e-6)
    assert float(vertical_b3["peak shaft speed"]) == pytest.approx(work.peak_speed[2, 1] / 0.005 * 60)
    markdown = (tmp_path / "motors.md").read_text()
    assert "efficiency: 0.8" in markdown and f"{work.cost_of_transport:.4f}" in markdown
    assert "motors sized at the gait's speed v = 0.12 m/s" in stdout and "sized: at the gait's speed" in markdown


def test_motors_at_the_limit_speed(tmp_path, capsys):
    """--at-limit sizes at v_max and says so: the table is energy() at that speed."""
    code, stdout, _ = run(capsys, "motors", "--swing-z", "septic", "--at-limit", "--out", tmp_path)
    robot, gait = quadsym.Robot.paper(), quadsym.Gait(swing_z="septic")
    v_max = quadsym.limit_speed(robot, gait).v
    assert code == 0 and f"motors sized at the limit speed v_max = {v_max:.4g} m/s" in stdout
    work = quadsym.energy(robot, quadsym.Gait(v=v_max, swing_z="septic"))
    rows = csv_rows(tmp_path / "motors.csv")
    assert float(rows[5]["peak force"]) == pytest.approx(work.peak_force[2, 1], rel=1e-12)
    assert any(f"v = {v_max!r} m/s" in line for line in csv_metadata(tmp_path / "motors.csv"))
    code, _, stderr = run(capsys, "motors", "--at-limit", "--out", tmp_path / "quartic")
    assert code == 2 and "no finite limit speed to size at" in stderr


def test_sweep_and_optimize_say_where_their_figures_hold(tmp_path, capsys):
    code, stdout, _ = run(
        capsys, "sweep", "--grid", "L2=0.42,0.45", "--swing-z", "septic", "--at", "0.9", "--out", tmp_path
    )
    assert code == 0 and "figures at 0.9 v_max" in stdout
    rows = csv_rows(tmp_path / "sweep.csv")
    assert float(rows[0]["speed"]) == pytest.approx(0.9 * float(rows[0]["v_max"]), rel=1e-12)
    argv = ["optimize", "--bound", "L2=0.30:0.60", "--bound", "h=0.10:0.22", "--maximize", "v_max"]
    argv += ["--subject-to", "peak_F_A=1100", "--swing-z", "septic", "--generations", 5, "--no-progress"]
    code, stdout, _ = run(capsys, *argv, "--out", tmp_path / "opt")
    record = json.loads((tmp_path / "opt" / "optimum.json").read_text())
    assert code == 0 and record["at"].startswith("at v_max = ") and record["speed"] == record["value"]
    assert "the figures hold at v_max" in stdout and record["on_bound"] == {"h": "low"}
    assert "h is on its low bound" in stdout
    code, _, stderr = run(capsys, "sweep", "--grid", "h=0.15", "--at", "fast", "--out", tmp_path / "bad")
    assert code == 2 and "--at expects gait, v_max or a fraction" in stderr


def test_energy_command_plots_cost_of_transport_against_speed(tmp_path, capsys):
    code, stdout, _ = run(capsys, "energy", "--v", "0.05:0.25:5", "--out", tmp_path)
    data = csv_columns(tmp_path / "energy_vs_speed.csv")
    assert code == 0 and data["v"].tolist() == pytest.approx([0.05, 0.1, 0.15, 0.2, 0.25])
    work = quadsym.energy(quadsym.Robot.paper(), quadsym.Gait(v=0.15, swing_z="septic", swing_x="quintic"))
    assert data["cost_of_transport_quintic_septic"][2] == pytest.approx(work.cost_of_transport, rel=1e-12)
    assert data["peak_power_quintic_septic"][2] == pytest.approx(work.peak_power.max(), rel=1e-12)
    assert "limit speed, paper x, septic z: 0.2463" in stdout
    assert "cost of transport and peak motor power at speeds 0.05, 0.1, 0.15, 0.2, 0.25 m/s" in stdout
    assert (tmp_path / "energy_vs_speed.png").read_bytes()[:4] == b"\x89PNG"
    line = _one_line_error(capsys, ["energy", "--v", "0:0.2:3", "--out", tmp_path / "bad"], None)
    assert "--v must give speeds > 0" in line


def test_version_and_python_dash_m(capsys):
    with pytest.raises(SystemExit) as exit_info:
        cli.main(["--version"])
    assert exit_info.value.code == 0 and capsys.readouterr().out.strip() == f"quadsym {quadsym.__version__}"
    done = subprocess.run([sys.executable, "-m", "quadsym", "--version"], capture_output=True, text=True, check=True)
    assert done.stdout.strip() == f"quadsym {quadsym.__version__}"


@pytest.mark.parametrize("command, has_a", [("solve", True), ("paper", False), ("sweep", False), ("motors", False)])
def test_help_lists_only_the_options_a_command_takes(capsys, command, has_a):
    with pytest.raises(SystemExit):
        cli.main([command, "--help"])
    assert ("--a A" in capsys.readouterr().out) == has_a


def test_files_load_with_pandas_and_numpy_and_say_what_made_them(tmp_path, capsys):
    import pandas

    code, _, _ = run(capsys, "solve", "--n", 9, "--set", "m=60", "--out", tmp_path)
    frame = pandas.read_csv(tmp_path / "solve.csv", comment="#")
    assert code == 0 and list(frame.columns[:2]) == ["t [s]", "phase"] and "phi_B1 [deg]" in frame.columns
    assert frame["support_B4"].dtype == bool and frame["phi_in_range_B1"].dtype == bool
    metadata = csv_metadata(tmp_path / "solve.csv")
    array = np.loadtxt(tmp_path / "solve.csv", delimiter=",", skiprows=len(metadata) + 1, usecols=(0, 2))
    reference = quadsym.solve(quadsym.Robot.paper().replace(m=60.0), quadsym.Gait(), frame["t [s]"].to_numpy())
    np.testing.assert_allclose(array[:, 1], reference.stability_margin, atol=1e-15)
    np.testing.assert_allclose(frame["N_B2 [N]"], reference.N[1], atol=1e-12)
    keys = ["# quadsym 0.1.0", "# robot", "# gait", "# criterion", "# lateral", "# mu", "# date"]
    assert [line.split(":")[0] for line in metadata] == keys
    code, _, _ = run(capsys, "solve", "--n", 9, "--format", "npz", "--out", tmp_path / "npz")
    with np.load(tmp_path / "npz" / "solve.npz") as data:
        assert "swing_x = paper" in str(data["metadata"]) and data["support_B1"].dtype == bool
    code, _, _ = run(capsys, "solve", "--n", 9, "--format", "json", "--out", tmp_path / "json")
    payload = json.loads((tmp_path / "json" / "solve.json").read_text())
    assert payload["units"]["N_B1"] == "N" and payload["columns"]["support_B1"][0] is True
    code, _, _ = run(capsys, "sweep", "--grid", "h=0.14,0.15", "--out", tmp_path / "sweep")
    sweep = pandas.read_csv(tmp_path / "sweep" / "sweep.csv", comment="#")
    assert "h [m]" in sweep.columns and "v_max [m/s]" in sweep.columns and sweep["valid"].dtype == bool


def test_report_tables_render(paper_output):
    """Every row of every markdown table has the header's number of cells (no stray '|')."""
    lines = (paper_output / "report.md").read_text().splitlines()
    tables, current = [], []
    for line in lines + [""]:
        if line.startswith("|"):
            current.append(line)
        elif current:
            tables.append(current)
            current = []
    assert len(tables) >= 5
    for table in tables:
        cells = [len(row.strip().strip("|").split("|")) for row in table]
        assert len(set(cells)) == 1, table[0]
    jumps = next(t for t in tables if t[0].startswith("| boundary |"))
    assert len(jumps) == 6 and jumps[2].startswith("| 0 |")


def test_limit_speed_ties_go_to_the_lowest_leg(robot):
    """B1 and B2 limit the symmetric robot equally; the report must not flip between them."""
    assert quadsym.limit_speed(robot, quadsym.Gait(swing_z="septic")).leg == "B1"
    assert quadsym.limit_speed(robot, quadsym.Gait(swing_z="septic", swing_x="quintic", clearance=0.1)).leg == "B1"


def test_optimize_writes_a_robot_file_the_other_commands_take(capsys, tmp_path):
    out = tmp_path / "best"
    code, stdout, err = run(
        capsys,
        *("optimize", "--bound", "L2=0.30:0.60", "--maximize", "v_max", "--subject-to", "peak_F_A=1100"),
        *("--swing-z", "septic", "--generations", "40", "--out", out),
    )
    assert code == 0, err
    record = json.loads((out / "optimum.json").read_text())
    assert (out / "convergence.png").stat().st_size > 10_000
    robot, gait_fields = quadsym.model.robotfile.load_setup(out / "optimum.toml")
    assert robot.L2 == record["x"]["L2"] and gait_fields["swing_z"] == "septic"
    assert record["scalars"]["peak_F_A"] <= 1100.0
    # at duty 3/4 a just-landed foot is given friction: JSON's null, and why beside it
    assert record["scalars"]["peak_friction_ratio"] is None and record["scalars_unbounded"] == ["peak_friction_ratio"]
    assert f"v_max = {record['value']:.6g} m/s at L2 = {robot.L2:.6g} m" in stdout
    code, stdout, err = run(capsys, "limit-speed", "--robot", out / "optimum.toml", "--out", tmp_path / "limit")
    assert code == 0, err
    assert json.loads((tmp_path / "limit" / "limit_speed.json").read_text())["v_max"] == record["value"]


@pytest.mark.parametrize(
    "argv, message",
    [
        (["--bound", "L2=0.3", "--maximize", "v_max"], "--bound L2 expects LOW:HIGH"),
        (["--bound", "L2=0.3:0.6", "--bound", "L2=0.3:0.5", "--maximize", "v_max"], "--bound L2 is given twice"),
        (["--bound", "L2=0.3:0.6", "--maximize", "speed"], "cannot optimise 'speed'"),
        (["--bound", "L2=0.3:0.6"], "one of the arguments --maximize --minimize is required"),
        (["--bound", "L2=0.3:0.6", "--maximize", "v_max", "--subject-to", "peak_F_A=big"], "expects a number"),
        (["--bound", "L2=0.3:0.6", "--maximize", "v_max", "--generations", "0"], "at least 1"),
        (["--bound", "L2=0.3:0.6", "--maximize", "v_max", "--generations", "100001"], "at most 100000"),
        (["--bound", "L2=0.3:0.6", "--maximize", "v_max", "--seed", "-1"], "seed must be a whole number >= 0"),
        (["--bound", "L2=0.3:0.6", "--maximize", "v_max", "--workers", "0"], "--workers must be at least 1"),
    ],
)
def test_optimize_refuses_bad_problems_in_one_line(capsys, tmp_path, argv, message):
    code, _, err = run(capsys, "optimize", *argv, "--out", tmp_path / "x")
    assert code == 2 and message in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "x").exists()


def test_a_sweep_on_local_workers_writes_the_same_file(capsys, tmp_path):
    pytest.importorskip("distributed")
    grid = ("--grid", "h=0.14:0.16:3", "--grid", "clearance=0:0.1:3", "--swing-z", "septic")
    assert run(capsys, "sweep", *grid, "--out", tmp_path / "here")[0] == 0
    code, _, err = run(capsys, "sweep", *grid, "--workers", "2", "--out", tmp_path / "there")
    assert code == 0, err
    assert csv_rows(tmp_path / "here" / "sweep.csv") == csv_rows(tmp_path / "there" / "sweep.csv")


def test_an_unreachable_scheduler_is_one_line(capsys, tmp_path):
    pytest.importorskip("distributed")
    code, _, err = run(capsys, "sweep", "--grid", "h=0.15", "--scheduler", "tcp://127.0.0.1:9", "--out", tmp_path)
    assert code == 2 and "cannot reach the Dask scheduler at tcp://127.0.0.1:9" in err


@pytest.mark.parametrize(
    "argv, message",
    [
        (["solve", "--n", "100000000"], "--n must be at most 1000000 (time points"),
        (["energy", "--v", "0.05:0.1:5000"], "--v must be at most 1000 (speeds"),
        (["sweep", "--grid", "h=0.1:0.2:1000000000000"], "has 1,000,000,000,000 points; at most 1,000,000"),
        (["sweep", "--grid", "h=0.15", "--workers", "100000"], "--workers must be at most"),
        (
            ["optimize", "--bound", "h=0.1:0.2", "--maximize", "v_max", "--generations", "10000000"],
            "--generations must be at most 100000",
        ),
        (["animate", "--fps", "1e9"], "fps must be a number from 1 to 60"),
        (["animate", "--periods", "1e9"], "periods must be a number in (0, 20]"),
    ],
)
def test_counts_a_user_types_have_upper_limits(tmp_path, capsys, argv, message):
    """A count large enough would run until killed or exhaust memory: refused at once."""
    out = tmp_path / "out"
    line = _one_line_error(capsys, [*argv, "--out", out], out)
    assert message in line, line
    assert not out.exists()


@pytest.mark.parametrize(
    "call",
    [
        lambda: quadsym.Gait(swing_z=np.eye(6)),
        lambda: quadsym.Robot(x_A=np.arange(12.0).reshape(3, 4)),
        lambda: quadsym.Robot.paper().replace(**{"bad\nname": 1.0}),
    ],
)
def test_messages_stay_on_one_line_whatever_the_value(call):
    with pytest.raises(ValueError) as raised:
        call()
    assert "\n" not in str(raised.value) and len(str(raised.value)) < 400, str(raised.value)


def test_scale_masses_on_the_command_line(tmp_path, capsys):
    """--scale-masses with --set L2: the file names the scaled bar masses; the solve's
    period follows the new stride (4 k l / 3)."""
    argv = ["solve", "--set", "L2=0.6", "--scale-masses", "--swing-z", "septic", "--n", 5, "--out", tmp_path]
    code, stdout, _ = run(capsys, *argv)
    scaled = quadsym.Robot.paper().replace(L2=0.6, scale_masses=True)
    metadata = "\n".join(csv_metadata(tmp_path / "solve.csv"))
    assert code == 0 and f"m4={scaled.m4!r}" in metadata and "L2=0.6" in metadata
    assert "tau = 10 s" in stdout
    from quadsym.cli.output import design_subtitle

    assert design_subtitle(scaled, quadsym.Gait()).endswith(
        "stride 1.2 m, period 10 s (the paper's robot: 0.96 m, 8 s)"
    )
    assert "stride" not in design_subtitle(quadsym.Robot.paper(), quadsym.Gait())


def test_energy_summary_gives_the_speeds_used():
    from quadsym.cli.energy import speeds_text

    assert speeds_text(np.array([0.12])) == "at speed 0.12 m/s"
    assert speeds_text(np.linspace(0.02, 0.24, 23)) == "at 23 speeds from 0.02 to 0.24 m/s"


def _drawn_figures(monkeypatch) -> dict:
    """The figures the commands write from now on, by file stem (kept open for a look at their artists)."""
    from quadsym.cli.output import Outputs

    drawn, add_figure = {}, Outputs.add_figure

    def keep(self, figure, stem, title=True):
        figure.canvas.draw()
        drawn[stem] = figure
        add_figure(self, figure, stem, title)

    monkeypatch.setattr(Outputs, "add_figure", keep)
    return drawn


def test_plot_redraws_a_saved_sweep_with_its_limit_and_optimum(tmp_path, capsys, monkeypatch):
    grid = ("--grid", "L2=0.35:0.45:3", "--grid", "h=0.12:0.18:4", "--swing-z", "septic")
    assert run(capsys, "sweep", *grid, "--out", tmp_path / "sweep")[0] == 0
    bounds = ("--bound", "L2=0.35:0.45", "--bound", "h=0.12:0.18", "--maximize", "v_max")
    optimize = ("optimize", *bounds, "--subject-to", "peak_F_A=1150", "--swing-z", "septic", "--generations", "5")
    assert run(capsys, *optimize, "--out", tmp_path / "best")[0] == 0
    drawn = _drawn_figures(monkeypatch)
    saved = tmp_path / "sweep" / "sweep.csv"
    argv = [
        "plot",
        saved,
        "--scalar",
        "v_max",
        "--contour",
        "peak_F_A=1150",
        "--optimum",
        tmp_path / "best" / "optimum.json",
    ]
    code, stdout, stderr = run(capsys, *argv, "--out", tmp_path / "plot")
    assert code == 0, stderr
    assert "replotted v_max over L2, h (12 cases)" in stdout and (tmp_path / "plot" / "sweep_v_max.png").exists()
    rows = csv_rows(saved)
    axes = drawn["sweep_v_max"].axes[0]
    mesh = next(c for c in axes.collections if type(c).__name__ == "QuadMesh")
    # the heat map's cells are the file's numbers, h along x (fastest in the file), L2 along y
    np.testing.assert_array_equal(mesh.get_array(), np.array([float(r["v_max"]) for r in rows]).reshape(3, 4))
    limit = next(c for c in axes.collections if list(getattr(c, "levels", [])) == [1150.0])
    assert len(limit.get_paths()[0].vertices) > 1
    best = json.loads((tmp_path / "best" / "optimum.json").read_text())
    star = next(line for line in axes.lines if line.get_marker() == "*")
    np.testing.assert_array_equal(star.get_xydata()[0], [best["x"]["h"], best["x"]["L2"]])
    legend = [t.get_text() for t in drawn["sweep_v_max"].legends[0].get_texts()]
    assert legend == ["peak_F_A = 1150 N", f"optimum: max v_max = {best['value']:.4g} m/s"]
    title = axes.get_title()
    assert "v = 0.12 m/s" in title and "z-law septic" in title and "L2" not in title and "h=" not in title


def test_plot_redraws_a_line_and_where_it_crosses_a_limit(tmp_path, capsys, monkeypatch):
    assert run(capsys, "sweep", "--grid", "v=0.05:0.2:4", "--set", "m=60", "--out", tmp_path)[0] == 0
    drawn = _drawn_figures(monkeypatch)
    argv = ["plot", tmp_path / "sweep.csv", "--scalar", "peak_F_A", "--out", tmp_path / "plot", "--contour"]
    code, stdout, _ = run(capsys, *argv, "peak_F_A=1e9")
    assert code == 0 and "no line for --contour peak_F_A=1e+09: the sweep's values do not cross it" in stdout
    rows = csv_rows(tmp_path / "sweep.csv")
    v, peak = (np.array([float(r[name]) for r in rows]) for name in ("v", "peak_F_A"))
    middle = float(0.5 * (peak[1] + peak[2]))
    assert run(capsys, *argv, f"peak_F_A={middle!r}")[0] == 0
    axes = drawn["sweep_peak_F_A"].axes[0]
    curve = next(line for line in axes.lines if line.get_marker() == "o")
    np.testing.assert_array_equal(curve.get_xydata(), np.column_stack([v, peak]))
    crossing = next(line for line in axes.lines if line.get_linestyle() == "--")
    assert crossing.get_xdata()[0] == pytest.approx(0.5 * (v[1] + v[2]), rel=1e-12)
    title = axes.get_title()
    assert "m=60.0" in title and "v =" not in title and "H = 0.05 m" in title


SWEEP_HEADER = "L2 [m],h [m],v_max [m/s],peak_F_A [N],valid,error"


@pytest.mark.parametrize(
    "text, argv, message",
    [
        (None, ["--scalar", "v_max"], "cannot read sweep file {file}: No such file or directory"),
        ("t [s],N_B1 [N]\n0.0,1.0\n", ["--scalar", "v_max"], "is not a sweep file: its columns t, N_B1 hold no"),
        (SWEEP_HEADER + "\n", ["--scalar", "v_max"], "holds no cases, only its header"),
        (
            "a,b,c,v_max [m/s],valid,error\n1,2,3,0.1,True,\n",
            ["--scalar", "v_max"],
            "is a sweep over 3 grid fields (a, b, c); quadsym plot draws a sweep over 1 or 2 fields",
        ),
        (
            SWEEP_HEADER + "\n0.4,0.2,0.1,1000,True,\n0.3,0.2,0.1,1000,True,\n0.4,0.1,0.1,1000,True,\n",
            ["--scalar", "v_max"],
            "is not a sweep grid: its 3 rows are not the 2 x 2 cases of L2, h",
        ),
        (
            SWEEP_HEADER + "\n0.3,0.1,0.1,1000,True,\n0.3,0.2,0.1,1000,True,\n"
            "0.4,0.2,0.1,1000,True,\n0.4,0.1,0.1,1000,True,\n",
            ["--scalar", "v_max"],
            "in the order quadsym sweep writes them (the last field fastest)",
        ),
        (SWEEP_HEADER + "\n0.3,0.1,0.1\n", ["--scalar", "v_max"], "line 2 has 3 cells; its header has 6"),
        (
            SWEEP_HEADER + "\n0.3,0.1,0.1,1000,True,\n",
            ["--scalar", "speed"],
            "--scalar 'speed' is not a plottable scalar of {file}; known: v_max, peak_F_A",
        ),
        (SWEEP_HEADER + "\n0.3,0.1,0.1,1000,True,\n", ["--scalar", "v_max", "--contour", "peak_F_A"], "NAME=VALUE"),
        (
            SWEEP_HEADER + "\n0.3,0.1,0.1,1000,True,\n",
            ["--scalar", "v_max", "--contour", "peak_F_A=high"],
            "--contour peak_F_A expects a finite number as its limit, got 'high'",
        ),
        (
            SWEEP_HEADER + "\n0.3,0.1,nan,1000,False,impossible\n",
            ["--scalar", "v_max"],
            "holds no possible case with a finite v_max; nothing to plot",
        ),
        (
            SWEEP_HEADER + "\n0.3,0.1,0.1,1000,True,\n",
            ["--scalar", "v_max", "--optimum", "{dir}/optimum.json"],
            "cannot read optimum file",
        ),
    ],
)
def test_plot_refuses_what_it_cannot_draw_in_one_line(tmp_path, capsys, text, argv, message):
    path = tmp_path / "sweep.csv"
    if text is not None:
        path.write_text(text)
    out = tmp_path / "out"
    line = _one_line_error(capsys, ["plot", path, *[a.format(dir=tmp_path) for a in argv], "--out", out], out)
    assert message.format(file=path) in line, line


def test_plot_reads_no_file_beyond_its_size_bound(tmp_path, capsys, monkeypatch):
    from quadsym.cli import plot

    path = tmp_path / "sweep.csv"
    path.write_text(SWEEP_HEADER + "\n0.3,0.1,0.1,1000,True,\n")
    monkeypatch.setattr(plot, "MAX_FILE_BYTES", path.stat().st_size - 1)
    argv = ["plot", path, "--scalar", "v_max", "--out", tmp_path / "out"]
    line = _one_line_error(capsys, argv, tmp_path / "out")
    assert f"sweep file {path} is larger than {path.stat().st_size - 1:,} bytes" in line
    assert not (tmp_path / "out").exists()
    monkeypatch.setattr(plot, "MAX_FILE_BYTES", path.stat().st_size)
    assert run(capsys, *argv)[0] == 0


def test_plot_places_an_optimum_only_over_its_own_fields(tmp_path, capsys):
    (tmp_path / "sweep.csv").write_text(SWEEP_HEADER + "\n0.3,0.1,0.1,1000,True,\n0.3,0.2,0.2,1100,True,\n")
    (tmp_path / "other.json").write_text(json.dumps({"x": {"L2": 0.3}, "objective": "v_max", "value": 0.2}))
    (tmp_path / "broken.json").write_text("{")
    argv = ["plot", tmp_path / "sweep.csv", "--scalar", "v_max", "--out", tmp_path / "out", "--optimum"]
    line = _one_line_error(capsys, [*argv, tmp_path / "other.json"], tmp_path / "out")
    assert "varies L2 and the sweep L2, h: it can be marked only on a sweep over the same fields" in line
    assert "is not JSON" in _one_line_error(capsys, [*argv, tmp_path / "broken.json"], tmp_path / "out")


def test_plot_draws_limit_lines_along_numbers_only(tmp_path, capsys):
    (tmp_path / "sweep.csv").write_text(
        "swing_z,v_max [m/s],peak_F_A [N],valid,error\nquartic,0.0,1300,True,\nseptic,0.25,1310,True,\n"
    )
    argv = ["plot", tmp_path / "sweep.csv", "--scalar", "v_max", "--out", tmp_path / "out"]
    line = _one_line_error(capsys, [*argv, "--contour", "peak_F_A=1305"], tmp_path / "out")
    assert "--contour needs numeric grid fields; swing_z is a swing law, not a number" in line
    code, stdout, _ = run(capsys, *argv)
    assert code == 0 and "replotted v_max over swing_z (2 cases)" in stdout


def test_plot_takes_no_robot_or_gait_options(capsys):
    with pytest.raises(SystemExit):
        cli.main(["plot", "--help"])
    shown = capsys.readouterr().out
    assert "--contour NAME=LIMIT" in shown and "--optimum FILE" in shown
    assert "--robot" not in shown and "--swing-z" not in shown and "--criterion" not in shown


def test_sweep_titles_leave_out_the_swept_fields(tmp_path, capsys, monkeypatch):
    drawn = _drawn_figures(monkeypatch)
    argv = ("sweep", "--grid", "v=0.08,0.12", "--grid", "swing_x=paper,quintic", "--set", "h=0.16", "--out", tmp_path)
    assert run(capsys, *argv)[0] == 0
    title = drawn["sweep_v_max"].axes[0].get_title()
    assert "v = " not in title and "x-law" not in title
    assert "h=0.16" in title and "H = 0.05 m" in title and "z-law quartic" in title


def test_the_subtitle_of_a_saved_file_is_the_figure_subtitle(robot):
    from quadsym.cli.output import design_subtitle, metadata_lines, subtitle_from_metadata

    changed = robot.replace(m=60.0, y_D=(-0.3, 0.3, -0.3, 0.3), h=0.16)
    sextic = tuple(float(c) for c in SEXTIC.split(","))
    for gait in (quadsym.Gait(), quadsym.Gait(clearance=0.08, swing_z=sextic, swing_x="quintic")):
        for omitted in ((), ("h",), ("v", "swing_z"), ("clearance", "y_D", "m")):
            lines = metadata_lines(changed, gait, criterion="motor-power")
            assert subtitle_from_metadata(lines, omitted) == design_subtitle(changed, gait, omitted)
    assert design_subtitle(changed, quadsym.Gait(), ("m", "y_D", "h")) == (
        "the paper's robot, v = 0.12 m/s, H = 0.05 m, x-law paper, z-law quartic"
    )
    assert subtitle_from_metadata([]) == ""


def _synthetic_sweep(values: np.ndarray, names=("L2", "h")):
    """A sweep's result as the figures read it, with ``values`` as its v_max."""
    from types import SimpleNamespace

    axes = {name: np.linspace(0.1, 0.2, size) for name, size in zip(names, values.shape)}
    return SimpleNamespace(axes=axes, valid=np.ones(values.shape, dtype=bool), v_max=values)


@pytest.mark.parametrize("scale, offset", [(1e-3, 0.0), (10.0, 1100.0), (1e-6, 0.02)])
def test_contour_and_colour_bar_labels_are_plain_numbers(scale, offset):
    from quadsym.present import plots

    grid = np.add.outer(np.arange(5.0), 2 * np.arange(6.0))
    figure = plots.sweep_figure(_synthetic_sweep(offset + scale * grid), "v_max", "v_max", "", {})
    figure.canvas.draw()
    heat, bar = figure.axes
    labels = [t.get_text() for t in heat.texts]
    contour = next(c for c in heat.collections if hasattr(c, "levels"))
    assert len(labels) >= 3
    for text in labels:
        assert "e" not in text and "+" not in text and "×" not in text
        assert any(float(text) == pytest.approx(level, abs=1e-9 * scale) for level in contour.levels)
    ticks = [t.get_text() for t in bar.get_yticklabels()]
    assert bar.yaxis.get_offset_text().get_text() == "" and not any("e" in t or "+" in t for t in ticks)
    plots.plt.close(figure)
    line = plots.sweep_figure(_synthetic_sweep(offset + scale * np.arange(5.0), ("h",)), "v_max", "v_max", "", {})
    line.canvas.draw()
    assert line.axes[0].yaxis.get_offset_text().get_text() == ""
    plots.plt.close(line)


def _laws(*names):
    axis = np.empty(len(names), dtype=object)
    axis[:] = names
    return axis


def _heat_map_parts(figure):
    """The heat map's axes, its cell mesh and the contour sets drawn on it."""
    axes = figure.axes[0]
    mesh = next(c for c in axes.collections if type(c).__name__ == "QuadMesh")
    return axes, mesh, [c for c in axes.collections if hasattr(c, "levels")]


@pytest.mark.parametrize(
    "axes",
    [
        {"swing_z": _laws("quartic", "septic", "0,0,0,64,-192,192,-64"), "v": np.array([0.05, 0.1, 0.15, 0.2])},
        {"h": np.array([0.12, 0.14, 0.18]), "swing_x": _laws("paper", "quintic")},
        {"swing_z": _laws("quartic", "septic"), "swing_x": _laws("paper", "quintic")},
    ],
    ids=["names-along-y", "names-along-x", "names-along-both"],
)
def test_a_heat_map_over_names_is_one_cell_per_name_without_contours(axes):
    from types import SimpleNamespace

    from quadsym.present import plots

    shape = tuple(values.size for values in axes.values())
    values = np.arange(float(np.prod(shape))).reshape(shape) ** 1.5  # varies along both fields
    result = SimpleNamespace(axes=axes, valid=np.ones(shape, dtype=bool), v_max=values)
    figure = plots.sweep_figure(result, "v_max", "v_max", "", {})
    figure.canvas.draw()
    heat, mesh, contours = _heat_map_parts(figure)
    assert contours == []
    np.testing.assert_array_equal(mesh.get_array(), values)
    y_values, x_values = axes.values()
    for axis, field in ((heat.xaxis, x_values), (heat.yaxis, y_values)):
        if field.dtype == object:
            assert [t.get_text() for t in axis.get_ticklabels()] == list(field)
            np.testing.assert_array_equal(axis.get_ticklocs(), np.arange(field.size))
    # one cell per case: a unit wide and centred on its tick along a name axis, around its value along a number axis
    corners = mesh.get_coordinates()
    assert corners.shape == (shape[0] + 1, shape[1] + 1, 2)
    for edges, field in ((corners[0, :, 0], x_values), (corners[:, 0, 1], y_values)):
        if field.dtype == object:
            np.testing.assert_allclose(0.5 * (edges[:-1] + edges[1:]), np.arange(field.size), atol=1e-12)
            np.testing.assert_allclose(np.diff(edges), 1.0)
        else:
            assert np.all((edges[:-1] < field) & (field < edges[1:]))
    # few cells: each carries its number, at its centre
    written = {(round(t.get_position()[0], 9), round(t.get_position()[1], 9)): t.get_text() for t in heat.texts}
    x_at = np.arange(x_values.size) if x_values.dtype == object else x_values
    y_at = np.arange(y_values.size) if y_values.dtype == object else y_values
    for (row, column), value in np.ndenumerate(values):
        assert float(written[(round(float(x_at[column]), 9), round(float(y_at[row]), 9))]) == pytest.approx(
            value, rel=1e-3
        )
    plots.plt.close(figure)


def test_limit_lines_over_a_name_axis_are_refused():
    from types import SimpleNamespace

    from quadsym.present import plots

    axes = {"swing_z": _laws("quartic", "septic"), "v": np.array([0.05, 0.1])}
    values = np.array([[1.0, 2.0], [3.0, 4.0]])
    result = SimpleNamespace(axes=axes, valid=np.ones((2, 2), dtype=bool), v_max=values)
    with pytest.raises(ValueError, match="constraint lines need numeric grid fields; swing_z holds names"):
        plots.sweep_figure(result, "v_max", "v_max", "", {}, contours=[(values, 2.5, "limit")])


def test_sweep_and_plot_draw_a_swing_law_axis_as_cells_of_the_swept_values(tmp_path, capsys, monkeypatch):
    drawn = _drawn_figures(monkeypatch)
    laws, speeds = ("quartic", "septic"), (0.05, 0.1, 0.15)
    grid = ("--grid", "swing_z=quartic,septic", "--grid", "v=0.05,0.1,0.15")
    code, _, stderr = run(capsys, "sweep", *grid, "--plot", "peak_F_A", "--out", tmp_path / "sweep")
    assert code == 0, stderr
    rows = csv_rows(tmp_path / "sweep" / "sweep.csv")
    assert [(r["swing_z"], float(r["v"])) for r in rows] == [(law, v) for law in laws for v in speeds]
    in_file = np.array([float(r["peak_F_A"]) for r in rows]).reshape(len(laws), len(speeds))
    # the file's numbers are the peaks a dense solve of each case finds
    for (row, column), value in np.ndenumerate(in_file):
        gait = quadsym.Gait(v=speeds[column], swing_z=laws[row])
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", quadsym.GaitWarning)  # the quartic law pulls a foot off
            period = quadsym.solve(quadsym.Robot.paper(), gait, [0.0]).T
            dense = quadsym.solve(quadsym.Robot.paper(), gait, np.linspace(0.0, 4 * period, 40001))
        assert value == pytest.approx(np.max(dense.F_A), rel=1e-4)
    replot = ["plot", tmp_path / "sweep" / "sweep.csv", "--scalar", "peak_F_A", "--out", tmp_path / "plot"]
    for drawn_by in ("sweep", "plot"):
        if drawn_by == "plot":
            assert run(capsys, *replot)[0] == 0
        axes, mesh, contours = _heat_map_parts(drawn["sweep_peak_F_A"])
        assert contours == [], drawn_by
        assert [t.get_text() for t in axes.get_yticklabels()] == list(laws)
        assert axes.get_xlabel() == "v [m/s]"
        np.testing.assert_array_equal(mesh.get_array(), in_file)


def test_a_sweep_marks_its_unbounded_friction_ratios_in_file_and_figure(tmp_path, capsys, monkeypatch):
    """At duty 3/4 the paper's split gives a just-landed, unloaded foot friction: the
    ratio is inf there, flagged beside it, and the heat map marks those cells apart
    from its colour scale."""
    drawn = _drawn_figures(monkeypatch)
    grid = ("--grid", "duty=0.75,0.85", "--grid", "clearance=0.03,0.05", "--swing-z", "septic")
    code, _, stderr = run(capsys, "sweep", *grid, "--plot", "peak_friction_ratio", "--out", tmp_path / "sweep")
    assert code == 0, stderr
    rows = csv_rows(tmp_path / "sweep" / "sweep.csv")
    peaks = np.array([float(r["peak_friction_ratio"]) for r in rows]).reshape(2, 2)
    flags = np.array([r["friction_ratio_unbounded"] == "True" for r in rows]).reshape(2, 2)
    np.testing.assert_array_equal(flags, np.isinf(peaks))
    np.testing.assert_array_equal(flags, [[True, True], [False, False]])
    replot = ["plot", tmp_path / "sweep" / "sweep.csv", "--scalar", "peak_friction_ratio", "--out", tmp_path / "plot"]
    for drawn_by in ("sweep", "plot"):
        if drawn_by == "plot":
            assert run(capsys, *replot)[0] == 0
        figure = drawn["sweep_peak_friction_ratio"]
        meshes = [c for c in figure.axes[0].collections if type(c).__name__ == "QuadMesh"]
        scale, marked = (np.ma.filled(mesh.get_array().astype(float), np.nan) for mesh in meshes)
        np.testing.assert_array_equal(np.isnan(scale), flags)  # no infinite value stretches the colour scale
        np.testing.assert_array_equal(scale[~flags], peaks[~flags])
        np.testing.assert_array_equal(np.isfinite(marked), flags)
        assert meshes[0].norm.vmax == peaks[~flags].max(), drawn_by
        legend = [t.get_text() for t in figure.legends[0].get_texts()]
        assert legend == ["peak abs(F)/N: unbounded"], drawn_by


def test_a_line_over_one_field_marks_an_infinite_value_at_its_top_edge():
    from quadsym.present import plots

    values = np.array([0.4, np.inf, 0.6, 0.5])
    sweep = _synthetic_sweep(values, ("h",))
    figure = plots.sweep_figure(sweep, "v_max", "v_max", "", {})
    figure.canvas.draw()
    axes = figure.axes[0]
    curve, marker = axes.lines
    np.testing.assert_array_equal(curve.get_ydata(), [0.4, np.nan, 0.6, 0.5])
    np.testing.assert_array_equal(marker.get_xdata(), [sweep.axes["h"][1]])
    assert marker.get_color() == plots.UNBOUNDED_COLOUR and axes.get_ylim()[1] < 1.0  # the scale: finite values
    assert [t.get_text() for t in figure.legends[0].get_texts()] == ["v_max: unbounded"]
    plots.plt.close(figure)


def test_energy_figure_dashes_curves_above_their_limit_speed_and_reaches_its_limit_lines():
    from quadsym.present import plots

    speeds = np.linspace(0.05, 0.25, 9)
    limits = {"slow": 0.12, "never": 0.0, "just beyond": 0.3, "far beyond": 1.0}
    curves = {label: (speeds**2, 10 * speeds) for label in limits}
    figure = plots.energy_figure(speeds, curves, limits, "test")
    for axes in figure.axes:
        for line, limit in zip(_by_colour(axes), limits.values()):
            solid, dashed = line
            assert solid is None or np.all(solid.get_xdata() <= limit)
            assert dashed is None or np.all(dashed.get_xdata()[1:] > limit)
        marked = [line.get_xdata()[0] for line in axes.lines if line.get_linestyle() == ":" and len(line.get_xdata())]
        assert sorted(marked) == [0.12, 0.3] and axes.get_xlim()[1] >= 0.3 and axes.get_xlim()[0] <= 0.05
    legend = [t.get_text() for t in figure.axes[1].get_legend().get_texts()]
    assert "far beyond (v_max 1 m/s, beyond the plot)" in legend and "slow (v_max 0.12 m/s)" in legend
    plots.plt.close(figure)


def _by_colour(axes):
    """Per curve colour, in drawing order: its solid line and its dashed line (None if absent)."""
    pairs = {}
    for line in axes.lines:
        if len(line.get_xdata()) > 1 and line.get_linestyle() in ("-", "--"):
            solid, dashed = pairs.get(line.get_color(), (None, None))
            pairs[line.get_color()] = (line, dashed) if line.get_linestyle() == "-" else (solid, line)
    return list(pairs.values())


LONG_SUBTITLE = (
    "the paper's robot with m=60.0, L1=0.16, L2=0.4 and 2 more, v = 0.12 m/s, H = 0.08 m, "
    "x-law quintic, z-law 0,0,0,64,-192,192,-64"
)


def _every_figure(robot):
    from quadsym.present import plots
    from quadsym.present.curves import period_curves

    gait = quadsym.Gait(swing_z="septic")
    curves = period_curves(robot, gait, points_per_phase=21)
    start = period_curves(robot, quadsym.Gait(v=0.0, a=0.0075), points_per_phase=21)
    clearances = [0.0, 0.01, 0.05, 0.1]
    table = {"quartic": (clearances, [0.3, 0.0, 0.0, 0.0]), "septic": (clearances, [0.38, 0.36, 0.25, 0.2])}
    speeds = np.linspace(0.05, 0.25, 5)
    yield plots.force_figure(curves, "F_D", LONG_SUBTITLE)
    yield plots.startup_figure(start, 0.12, 0.0075)
    yield plots.limit_speed_figure(table, subtitle=LONG_SUBTITLE)
    yield plots.margin_figure(np.linspace(0, 8, 9), np.ones(9), 2.0, 0.25, LONG_SUBTITLE)
    yield plots.sweep_figure(_synthetic_sweep(np.arange(12.0).reshape(3, 4)), "v_max", "v_max", LONG_SUBTITLE)
    yield plots.sweep_figure(_synthetic_sweep(np.arange(4.0), ("h",)), "v_max", "v_max", LONG_SUBTITLE)
    yield plots.energy_figure(speeds, {"a": (speeds, speeds)}, {"a": 0.2}, LONG_SUBTITLE)
    yield plots.convergence_figure(np.linspace(0.1, 0.2, 6), "v_max", "maximize", LONG_SUBTITLE)


def test_titles_fit_inside_their_figures(robot):
    from quadsym.present import plots

    for figure in _every_figure(robot):
        figure.canvas.draw()
        renderer, box = figure.canvas.get_renderer(), figure.bbox
        titles = [figure._suptitle] + [axes.title for axes in figure.axes]
        shown = [title for title in titles if title is not None and title.get_text()]
        assert shown
        for title in shown:
            extent = title.get_window_extent(renderer)
            inside = box.x0 <= extent.x0 and extent.x1 <= box.x1 and box.y0 <= extent.y0 and extent.y1 <= box.y1
            assert inside, (title.get_text(), extent, box)
        plots.plt.close(figure)


def test_force_figures_say_what_the_open_and_filled_markers_mean(robot):
    from quadsym.present import plots
    from quadsym.present.curves import period_curves

    curves = period_curves(robot, quadsym.Gait(), points_per_phase=21)
    for figure in (plots.force_figure(curves, "N"), plots.startup_figure(curves, 0.12, 0.0)):
        legend = figure.legends[0] if figure.legends else figure.axes[0].get_legend()
        entries = dict(zip([t.get_text() for t in legend.get_texts()], legend.legend_handles))
        open_marker, filled_marker = entries["open: just before a jump"], entries["filled: just after"]
        assert open_marker.get_markerfacecolor() in ("white", "w") and filled_marker.get_markerfacecolor() == "0.3"
        drawn = [line for axes in figure.axes for line in axes.lines if line.get_marker() in plots.LEG_MARKERS]
        assert {line.get_markerfacecolor() == "white" for line in drawn} == {True, False}  # both kinds are drawn
        plots.plt.close(figure)


def test_the_report_says_when_the_geometry_changed_the_stride(tmp_path, capsys):
    from quadsym.model.gait_laws import stride
    from quadsym.present.report import geometry_note

    longer = quadsym.Robot.paper().replace(L2=0.6)
    assert stride(longer, quadsym.Gait()) == pytest.approx(4.0 * 5.0 * 0.18 / 3.0, rel=1e-15)
    note = geometry_note(longer, quadsym.Gait())
    assert note == [
        "- stride 1.2 m and period 10 s at v = 0.12 m/s, changed with the geometry (the paper's robot: 0.96 m, 8 s); "
        "the paper's statements below are about its own robot"
    ]
    assert geometry_note(quadsym.Robot.paper().replace(m=60.0), quadsym.Gait()) == []
    # at duty 0.85 the stride is k l / duty = 4 * 0.18 / 0.85 and the period follows it
    slower = quadsym.Gait(duty=0.85)
    assert stride(quadsym.Robot.paper(), slower) == pytest.approx(4.0 * 0.18 / 0.85, rel=1e-15)
    assert geometry_note(quadsym.Robot.paper(), slower) == [
        "- stride 0.8471 m and period 7.059 s at v = 0.12 m/s, changed with the duty factor (the paper's robot: "
        "0.96 m, 8 s); the paper's statements below are about its own robot"
    ]
    # the period a solve tabulates is the same stride over the speed
    from quadsym.model.gait import schedule

    assert schedule(quadsym.Robot.paper(), slower).tau == pytest.approx(4.0 * 0.18 / 0.85 / 0.12)


# --- duty factor, swing order and terrain ------------------------------------------


def test_solve_takes_the_duty_factor_and_the_swing_order(capsys, tmp_path):
    code, _, err = run(
        capsys, "solve", "--duty", "0.85", "--order", "B2,B3,B1,B4", "--swing-z", "septic", "--out", tmp_path
    )
    assert code == 0, err
    metadata = " ".join(csv_metadata(tmp_path / "solve.csv"))
    assert "duty = 0.85" in metadata and "order = B2,B3,B1,B4" in metadata
    columns = csv_columns(tmp_path / "solve.csv")
    gait = quadsym.Gait(swing_z="septic", duty=0.85, order=("B2", "B3", "B1", "B4"))
    expected = quadsym.solve(quadsym.Robot.paper(), gait, columns["t"])
    np.testing.assert_allclose(columns["N_B3"], expected.N[2], rtol=1e-9, atol=1e-9)


@pytest.mark.parametrize(
    ("argv", "words"),
    [
        (["--duty", "0.7"], "Gait.duty must lie within [0.75, 1)"),
        (["--order", "B1,B2,B2,B4"], "Gait.order must name each leg B1..B4 once"),
        (["--duty", "0.8", "--criterion", "friction-ratio", "--lateral"], "not available with four feet"),
    ],
)
def test_bad_duty_and_order_are_one_line_errors(capsys, tmp_path, argv, words):
    code, out, err = run(capsys, "solve", *argv, "--out", tmp_path)
    assert code == 2 and words in err and err.count("\n") == 1
    assert not any(tmp_path.iterdir())


def test_a_robot_file_keeps_the_gaits_new_fields(tmp_path):
    from quadsym.model.robotfile import setup_to_toml

    gait = quadsym.Gait(swing_z="septic", duty=0.9, order=("B1", "B3", "B2", "B4"), slope=0.1)
    path = tmp_path / "design.toml"
    path.write_text(setup_to_toml(quadsym.Robot.paper(), gait))
    assert quadsym.load_robot(path) == (quadsym.Robot.paper(), gait)


def test_terrain_prints_and_writes_the_limit_slopes(capsys, tmp_path):
    code, out, err = run(
        capsys,
        "terrain",
        "--mu",
        "0.1,0.5",
        "--duties",
        "0.8",
        "--direction",
        "up",
        "--swing-z",
        "septic",
        "--out",
        tmp_path,
    )
    assert code == 0, err
    rows = csv_rows(tmp_path / "terrain_slope.csv")
    assert [row["mu"] for row in rows] == ["0.1", "0.5"]
    gait = quadsym.Gait(swing_z="septic", duty=0.8)
    for row in rows:
        limit = quadsym.limit_slope(quadsym.Robot.paper(), gait, mu=float(row["mu"]))
        assert float(row["limit_slope"]) == pytest.approx(limit.degrees, abs=0.01)
        assert row["reason"] == limit.reason
    speeds = csv_columns(tmp_path / "terrain_speed.csv")
    assert speeds["v_max"][0] == pytest.approx(
        quadsym.limit_speed(quadsym.Robot.paper(), quadsym.Gait(swing_z="septic")).v
    )
    assert (tmp_path / "terrain.png").exists() and "limit slopes" in out
    assert "case/s" not in err and "terrain:" not in err  # stderr is not a terminal here: no bar
    on_slopes = csv_rows(tmp_path / "terrain_speed_slope.csv")
    assert {row["duty"] for row in on_slopes} == {"0.8"} and len(on_slopes) == 41
    for row in on_slopes[::10]:
        ramp = dataclasses.replace(gait, slope=math.radians(float(row["slope"])))
        assert float(row["v_max"]) == pytest.approx(quadsym.limit_speed(quadsym.Robot.paper(), ramp, mu=0.6).v)


def test_help_says_the_duty_bounds_and_the_order(capsys):
    with pytest.raises(SystemExit):
        cli.main(["solve", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "3/4 <= duty < 1" in text and "the order they lift off" in text and "in degrees" in text


def test_the_report_s_start_up_works_at_any_duty_factor():
    """quadsym paper --duty 0.85: the start-up accelerates the body, which a duty above 3/4
    refuses, so it is computed at the paper's duty factor, and the report says so."""
    from quadsym.present.curves import period_curves
    from quadsym.present.report import _startup_lines, startup_gait

    robot, gait = quadsym.Robot.paper(), quadsym.Gait(duty=0.85, swing_z="septic")
    start = startup_gait(robot, gait)
    assert (start.duty, start.v, start.swing_z) == (0.75, 0.0, "septic")
    # from rest to 0.12 m/s over four phases of k l / 3: v^2 = 2 a (4 k l / 3)
    assert start.a == pytest.approx(0.12**2 / (2.0 * 4.0 * 4.0 * 0.18 / 3.0), rel=1e-15)
    curves = period_curves(robot, start, points_per_phase=21)
    text = "\n".join(_startup_lines((start, curves), gait))
    assert "computed at the paper's duty factor 3/4, not the gait's 0.85" in text
    assert "duty factor" not in "\n".join(_startup_lines((start, curves), quadsym.Gait()))
