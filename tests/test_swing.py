"""Swing laws: the paper's eq 14 against its printed closed form (eqs 15, 16),
the quintic against the textbook minimum-jerk formula, the eq-13 conditions at
every phase for every law, the printed z-laws (eq 17.1 and the septic law), and
custom height laws with their checks."""

import dataclasses
import math
import re

import numpy as np
import pytest

import quadsym
from quadsym.dynamics.kinematics import slider_states_at
from quadsym.model.gait import SWING_LEG, schedule
from quadsym.model.swing import SWING_Z_LAWS, swing_x_coefficients

SEXTIC = (0.0, 0.0, 0.0, 64.0, -192.0, 192.0, -64.0)  # 64 u^3 (1 - u)^3
GAITS = {
    "constant": quadsym.Gait(v=0.12),
    "fast": quadsym.Gait(v=0.3, clearance=0.1),
    "start-up": quadsym.Gait(v=0.0, a=0.0075),
    "speeding-up": quadsym.Gait(v=0.1, a=0.01),
    "braking": quadsym.Gait(v=0.2, a=-0.004),
}
LAWS = [(x, z) for x in ("paper", "quintic") for z in ("quartic", "septic", SEXTIC)]


def printed_closed_form(rho1, rho2, rho3, rho4, rho5):
    """A1..A6 as eq 15 prints them."""
    A5 = (9 * rho1 - 7 * rho2 + 6 * rho3 + 6 * rho4 + 2 * rho5) / 16
    A6 = A5 - (rho1 + rho2 + 2 * rho5) / 8
    A1 = (4 * rho2 + rho5 - 5 * A5) / 3
    A2 = (4 * rho1 + rho5 + 5 * A6) / 3
    A3 = (rho3 - A1 - 3 * A5) / 2
    A4 = rho1 - A2 - A6
    return np.array([A1, A2, A3, A4, A5, A6])


@pytest.mark.parametrize("name", ["constant", "speeding-up", "braking", "start-up"])
def test_paper_series_equals_the_printed_closed_form(robot, name):
    """Eq 16 with t0 the swing's start: rho1, rho2 the stroke ends, rho4 with pi (not pi^2)."""
    gait = GAITS[name]
    plan = schedule(robot, gait)
    ratio = robot.L1 / (robot.L1 + robot.L2)
    for k in range(4):  # rear legs (B4, B3) and front legs (B2, B1)
        leg = SWING_LEG[k]
        T = plan.phase_T[k]
        v0, v1 = plan.phase_speed[k], plan.phase_speed[k] + gait.a * T  # a_c t + v_c0 at t0 and t1
        rho1 = plan.rear_end[leg]  # -(b + l) for a rear leg, b for a front one
        rho2 = rho1 + robot.l
        rho3 = -2 * ratio * T * v0 / math.pi
        rho4 = -2 * ratio * T * v1 / math.pi
        rho5 = -4 * ratio * T**2 * gait.a / math.pi**2
        expected = printed_closed_form(rho1, rho2, rho3, rho4, rho5)
        np.testing.assert_allclose(plan.swing_coefficients[k], expected, rtol=0, atol=1e-15)


def test_paper_series_has_no_constant_term(robot):
    """x_D itself is the series: at s = 0 it is A2 + A4 + A6, not a stroke end plus a distance."""
    plan = schedule(robot, quadsym.Gait())
    A = plan.swing_coefficients[0]  # B4, from -(b + l)
    assert A[1] + A[3] + A[5] == pytest.approx(-(robot.b + robot.l), abs=1e-15)


def test_quintic_equals_the_minimum_jerk_formula():
    """c0..c5 in u = s/T for general end conditions (the standard closed form)."""
    T, (x0, v0, a0), (x1, v1, a1) = 1.7, (0.12, -0.03, 0.002), (0.3, -0.04, 0.002)
    d = x1 - x0
    expected = [
        x0,
        v0 * T,
        a0 * T**2 / 2,
        10 * d - (6 * v0 + 4 * v1) * T - (3 * a0 - a1) * T**2 / 2,
        -15 * d + (8 * v0 + 7 * v1) * T + (3 * a0 - 2 * a1) * T**2 / 2,
        6 * d - 3 * (v0 + v1) * T - (a0 - a1) * T**2 / 2,
    ]
    np.testing.assert_allclose(swing_x_coefficients("quintic", T, (x0, v0, a0), (x1, v1, a1)), expected, atol=1e-14)


def test_quintic_is_a_polynomial_of_degree_five(robot):
    """Its sixth finite difference vanishes along the swing (the paper's series does not)."""
    for law, vanishes in (("quintic", True), ("paper", False)):
        plan = schedule(robot, quadsym.Gait(swing_x=law))
        since = np.linspace(0.1, 0.1 + 6 * 0.05, 7)
        states, _ = slider_states_at(plan, np.zeros(7, dtype=int), since)
        sixth = np.diff(states[:, 3, 0], n=6)[0]
        assert (abs(sixth) < 1e-14) == vanishes, law


