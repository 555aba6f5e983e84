"""The duty factor, four feet down and the swing order (docs/model.md, "Duty factor",
"Four feet down", "Swing order"): the gait's timing, the split's optimality checked
from an independent geometry, statics on a slope, friction-ratio against a brute-force
linear programme, and the limit speed against the feasibility of the normal forces."""

import dataclasses

import numpy as np
import pytest
import scipy.integrate
import scipy.linalg
import scipy.optimize

import quadsym
from quadsym.dynamics.criteria import CRITERION_TABLE, LEAST_THRUSTS, criterion_named
from quadsym.model.gait import CYCLIC_ORDERS, PAPER_ORDER
from tests.cases import ASYMMETRIC, PAPER, case_times, gait_period, quiet_solve
from tests.reference import (
    finite_difference_motion,
    jet_motion,
    power_balance_residual,
    whole_robot_residuals,
)
from tests.split_geometry import (
    constraint_matrix,
    gradient_and_hessian,
    jacobians,
    objective_terms,
    thrust_gradients,
)

DUTIES = (0.8, 0.85, 0.9)
QUADRATIC = tuple(row.name for row in CRITERION_TABLE if row.quadratic)  # every quadratic row of the table


# --- timing ------------------------------------------------------------------------


@pytest.mark.parametrize("duty", (0.75, *DUTIES))
def test_each_foot_is_down_for_the_duty_factor_and_four_for_the_rest(duty):
    gait = quadsym.Gait(v=0.1, swing_z="septic", duty=duty)
    tau = gait_period(PAPER, gait)
    t = (np.arange(40_000) + 0.5) / 40_000 * tau
    result = quiet_solve(PAPER, gait, t)
    assert result.tau == pytest.approx(tau, rel=1e-12)
    np.testing.assert_allclose(result.support.mean(axis=1), duty, atol=1e-4)
    assert result.support.all(axis=0).mean() == pytest.approx(4.0 * (duty - 0.75), abs=1e-4)
    assert result.support.sum(axis=0).min() >= 3


@pytest.mark.parametrize("order", CYCLIC_ORDERS)
def test_the_legs_lift_off_in_the_order_a_quarter_period_apart(order):
    gait = quadsym.Gait(v=0.1, swing_z="septic", duty=0.85, order=order)
    tau = gait_period(PAPER, gait)
    step = tau * 1e-5
    for index, name in enumerate(order):
        leg = int(name[1]) - 1
        lift_off = index * tau / 4.0
        result = quiet_solve(PAPER, gait, [lift_off - step + (tau if index == 0 else 0.0), lift_off + step])
        assert result.support[leg].tolist() == [True, False], name
        # it touches down (1 - duty) tau later at the front end of its stroke
        touch_down = lift_off + 0.15 * tau
        result = quiet_solve(PAPER, gait, [touch_down - step, touch_down + step])
        assert result.support[leg].tolist() == [False, True], name


@pytest.mark.parametrize("duty", DUTIES)
def test_a_support_stroke_is_l_at_the_rate_minus_v_over_k(duty):
    gait = quadsym.Gait(v=0.13, swing_z="septic", swing_x="quintic", duty=duty)
    tau = gait_period(ASYMMETRIC, gait)
    t = np.linspace(0.0, tau, 20_001)
    result = quiet_solve(ASYMMETRIC, gait, t)
    x_D = result.sliders[:, 0]
    for leg in range(4):
        down = result.support[leg]
        np.testing.assert_allclose(result.xd[leg, down], -gait.v / ASYMMETRIC.k, rtol=1e-12)
        assert np.ptp(x_D[leg, down]) == pytest.approx(ASYMMETRIC.l * (1.0 - 1.0 / 20_000 / duty), rel=1e-3)


