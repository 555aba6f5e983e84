"""docs/model.md, "Checks", kinematics: generated rates and accelerations against finite
differences of the generated positions, and generated positions against an
independent numpy geometry."""

import numpy as np
import pytest

import quadsym
from quadsym.dynamics.kinematics import leg_kinematics_grid, slider_states
from quadsym.model.gait import schedule
from tests.conftest import interior_times
from tests.reference import FIRST, SECOND, STENCIL, leg_points

ELEMENTS = [
    "bar1_C7_C5",
    "bar2_A_C7",
    "bar3_C8_D",
    "bar4_D_C6",
    "foot_C5",
    "joint_C6",
    "joint_C7",
    "joint_C8",
    "slider_xy_C9",
    "slider_z_C10",
]
BARS = ELEMENTS[:4]
STEP = 1e-4


@pytest.fixture(scope="module", params=[("paper", "quartic"), ("paper", "septic"), ("quintic", "septic")], ids=str)
def stencil_kinematics(request, robot):
    swing_x, swing_z = request.param
    plan = schedule(robot, quadsym.Gait(v=0.12, clearance=0.06, swing_z=swing_z, swing_x=swing_x))
    centres = interior_times(plan.T, 9)
    times = (centres[:, None] + STEP * STENCIL).ravel()
    states, _, _ = slider_states(plan, times)
    kinematics = leg_kinematics_grid(robot, states)
    shaped = {name: values.reshape(4, centres.size, 5) for name, values in kinematics.items()}
    return shaped, states.reshape(centres.size, 5, 4, 6)


def _fd(values, order):
    weights = FIRST if order == 1 else SECOND
    return np.einsum("s,lns->ln", weights, values) / STEP**order


def _scale(values):
    return max(1.0, float(np.max(np.abs(values))))


def test_element_velocities_and_accelerations(stencil_kinematics):
    kin, _ = stencil_kinematics
    for element in ELEMENTS:
        for axis in "xyz":
            position = kin[f"{element}_p{axis}"]
            velocity = kin[f"{element}_v{axis}"][:, :, 2]
            acceleration = kin[f"{element}_a{axis}"][:, :, 2]
            np.testing.assert_allclose(velocity, _fd(position, 1), atol=1e-9, err_msg=f"{element} v{axis}")
            np.testing.assert_allclose(
                acceleration, _fd(position, 2), atol=1e-5 * _scale(acceleration), err_msg=f"{element} a{axis}"
            )


def test_angle_rates(stencil_kinematics):
    kin, _ = stencil_kinematics
    for angle in ("phi", "alpha", "beta"):
        values = np.unwrap(kin[angle], axis=-1)
        np.testing.assert_allclose(kin[f"{angle}d"][:, :, 2], _fd(values, 1), atol=1e-9)
        np.testing.assert_allclose(kin[f"{angle}dd"][:, :, 2], _fd(values, 2), atol=1e-5)


def test_bar_angular_velocity_turns_the_bar_axis(stencil_kinematics):
    """omega x e = de/dt for each bar axis e, and eps = d omega / dt."""
    kin, _ = stencil_kinematics
    for angle in ("alpha", "beta"):  # bars 1 and 3 turn at alpha, bars 2 and 4 at beta
        bar = angle
        u = np.stack([np.cos(kin["phi"]), np.sin(kin["phi"]), np.zeros_like(kin["phi"])], axis=-1)
        e = np.sin(kin[angle])[..., None] * u
        e[..., 2] += np.cos(kin[angle])
        e_rate = np.einsum("s,lnsc->lnc", FIRST, e) / STEP
        omega = np.stack([kin[f"omega_{angle}_{a}"] for a in "xyz"], axis=-1)
        np.testing.assert_allclose(np.cross(omega[:, :, 2], e[:, :, 2]), e_rate, atol=1e-9, err_msg=bar)
        eps = np.stack([kin[f"eps_{angle}_{a}"][:, :, 2] for a in "xyz"], axis=-1)
        np.testing.assert_allclose(eps, np.einsum("s,lnsc->lnc", FIRST, omega) / STEP, atol=1e-7, err_msg=bar)


