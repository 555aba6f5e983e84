"""Friction the feet can supply (docs/model.md, "Friction the feet can supply"): the split
as one value, each criterion minimised inside the friction cones and checked by an
independent brute force and by its optimality conditions, the least-mu split where no
split fits, the honest default's line, and the limit speed that honours mu."""

import dataclasses
import math
import warnings

import numpy as np
import pytest
import scipy.linalg
import scipy.optimize

import quadsym
from quadsym.dynamics.criteria import CRITERION_TABLE
from tests.cases import ASYMMETRIC, PAPER, gait_period, quiet_solve
from tests.split_geometry import constraint_matrix, jacobians, objective_terms, thrust_gradients

QUADRATIC = tuple(row.name for row in CRITERION_TABLE if row.quadratic)
# The designer's ramp: the paper's robot with a 20 kg payload up 10 deg on rubber feet.
RAMP_ROBOT = dataclasses.replace(PAPER, m=PAPER.m + 20.0)
RAMP = quadsym.Gait(v=0.17, duty=0.848, swing_z="septic", slope=math.radians(10.0))
RUBBER = 0.6


def _weight(robot) -> float:
    return robot.total_mass * robot.g


# --- the split as one value ---------------------------------------------------------


def test_a_split_value_gives_the_bits_of_its_keywords():
    gait = quadsym.Gait(v=0.12, swing_z="septic", duty=0.85)
    t = np.linspace(0.0, gait_period(PAPER, gait), 301)
    by_keywords = quiet_solve(PAPER, gait, t, criterion="actuator-force", mu=0.5)
    by_value = quiet_solve(PAPER, gait, t, split=quadsym.Split("actuator-force", mu=0.5))
    for name in ("N", "F", "F_D", "F_A"):
        np.testing.assert_array_equal(getattr(by_keywords, name), getattr(by_value, name))
    assert by_value.split == quadsym.Split(criterion="actuator-force", mu=0.5) and by_value.mu == 0.5
    assert quiet_solve(PAPER, gait, t).split == quadsym.Split()


@pytest.mark.parametrize(
    "options, words",
    [
        ({"mu": 0.0}, "mu (the feet's friction coefficient) must be > 0"),
        ({"mu": -0.3}, "must be > 0 and finite"),
        ({"mu": math.inf}, "mu must be finite"),
        ({"mu": "0.6"}, "mu must be a real number"),
        ({"split": quadsym.Split(), "mu": 0.6}, "either as split=quadsym.Split(...) or as the keywords"),
        ({"split": quadsym.Split(), "criterion": "foot-force"}, "not both"),
        ({"split": {"mu": 0.6}}, "split must be a quadsym.Split"),
    ],
)
def test_a_bad_split_names_the_option_and_the_limit(options, words):
    with pytest.raises(ValueError, match="^" + r".*" + __import__("re").escape(words)):
        quadsym.solve(PAPER, quadsym.Gait(v=0.12), [0.5], **options)


def test_mu_and_split_reach_energy_limit_speed_sweep_and_optimize():
    split = quadsym.Split(mu=RUBBER)
    gait = dataclasses.replace(RAMP, v=0.12)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", quadsym.GaitWarning)
        by_value = quadsym.energy(RAMP_ROBOT, gait, split=split)
        by_keyword = quadsym.energy(RAMP_ROBOT, gait, mu=RUBBER)
        unbounded = quadsym.energy(RAMP_ROBOT, gait)
    np.testing.assert_array_equal(by_value.peak_force, by_keyword.peak_force)
    assert not np.array_equal(by_value.rms_force, unbounded.rms_force)  # the split changed
    assert quadsym.limit_speed(PAPER, quadsym.Gait(swing_z="septic"), split=quadsym.Split()).mu is None
    # a sweep's v_max and figures honour mu: each case as limit_speed and solve give it
    # (flat ground at duty 3/4, where mu = 0.01 binds below the normal forces' 0.246 m/s)
    flat = quadsym.Gait(v=0.05, swing_z="septic")
    masses = [41.0, 51.0, 61.0]
    swept = quadsym.sweep(PAPER, flat, {"m": masses}, mu=0.01, at=0.9)
    for m, v_max, peak in zip(masses, swept.v_max, swept.peak_friction_ratio):
        robot = PAPER.replace(m=m)
        limit = quadsym.limit_speed(robot, flat, mu=0.01)
        assert v_max == limit.v and "friction cone mu = 0.01" in limit.reason
        at = dataclasses.replace(flat, v=0.9 * v_max)
        assert 0.005 < peak <= 0.01 * (1 + 1e-9)
        dense = quiet_solve(robot, at, np.linspace(0, gait_period(robot, at), 2001), mu=0.01)
        assert np.nanmax(dense.mu_required) <= 0.0100001
    best = quadsym.optimize(PAPER, flat, {"h": (0.12, 0.18)}, maximize="v_max", mu=0.01, generations=3)
    assert best.value == quadsym.limit_speed(best.robot, best.gait, mu=0.01).v