def test_a_rotated_order_is_the_same_gait_started_a_quarter_period_later():
    gait = quadsym.Gait(v=0.1, swing_z="septic", duty=0.85)
    rotated = quadsym.Gait(v=0.1, swing_z="septic", duty=0.85, order=(*PAPER_ORDER[1:], PAPER_ORDER[0]))
    tau = gait_period(ASYMMETRIC, gait)
    t = np.linspace(0.013, 0.987, 301) * tau
    first, second = quiet_solve(ASYMMETRIC, gait, t + tau / 4.0), quiet_solve(ASYMMETRIC, rotated, t)
    for name in ("N", "F", "F_D", "F_A"):
        np.testing.assert_allclose(getattr(second, name), getattr(first, name), atol=1e-8, err_msg=name)


# --- statics on a slope --------------------------------------------------------------


@pytest.mark.parametrize("duty", (0.75, 0.9))
@pytest.mark.parametrize("criterion", QUADRATIC)
def test_standing_still_on_a_banked_slope(duty, criterion):
    """At a crawl of 1e-6 m/s the inertia vanishes: sum N = M g cos(slope) cos(bank),
    sum F = M g sin(slope), sum F_y = M g cos(slope) sin(bank), with three feet down
    and with four."""
    slope, bank = 0.17, -0.09
    gait = quadsym.Gait(v=1e-6, swing_z="septic", duty=duty, slope=slope, bank=bank)
    t = np.linspace(0.0, 1.0, 997) * gait_period(ASYMMETRIC, gait)
    result = quiet_solve(ASYMMETRIC, gait, t, criterion=criterion, lateral=True)
    weight = ASYMMETRIC.total_mass * ASYMMETRIC.g
    tolerance = 1e-9 * weight
    np.testing.assert_allclose(result.N.sum(axis=0), weight * np.cos(slope) * np.cos(bank), atol=tolerance)
    np.testing.assert_allclose(result.F.sum(axis=0), weight * np.sin(slope), atol=tolerance)
    np.testing.assert_allclose(result.F_y.sum(axis=0), weight * np.cos(slope) * np.sin(bank), atol=tolerance)
    assert result.support.all(axis=0).any() == (duty > 0.75)


# --- the split's optimality, from an independent geometry ----------------------------


@pytest.mark.parametrize("lateral", (False, True))
@pytest.mark.parametrize("criterion", QUADRATIC)
def test_no_step_that_keeps_the_equations_lowers_the_criterion(criterion, lateral):
    """With four feet down: along every direction of the equations' null space the
    criterion's gradient vanishes (it is convex: no step lowers it), and for the power
    criteria, along the directions it does not see, so does the tie-break's,
    sum F_D^2 + F_A^2."""
    gait = quadsym.Gait(v=0.14, swing_z="septic", duty=0.88, slope=0.05, bank=0.03 if lateral else 0.0)
    t = np.linspace(0.0, 1.0, 61) * gait_period(ASYMMETRIC, gait)
    result = quiet_solve(ASYMMETRIC, gait, t, criterion=criterion, lateral=lateral)
    four = np.flatnonzero(result.support.all(axis=0))
    assert four.size > 10
    rng = np.random.default_rng(5)
    for i in four:
        gradients = thrust_gradients(jacobians(ASYMMETRIC, result, i), lateral)
        null = scipy.linalg.null_space(constraint_matrix(ASYMMETRIC, result, i, lateral))
        values, rows, weights = objective_terms(criterion, result, i, gradients)
        gradient, hessian = gradient_and_hessian(values, rows, weights)
        scale = np.abs(gradient).max() + np.abs(hessian).max() * 100.0
        assert np.abs(gradient @ null).max() < 1e-7 * scale, (criterion, result.t[i])
        for _ in range(5):  # a step of 1 N along a random feasible direction
            step = null @ rng.normal(size=null.shape[1])
            step /= np.linalg.norm(step)
            moved = values + rows @ step
            assert np.sum(weights * moved**2) >= np.sum(weights * values**2) - 1e-9 * scale
        if criterion_named(criterion).tie_break == LEAST_THRUSTS:
            reduced = null.T @ hessian @ null
            eigenvalues, vectors = np.linalg.eigh(reduced)
            unseen = null @ vectors[:, eigenvalues < 1e-9 * eigenvalues.max()]
            assert unseen.shape[1] >= 1  # the internal force mode the criterion does not see
            tie_values = np.r_[result.F_D[:, i], result.F_A[:, i]]
            tie_rows = np.concatenate([gradients[:, 0], gradients[:, 1]])
            tie_gradient = 2.0 * tie_values @ tie_rows
            assert np.abs(tie_gradient @ unseen).max() < 1e-7 * (np.abs(tie_gradient).max() + 1.0)


