"""quadsym.simulate: MuJoCo walks the exported robot under quadsym's thrusts plus a PD.
The bounds are the issue's, against what this machine measures (docs/model.md, "The
robot in MuJoCo"): the body within 2 mm of its plan (1.52 mm measured over two periods
of the paper's robot, septic, 0.12 m/s: a drift of 0.34 mm a half period), the PD at
most 5 % of the peak thrust (4.64 %: an internal push between the support feet that
the friction holds), a support foot sliding by at most 0.2 mm (0.076 mm), and the
contact normal forces within 1 % of the weight of quadsym's N away from its jumps
(0.52 %)."""

from __future__ import annotations

import numpy as np
import pytest

import quadsym
from quadsym.cli import main

mujoco = pytest.importorskip("mujoco")

SEPTIC = quadsym.Gait(v=0.12, swing_z="septic")


@pytest.fixture(scope="module")
def walk():
    return quadsym.simulate(quadsym.Robot.paper(), SEPTIC, periods=2)


@pytest.fixture(scope="module")
def pd_alone():
    return quadsym.simulate(quadsym.Robot.paper(), SEPTIC, periods=1, feedforward=False)


def test_the_thrusts_walk_the_robot_along_its_plan(walk):
    assert not walk.fell and walk.t[-1] == pytest.approx(16.0, abs=1e-9)  # two periods of 8 s
    assert walk.largest_deviation < 2e-3
    assert walk.largest_turn < np.radians(0.05)
    assert walk.feedback_share < 0.05
    assert walk.foot_slip < 2e-4
    assert walk.normal_error < 0.01
    assert walk.settled.mean() > 0.9  # the jumps' neighbourhoods are a small part of the run


def test_the_engines_feet_carry_quadsyms_load(walk):
    """Over the settled times each foot's mean normal force is quadsym's to 0.1 % of the
    weight, and the feet together carry the weight (MuJoCo's own contact forces)."""
    weight = walk.robot.total_mass * walk.robot.g
    settled = walk.settled
    np.testing.assert_allclose(
        walk.normal[:, settled].mean(axis=1), walk.planned_normal[:, settled].mean(axis=1), rtol=0, atol=1e-3 * weight
    )
    assert np.abs(walk.normal[:, settled].sum(axis=0) - weight).max() < 0.01 * weight


def test_without_the_feed_forward_the_pd_alone_strays(walk, pd_alone):
    assert pd_alone.largest_deviation > 20 * walk.largest_deviation
    assert pd_alone.feedback_share > 0.5  # it must supply the thrusts itself


def test_a_plan_that_pulls_a_foot_off_says_so(walk):
    """On a 10 deg slope at duty 3/4 the plan pulls B1 off at its touch-down: the summary
    says that it measures a gait quadsym refuses, before any number."""
    slope = quadsym.Gait(v=0.1, slope=np.radians(10), swing_z="septic")
    with pytest.warns(quadsym.GaitWarning):
        run = quadsym.simulate(quadsym.Robot.paper(), slope, periods=0.05)
    assert run.pulled_off == ("B1",) and "the plan itself pulls B1 off the ground" in run.lines()[1]
    assert walk.pulled_off == () and not any("pulls" in line for line in walk.lines())


def test_bad_options_are_refused_by_name():
    for options, words in (({"periods": 0.0}, "periods"), ({"kp": -1.0}, "kp"), ({"kd": float("nan")}, "kd")):
        with pytest.raises(ValueError, match=f"^{words} must be in"):
            quadsym.simulate(quadsym.Robot.paper(), SEPTIC, **options)


def test_the_command_writes_the_figure_the_table_and_the_model(tmp_path, capsys):
    out = tmp_path / "run"
    code = main(
        ["simulate", "--swing-z", "septic", "--periods", "0.25", "--fps", "2", "--out", str(out), "--no-progress"]
    )
    printed = capsys.readouterr().out
    assert code == 0, printed
    assert "the body stays within" in printed and "the PD supplies at most" in printed
    for name in ("simulation.png", "simulation.csv", "simulation.xml"):
        assert (out / name).stat().st_size > 1000
    gif = out / "simulation.gif"
    assert gif.exists() and gif.read_bytes()[:6] == b"GIF89a" or "no animation: no headless OpenGL" in printed
    rows = (out / "simulation.csv").read_text().splitlines()
    header = next(line for line in rows if not line.startswith("#")).split(",")
    assert header[:4] == ["t", "dx_mm", "dy_mm", "dz_mm"] and {"PD_F_A_B1", "N_B1_mujoco", "F_B4_quadsym"} <= set(
        header
    )
    model = mujoco.MjModel.from_xml_path(str(out / "simulation.xml"))
    assert mujoco.mj_getTotalmass(model) == pytest.approx(quadsym.Robot.paper().total_mass, rel=1e-14)


def test_export_prints_the_engines_check(tmp_path, capsys):
    path = tmp_path / "walker.xml"
    code = main(["export", "--mjcf", str(path), "--times", "0.5,2.5,4.5", "--swing-z", "septic", "--check"])
    printed = capsys.readouterr().out
    assert code == 0, printed
    assert f"wrote {path}: 3 keyframe(s), thrusts under the motor-power split, lateral friction" in printed
    acceleration = float(printed.split("body acceleration: at most ")[1].split(" g")[0])
    assert acceleration < 1e-3
    assert mujoco.MjModel.from_xml_path(str(path)).nkey == 3
    assert main(["export", "--mjcf", str(tmp_path / "walker.txt")]) == 2
    assert main(["export", "--mjcf", str(path), "--times", "1,x"]) == 2
    assert "--times expects times" in capsys.readouterr().err
