"""The engine's check (quadsym.sim.check): MuJoCo's forward dynamics at quadsym's planned
states reproduce quadsym's body acceleration, normal forces, feet and mass, with three
feet down and with four, over the paper's robot, a changed robot, a slope, a bank and
duty 0.85; and where the engine disagrees (a pulled-off foot, stairs), it does so for
the reasons docs/model.md gives."""

from __future__ import annotations

import numpy as np
import pytest

import quadsym
from quadsym.model.gait import schedule
from quadsym.sim.check import engine_check
from quadsym.sim.mjcf import mjcf_text
from tests.conftest import interior_times

mujoco = pytest.importorskip("mujoco")

ROBOT = quadsym.Robot.paper()
CHANGED = ROBOT.replace(m=70.0, L2=0.5, h=0.16, m1=1.4)
CASES = {
    "paper": (ROBOT, quadsym.Gait(v=0.12)),  # the paper's own gait: quartic law at 5 cm
    "septic": (ROBOT, quadsym.Gait(v=0.12, swing_z="septic")),
    "changed robot": (CHANGED, quadsym.Gait(v=0.1, swing_z="septic")),
    "slope 10 deg": (ROBOT, quadsym.Gait(v=0.1, slope=np.radians(10), swing_z="septic")),
    "bank 5 deg": (ROBOT, quadsym.Gait(v=0.1, bank=np.radians(5), swing_z="septic")),
    "duty 0.85": (ROBOT, quadsym.Gait(v=0.12, duty=0.85, swing_z="septic")),
}
# The bounds.  Measured (16 constraint copies per loop joint, 1e-6 m feet): body
# acceleration at most 6.8e-4 g (slope), contact normal forces 2.2e-4 of the weight (duty 0.85).
ACCELERATION = 1e-3  # of g
NORMAL = 0.005  # of the weight
# MuJoCo's rigid equations at quadsym's plan: forces of up to 1.7 kN in the loops.
RIGID = 1e-5  # [N]


def loaded_times(robot, gait, per_phase: int = 4) -> np.ndarray:
    """Times inside the phases where every support foot carries at least 2 % of the
    weight: MuJoCo's contacts push and never pull (a foot quadsym loads lightly or pulls
    is the finding of test_a_pulled_off_foot_lifts_in_the_engine)."""
    T = schedule(robot, gait).T
    t = interior_times(T, per_phase, margin=0.05)
    result = quadsym.solve(robot, gait, t, lateral=True)
    least = np.min(np.where(result.support, result.N, np.inf), axis=0)
    return t[least > 0.02 * robot.total_mass * robot.g]


@pytest.mark.parametrize("name", list(CASES))
def test_mujoco_reproduces_quadsyms_dynamics_at_planned_states(name):
    robot, gait = CASES[name]
    times = loaded_times(robot, gait)
    assert times.size >= 8
    check = engine_check(robot, gait, times)
    assert check.total_mass == pytest.approx(robot.total_mass, rel=1e-14)
    assert np.array_equal(check.contacts, check.support)
    assert check.foot_error.max() < 1e-9
    assert check.acceleration_error.max() < ACCELERATION
    assert check.normal_error.max() < NORMAL
    assert check.equation_residual.max() < RIGID
    feet_down = check.support.sum(axis=0)
    if gait.duty > 0.75:
        assert {3, 4} <= set(feet_down)  # both kinds of instant were checked


def test_the_check_fails_on_wrong_thrusts():
    """A fault of 1 % in the vertical thrusts at the keyframes moves the body beyond the bound."""
    robot, gait = CASES["septic"]
    times = loaded_times(robot, gait, per_phase=2)
    model = mujoco.MjModel.from_xml_string(mjcf_text(robot, gait, times, friction=10.0))
    data = mujoco.MjData(model)
    planned = engine_check(robot, gait, times)
    for k in range(times.size):
        model.key_ctrl[k][1::2] *= 1.01  # F_A of every leg
        mujoco.mj_resetDataKeyframe(model, data, k)
        mujoco.mj_forward(model, data)
        error = np.linalg.norm(data.qacc[:3] - planned.planned_acceleration[:, k]) / robot.g
        assert error > 5 * ACCELERATION


