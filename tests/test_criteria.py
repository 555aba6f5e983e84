"""Optimality criteria for the friction split, each against brute-force minimisation."""

import math

import numpy as np
import pytest

import quadsym
from quadsym.dynamics.criteria import (
    ALL_LEGS,
    CRITERIA,
    CRITERION_TABLE,
    FOOT_FORCES,
    LEAST_THRUSTS,
    PAIR,
    RATIO,
    THRUSTS,
    criterion_named,
)
from quadsym.dynamics.kinematics import slider_states
from quadsym.model.gait import schedule
from tests.cases import case_times
from tests.conftest import interior_times
from tests.reference import leg_jets, leg_points

ROBOTS = {
    "paper": quadsym.Robot.paper(),
    "lopsided": quadsym.Robot.paper().replace(y_D=(-0.3, 0.27, -0.29, 0.26), x_A=(0.07, 0.05, -0.05, -0.07)),
}
GAIT = quadsym.Gait(v=0.12, clearance=0.05, swing_z="septic")
SHIFTS = np.linspace(-2.0, 2.0, 40001)
QUADRATIC = [row.name for row in CRITERION_TABLE if row.quadratic]


def test_each_criterion_s_row_says_what_the_paper_and_the_spec_define():
    """The table is what the split code and the optimality tests below read: each row's
    properties are the criterion's definition (eq 24 for motor-power, SPEC section 8 for
    the tie-break of the power criteria with four feet down)."""
    rows = {row.name: row for row in CRITERION_TABLE}
    assert (rows["motor-power"].objective, rows["motor-power"].legs) == (THRUSTS, PAIR)
    assert not rows["motor-power"].counts_f_a and rows["motor-power"].rate_weighted
    assert (rows["all-motor-power"].legs, rows["all-motor-power"].counts_f_a) == (ALL_LEGS, True)
    assert rows["all-motor-power"].rate_weighted and not rows["actuator-force"].rate_weighted
    assert (rows["actuator-force"].legs, rows["actuator-force"].counts_f_a) == (ALL_LEGS, True)
    assert (rows["foot-force"].objective, rows["friction-ratio"].objective) == (FOOT_FORCES, RATIO)
    assert [row.name for row in CRITERION_TABLE if row.tie_break == LEAST_THRUSTS] == [
        "motor-power",
        "all-motor-power",
    ]
    assert [row.name for row in CRITERION_TABLE if not row.quadratic] == ["friction-ratio"]
    assert [row.name for row in CRITERION_TABLE if not row.four_feet_lateral] == ["friction-ratio"]


def objective(name, result, i, shifts, rates, free, stiffness=(1.0, 1.0)):
    """Criterion value when the friction moves by shifts * free from the solution.

    The foot moves k times as fast as its horizontal slider and not at all along x
    when the vertical slider moves (docs/model.md erratum, eq 29): dF_D/dF = -k, dF_A/dF = 0.
    """
    k = result.robot.k
    support = result.support[:, i]
    friction = result.F[:, i, None] + free[:, None] * shifts
    thrust_x = result.F_D[:, i, None] - k * free[:, None] * shifts
    thrust_z = np.broadcast_to(result.F_A[:, i, None], thrust_x.shape)
    xd, zd = rates[:, 0, None], rates[:, 1, None]
    pair = [0, 2] if result.phase[i] <= 1 else [1, 3]
    row = criterion_named(name)  # the criterion's meaning from its table row
    if row.objective == THRUSTS:
        legs = pair if row.legs == PAIR else [0, 1, 2, 3]
        w_d = xd**2 if row.rate_weighted else np.ones_like(xd)
        w_a = (zd**2 if row.rate_weighted else np.ones_like(zd)) if row.counts_f_a else np.zeros_like(zd)
        return np.sum((w_d * thrust_x**2 + w_a * thrust_z**2)[legs], axis=0)
    if row.objective == FOOT_FORCES:
        w_n, w_t = stiffness
        return np.sum(np.where(support[:, None], w_n * result.N[:, i, None] ** 2 + w_t * friction**2, 0.0), axis=0)
    loose = support & (np.abs(free) > 1e-9)
    return np.max(np.abs(friction[loose]) / result.N[loose, i, None], axis=0)


