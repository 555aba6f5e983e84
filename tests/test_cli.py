"""The quadsym command line: outputs, numbers, and one-line errors with no partial files."""

import csv
import json
import shutil
import subprocess
import sys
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
    assert load_robot(None) == quadsym.Robot.paper()
    assert "m10 = 1.42" in paper_robot_text()


def test_robot_file_overrides_only_what_it_names(tmp_path):
    path = tmp_path / "heavy.toml"
    path.write_text("m = 70.0\ny_D = [-0.3, 0.3, -0.3, 0.3]\n")
    robot = load_robot(path)
    assert robot.m == 70.0 and robot.y_D == (-0.3, 0.3, -0.3, 0.3) and robot.L1 == 0.15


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
            "unknown table(s) [gate] (did you mean [gait]?); a robot file holds robot fields and a [gait] table",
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


def test_solve_warns_when_phi_leaves_the_mechanical_range(tmp_path, capsys):
    code, _, stderr = run(capsys, "solve", "--n", 81, "--out", tmp_path)
    assert code == 0
    # at the rear end of its stroke B1's leg plane turns to 333.4 deg, below the paper's 335,
    # and the swing overshoots the stroke end a little further; one line for all legs
    lines = [line for line in stderr.splitlines() if line.startswith("quadsym: warning:")]
    assert len(lines) == 1 and "phi leaves the mechanical range of 4 legs" in lines[0]
    reached = float(lines[0].split("B1 reaches ")[1].split(" deg")[0])
    assert reached < 333.44 and "(range 335-360)" in lines[0]


def test_limit_speed_command_matches_the_api(tmp_path, capsys):
    code, stdout, _ = run(capsys, "limit-speed", "--swing-z", "septic", "--clearance", 0.05, "--out", tmp_path)
    exact = quadsym.limit_speed(quadsym.Robot.paper(), quadsym.Gait(clearance=0.05, swing_z="septic"))
    record = json.loads((tmp_path / "limit_speed.json").read_text())
    assert code == 0 and record["v_max"] == exact.v and record["leg"] == exact.leg
    assert f"{exact.v:.6g}" in stdout
    margin = csv_columns(tmp_path / "margin.csv")
    assert margin["min_N"].min() > -1e-9 * 911 and (tmp_path / "margin.png").read_bytes()[:4] == b"\x89PNG"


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


@pytest.fixture(scope="module")
def paper_output(tmp_path_factory):
    out = tmp_path_factory.mktemp("paper")
    assert cli.main(["paper", "--out", str(out)]) == 0
    return out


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
    # lead screw: torque = F lead / (2 pi), speed in rpm = v / lead * 60
    assert float(vertical_b3["peak torque"]) == pytest.approx(work.peak_force[2, 1] * 0.005 / (2 * np.pi))
    assert float(vertical_b3["peak shaft speed"]) == pytest.approx(work.peak_speed[2, 1] / 0.005 * 60)
    markdown = (tmp_path / "motors.md").read_text()
    assert "efficiency: 0.8" in markdown and f"{work.cost_of_transport:.4f}" in markdown


def test_energy_command_plots_cost_of_transport_against_speed(tmp_path, capsys):
    code, stdout, _ = run(capsys, "energy", "--v", "0.05:0.25:5", "--out", tmp_path)
    data = csv_columns(tmp_path / "energy_vs_speed.csv")
    assert code == 0 and data["v"].tolist() == pytest.approx([0.05, 0.1, 0.15, 0.2, 0.25])
    work = quadsym.energy(quadsym.Robot.paper(), quadsym.Gait(v=0.15, swing_z="septic", swing_x="quintic"))
    assert data["cost_of_transport_quintic_septic"][2] == pytest.approx(work.cost_of_transport, rel=1e-12)
    assert data["peak_power_quintic_septic"][2] == pytest.approx(work.peak_power.max(), rel=1e-12)
    assert "limit speed, paper x, septic z: 0.2463" in stdout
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
    keys = ["# quadsym 0.1.0", "# robot", "# gait", "# criterion", "# lateral", "# date"]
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
        (["sweep", "--grid", "h=0.1:0.2:1000000000000"], "has 1000000000000 points; a sweep takes at most 10000000"),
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