# --- the newcomer's ramp ---------------------------------------------------------------


def test_on_the_ramp_every_foot_stays_inside_the_cone_and_the_motors_are_sized_for_it():
    """The case that found the gap: unbounded, the motor-power split needs |F|/N up to
    about 18; with mu = 0.6 every support foot stays inside its cone, the thrusts
    still balance the same robot, and energy sizes the motors for that split."""
    t = np.linspace(0.0, gait_period(RAMP_ROBOT, RAMP), 20001)
    free = quiet_solve(RAMP_ROBOT, RAMP, t)
    bounded = quiet_solve(RAMP_ROBOT, RAMP, t, mu=RUBBER)
    weight = _weight(RAMP_ROBOT)
    assert np.nanmax(free.mu_required) > 10.0
    inside = np.abs(bounded.F) <= RUBBER * bounded.N + 1e-9 * weight
    assert np.all(inside | ~bounded.support)
    assert not bounded.slipping.any() and not bounded.notes
    # the normal forces with three feet down are the support triangle's, whatever the split
    three = bounded.support.sum(axis=0) == 3
    np.testing.assert_allclose(bounded.N[:, three], free.N[:, three], atol=1e-9 * weight)
    # the friction still holds the robot on the ramp: sum F = the same resultant
    np.testing.assert_allclose(bounded.F.sum(axis=0), free.F.sum(axis=0), atol=1e-9 * weight)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", quadsym.GaitWarning)
        motors = quadsym.energy(RAMP_ROBOT, RAMP, mu=RUBBER)
    assert np.all(np.isfinite(motors.peak_force)) and motors.peak_force[:, 1].max() > 1000.0


def test_without_mu_the_default_says_once_where_it_needs_more_friction_than_a_foot_has():
    """SPEC section 7: at duty 3/4 and 0.12 m/s the motor-power split needs |F|/N > 1 for
    2.5 % of the support time (80 001 points of one period); at duty 0.85, at most 0.34."""
    paper = quadsym.Gait(v=0.12, swing_z="septic")
    t = np.linspace(0.0, gait_period(PAPER, paper), 80001)
    with pytest.warns(quadsym.GaitWarning) as caught:
        result = quadsym.solve(PAPER, paper, t)
    friction = [w.message for w in caught if w.message.kind == "friction"]
    assert len(friction) == 1
    text = str(friction[0])
    share = float(text.split(" for ")[1].split(" %")[0])
    over = (np.where(result.support, result.mu_required, 0.0) > 1.0).sum() / result.support.sum()
    assert share == pytest.approx(100.0 * over, abs=0.005) and 2.4 < share < 2.6
    assert "mu" in text and "--mu" in text and "B" in text and text in result.notes
    four = quadsym.Gait(v=0.12, swing_z="septic", duty=0.85)
    quiet = quiet_solve(PAPER, four, np.linspace(0.0, gait_period(PAPER, four), 20001))
    assert np.nanmax(quiet.mu_required) < 0.35
    assert not [note for note in quiet.notes if "friction" in note]


# --- optimality inside the cones, by brute force --------------------------------------


