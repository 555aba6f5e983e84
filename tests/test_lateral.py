"""Lateral friction (option): six equations, symmetry, criteria over the larger null space."""

import numpy as np
import pytest

import quadsym
from quadsym.dynamics.kinematics import slider_states
from quadsym.model.gait import schedule
from tests.conftest import interior_times
from tests.reference import finite_difference_motion, leg_points, whole_robot_residuals

GAIT = quadsym.Gait(v=0.12, clearance=0.05, swing_z="septic")
CRITERIA = ["motor-power", "all-motor-power", "actuator-force", "foot-force", "friction-ratio"]


@pytest.mark.parametrize("criterion", CRITERIA)
def test_all_six_equations_balance(robot, criterion):
    t = interior_times(2.0, 5)
    result = quadsym.solve(robot, GAIT, t, criterion=criterion, lateral=True)
    motion, _ = finite_difference_motion(robot, GAIT, t)
    force, moment = whole_robot_residuals(robot, 0.0, result, motion)
    weight = robot.total_mass * robot.g
    assert np.max(np.abs(force)) < 1e-7 * weight  # sum F_y included now
    assert np.max(np.abs(moment)) < 1e-7 * weight


@pytest.mark.parametrize("criterion", CRITERIA)
def test_lateral_forces_follow_the_left_right_symmetry(robot, criterion):
    """Mirroring y swaps B1<->B2 and B3<->B4 and shifts the gait by half a period."""
    t = np.linspace(0.05, 3.95, 40)
    now = quadsym.solve(robot, GAIT, t, criterion=criterion, lateral=True)
    later = quadsym.solve(robot, GAIT, t + 4.0, criterion=criterion, lateral=True)
    mirror = [1, 0, 3, 2]
    for q, sign in (("N", 1), ("F", 1), ("F_D", 1), ("F_A", 1), ("F_y", -1)):
        np.testing.assert_allclose(getattr(later, q)[mirror], sign * getattr(now, q), atol=1e-9, err_msg=q)
    assert np.max(np.abs(now.F_y)) > 0.1  # the lateral forces are really there


def test_without_the_option_there_is_no_lateral_friction(robot):
    res = quadsym.solve(robot, GAIT, [1.0, 3.0])
    assert np.all(res.F_y == 0.0) and not res.lateral


def _null_space(feet):
    """Directions of (F_a, F_b, F_c, Fy_a, Fy_b, Fy_c) that keep sum F, sum F_y and sum (x F_y - y F)."""
    x, y = feet[:, 0], feet[:, 1]
    system = np.array([np.r_[np.ones(3), np.zeros(3)], np.r_[np.zeros(3), np.ones(3)], np.r_[-y, x]])
    return np.linalg.svd(system)[2][3:]


@pytest.mark.parametrize("criterion", CRITERIA)
def test_criteria_minimise_over_the_larger_null_space(robot, criterion):
    plan = schedule(robot, GAIT)
    t = np.array([0.7, 2.9, 4.4, 7.1])
    result = quadsym.solve(robot, GAIT, t, criterion=criterion, lateral=True)
    states, _, _ = slider_states(plan, t)
    rng = np.random.default_rng(2)
    for i in range(t.size):
        legs = np.flatnonzero(result.support[:, i])
        feet = np.array(
            [leg_points(robot, leg, states[i : i + 1, leg, 0], states[i : i + 1, leg, 3])["C5"][0] for leg in legs]
        )
        null = _null_space(feet)
        moves = np.concatenate([rng.normal(0, 1.0, (400, 3)), np.eye(3), -np.eye(3)]) @ null * 0.5
        F = result.F[legs, i] + moves[:, :3]
        Fy = result.F_y[legs, i] + moves[:, 3:]
        N = result.N[legs, i]
        thrust_x = result.F_D[legs, i] - robot.k * moves[:, :3]
        thrust_z = result.F_A[legs, i]
        rates = states[i, legs][:, [1, 4]]
        pair = np.isin(legs, [0, 2] if result.phase[i] <= 1 else [1, 3])
        swing = [leg for leg in range(4) if leg not in legs][0]
        swing_power = (result.F_D[swing, i] * states[i, swing, 1]) ** 2 + (
            result.F_A[swing, i] * states[i, swing, 4]
        ) ** 2
        if criterion == "motor-power":
            value = np.sum((thrust_x[:, pair] * rates[pair, 0]) ** 2, axis=1)
        elif criterion == "all-motor-power":
            value = np.sum((thrust_x * rates[:, 0]) ** 2 + (thrust_z * rates[:, 1]) ** 2, axis=1) + swing_power
        elif criterion == "actuator-force":
            value = np.sum(thrust_x**2 + thrust_z**2, axis=1)
        elif criterion == "foot-force":
            value = np.sum(N**2 + F**2 + Fy**2, axis=1)
        else:
            value = np.max(np.abs(F) / N, axis=1)
        reference = {
            "motor-power": np.sum((result.F_D[legs, i][pair] * rates[pair, 0]) ** 2),
            "all-motor-power": np.sum((result.F_D[legs, i] * rates[:, 0]) ** 2 + (thrust_z * rates[:, 1]) ** 2)
            + swing_power,
            "actuator-force": np.sum(result.F_D[legs, i] ** 2 + thrust_z**2),
            "foot-force": np.sum(N**2 + result.F[legs, i] ** 2 + result.F_y[legs, i] ** 2),
            "friction-ratio": np.max(np.abs(result.F[legs, i]) / N),
        }[criterion]
        assert np.all(value >= reference * (1 - 1e-9) - 1e-12), (criterion, t[i])
        # tie-break: the one null direction that moves F_y alone never lowers sum F_y^2
        combination = np.linalg.svd(null[:, :3].T)[2][-1]
        keep_f = combination @ null
        assert np.allclose(keep_f[:3], 0.0, atol=1e-12)
        if criterion != "foot-force":
            for step in (-0.1, 0.1):
                assert np.sum((result.F_y[legs, i] + step * keep_f[3:]) ** 2) >= np.sum(result.F_y[legs, i] ** 2)