@pytest.mark.parametrize("robot_name", list(ROBOTS))
@pytest.mark.parametrize("criterion", list(CRITERIA))  # every row of the criterion table
def test_criterion_is_the_brute_force_minimum(robot_name, criterion):
    robot = ROBOTS[robot_name]
    plan = schedule(robot, GAIT)
    rng = np.random.default_rng(5)
    t = np.sort(rng.uniform(0.05, 0.95, 8) * plan.tau)
    stiffness = (1.0, 2.5)
    result = quadsym.solve(robot, GAIT, t, criterion=criterion, stiffness=stiffness)
    states, _, _ = slider_states(plan, t)
    for i in range(t.size):
        feet_y = np.array(
            [
                leg_points(robot, leg, states[i : i + 1, leg, 0], states[i : i + 1, leg, 3])["C5"][0, 1]
                for leg in range(4)
            ]
        )
        legs = np.flatnonzero(result.support[:, i])
        a, b, c = legs
        free = np.zeros(4)
        free[[a, b, c]] = feet_y[b] - feet_y[c], feet_y[c] - feet_y[a], feet_y[a] - feet_y[b]  # keeps sum F, sum y F
        free /= np.max(np.abs(free))
        if criterion == "friction-ratio" and np.any(result.N[legs, i] <= 0):
            continue
        values = objective(criterion, result, i, SHIFTS, states[i][:, [1, 4]], free, stiffness)
        best = SHIFTS[np.argmin(values)]
        assert abs(best) <= 2 * (SHIFTS[1] - SHIFTS[0]), (criterion, t[i], best)
        assert values[np.argmin(np.abs(SHIFTS))] <= values.min() * (1 + 1e-9) + 1e-12


def test_criteria_that_coincide_for_the_symmetric_robot(robot):
    """With equal slider rates and F_A independent of the friction, the three
    actuator criteria all give equal horizontal thrusts on the double-support side."""
    t = interior_times(2.0, 25)
    results = [quadsym.solve(robot, GAIT, t, criterion=c) for c in ("motor-power", "all-motor-power", "actuator-force")]
    for other in results[1:]:
        np.testing.assert_allclose(other.F, results[0].F, atol=1e-9)


def test_friction_ratio_needs_the_least_friction_coefficient(robot):
    t = np.linspace(0, 8, 4001)
    ratios = {c: quadsym.solve(robot, GAIT, t, criterion=c).mu_required for c in ("motor-power", "friction-ratio")}
    # the paper's split loads a just-landed, unloaded foot with friction: mu is unbounded there
    assert np.isinf(ratios["motor-power"]).any()
    least = ratios["friction-ratio"]
    assert np.all(np.isfinite(least[~np.isnan(least)])) and np.nanmax(least) < 0.02


def test_mu_required_is_nan_exactly_for_swing_legs(robot):
    res = quadsym.solve(robot, GAIT, np.linspace(0.1, 7.9, 79), criterion="friction-ratio")
    np.testing.assert_array_equal(np.isnan(res.mu_required), ~res.support)
    down = res.support & (res.N > 1.0)
    np.testing.assert_allclose(res.mu_required[down], np.abs(res.F[down]) / res.N[down])
    np.testing.assert_array_equal(res.min_normal, np.min(np.where(res.support, res.N, np.inf), axis=0))


def test_stability_margin_against_independent_geometry(robot):
    t = np.linspace(0.05, 7.95, 60)
    res = quadsym.solve(robot, GAIT, t)
    plan = schedule(robot, GAIT)
    states, support, _ = slider_states(plan, t)
    for i in range(t.size):
        centre = np.zeros(2)
        feet = []
        for leg in range(4):
            points = leg_points(robot, leg, states[i : i + 1, leg, 0], states[i : i + 1, leg, 3])
            for position, mass, _, _ in points["elements"]:
                centre += mass * position[0, :2]
            if support[i, leg]:
                feet.append(points["C5"][0, :2])
        centre /= robot.total_mass
        distances = []
        for p, q, r in ((0, 1, 2), (1, 2, 0), (2, 0, 1)):
            edge = feet[q] - feet[p]
            normal = np.array([-edge[1], edge[0]]) / np.linalg.norm(edge)
            if np.dot(feet[r] - feet[p], normal) < 0:
                normal = -normal
            distances.append(np.dot(centre - feet[p], normal))
        assert res.stability_margin[i] == pytest.approx(min(distances), abs=1e-12)
    # the centre of mass lies inside the triangle between transitions and on its edge at them
    assert np.all(res.stability_margin > 0)
    edge = quadsym.solve(robot, GAIT, [0.0, 4.0])
    np.testing.assert_allclose(edge.stability_margin, 0.0, atol=1e-12)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(criterion="least-effort"), "criterion must be one of motor-power"),
        (dict(criterion="foot-force", stiffness=(1.0, 0.0)), "stiffness tangential weight must be > 0"),
        (dict(criterion="foot-force", stiffness=(1.0,)), r"stiffness \(normal, tangential\) must hold 2 numbers"),
        (dict(criterion="foot-force", stiffness="12"), r"stiffness \(normal, tangential\) must be a sequence"),
        (dict(criterion="foot-force", stiffness=(1.0, math.inf)), "must be finite"),
        (dict(criterion=["motor-power"]), "criterion must be one of"),
        (dict(criterion={}), "criterion must be one of"),
        (dict(lateral="off"), "lateral must be True or False, got 'off'"),
        (dict(lateral=2), "lateral must be True or False, got 2"),
    ],
)
def test_bad_criteria(robot, kwargs, message):
    with pytest.raises(ValueError, match=message):
        quadsym.solve(robot, GAIT, [1.0], **kwargs)