def _three_feet_family(robot, result, i):
    """(u0, direction, values, rows, weights) at a point with three feet down: the
    forces u = u0 + s direction (u = (N, F) of the four feet) that satisfy the reference
    geometry's whole-robot equations with the swing foot unloaded, and the criterion's
    affine values along s."""
    swing = int(np.flatnonzero(~result.support[:, i])[0])
    matrix = constraint_matrix(robot, result, i, False)
    unloaded = np.zeros((2, 8))
    unloaded[0, swing], unloaded[1, 4 + swing] = 1.0, 1.0
    null = scipy.linalg.null_space(np.vstack([matrix, unloaded]))
    assert null.shape[1] == 1
    return np.r_[result.N[:, i], result.F[:, i]], null[:, 0]


def _cone_interval(u0, direction, mu):
    """The s with |F_i| <= mu N_i at every loaded foot, from the linear inequalities."""
    low, high = -np.inf, np.inf
    for leg in range(4):
        for sign in (1.0, -1.0):  # sign F - mu N <= 0
            value = sign * u0[4 + leg] - mu * u0[leg]
            slope = sign * direction[4 + leg] - mu * direction[leg]
            if abs(slope) < 1e-15:
                assert value <= 1e-9
            elif slope > 0:
                high = min(high, -value / slope)
            else:
                low = max(low, -value / slope)
    return low, high


@pytest.mark.parametrize("criterion", QUADRATIC)
def test_with_three_feet_down_no_split_inside_the_cones_does_better(criterion):
    """The free direction is one number: along it, over the interval the cones leave, a
    dense grid and a bounded scalar search find no lower criterion than quadsym's split,
    which sits on a cone's edge wherever the unconstrained split leaves the cone."""
    gait = quadsym.Gait(v=0.16, swing_z="septic", slope=0.12)
    mu = 0.3
    t = np.linspace(0.01, 0.99, 41) * gait_period(ASYMMETRIC, gait)
    bounded = quiet_solve(ASYMMETRIC, gait, t, criterion=criterion, mu=mu)
    free = quiet_solve(ASYMMETRIC, gait, t, criterion=criterion)
    weight = _weight(ASYMMETRIC)
    checked = bound_points = 0
    for i in range(t.size):
        if bounded.support[:, i].sum() != 3 or np.any(bounded.N[bounded.support[:, i], i] < 0):
            continue
        u0, direction = _three_feet_family(ASYMMETRIC, bounded, i)
        low, high = _cone_interval(u0, direction, mu)
        if not low <= high + 1e-9:
            continue  # no split fits: the least-mu case, tested below
        gradients = thrust_gradients(jacobians(ASYMMETRIC, bounded, i), False)
        values, rows, weights = objective_terms(criterion, bounded, i, gradients)

        def cost(s, values=values, rows=rows, weights=weights, direction=direction):
            return float(np.sum(weights * (values + rows @ (s * direction)) ** 2))

        grid = np.linspace(low, high, 20001)
        best_grid = min(cost(s) for s in grid)
        found = scipy.optimize.minimize_scalar(cost, bounds=(low, high), method="bounded", options={"xatol": 1e-12})
        brute = min(best_grid, found.fun, cost(low), cost(high))
        scale = 1e-9 * (abs(brute) + 1e-6)
        assert cost(0.0) <= brute + scale + 1e-9 * weight, (criterion, t[i])
        free_ratio = np.max(np.abs(free.F[:, i]) / np.where(free.support[:, i], free.N[:, i], np.inf))
        if free_ratio > mu * (1 + 1e-6):
            bound_points += 1
            ratios = np.abs(bounded.F[:, i]) / np.where(bounded.support[:, i], bounded.N[:, i], np.inf)
            assert np.max(ratios) == pytest.approx(mu, rel=1e-7), (criterion, t[i])  # a cone is active
        checked += 1
    assert checked > 20 and bound_points > 3, (checked, bound_points)


