"""Accelerating and decelerating body (a_C != 0): eq 12 phases, eq 13 boundary
conditions, and the balances with the fictitious force of the body frame."""

import math

import numpy as np
import pytest

import quadsym
from quadsym.dynamics.kinematics import slider_states_at
from quadsym.model.gait import schedule
from tests.reference import finite_difference_motion, power_balance_residual, whole_robot_residuals

STARTUP = quadsym.Gait(v=0.0, a=0.12**2 / (8 * 0.24), clearance=0.05, swing_z="septic")  # rest to 0.12 m/s in 4 phases
GAITS = {
    "startup": STARTUP,
    "speeding-up": quadsym.Gait(v=0.1, a=0.01, clearance=0.05, swing_z="quartic"),
    "braking": quadsym.Gait(v=0.2, a=-0.004, clearance=0.05, swing_z="septic"),
}


def test_phase_durations_follow_eq_12(robot):
    gait = GAITS["speeding-up"]
    plan = schedule(robot, gait, horizon=20.0)
    step = robot.k * robot.l / 3  # each phase moves the body by k l / 3
    v = gait.v
    for T in plan.phase_T[:8]:
        expected = (math.sqrt(v**2 + 2 * gait.a * step) - v) / gait.a  # eq 12, a != 0
        assert T == pytest.approx(expected, rel=1e-12)
        assert v * T + 0.5 * gait.a * T**2 == pytest.approx(step, rel=1e-12)
        v += gait.a * T
    assert plan.phase_start[-1] > 20.0


def test_start_up_reaches_the_speed_after_one_gait_cycle(robot):
    plan = schedule(robot, STARTUP)
    assert plan.phase_speed[0] == 0.0
    assert plan.phase_start[4] == pytest.approx(0.12 / STARTUP.a, rel=1e-12)  # 16 s
    assert plan.phase_speed[0] + STARTUP.a * plan.phase_start[4] == pytest.approx(0.12, rel=1e-12)


@pytest.mark.parametrize("name", list(GAITS))
def test_sliders_match_the_body_motion_and_eq_13(robot, name):
    gait = GAITS[name]
    plan = schedule(robot, gait)
    for k in range(4):
        T = plan.phase_T[k]
        since = np.array([0.0, T])
        states, support = slider_states_at(plan, np.array([k, k]), since)
        speed = plan.phase_speed[k] + gait.a * since
        # every leg, supporting or swinging, moves with the body at both phase ends (eq 13)
        np.testing.assert_allclose(states[:, :, 1], (-speed / robot.k)[:, None] * np.ones(4), atol=1e-12)
        np.testing.assert_allclose(states[:, :, 2], -gait.a / robot.k, atol=1e-10)
        swing = int(np.flatnonzero(~support[0])[0])
        rear = plan.rear_end[swing]
        np.testing.assert_allclose(states[:, swing, 0], [rear, rear + robot.l], atol=1e-12)


@pytest.fixture(scope="module", params=list(GAITS))
def case(request):
    robot = quadsym.Robot.paper()
    gait = GAITS[request.param]
    plan = schedule(robot, gait)
    inside = np.linspace(0.02, 0.98, 9)
    t = np.concatenate([plan.phase_start[k] + inside * plan.phase_T[k] for k in range(4)])
    result = quadsym.solve(robot, gait, t)
    motion, _ = finite_difference_motion(robot, gait, t)
    return robot, gait, result, motion


def test_power_balance_with_the_fictitious_force(case):
    """In the accelerating body frame every mass also feels -m a_C i."""
    robot, gait, result, motion = case
    for leg in range(4):
        residual = power_balance_residual(robot, gait.a, result, motion, leg)
        assert np.max(np.abs(residual)) < 1e-7, f"B{leg + 1}"


def test_whole_robot_balance_with_body_acceleration(case):
    robot, gait, result, motion = case
    force, moment = whole_robot_residuals(robot, gait.a, result, motion)
    weight = robot.total_mass * robot.g
    assert np.max(np.abs(force[:, [0, 2]])) < 1e-7 * weight
    assert np.max(np.abs(moment)) < 1e-7 * weight


def test_vanishing_acceleration_gives_the_constant_speed_results(robot):
    t = np.linspace(0.0, 7.99, 400)
    steady = quadsym.solve(robot, quadsym.Gait(v=0.12), t)
    for a in (1e-9, -1e-9):
        nearly = quadsym.solve(robot, quadsym.Gait(v=0.12, a=a), t)
        for q in ("N", "F", "F_D", "F_A"):
            np.testing.assert_allclose(getattr(nearly, q), getattr(steady, q), atol=1e-4)
    # and the difference shrinks in proportion to a
    gaps = [np.max(np.abs(quadsym.solve(robot, quadsym.Gait(v=0.12, a=a), t).F_D - steady.F_D)) for a in (1e-6, 1e-7)]
    assert gaps[1] == pytest.approx(gaps[0] / 10, rel=0.05)


def test_braking_past_the_stop_is_an_error(robot):
    gait = quadsym.Gait(v=0.1, a=-0.01)  # stops at t = 10 s, after 0.5 m: inside the third phase (from 8 s)
    plan = schedule(robot, gait)
    assert plan.phase_T.size == 2
    quadsym.solve(robot, gait, np.linspace(0, plan.phase_start[2] - 1e-3, 50))
    with pytest.raises(ValueError, match=r"the body stops at t = 10 s .* time grid must end by 8 s"):
        quadsym.solve(robot, gait, np.linspace(0, 9.0, 50))


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(v=0.0), "Gait.v must be > 0"),
        (dict(v=0.0, a=-0.1), "Gait.a must be > 0 to start from rest"),
        (dict(v=-0.1, a=0.1), "Gait.v must be >= 0"),
        (dict(a=math.nan), "Gait.a must be finite"),
    ],
)
def test_bad_accelerating_gaits(kwargs, message):
    with pytest.raises(ValueError, match=message):
        quadsym.Gait(**kwargs)


def test_negative_time_and_periodic_tools_are_refused(robot):
    with pytest.raises(ValueError, match="t must be >= 0 for an accelerating gait"):
        quadsym.solve(robot, STARTUP, [-1.0, 0.0])
    with pytest.raises(ValueError, match="limit_speed needs a constant speed"):
        quadsym.limit_speed(robot, STARTUP)
    with pytest.raises(ValueError, match="sweeps need a constant speed"):
        quadsym.sweep(robot, STARTUP, {"h": [0.15]})


@pytest.mark.parametrize("criterion", ["motor-power", "all-motor-power"])
def test_power_criteria_are_continuous_at_rest(robot, criterion):
    """At t = 0 of a start from rest every rate vanishes; the split is the limit t -> 0+."""
    res = quadsym.solve(robot, STARTUP, [0.0, 1e-7], criterion=criterion)
    np.testing.assert_allclose(res.F[:, 0], res.F[:, 1], atol=1e-5)
    np.testing.assert_allclose(res.F_D[:, 0], res.F_D[:, 1], atol=1e-5)
