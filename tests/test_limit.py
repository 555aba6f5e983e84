"""Exact limit speed (docs/model.md, "Limit speed") against brute-force bisection."""

import dataclasses

import numpy as np
import pytest

import quadsym

# Another robot: heavier, other slider and height.  (Any left-right or front-rear
# asymmetry makes some foot need a negative normal force at a transition even at rest.)
OTHER = quadsym.Robot.paper().replace(m=55.0, m9=5.0, z_D=-0.04, h=0.16, L2=0.42)
# Rounding of N against the weight; the grid avoids the exact phase boundaries,
# where an unloaded foot carries N = 0 up to rounding.
ROUNDING = 1e-12


def min_normal_force(robot, gait, per_phase=4000):
    """Smallest support normal force over a period (over the weight), on a dense
    grid that also samples 1e-8 T and 1e-6 T after and before every phase boundary."""
    T = quadsym.solve(robot, gait, [0.0]).T
    inside = (np.arange(per_phase) + 0.5) * T / per_phase
    near = np.array([1e-8, 1e-6, 1 - 1e-6, 1 - 1e-8]) * T
    t = np.concatenate([inside + k * T for k in range(4)] + [near + k * T for k in range(4)])
    res = quadsym.solve(robot, gait, t)
    return np.min(np.where(res.support, res.N, np.inf)) / (robot.total_mass * robot.g)


def bisect_limit(robot, gait, lo=0.01, hi=1.0, steps=30):
    assert min_normal_force(robot, dataclasses.replace(gait, v=lo)) >= -ROUNDING
    assert min_normal_force(robot, dataclasses.replace(gait, v=hi)) < -ROUNDING
    for _ in range(steps):
        mid = 0.5 * (lo + hi)
        if min_normal_force(robot, dataclasses.replace(gait, v=mid)) >= -ROUNDING:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


# A custom height law: 64 u^3 (1 - u)^3, peak 1 at u = 1/2.
SEXTIC = (0.0, 0.0, 0.0, 64.0, -192.0, 192.0, -64.0)


@pytest.mark.parametrize(
    "robot, gait, published",
    [
        (quadsym.Robot.paper(), quadsym.Gait(clearance=0.05, swing_z="septic"), 0.2463),
        (quadsym.Robot.paper(), quadsym.Gait(clearance=0.0, swing_z="septic"), 0.3835),
        (quadsym.Robot.paper(), quadsym.Gait(clearance=0.05, swing_z="septic", swing_x="quintic"), 0.2263),
        (quadsym.Robot.paper(), quadsym.Gait(clearance=0.05, swing_z=SEXTIC), None),
        (OTHER, quadsym.Gait(clearance=0.08, swing_z="septic"), None),
    ],
    ids=["paper-H0.05", "paper-H0", "quintic-H0.05", "custom-z", "other-H0.08"],
)
def test_limit_speed_equals_brute_force_bisection(robot, gait, published):
    """The figures the README and the report publish are checked by brute force too."""
    exact = quadsym.limit_speed(robot, gait)
    brute_force = bisect_limit(robot, gait)
    assert exact.v == pytest.approx(brute_force, rel=1e-5)
    if published is not None:
        assert brute_force == pytest.approx(published, abs=1e-4)


def test_a_robot_asymmetric_left_to_right_cannot_crawl_at_all():
    """At a transition the unloaded foot carries nothing only by symmetry."""
    lopsided = quadsym.Robot.paper().replace(y_D=(-0.285, 0.28, -0.28, 0.275))
    exact = quadsym.limit_speed(lopsided, quadsym.Gait(clearance=0.05, swing_z="septic"))
    assert exact.v == 0.0 and "even at rest" in exact.reason
    assert min_normal_force(lopsided, quadsym.Gait(v=0.001, clearance=0.05, swing_z="septic")) < -1e-6


def test_at_the_limit_the_limiting_foot_just_touches_zero(robot, weight):
    exact = quadsym.limit_speed(robot, quadsym.Gait(clearance=0.05, swing_z="septic"))
    slightly = [quadsym.Gait(v=exact.v * f, clearance=0.05, swing_z="septic") for f in (0.999, 1.001)]
    assert min_normal_force(robot, slightly[0]) >= -ROUNDING
    assert min_normal_force(robot, slightly[1]) < -ROUNDING
    # the reported leg and instant: B1 or B2 just after touch-down, at the start of its phase
    assert exact.leg in ("B1", "B2") and exact.phase in (0, 2)
    assert exact.t == pytest.approx(exact.phase * 2.0 * 0.12 / exact.v, abs=1e-6)
    assert exact.fraction == pytest.approx(exact.phase / 4.0, abs=1e-6)


def test_limit_speed_decreases_with_clearance(robot):
    speeds = [quadsym.limit_speed(robot, quadsym.Gait(clearance=h, swing_z="septic")).v for h in (0.0, 0.05, 0.1, 0.2)]
    assert all(a > b for a, b in zip(speeds, speeds[1:]))


def test_printed_quartic_law_has_no_positive_limit_speed(robot):
    """Lifting off with a nonzero acceleration pulls the touching-down foot off at any speed."""
    exact = quadsym.limit_speed(robot, quadsym.Gait(clearance=0.05, swing_z="quartic"))
    assert exact.v == 0.0
    assert "at any speed" in exact.reason
    assert min_normal_force(robot, quadsym.Gait(v=0.01, clearance=0.05, swing_z="quartic")) < -ROUNDING
    # without lift the two laws agree
    flat = [quadsym.limit_speed(robot, quadsym.Gait(clearance=0.0, swing_z=law)).v for law in ("quartic", "septic")]
    assert flat[0] == pytest.approx(flat[1], rel=1e-12)