def _four_feet_case():
    """Four feet down on a slope with feet whose cones bind: the asymmetric robot."""
    gait = quadsym.Gait(v=0.14, swing_z="septic", duty=0.9, slope=0.2)
    t = np.linspace(0.0, 1.0, 81) * gait_period(ASYMMETRIC, gait)
    return gait, t, 0.23  # the unconstrained splits need up to 0.29 with four feet down, friction-ratio 0.204


@pytest.mark.parametrize("criterion", QUADRATIC)
def test_with_four_feet_down_the_split_meets_the_optimality_conditions_inside_the_cones(criterion):
    """With four feet down the split inside the cones is a convex QP over three free
    directions.  Checked without the enumeration: the split satisfies every cone; its
    criterion's gradient along the free directions is a non-negative combination of
    the active cones' normals (KKT, which for a convex problem proves optimality); and
    SLSQP from the unconstrained split finds nothing lower."""
    gait, t, mu = _four_feet_case()
    bounded = quiet_solve(ASYMMETRIC, gait, t, criterion=criterion, mu=mu)
    free = quiet_solve(ASYMMETRIC, gait, t, criterion=criterion)
    weight = _weight(ASYMMETRIC)
    four = np.flatnonzero(bounded.support.all(axis=0))
    active_points = 0
    for i in four:
        u = np.r_[bounded.N[:, i], bounded.F[:, i]]
        cones = np.array([[sign if k == 4 + leg else (-mu if k == leg else 0.0) for k in range(8)]
                          for leg in range(4) for sign in (1.0, -1.0)])  # fmt: skip
        excess = cones @ u
        if np.any(bounded.slipping[:, i]):
            continue  # no split fits
        assert excess.max() <= 1e-9 * weight, (criterion, t[i])
        null = scipy.linalg.null_space(constraint_matrix(ASYMMETRIC, bounded, i, False))
        gradients = thrust_gradients(jacobians(ASYMMETRIC, bounded, i), False)
        values, rows, weights = objective_terms(criterion, bounded, i, gradients)
        gradient = 2.0 * (weights * values) @ rows @ null
        scale = np.abs(2.0 * (weights * np.abs(values)) @ np.abs(rows)).max() + 1e-12
        active = np.flatnonzero(excess > -1e-7 * weight)
        if active.size:
            active_points += 1
            normals = (cones[active] @ null).T  # gradient = -normals @ lambda, lambda >= 0
            multipliers, *_ = np.linalg.lstsq(-normals, gradient, rcond=None)
            residual = gradient + normals @ multipliers
            assert np.abs(residual).max() < 1e-6 * scale, (criterion, t[i])
            assert multipliers.min() > -1e-6 * scale, (criterion, t[i])
        else:
            assert np.abs(gradient).max() < 1e-6 * scale, (criterion, t[i])

        def cost(z, values=values, rows=rows, weights=weights, null=null):
            return float(np.sum(weights * (values + rows @ (null @ z)) ** 2))

        def inside(z, cones=cones, u=u, null=null):
            return -(cones @ (u + null @ z))

        start = np.linalg.lstsq(null, np.r_[free.N[:, i], free.F[:, i]] - u, rcond=None)[0]
        found = scipy.optimize.minimize(
            cost,
            start,
            method="SLSQP",
            constraints=[{"type": "ineq", "fun": inside}],
            options={"ftol": 1e-14, "maxiter": 500},
        )
        if found.success and np.max(cones @ (u + null @ found.x)) <= 1e-9 * weight:
            assert cost(np.zeros(3)) <= found.fun + 1e-7 * (abs(found.fun) + scale), (criterion, t[i])
    assert four.size > 20 and active_points > 5, (four.size, active_points)


