import dataclasses
import math

import numpy as np
import pytest

import quadsym


def test_paper_defaults_match_spec(robot):
    assert (robot.m, robot.m1, robot.m2, robot.m3, robot.m4) == (51.0, 1.17, 1.37, 0.48, 0.88)
    assert (robot.m5, robot.m6, robot.m7, robot.m8, robot.m9, robot.m10) == (0.6, 0.2, 0.2, 0.2, 3.95, 1.42)
    assert (robot.L1, robot.L2, robot.l, robot.b, robot.h, robot.g) == (0.15, 0.45, 0.18, 0.12, 0.15, 9.81)
    assert robot.x_A == (0.06, 0.06, -0.06, -0.06)
    assert robot.y_A == (-0.25, 0.25, -0.25, 0.25)
    assert robot.y_D == (-0.28, 0.28, -0.28, 0.28)
    assert robot.d9 == (0.09, -0.09, 0.09, -0.09)
    assert robot.d10 == (0.06, -0.06, 0.06, -0.06)
    assert robot.z_D == -0.05


def test_derived_quantities(robot):
    assert robot.k == pytest.approx(4.0)
    # foot height k z_D - (k - 1) z0 must be -h
    assert robot.k * robot.z_D - (robot.k - 1) * robot.z0 == pytest.approx(-robot.h)
    assert robot.total_mass == pytest.approx(51.0 + 4 * 10.47)  # 10.47 kg per leg


def test_replace_changes_only_named_fields(robot):
    other = robot.replace(m=60.0, L2=0.40)
    assert (other.m, other.L2) == (60.0, 0.40)
    assert other.L1 == robot.L1 and robot.m == 51.0
    with pytest.raises(dataclasses.FrozenInstanceError):
        other.m = 1.0  # frozen


@pytest.mark.parametrize(
    "changes, message",
    [
        (dict(m=-1.0), "Robot.m must be > 0"),
        (dict(m3=-0.1), "Robot.m3 must be >= 0"),
        (dict(L1=0.0), "Robot.L1 must be > 0"),
        (dict(h=math.nan), "Robot.h must be finite"),
        (dict(g=math.inf), "Robot.g must be finite"),
        (dict(l="long"), "Robot.l must be a real number"),
        (dict(x_A=(0.1, 0.2)), "Robot.x_A must hold 4 numbers"),
        (dict(y_D=(0.1, 0.2, math.nan, 0.3)), r"Robot.y_D\[2\] must be finite"),
        (dict(mass=3.0), "unknown Robot field"),
    ],
)
def test_bad_parameters_name_the_field(robot, changes, message):
    with pytest.raises(ValueError, match=message):
        robot.replace(**changes)


def test_bar_masses_can_follow_the_link_lengths():
    """scale_masses keeps each bar's mass per metre: bars 1 and 2 are L1 + L2 long,
    bar 3 L1, bar 4 L2 (docs/model.md, "Mass elements"); the rest keep their masses."""
    paper = quadsym.Robot.paper()
    longer = paper.replace(L1=0.17, L2=0.52, scale_masses=True)
    lengths = {"m1": (0.15 + 0.45, 0.17 + 0.52), "m2": (0.6, 0.69), "m3": (0.15, 0.17), "m4": (0.45, 0.52)}
    for name, (before, after) in lengths.items():
        assert getattr(longer, name) / after == pytest.approx(getattr(paper, name) / before, rel=1e-15)
    for name in ("m", "m5", "m6", "m7", "m8", "m9", "m10"):
        assert getattr(longer, name) == getattr(paper, name)
    assert paper.replace(L2=0.52).m4 == paper.m4  # the default keeps the masses
    assert paper.replace(L2=0.52, m4=2.0, scale_masses=True).m4 == 2.0  # a mass given wins
    assert longer.total_mass > paper.total_mass
    with pytest.raises(ValueError, match="scale_masses must be True or False"):
        paper.replace(L2=0.5, scale_masses="yes")


def test_slider_strokes_refuse_a_gait_that_needs_more():
    """x_stroke, z_stroke: unset (inf) by default; set, a gait that needs more travel is
    refused by solve and limit_speed with the travel it needs, which equals the sliders'
    own range on a fine grid (the swing's overshoot included; A drops H / (k - 1))."""
    paper = quadsym.Robot.paper()
    assert paper.x_stroke == paper.z_stroke == math.inf
    gait = quadsym.Gait(swing_z="septic")
    dense = quadsym.solve(paper, gait, np.linspace(0.0, 8.0, 80001))
    x_travel = np.ptp(dense.sliders[0, 0])
    z_travel = np.ptp(dense.sliders[0, 3])
    assert z_travel == pytest.approx(0.05 / 3.0, rel=1e-7)  # the grid next to the peak
    from quadsym.dynamics.validation import needed_strokes

    needed = needed_strokes({"b": paper.b, "l": paper.l, "k": paper.k}, 0.05, 0)  # the paper's x law
    assert x_travel == pytest.approx(float(needed[0]), abs=1e-9) and needed[1] == pytest.approx(z_travel, rel=1e-7)
    assert x_travel - paper.l == pytest.approx(0.00866, abs=1e-5)  # the paper's series overshoots both ends
    roomy = paper.replace(x_stroke=x_travel + 1e-6, z_stroke=z_travel + 1e-9)
    quadsym.solve(roomy, gait, [0.0])
    tight = paper.replace(x_stroke=x_travel - 1e-6)
    with pytest.raises(ValueError, match=r"needs a horizontal \(x_D\) slider stroke of 0.1887 m.*x_stroke is 0.188655"):
        quadsym.solve(tight, gait, [0.0])
    with pytest.raises(ValueError, match="x_stroke"):
        quadsym.limit_speed(tight, gait)
    low = paper.replace(z_stroke=0.015)
    with pytest.raises(ValueError, match=r"vertical \(z_A\) slider stroke of 0.01667 m \(clearance 0.05 m"):
        quadsym.solve(low, gait, [0.0])
    quadsym.solve(low, quadsym.Gait(swing_z="septic", clearance=0.04), [0.0])  # 0.0133 m fits
    for bad in (0.0, -1.0):
        with pytest.raises(ValueError, match="Robot.x_stroke must be > 0"):
            paper.replace(x_stroke=bad)


def test_sweeps_flag_the_cases_that_need_more_stroke(robot):
    """The closed form a sweep uses agrees with solve's check case by case."""
    tight = robot.replace(x_stroke=0.1882, z_stroke=0.02)
    grid = {"clearance": [0.03, 0.05, 0.07], "swing_x": ["paper", "quintic"], "b": [0.11, 0.12]}
    result = quadsym.sweep(tight, quadsym.Gait(swing_z="septic"), grid)
    for index in np.ndindex(*result.shape):
        clearance, law, b = (grid[name][i] for name, i in zip(grid, index))
        try:
            quadsym.solve(tight.replace(b=b), quadsym.Gait(clearance=clearance, swing_x=law, swing_z="septic"), [0.0])
            refused = ""
        except ValueError as exc:
            refused = str(exc)
        assert result.error[index] == refused
    assert 0 < result.valid.sum() < result.valid.size