@pytest.mark.parametrize("name", list(GAITS))
@pytest.mark.parametrize("swing_x, swing_z", LAWS, ids=str)
def test_eq_13_conditions_hold_for_every_law_at_every_phase(robot, name, swing_x, swing_z):
    """At both ends of every phase the swing leg sits at its stroke ends and moves with the support legs."""
    gait = dataclasses.replace(GAITS[name], swing_x=swing_x, swing_z=swing_z)
    plan = schedule(robot, gait, horizon=30.0 if not gait.periodic else 0.0)
    phases = range(min(plan.phase_T.size, 12))
    for k in phases:
        T = plan.phase_T[k]
        states, support = slider_states_at(plan, np.array([k, k]), np.array([0.0, T]))
        swing = SWING_LEG[k % 4]
        assert not support[:, swing].any() and support[:, [leg for leg in range(4) if leg != swing]].all()
        speed = plan.phase_speed[k] + gait.a * np.array([0.0, T])
        rear = plan.rear_end[swing]
        np.testing.assert_allclose(states[:, swing, 0], [rear, rear + robot.l], atol=1e-14)
        np.testing.assert_allclose(states[:, swing, 1], -speed / robot.k, atol=1e-14)
        np.testing.assert_allclose(states[:, swing, 2], -gait.a / robot.k, atol=1e-13)
        # the foot is on the ground and has no vertical speed at lift-off and touch-down
        np.testing.assert_allclose(states[:, swing, 3], robot.z0, atol=1e-14)
        np.testing.assert_allclose(states[:, swing, 4], 0.0, atol=1e-13)


def test_named_z_laws_are_the_printed_formulas(robot):
    """quartic: eq 17.1, z = z0 + lambda s^2 (s - T)^2, lambda = -16 H / ((k - 1) T^4);
    septic: z = z0 + lambda s^3 (s - T)^4, lambda = -H / ((k - 1) T^7 6912/823543)."""
    H, k, z0 = 0.07, robot.k, robot.z0
    for law in ("quartic", "septic"):
        plan = schedule(robot, quadsym.Gait(clearance=H, swing_z=law))
        T = plan.T
        s = np.linspace(0.0, T, 101)
        r = s - T
        states, _ = slider_states_at(plan, np.zeros(s.size, dtype=int), s)
        z, zd, zdd = states[:, 3, 3], states[:, 3, 4], states[:, 3, 5]
        if law == "quartic":
            lam = -16 * H / ((k - 1) * T**4)
            expected = (
                z0 + lam * s**2 * r**2,
                lam * (2 * s * r**2 + 2 * s**2 * r),
                lam * (2 * r**2 + 8 * s * r + 2 * s**2),
            )
        else:
            lam = -H / ((k - 1) * T**7 * (6912 / 823543))
            expected = (
                z0 + lam * s**3 * r**4,
                lam * (3 * s**2 * r**4 + 4 * s**3 * r**3),
                lam * (6 * s * r**4 + 24 * s**2 * r**3 + 12 * s**3 * r**2),
            )
        for value, reference in zip((z, zd, zdd), expected):
            np.testing.assert_allclose(value, reference, rtol=0, atol=1e-12 * max(1.0, np.max(np.abs(reference))))


@pytest.mark.parametrize("law, peak_fraction", [("quartic", 0.5), ("septic", 3 / 7), (SEXTIC, 0.5)], ids=str)
def test_clearance_is_the_peak_foot_height(robot, law, peak_fraction):
    plan = schedule(robot, quadsym.Gait(clearance=0.05, swing_z=law))
    s = np.linspace(0, plan.T, 70001)
    states, _ = slider_states_at(plan, np.zeros(s.size, dtype=int), s)
    foot_height = -(robot.k - 1) * (states[:, 3, 3] - robot.z0)
    assert foot_height.max() == pytest.approx(0.05, rel=1e-9)
    assert s[np.argmax(foot_height)] == pytest.approx(peak_fraction * plan.T, abs=2 * (s[1] - s[0]))
    assert foot_height.min() >= -1e-15


def test_only_the_quartic_law_lifts_off_with_a_vertical_acceleration(robot):
    for law, lifts_with_acceleration in (("quartic", True), ("septic", False), (SEXTIC, False)):
        plan = schedule(robot, quadsym.Gait(swing_z=law))
        states, _ = slider_states_at(plan, np.array([0, 0]), np.array([0.0, plan.T]))
        # quartic: d2z/ds2 = 2 lambda T^2 = -32 H / ((k - 1) T^2) at both ends
        expected = -32 * 0.05 / ((robot.k - 1) * plan.T**2) if lifts_with_acceleration else 0.0
        np.testing.assert_allclose(states[:, 3, 5], expected, atol=1e-14)