def test_generated_positions_equal_independent_geometry(stencil_kinematics, robot):
    kin, states = stencil_kinematics
    for leg in range(4):
        points = leg_points(robot, leg, states[:, 2, leg, 0], states[:, 2, leg, 3])
        for name, (position, *_rest) in zip(ELEMENTS, points["elements"]):
            generated = np.stack([kin[f"{name}_p{a}"][leg, :, 2] for a in "xyz"], axis=-1)
            np.testing.assert_allclose(generated, position, atol=1e-13, err_msg=f"B{leg + 1} {name}")
        # the pantograph closes: D = C8 - L1 e(alpha), foot = A + k (D - A)
        np.testing.assert_allclose(points["C8_from_alpha"], points["C8"], atol=1e-13)
        np.testing.assert_allclose(points["C5"], points["A"] + robot.k * (points["D"] - points["A"]), atol=1e-13)


def test_angle_rates_match_the_printed_equations(stencil_kinematics, robot):
    """Cross-check against the paper's eqs 1.2, 1.3, 3.2, 3.3, 3.5 and 3.6 (printed correctly)."""
    kin, states = stencil_kinematics
    L1 = robot.L1
    for leg in range(4):
        x, xd, xdd, z, zd, zdd = (states[:, 2, leg, k] for k in range(6))
        a, b, p = (kin[name][leg, :, 2] for name in ("alpha", "beta", "phi"))
        ad, bd, pd = (kin[name][leg, :, 2] for name in ("alphad", "betad", "phid"))
        dx, dy = x - robot.x_A[leg], robot.y_D[leg] - robot.y_A[leg]
        rho2 = dx**2 + dy**2
        np.testing.assert_allclose(pd, -xd * dy / rho2, atol=1e-14)
        np.testing.assert_allclose(
            kin["phidd"][leg, :, 2], -xdd * dy / rho2 + 2 * dx * dy * xd**2 / rho2**2, atol=1e-13
        )
        sine = L1 * np.sin(b - a)
        np.testing.assert_allclose(ad, -(xd * np.cos(p) * np.sin(b) - zd * np.cos(b)) / sine, atol=1e-13)
        np.testing.assert_allclose(bd, -(xd * np.cos(p) * np.sin(a) - zd * np.cos(a)) / sine, atol=1e-13)
        drive = xdd * np.cos(p) - xd * pd * np.sin(p)
        alpha_dd = -(L1 * (bd**2 - ad**2 * np.cos(b - a)) + drive * np.sin(b) - zdd * np.cos(b)) / sine
        beta_dd = -(L1 * (bd**2 * np.cos(b - a) - ad**2) + drive * np.sin(a) - zdd * np.cos(a)) / sine
        np.testing.assert_allclose(kin["alphadd"][leg, :, 2], alpha_dd, atol=1e-12)
        np.testing.assert_allclose(kin["betadd"][leg, :, 2], beta_dd, atol=1e-12)


def test_the_pose_kernel_is_the_kinematics_kernel_in_brief(robot):
    """Result.foot and the angles come from leg_pose, the positions of leg_kinematics
    alone: both generated from one derivation, they agree to rounding; the sliders are
    those the forces were solved with, and every motion field is read-only."""
    gait = quadsym.Gait(swing_z="septic", swing_x="quintic")
    t = np.linspace(0.0, 16.0, 3001)
    res = quadsym.solve(robot.replace(x_A=(0.07, 0.05, -0.04, -0.08)), gait, t)
    states, _, _ = slider_states(schedule(res.robot, gait, horizon=16.0), t)
    full = leg_kinematics_grid(res.robot, states)
    np.testing.assert_array_equal(res.sliders, states.transpose(1, 2, 0))
    for name in ("phi", "alpha", "beta"):
        np.testing.assert_allclose(getattr(res, name), full[name], rtol=0, atol=1e-15)
    for axis, component in zip("xyz", res.foot):
        np.testing.assert_allclose(component, full[f"foot_C5_p{axis}"], rtol=0, atol=1e-15)
    for field in ("sliders", "xd", "zd", "foot", "phi", "alpha", "beta"):
        with pytest.raises(ValueError, match="read-only"):
            getattr(res, field)[0, 0] = 1.0