def _least_ratio_brute_force(normal, friction, null_n, null_f) -> float:
    """min over the split of max |F_i| / N_i, by linear programmes in (s, r) on a grid
    of the normal forces' free mode t, then a bounded search around the best."""

    def at(t):
        loads = normal + t * null_n
        if np.any(loads <= 0.0):
            return np.inf
        # variables (s1, s2, r): +-(f + S s) <= r N
        a = np.vstack([np.c_[null_f, -loads], np.c_[-null_f, -loads]])
        b = np.r_[-friction, friction]
        solution = scipy.optimize.linprog([0.0, 0.0, 1.0], A_ub=a, b_ub=b, bounds=[(None, None)] * 3)
        return solution.fun if solution.status == 0 else np.inf

    positive, negative = null_n > 0, null_n < 0
    low = np.max(-normal[positive] / null_n[positive])
    high = np.min(-normal[negative] / null_n[negative])
    grid = np.linspace(low, high, 202)[1:-1]
    values = [at(t) for t in grid]
    best = int(np.argmin(values))
    bracket = (grid[max(best - 1, 0)], grid[min(best + 1, grid.size - 1)])
    refined = scipy.optimize.minimize_scalar(at, bounds=bracket, method="bounded", options={"xatol": 1e-12})
    return min(values[best], refined.fun)


def test_friction_ratio_with_four_feet_is_the_least_ratio_of_any_split():
    gait = quadsym.Gait(v=0.12, swing_z="septic", duty=0.85, slope=0.2)
    t = np.linspace(0.0, 1.0, 41) * gait_period(ASYMMETRIC, gait)
    result = quiet_solve(ASYMMETRIC, gait, t, criterion="friction-ratio")
    four = np.flatnonzero(result.support.all(axis=0))[::3]
    assert four.size >= 4
    for i in four:
        matrix = constraint_matrix(ASYMMETRIC, result, i, False)
        null = scipy.linalg.null_space(matrix)
        # split the null space into its N part (one direction) and its F part (two)
        null_n = scipy.linalg.null_space(matrix[:3, :4])[:, 0]
        null_f = scipy.linalg.null_space(matrix[3:, 4:])
        assert null.shape[1] == 3
        ratio = np.max(np.abs(result.F[:, i]) / result.N[:, i])
        brute = _least_ratio_brute_force(result.N[:, i], result.F[:, i], null_n, null_f)
        assert ratio <= brute * (1.0 + 1e-9) + 1e-12
        assert brute <= ratio * (1.0 + 1e-6)