def test_a_pulled_off_foot_lifts_in_the_engine():
    """Where quadsym's split pulls a support foot (N < 0: the gait cannot be walked
    there), the engine's foot carries nothing and the body accelerates."""
    robot, gait = CASES["slope 10 deg"]
    t = np.linspace(0.0, 4 * schedule(robot, gait).T, 4001)
    result = quadsym.solve(robot, gait, t, lateral=True)
    pulled = np.min(np.where(result.support, result.N, np.inf), axis=0)
    k = int(np.argmin(pulled))
    weight = robot.total_mass * robot.g
    assert pulled[k] < -0.01 * weight
    check = engine_check(robot, gait, t[k : k + 1])
    leg = int(np.argmin(np.where(result.support[:, k], result.N[:, k], np.inf)))
    assert check.normal[leg, 0] < 0.005 * weight < abs(result.N[leg, k])
    assert check.acceleration_error[0] > 2 * ACCELERATION
    assert check.equation_residual[0] < RIGID  # the plan itself satisfies MuJoCo's equations


def test_stairs_disagree_by_the_engines_contact_approximation():
    """Over stairs the engine's body accelerates sideways by up to 9e-3 g although
    quadsym's plan satisfies its rigid equations.  MuJoCo's contact rows take the contact
    point's acceleration as J qacc, without the term J' qvel of a moving leg: a small
    sideways squeeze between feet at different heights then rolls the body.  With the
    term put back (the same soft solve, in numpy, near-rigid), the plan is reproduced."""
    robot = ROBOT
    gait = quadsym.Gait(v=0.1, duty=0.85, swing_z="septic", ground=quadsym.Ground.stairs(0.02, 0.3, 3, 1.6))
    times = np.array([9.21, 22.57])  # feet on two treads
    check = engine_check(robot, gait, times)
    assert check.equation_residual.max() < RIGID
    assert check.normal_error.max() < NORMAL
    assert 2 * ACCELERATION < check.acceleration_error.max() < 15 * ACCELERATION
    model = mujoco.MjModel.from_xml_string(mjcf_text(robot, gait, times, friction=10.0))
    data = mujoco.MjData(model)
    for k in range(times.size):
        mujoco.mj_resetDataKeyframe(model, data, k)
        mujoco.mj_forward(model, data)
        jacobian = data.efc_J.reshape(data.nefc, model.nv).copy()
        velocity_product = (jacobian_at(model, k, 1e-6) - jacobian_at(model, k, -1e-6)) / 2e-6 @ data.qvel
        reference = data.efc_aref.copy()
        contacts = slice(data.ne, data.nefc)
        reference[contacts] = -velocity_product[contacts]  # at rest on the ground, with J' qvel
        mass = np.zeros((model.nv, model.nv))
        mujoco.mj_fullM(model, data, mass)
        rigid = data.efc_R * 0.01  # the same solve, a hundred times stiffer
        system = mass + jacobian.T @ (jacobian / rigid[:, None])
        acceleration = np.linalg.solve(system, mass @ data.qacc_smooth + jacobian.T @ (reference / rigid))
        plain = reference.copy()
        plain[contacts] = 0.0
        without = np.linalg.solve(system, mass @ data.qacc_smooth + jacobian.T @ (plain / rigid))
        assert np.linalg.norm(acceleration[:3]) / robot.g < 1e-3 < np.linalg.norm(without[:3]) / robot.g


def jacobian_at(model, k: int, dt: float) -> np.ndarray:
    """The constraint Jacobian after moving the keyframe's state along its velocity by dt."""
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, k)
    position = data.qpos.copy()
    mujoco.mj_integratePos(model, position, data.qvel, dt)
    data.qpos[:] = position
    mujoco.mj_forward(model, data)
    return data.efc_J.reshape(data.nefc, model.nv).copy()