@pytest.mark.parametrize("duty", (0.75, 0.9))
def test_where_no_split_fits_the_cones_the_split_is_the_one_needing_the_least_mu(duty):
    """On a 10 deg ramp no foot can hold with mu = 0.05 (tan 10 deg = 0.18): every
    support point slips, a GaitWarning names it, and the split is friction-ratio's."""
    gait = quadsym.Gait(v=0.1, swing_z="septic", duty=duty, slope=math.radians(10.0))
    t = np.linspace(0.0, gait_period(PAPER, gait), 401)
    with pytest.warns(quadsym.GaitWarning) as caught:
        bounded = quadsym.solve(PAPER, gait, t, mu=0.05)
    least = quiet_solve(PAPER, gait, t, criterion="friction-ratio")
    slipping = [str(w.message) for w in caught if w.message.kind == "slipping"]
    assert len(slipping) == 1 and "mu = 0.05" in slipping[0] and "least mu" in slipping[0]
    assert bounded.slipping.sum() > 0.9 * bounded.support.sum()
    weight = _weight(PAPER)
    # where a foot is pulled off (N < 0: at duty 3/4 the diagonal changes of support on
    # a slope) no friction helps, and the split there is the criterion's own
    loaded = np.all((bounded.N >= 0.0) | ~bounded.support, axis=0)
    assert loaded.sum() > 0.9 * t.size
    for name in ("N", "F", "F_D", "F_A"):
        np.testing.assert_allclose(
            getattr(bounded, name)[:, loaded], getattr(least, name)[:, loaded], atol=1e-9 * weight, err_msg=name
        )


def test_a_mu_no_split_needs_keeps_the_unbounded_forces():
    """A cone wider than the need changes nothing (to rounding: the point-by-point
    code): everywhere but at the instants of a diagonal touch-down, where the unbounded
    split gives a foot without load friction and any cone takes it away."""
    for duty in (0.75, 0.85):
        gait = quadsym.Gait(v=0.12, swing_z="septic", duty=duty)
        t = np.linspace(0.013, 0.987, 997) * gait_period(PAPER, gait)
        free = quiet_solve(PAPER, gait, t)
        wide = quiet_solve(PAPER, gait, t, mu=1e6)
        needed = np.nanmax(free.mu_required, axis=0) <= 1e6
        assert needed.sum() >= t.size - 2
        for name in ("N", "F", "F_D", "F_A"):
            np.testing.assert_allclose(
                getattr(wide, name)[:, needed], getattr(free, name)[:, needed], atol=1e-9, rtol=0, err_msg=name
            )


# --- the limit speed that honours mu ---------------------------------------------------


def _largest_need(robot, gait, points: int = 20001) -> tuple:
    """(the largest |F|/N of the least-mu split, the most pulled-off N) over a dense grid of a period."""
    t = np.linspace(0.0, gait_period(robot, gait), points)
    least = quiet_solve(robot, gait, t, criterion="friction-ratio")
    return np.nanmax(least.mu_required), np.min(np.where(least.support, least.N, np.inf))


def _bisected_limit(robot, gait, mu: float, top: float) -> float:
    """The limit speed by bisection on an independent check of each speed: the sampled
    and refined least-mu need over the whole period (FrictionNeed, the limit slope's)."""
    from tests.friction_need import FrictionNeed

    passed, failed = 1e-6 * top, top
    while failed - passed > 1e-8:
        middle = 0.5 * (passed + failed)
        if FrictionNeed(robot, dataclasses.replace(gait, v=middle)).violation(mu) is None:
            passed = middle
        else:
            failed = middle
    return passed