@pytest.mark.parametrize("name", ["quartic", "septic"])
def test_a_named_law_and_its_coefficients_give_the_same_forces(robot, name):
    t = np.linspace(0.0, 8.0, 2001)
    named = quadsym.solve(robot, quadsym.Gait(swing_z=name), t)
    written = quadsym.solve(robot, quadsym.Gait(swing_z=list(SWING_Z_LAWS[name])), t)
    for quantity in ("N", "F", "F_D", "F_A"):
        np.testing.assert_allclose(getattr(written, quantity), getattr(named, quantity), rtol=0, atol=1e-9)
    typed = (0, 0, 16, -32, 16)  # the quartic, as a user would type it
    np.testing.assert_allclose(
        quadsym.solve(robot, quadsym.Gait(swing_z=typed), t).N,
        quadsym.solve(robot, quadsym.Gait(swing_z="quartic"), t).N,
        atol=1e-9,
    )


def test_the_swing_laws_change_the_forces(robot):
    """x_D as the series (the paper) is not the quintic; they differ by newtons at 0.12 m/s."""
    t = np.linspace(0.0, 8.0, 801)
    paper = quadsym.solve(robot, quadsym.Gait(swing_z="septic"), t)
    quintic = quadsym.solve(robot, quadsym.Gait(swing_z="septic", swing_x="quintic"), t)
    assert np.max(np.abs(paper.F_A - quintic.F_A)) > 0.5


@pytest.mark.parametrize(
    "law, message",
    [
        ((0.1, 0.0, 16.0, -32.0, 16.0), "f(0) = 0"),
        ((0.0, 0.0, 16.0, -32.0, 16.1), "f(1) = 0"),
        ((0.0, 1.0, 3.0, -8.0, 4.0), "f'(0) = 0"),  # 1 + 3 - 8 + 4 = 0, f'(0) = 1
        ((0.0, 0.0, 1.0, -1.0), "f'(1) = 0"),  # u^2 (1 - u)
        ((0.0, 0.0, -16.0, 32.0, -16.0), "f(u) >= 0"),
        ((0.0, 0.0, 8.0, -16.0, 8.0), "max f = 1"),
        ((0.0, 0.0, 16.0, -32.0, 16.0 + 1e-8), "f(1) = 0"),  # beyond the 1e-9 tolerance
        ((0.0, 0.0, 16.0, float("nan")), "Gait.swing_z[3] must be finite"),
        ((0.0, 0.0, "16"), "Gait.swing_z[2] must be a real number"),
        ((0.0,), "2 to 32 coefficients"),
        (b"quartic", "a law name or a sequence"),
        ("quintic", "Gait.swing_z must be one of quartic, septic"),
    ],
    ids=str,
)
def test_bad_height_laws_name_the_broken_condition(law, message):
    with pytest.raises(ValueError, match=re.escape(message)):
        quadsym.Gait(swing_z=law)


def test_height_law_tolerance_is_1e_9():
    quadsym.Gait(swing_z=(0.0, 0.0, 16.0, -32.0, 16.0 + 2e-10))  # within the tolerance: accepted
    quadsym.Gait(swing_z=(4e-10, 0.0, 16.0, -32.0, 16.0))


def test_custom_law_is_stored_as_a_tuple_and_hashable():
    gait = quadsym.Gait(swing_z=[0, 0, 16, -32, 16])
    assert gait.swing_z == (0.0, 0.0, 16.0, -32.0, 16.0) and hash(gait) == hash(quadsym.Gait(swing_z=gait.swing_z))


def test_quarter_sin_cos_matches_libm_over_the_swing():
    """The swing's sine and cosine are polynomials (they vectorize); over the quarter
    period a swing spans they agree with libm to two units in the last place."""
    import math

    from quadsym.dynamics.kernels.sliders import quarter_sin_cos

    for theta in np.linspace(0.0, math.pi / 2.0, 20001):
        sine, cosine = quarter_sin_cos(theta)
        assert abs(sine - math.sin(theta)) <= 4.5e-16
        assert abs(cosine - math.cos(theta)) <= 4.5e-16


@pytest.mark.parametrize("law", ["paper", "quintic"])
def test_the_numpy_basis_is_the_kernels_swing_law(law):
    """model.swing.basis_values (numpy, from the basis that builds the conditions
    matrix) and the kernels' swing_x_state (numba, quarter-angle Taylor series for the
    paper's harmonics) give the same swing, to rounding."""
    from quadsym.dynamics.kernels.sliders import swing_x_state
    from quadsym.model.swing import SWING_X_LAWS, basis_values, swing_x_coefficients

    code = SWING_X_LAWS[law]
    coefficients = swing_x_coefficients(law, 1.7, (0.12, -0.03, 0.01), (0.3, -0.02, -0.01))
    table = np.ascontiguousarray(coefficients[None, :])
    u = np.linspace(0.0, 1.0, 101)
    kernel = np.array([swing_x_state(code, table, 0, at * 1.7, 1.7)[0] for at in u])
    np.testing.assert_allclose(coefficients @ basis_values(code, u), kernel, rtol=0, atol=1e-15)
