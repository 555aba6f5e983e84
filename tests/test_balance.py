"""docs/model.md, "Checks": per-leg power balance and whole-robot balance, recomputed
from an independent geometry with finite-differenced motion."""

import numpy as np
import pytest

import quadsym
from tests.cases import ASYMMETRIC, CASES, case_times
from tests.conftest import interior_times
from tests.reference import finite_difference_motion, jet_motion, power_balance_residual, whole_robot_residuals

GAITS = [
    quadsym.Gait(v=0.12, clearance=0.05, swing_z="quartic"),
    quadsym.Gait(v=0.12, clearance=0.05, swing_z="septic"),
    quadsym.Gait(v=0.25, clearance=0.10, swing_z="quartic"),
    quadsym.Gait(v=0.12, clearance=0.05, swing_z="septic", swing_x="quintic"),
    # a custom height law, 64 u^3 (1 - u)^3
    quadsym.Gait(v=0.2, clearance=0.08, swing_z=(0, 0, 0, 64, -192, 192, -64), swing_x="quintic"),
]
ROBOTS = {
    "paper": quadsym.Robot.paper(),
    # an asymmetric robot, so that no symmetry hides an error
    "asymmetric": ASYMMETRIC,
}


@pytest.fixture(scope="module", params=[(r, i) for r in ROBOTS for i in range(len(GAITS))], ids=str)
def case(request):
    name, gait_index = request.param
    robot, gait = ROBOTS[name], GAITS[gait_index]
    plan_T = quadsym.solve(robot, gait, [0.0]).T
    t = interior_times(plan_T, 7)
    result = quadsym.solve(robot, gait, t)
    motion, support = finite_difference_motion(robot, gait, t)
    return robot, gait, result, motion, support


def test_support_flags_agree(case):
    _, _, result, _, support = case
    np.testing.assert_array_equal(result.support, support.T)


def test_per_leg_power_balance(case):
    """F_D x' + F_A z' + (F i + N k).v_foot - sum m g z'_P = dT_rel/dt for every leg."""
    robot, _, result, motion, _ = case
    for leg in range(4):
        residual = power_balance_residual(robot, 0.0, result, motion, leg)
        assert np.max(np.abs(residual)) < 1e-7, f"B{leg + 1}"


def test_whole_robot_balance(case):
    """Sum F_x, F_z and the three moments about C vanish with the solved ground forces."""
    robot, _, result, motion, _ = case
    force, moment = whole_robot_residuals(robot, 0.0, result, motion)
    weight = robot.total_mass * robot.g
    assert np.max(np.abs(force[:, [0, 2]])) < 1e-7 * weight
    assert np.max(np.abs(moment)) < 1e-7 * weight  # lever arms are about 1 m


def test_swing_leg_carries_no_ground_force(case):
    _, _, result, _, _ = case
    assert np.all(result.N[~result.support] == 0.0) and np.all(result.F[~result.support] == 0.0)


def test_support_feet_rest_on_the_ground(case):
    """Support feet sit at height -h and move back at -v relative to the body."""
    robot, gait, result, motion, _ = case
    for leg in range(4):
        down = result.support[leg]
        np.testing.assert_allclose(motion[leg]["foot"][down, 2], -robot.h, atol=1e-12)
        np.testing.assert_allclose(motion[leg]["foot_velocity"][down, 0], -gait.v, rtol=1e-8)


def test_friction_split_minimises_motor_power_by_brute_force(case):
    """Move the friction along the one direction the five equations leave free and
    scan: the summed squared power of the double-support horizontal motors is least
    at the solution.  The foot moves k times as fast as its slider (docs/model.md erratum, eq 29)."""
    robot, _, result, motion, _ = case
    shifts = np.linspace(-3.0, 3.0, 60001)
    for i in range(result.t.size):
        pair = [0, 2] if result.phase[i] <= 1 else [1, 3]
        legs = np.flatnonzero(result.support[:, i])
        y = {leg: motion[leg]["foot"][i, 1] for leg in legs}
        (single,) = [leg for leg in legs if leg not in pair]
        a, b = pair
        free = {a: y[b] - y[single], b: y[single] - y[a], single: y[a] - y[b]}  # keeps sum F and sum y F
        power = 0.0
        for leg in pair:
            rate = motion[leg]["slider"][i, 1]
            thrust = result.F_D[leg, i] - robot.k * free[leg] * shifts
            power = power + (thrust * rate) ** 2
        assert abs(shifts[np.argmin(power)]) <= shifts[1] - shifts[0]


# --- At every instant, from the position jets --------------------------------------
# Without time differences the balances hold to rounding (about 1e-12 of the weight)
# at any time, phase boundaries included, and over every case of tests/cases.py.


@pytest.fixture(scope="module", params=CASES, ids=[case[0] for case in CASES])
def exact_case(request):
    _, robot, gait, options = request.param
    t = case_times(robot, gait)
    result = quadsym.solve(robot, gait, t, **options)
    motion, _ = jet_motion(robot, gait, t)
    return robot, gait, options, result, motion


def test_whole_robot_balance_at_every_instant(exact_case):
    """Sum F and sum M about C vanish with the solved N, F (and F_y) at phase starts,
    just before phase ends and inside: 1e-4 of any force term would show."""
    robot, gait, options, result, motion = exact_case
    force, moment = whole_robot_residuals(robot, gait.a, result, motion)
    weight = robot.total_mass * robot.g
    checked = force if options.get("lateral") else force[:, [0, 2]]  # without F_y, sum F_y is not an equation
    assert np.max(np.abs(checked)) < 1e-10 * weight
    assert np.max(np.abs(moment)) < 1e-10 * weight * (robot.L1 + robot.L2)


def test_per_leg_power_balance_at_every_instant(exact_case):
    robot, gait, _, result, motion = exact_case
    for leg in range(4):
        assert np.max(np.abs(power_balance_residual(robot, gait.a, result, motion, leg))) < 1e-8, f"B{leg + 1}"