@pytest.mark.parametrize("duty, mu", [(0.848, 0.2), (0.75, 0.01), (0.9, 0.22)])
def test_the_limit_speed_with_mu_is_that_of_an_independent_bisection_and_holds_on_both_sides(duty, mu):
    """The exact limit (a linear programme in v^2 at each instant) against a bisection
    of a sampled check of the least-mu split over the whole period: to 1e-6 m/s; dense
    solves hold just below it and fail just above it, near the reported instant."""
    # the ramp with four feet down; the paper's gait on flat ground (on any slope its
    # diagonal changes of support pull a foot off)
    gait = dataclasses.replace(RAMP, v=0.05, duty=duty, slope=math.radians(10.0) if duty != 0.75 else 0.0)
    robot = RAMP_ROBOT if duty != 0.75 else PAPER
    limit = quadsym.limit_speed(robot, gait, mu=mu)
    free = quadsym.limit_speed(robot, gait)
    assert 0.0 < limit.v < free.v and limit.mu == mu, (limit, free)
    assert f"friction cone mu = {mu:g}" in limit.reason and limit.leg in quadsym.LEGS
    assert limit.v == pytest.approx(_bisected_limit(robot, gait, mu, free.v), abs=1e-6)
    below = _largest_need(robot, dataclasses.replace(gait, v=limit.v * (1 - 1e-4)))
    assert below[0] <= mu * (1 + 1e-9) and below[1] >= -1e-9 * _weight(robot)
    above_gait = dataclasses.replace(gait, v=limit.v * (1 + 1e-3))
    tau = gait_period(robot, above_gait)
    at = limit.fraction * tau
    t = np.clip(np.linspace(at - 0.01 * tau, at + 0.01 * tau, 4001), 0.0, None)
    assert np.nanmax(quiet_solve(robot, above_gait, t, criterion="friction-ratio").mu_required) > mu
    # a wide cone leaves the limit of the normal forces, and its reason
    wide = quadsym.limit_speed(robot, gait, mu=5.0)
    assert wide.v == pytest.approx(free.v, rel=1e-12) and wide.reason == free.reason


def test_a_gait_that_needs_more_than_mu_at_rest_has_no_speed():
    gait = dataclasses.replace(RAMP, v=0.05)
    limit = quadsym.limit_speed(RAMP_ROBOT, gait, mu=0.15)  # tan 10 deg = 0.176
    assert limit.v == 0.0 and "even at rest" in limit.reason and "mu = 0.15" in limit.reason
    assert _largest_need(RAMP_ROBOT, dataclasses.replace(gait, v=1e-3), 4001)[0] > 0.15


# --- the command line and robot files -------------------------------------------------


def _run(capsys, *argv):
    from quadsym import cli

    code = cli.main([str(a) for a in argv])
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def test_mu_on_the_command_line_and_in_a_robot_file(tmp_path, capsys):
    """--mu keeps the split inside the cones (solve's slipping columns, the metadata);
    a robot file's [split] table holds it, an option overrides it (--mu none: unbounded),
    and limit-speed honours it."""
    ramp = ["--set", f"m={RAMP_ROBOT.m}", "--slope", 10, "--duty", 0.848, "--swing-z", "septic", "--v", 0.12]
    code, _, stderr = _run(capsys, "solve", *ramp, "--mu", 0.6, "--n", 401, "--out", tmp_path / "mu")
    assert code == 0 and stderr == ""
    text = (tmp_path / "mu" / "solve.csv").read_text()
    assert "# mu: 0.6" in text and "slipping_B1" in text
    code, _, stderr = _run(capsys, "solve", *ramp, "--n", 401, "--out", tmp_path / "free")
    assert code == 0 and "needs |F|/N > 1" in stderr
    assert "# mu: unbounded" in (tmp_path / "free" / "solve.csv").read_text()
    robot_file = tmp_path / "rubber.toml"
    robot_file.write_text(f'm = {RAMP_ROBOT.m}\n\n[split]\ncriterion = "actuator-force"\nmu = 0.2\n')
    assert quadsym.load_split(robot_file) == quadsym.Split("actuator-force", mu=0.2)
    code, out, _ = _run(capsys, "limit-speed", "--robot", robot_file, "--slope", 10, "--duty", 0.848, "--swing-z",
                        "septic", "--out", tmp_path / "limit")  # fmt: skip
    gait = dataclasses.replace(RAMP, v=0.12)
    assert code == 0 and f"{quadsym.limit_speed(RAMP_ROBOT, gait, mu=0.2).v:.6g}" in out and "mu = 0.2" in out
    code, out, _ = _run(capsys, "limit-speed", "--robot", robot_file, "--slope", 10, "--duty", 0.848, "--swing-z",
                        "septic", "--mu", "none", "--out", tmp_path / "free-limit")  # fmt: skip
    assert code == 0 and f"{quadsym.limit_speed(RAMP_ROBOT, gait).v:.6g}" in out
    code, _, stderr = _run(capsys, "solve", "--mu", -1, "--out", tmp_path / "bad")
    assert code == 2 and len(stderr.splitlines()) == 1 and "mu" in stderr and "> 0" in stderr
    bad = tmp_path / "bad.toml"
    bad.write_text("[split]\nmuu = 0.5\n")
    code, _, stderr = _run(capsys, "solve", "--robot", bad, "--out", tmp_path / "bad")
    assert code == 2 and "unknown split field(s) muu in [split] (did you mean mu?)" in stderr