def test_friction_ratio_among_its_equal_minimisers_takes_the_least_thrusts():
    """The least ratio is often reached by a whole face of splits (here by vertices that
    unload different feet).  Among them the split takes the least sum (F_D^2 + F_A^2):
    no split of the same largest ratio found by SLSQP over the free directions (the
    thrusts affine in the forces, from the reference geometry) has smaller thrusts."""
    gait = quadsym.Gait(v=0.12, swing_z="septic", duty=0.9)
    t = np.linspace(0.0, 1.0, 41) * gait_period(PAPER, gait)
    result = quiet_solve(PAPER, gait, t, criterion="friction-ratio")
    four = np.flatnonzero(result.support.all(axis=0))[::2]
    assert four.size >= 5
    for i in four:
        u = np.r_[result.N[:, i], result.F[:, i]]
        loaded = u[:4] > 1e-9 * u[:4].sum()
        ratio = np.max(np.abs(u[4:][loaded]) / u[:4][loaded])
        null = scipy.linalg.null_space(constraint_matrix(PAPER, result, i, False))
        gradients = thrust_gradients(jacobians(PAPER, result, i), False)
        rows = np.concatenate([gradients[:, 0], gradients[:, 1]]) @ null
        thrusts = np.r_[result.F_D[:, i], result.F_A[:, i]]

        scale = float(np.sum(thrusts**2))

        def cost(z, rows=rows, thrusts=thrusts, scale=scale):
            # relative to the solver's own thrusts: SLSQP's line search fails on a cost of 1e6 N^2
            return float(np.sum((thrusts + rows @ z) ** 2)) / scale

        def inside(z, u=u, null=null, ratio=ratio):
            moved = u + null @ z
            return np.r_[ratio * moved[:4] - moved[4:], ratio * moved[:4] + moved[4:]]

        best = scipy.optimize.minimize(
            cost, np.zeros(3), constraints=[{"type": "ineq", "fun": inside}], method="SLSQP", options={"ftol": 1e-14}
        )
        assert best.success and np.all(inside(best.x) >= -1e-7), best.message
        assert cost(np.zeros(3)) <= best.fun * (1.0 + 1e-7) + 1e-9 / scale, (result.t[i], cost(np.zeros(3)), best.fun)


# --- the limit speed -----------------------------------------------------------------


def _feasibility_margin(robot, result) -> float:
    """The smallest normal force any split could give: with three feet down the solved
    N; with four, max over t of min_i (N_i + t nu_i), nu the normal forces' free mode
    from the reference's feet (the lines' crossings hold the maximum)."""
    worst = np.inf
    for i in range(result.t.size):
        down = result.support[:, i]
        normal = result.N[down, i]
        if not down.all():
            worst = min(worst, normal.min())
            continue
        null_n = scipy.linalg.null_space(constraint_matrix(robot, result, i, False)[:3, :4])[:, 0]
        candidates = [
            (normal[b] - normal[a]) / (null_n[a] - null_n[b])
            for a in range(4)
            for b in range(a + 1, 4)
            if null_n[a] != null_n[b]
        ]
        worst = min(worst, max(np.min(normal + t * null_n) for t in candidates))
    return worst


@pytest.mark.parametrize(
    ("robot", "gait"),
    [
        (PAPER, quadsym.Gait(swing_z="septic", duty=0.85)),
        (PAPER, quadsym.Gait(swing_z="septic", swing_x="quintic", duty=0.8, slope=-0.02)),
        (PAPER, quadsym.Gait(swing_z="septic", clearance=0.02, duty=0.95)),
    ],
    ids=["paper-0.85", "paper-0.8-downhill", "paper-0.95"],
)
def test_the_limit_speed_is_where_no_split_keeps_every_foot_down(robot, gait):
    limit = quadsym.limit_speed(robot, gait)
    assert 0.0 < limit.v < np.inf
    weight = robot.total_mass * robot.g
    below = dataclasses.replace(gait, v=limit.v * (1.0 - 1e-6))
    tau = gait_period(robot, below)
    t = np.linspace(0.0, 1.0, 4001) * tau
    assert _feasibility_margin(robot, quiet_solve(robot, below, t)) >= -1e-9 * weight
    # just above it, a foot (or an edge's pair of feet) is pulled off near the limit's instant
    above = dataclasses.replace(gait, v=limit.v * (1.0 + 1e-4))
    tau = gait_period(robot, above)
    around = (limit.fraction + np.linspace(-2e-3, 2e-3, 801)) % 1.0 * tau
    assert _feasibility_margin(robot, quiet_solve(robot, above, around)) < 0.0


def test_only_the_papers_swing_order_walks_at_the_papers_duty_factor():
    speeds = {
        order: quadsym.limit_speed(PAPER, quadsym.Gait(swing_z="septic", order=order)).v for order in CYCLIC_ORDERS
    }
    assert speeds.pop(PAPER_ORDER) == pytest.approx(0.2463, abs=1e-4)
    assert all(speed == 0.0 for speed in speeds.values())