def test_criteria_change_only_the_friction(robot):
    """The criterion changes only the friction: N is the same for every criterion."""
    t = np.linspace(0.1, 7.9, 50)
    reference = quadsym.solve(robot, GAIT, t).N
    for criterion in ("friction-ratio", "foot-force"):
        np.testing.assert_allclose(quadsym.solve(robot, GAIT, t, criterion=criterion).N, reference, atol=1e-9)


@pytest.mark.parametrize("robot_name", list(ROBOTS))
@pytest.mark.parametrize("criterion", QUADRATIC)
def test_quadratic_criteria_are_stationary_along_the_free_friction(robot_name, criterion):
    """The criterion's derivative along the one friction direction the five equations
    leave free vanishes at the solution, relative to the size of its terms: a sharper
    test than the scan above (a 1e-4 error in the step shows).  How the thrusts change
    with the friction comes from the independent geometry's own partials:
    dF_D/dF = -dx_foot/dx_D, dF_A/dF = -dx_foot/dz_A (Jourdain with the foot force)."""
    robot = ROBOTS[robot_name]
    t = case_times(robot, GAIT)  # phase starts, insides and ends
    w_n, w_t = 1.0, 2.5
    result = quadsym.solve(robot, GAIT, t, criterion=criterion, stiffness=(w_n, w_t))
    states, _, _ = slider_states(schedule(robot, GAIT, horizon=float(t.max())), t)
    jets = [leg_jets(robot, leg, states[:, leg]) for leg in range(4)]
    for i in range(t.size):
        legs = np.flatnonzero(result.support[:, i])
        y = {leg: jets[leg].value[i, 14, 1] for leg in legs}
        a, b, c = legs
        free = {a: y[b] - y[c], b: y[c] - y[a], c: y[a] - y[b]}  # keeps sum F and sum y F
        pair = [0, 2] if result.phase[i] <= 1 else [1, 3]
        terms, sizes = [], []  # sizes: the terms were every force as large as the weight
        weight = robot.total_mass * robot.g
        row = criterion_named(criterion)
        counted = pair if row.legs == PAIR else legs
        for leg in legs:
            foot_per_x, foot_per_z = jets[leg].per_x[i, 14, 0], jets[leg].per_z[i, 14, 0]
            # x_foot = k x_D - (k - 1) x_A: zero by construction, bar the differences' 1e-13
            foot_per_z = 0.0 if abs(foot_per_z) < 1e-10 * abs(foot_per_x) else foot_per_z
            d_thrust_x, d_thrust_z = -free[leg] * foot_per_x, -free[leg] * foot_per_z
            thrust_x, thrust_z = result.F_D[leg, i], result.F_A[leg, i]
            rate_x, rate_z = states[i, leg, 1], states[i, leg, 4]
            if row.objective == FOOT_FORCES:
                terms.append(w_t * result.F[leg, i] * free[leg])
                sizes.append(w_t * weight * abs(free[leg]))
            elif leg in counted:  # a thrust criterion: w_d F_D dF_D + w_a F_A dF_A
                w_d = rate_x**2 if row.rate_weighted else 1.0
                w_a = (rate_z**2 if row.rate_weighted else 1.0) if row.counts_f_a else 0.0
                terms += [w_d * thrust_x * d_thrust_x, w_a * thrust_z * d_thrust_z]
                sizes.append(weight * (w_d * abs(d_thrust_x) + w_a * abs(d_thrust_z)))
        # rounding: where the thrusts vanish (a symmetric robot at a transition) the
        # terms are zero but for it
        tolerance = 1e-9 * sum(abs(term) for term in terms) + 1e-15 * sum(sizes)
        assert abs(sum(terms)) <= tolerance, (criterion, t[i])