def test_a_saved_optimum_carries_its_split(tmp_path, capsys):
    code, _, _ = _run(capsys, "optimize", "--swing-z", "septic", "--bound", "h=0.12:0.18", "--maximize", "v_max",
                      "--criterion", "friction-ratio", "--mu", 0.02, "--generations", 2, "--out", tmp_path)  # fmt: skip
    assert code == 0
    saved = quadsym.load_split(tmp_path / "optimum.toml")
    assert saved == quadsym.Split("friction-ratio", mu=0.02)


# --- lateral friction: the inscribed pyramid ---------------------------------------------

BANK = 0.15  # rad, about 8.6 deg: the robot walks across a slope


def _pyramid_rows(mu: float) -> np.ndarray:
    """|F_i| + |F_y,i| <= mu N_i over u = (N, F, F_y), written independently of the kernels."""
    rows = []
    for leg in range(4):
        for sign_f in (1.0, -1.0):
            for sign_y in (1.0, -1.0):
                row = np.zeros(12)
                row[leg], row[4 + leg], row[8 + leg] = -mu, sign_f, sign_y
                rows.append(row)
    return np.array(rows)


def _lateral_family(robot, result, i):
    """(u, null): the split at point i and the free directions of every split of the
    same instant, from the reference geometry; a swinging foot carries nothing."""
    matrix = constraint_matrix(robot, result, i, True)
    for leg in np.flatnonzero(~result.support[:, i]):
        for k in (leg, 4 + leg, 8 + leg):
            row = np.zeros(12)
            row[k] = 1.0
            matrix = np.vstack([matrix, row])
    u = np.r_[result.N[:, i], result.F[:, i], result.F_y[:, i]]
    return u, scipy.linalg.null_space(matrix)


@pytest.mark.parametrize("duty", (0.75, 0.9))
@pytest.mark.parametrize("criterion", ("motor-power", "actuator-force", "foot-force"))
def test_with_lateral_friction_no_split_inside_the_pyramids_does_better(duty, criterion):
    """On a bank the lateral split needs up to several times mu; with mu it keeps every
    foot inside |F| + |F_y| <= mu N (so inside the real cone), keeps the unbounded bits
    where they fit, binds a face where they do not, and SLSQP over the free directions
    (three with three feet down, six with four, from the reference geometry) finds no
    lower criterion inside the pyramids."""
    mu = 0.3
    gait = quadsym.Gait(v=0.08, swing_z="septic", duty=duty, bank=BANK)
    t = np.linspace(0.0, gait_period(PAPER, gait), 61)
    bounded = quiet_solve(PAPER, gait, t, criterion=criterion, lateral=True, mu=mu)
    free = quiet_solve(PAPER, gait, t, criterion=criterion, lateral=True)
    weight = _weight(PAPER)
    rows = _pyramid_rows(mu)
    moved = 0
    for i in range(t.size):
        u, null = _lateral_family(PAPER, bounded, i)
        u_free = np.r_[free.N[:, i], free.F[:, i], free.F_y[:, i]]
        if (rows @ u_free).max() <= 1e-10 * weight:
            np.testing.assert_array_equal(u, u_free)
            continue
        if bounded.slipping[:, i].any():
            continue
        moved += 1
        assert (rows @ u).max() <= 1e-9 * weight, t[i]
        assert (rows @ u).max() >= -1e-7 * weight, t[i]  # a face binds
        gradients = thrust_gradients(jacobians(PAPER, bounded, i), True)
        values, grows, weights = objective_terms(criterion, bounded, i, gradients)

        def cost(z, values=values, grows=grows, weights=weights, null=null):
            return float(np.sum(weights * (values + grows @ (null @ z)) ** 2))

        def inside(z, u=u, null=null):
            return -(rows @ (u + null @ z))

        scale = float(np.sum(weights * values**2)) + 1e-12
        for start in (np.zeros(null.shape[1]), null.T @ (u_free - u)):
            found = scipy.optimize.minimize(
                cost, start, method="SLSQP", constraints=[{"type": "ineq", "fun": inside}],
                options={"ftol": 1e-15, "maxiter": 1000},
            )  # fmt: skip
            if np.max(rows @ (u + null @ found.x)) <= 1e-9 * weight:
                assert cost(np.zeros(null.shape[1])) <= found.fun + 1e-7 * scale, (criterion, duty, t[i])
    assert moved >= 5, moved