def test_the_papers_figures_are_unchanged_by_the_new_fields():
    limit = quadsym.limit_speed(PAPER, quadsym.Gait(swing_z="septic", duty=0.75, order=PAPER_ORDER))
    assert limit.v == pytest.approx(0.2463, abs=1e-4)


# --- bad input -----------------------------------------------------------------------


@pytest.mark.parametrize(
    ("fields", "words"),
    [
        ({"duty": 0.7}, "Gait.duty must lie within [0.75, 1)"),
        ({"duty": 1.0}, "Gait.duty must lie within [0.75, 1)"),
        ({"duty": float("nan")}, "Gait.duty"),
        ({"duty": 0.8, "a": 0.01}, "needs a constant speed"),
        ({"order": ("B1", "B1", "B2", "B3")}, "Gait.order must name each leg B1..B4 once"),
        ({"order": "B1,B2,B3"}, "Gait.order must name each leg B1..B4 once"),
        ({"order": 5}, "Gait.order must name each leg B1..B4 once"),
    ],
)
def test_bad_duty_and_order_name_the_field_and_the_limit(fields, words):
    with pytest.raises(ValueError, match=words.replace("(", r"\(").replace(")", r"\)").replace("[", r"\[")):
        quadsym.Gait(**fields)


def test_friction_ratio_with_lateral_friction_and_four_feet_is_refused_clearly():
    with pytest.raises(ValueError, match="friction-ratio with lateral friction is not available with four feet"):
        quadsym.solve(PAPER, quadsym.Gait(duty=0.8), [0.0], criterion="friction-ratio", lateral=True)
    # sweeps and optimize take the user's split to the batch kernels: they refuse it too,
    # for a duty axis or bound as for the gait's own duty factor
    refused = "friction-ratio with lateral friction is not available with four feet"
    with pytest.raises(ValueError, match=refused):
        quadsym.sweep(PAPER, quadsym.Gait(), {"duty": [0.75, 0.8]}, criterion="friction-ratio", lateral=True)
    with pytest.raises(ValueError, match=refused):
        quadsym.sweep(PAPER, quadsym.Gait(duty=0.8), {"h": [0.15]}, criterion="friction-ratio", lateral=True)
    with pytest.raises(ValueError, match=refused):
        quadsym.optimize(
            PAPER, quadsym.Gait(), {"duty": (0.75, 0.9)}, maximize="v_max", criterion="friction-ratio", lateral=True
        )


def test_the_report_s_criteria_table_says_which_criterion_is_not_offered():
    """quadsym paper --duty 0.85 --lateral: the table runs every criterion the table
    offers with four feet down and lateral friction, and says which it does not."""
    from quadsym.present.report import criteria_markdown, criteria_table

    rows = criteria_table(PAPER, quadsym.Gait(duty=0.85, swing_z="septic"), points=401, lateral=True)
    offered = {row["criterion"]: row["offered"] for row in rows}
    assert offered == {row.name: row.four_feet_lateral for row in CRITERION_TABLE}
    assert all(row["peak_F_D"] > 0.0 for row in rows if row["offered"])
    text = "\n".join(criteria_markdown(rows))
    assert "| friction-ratio | not offered with four feet down and lateral friction |" in text


def test_an_order_given_as_text_is_the_same_gait():
    assert quadsym.Gait(order="B4,B2,B3,B1") == quadsym.Gait()
    assert quadsym.Gait(order=["B1", "B3", "B2", "B4"]).order == ("B1", "B3", "B2", "B4")


# --- energy and sweeps ---------------------------------------------------------------