@pytest.mark.parametrize("duty", (0.75, 0.9))
def test_with_lateral_friction_where_no_split_fits_the_split_needs_the_least_mu(duty):
    """On the bank with mu = 0.05 (tan 8.6 deg = 0.15) every foot slips: the split is one
    of the least largest (|F| + |F_y|) / N, checked by a linear programme (HiGHS) over
    the free directions of the reference geometry."""
    gait = quadsym.Gait(v=0.08, swing_z="septic", duty=duty, bank=BANK)
    t = np.linspace(0.0, gait_period(PAPER, gait), 21)
    with pytest.warns(quadsym.GaitWarning, match="slip"):
        bounded = quadsym.solve(PAPER, gait, t, lateral=True, mu=0.05)
    assert bounded.slipping.any(axis=0).mean() > 0.9
    checked = 0
    for i in range(t.size):
        u, null = _lateral_family(PAPER, bounded, i)
        down = bounded.support[:, i]
        if bounded.N[down, i].min() < 0.0:
            continue  # a foot pulled off (the diagonal change at duty 3/4): no friction helps
        checked += 1
        need = np.max((np.abs(u[4:8]) + np.abs(u[8:]))[down] / u[:4][down])

        # some split fits the pyramids at r: a feasibility programme over the free directions
        def feasible(r, u=u, null=null):
            rows = _pyramid_rows(r)
            found = scipy.optimize.linprog(
                np.zeros(null.shape[1]), A_ub=rows @ null, b_ub=-(rows @ u), bounds=(None, None), method="highs"
            )
            return found.status == 0

        assert feasible(need * (1.0 + 1e-7) + 1e-12), (duty, t[i])
        assert not feasible(need * (1.0 - 1e-6)), (duty, t[i])
    assert checked >= 15, checked


def test_the_limit_speed_with_mu_and_lateral_friction_is_refused_in_one_line_and_the_explorer_says_so():
    gait = quadsym.Gait(v=0.08, swing_z="septic", bank=BANK)
    refused = "the limit speed with mu and lateral friction is not available"
    calls = (
        lambda: quadsym.limit_speed(PAPER, gait, lateral=True, mu=0.5),
        lambda: quadsym.sweep(PAPER, gait, {"h": [0.15, 0.16]}, lateral=True, mu=0.5),
        lambda: quadsym.optimize(PAPER, gait, {"h": (0.14, 0.16)}, maximize="v_max", lateral=True, mu=0.5),
    )
    for call in calls:
        with pytest.raises(ValueError, match=refused):
            call()
    from quadsym.explore.app import summary_html
    from quadsym.explore.views import design_views
    from quadsym.present.links import design_from_query

    design, errors = design_from_query("mu=0.5&lateral=true&bank=0.15&swing_z=septic&v=0.08")
    assert errors == {}
    views = design_views(design, points_per_phase=40, frames_per_period=8)
    assert views.limit is None and "not available" in views.unavailable and views.energy is not None
    page = summary_html(views)
    assert "not available" in page and "Cost of transport" in page
    ratio = views.friction.ratio
    held = np.isfinite(ratio) & ~views.friction.slipping
    assert held.sum() > 100 and ratio[held].max() <= 0.5 * (1.0 + 1e-6)  # (1e-9 of the weight on a light foot)