def test_the_energy_with_four_feet_down_is_the_integral_of_the_motor_power():
    """The quadrature splits each phase at the touch-down, where the forces jump: the
    positive motor work agrees with a converged trapezoid rule to 5e-5 (the Gauss
    rule's own error at the kinks of max(P, 0); without the split it is 2.5e-4)."""
    gait = quadsym.Gait(v=0.12, swing_z="septic", duty=0.85)
    result = quadsym.energy(PAPER, gait)
    tau = gait_period(PAPER, gait)
    t = np.linspace(0.0, tau, 400_001)
    solved = quiet_solve(PAPER, gait, t)
    power = np.clip(solved.P_D, 0.0, None) + np.clip(solved.P_A, 0.0, None)
    work = scipy.integrate.trapezoid(power.sum(axis=0), t)
    distance = gait.v * tau
    assert result.cost_of_transport == pytest.approx(work / (PAPER.total_mass * PAPER.g * distance), rel=5e-5)


def test_a_sweep_over_the_duty_factor_gives_each_cases_own_figures():
    gait = quadsym.Gait(v=0.12, swing_z="septic")
    duties = [0.75, 0.8, 0.9]
    swept = quadsym.sweep(PAPER, gait, {"duty": duties})
    for index, duty in enumerate(duties):
        alone = dataclasses.replace(gait, duty=duty)
        assert swept.v_max[index] == quadsym.limit_speed(PAPER, alone).v
        # the sweep's swing nodes sit 2e-9 of a phase closer together (its one-sided end)
        energy = quadsym.energy(PAPER, alone).cost_of_transport
        assert swept.cost_of_transport[index] == pytest.approx(energy, rel=1e-8)


# --- balances over every swing order, and by finite differences -----------------------


@pytest.mark.parametrize("order", CYCLIC_ORDERS)
def test_every_swing_order_balances_the_whole_robot_and_each_leg(order):
    """Whole-robot balance with the gravity vector and the per-leg power balance, from
    the independent geometry's position jets, at every swing order with four feet
    down part of the time, on a banked slope."""
    gait = quadsym.Gait(v=0.11, swing_z="septic", duty=0.85, order=order, slope=0.06, bank=-0.04)
    t = case_times(ASYMMETRIC, gait)
    result = quiet_solve(ASYMMETRIC, gait, t, criterion="actuator-force", lateral=True)
    motion, _ = jet_motion(ASYMMETRIC, gait, t)
    force, moment = whole_robot_residuals(ASYMMETRIC, 0.0, result, motion)
    weight = ASYMMETRIC.total_mass * ASYMMETRIC.g
    assert np.max(np.abs(force)) < 1e-10 * weight
    assert np.max(np.abs(moment)) < 1e-10 * weight * (ASYMMETRIC.L1 + ASYMMETRIC.L2)
    for leg in range(4):
        assert np.max(np.abs(power_balance_residual(ASYMMETRIC, 0.0, result, motion, leg))) < 1e-8


@pytest.mark.parametrize("duty", DUTIES)
def test_the_balances_hold_with_finite_differenced_motion(duty):
    """The same balances with every velocity and acceleration taken by finite
    differences of positions, away from lift-offs and touch-downs (the stencil must
    not straddle a jump)."""
    gait = quadsym.Gait(v=0.12, swing_z="septic", duty=duty, slope=-0.05)
    tau = gait_period(PAPER, gait)
    quarter, swing = tau / 4.0, (1.0 - duty) * tau
    inside = []
    for phase in range(4):
        for start, stop in ((0.0, swing), (swing, quarter)):
            inside += list(phase * quarter + np.linspace(start, stop, 7)[1:-1])
    t = np.array(inside)
    result = quiet_solve(PAPER, gait, t)
    motion, support = finite_difference_motion(PAPER, gait, t)
    np.testing.assert_array_equal(result.support, support.T)
    force, moment = whole_robot_residuals(PAPER, 0.0, result, motion)
    weight = PAPER.total_mass * PAPER.g
    assert np.max(np.abs(force[:, [0, 2]])) < 1e-7 * weight
    assert np.max(np.abs(moment)) < 1e-7 * weight
    for leg in range(4):
        assert np.max(np.abs(power_balance_residual(PAPER, 0.0, result, motion, leg))) < 1e-7
