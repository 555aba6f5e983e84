"""quadsym.optimize against brute force: a fine grid, limit_speed and energy."""

import numpy as np
import pytest

import quadsym
from quadsym.studies.optimize import optimize

GAIT = quadsym.Gait(swing_z="septic")
BOUNDS = {"L2": (0.30, 0.60), "h": (0.10, 0.22)}
LIMIT = {"peak_F_A": 1100.0}


@pytest.fixture(scope="module")
def fine_grid(robot):
    grid = {"L2": np.linspace(0.30, 0.60, 61), "h": np.linspace(0.10, 0.22, 49)}
    return quadsym.sweep(robot, GAIT, grid, at="v_max")


@pytest.fixture(scope="module")
def fastest(robot):
    return optimize(robot, GAIT, bounds=BOUNDS, maximize="v_max", subject_to=LIMIT)


def test_the_optimum_beats_every_feasible_point_of_a_fine_grid(fine_grid, fastest):
    feasible = fine_grid.valid & (fine_grid.peak_F_A <= LIMIT["peak_F_A"])
    assert 0 < feasible.sum() < feasible.size  # the limit binds somewhere in the box
    best_on_grid = np.max(fine_grid.v_max[feasible])
    assert fastest.value >= best_on_grid
    assert np.max(fine_grid.v_max) > fastest.value  # without the limit the grid goes faster
    assert fastest.scalars["peak_F_A"] <= LIMIT["peak_F_A"]
    for name, (low, high) in BOUNDS.items():
        assert low <= fastest.x[name] <= high


def test_the_optimum_is_what_the_single_case_functions_say(robot, fastest):
    assert fastest.robot == robot.replace(**fastest.x)
    assert fastest.value == quadsym.limit_speed(fastest.robot, fastest.gait).v
    single = quadsym.sweep(fastest.robot, fastest.gait, {"h": [fastest.robot.h]})
    assert fastest.scalars["peak_F_A"] == single.peak_F_A[0]
    assert fastest.scalars["cost_of_transport"] == pytest.approx(
        quadsym.energy(fastest.robot, fastest.gait).cost_of_transport, rel=1e-12
    )
    # the history is the best feasible value so far: it never gets worse
    assert np.all(np.diff(fastest.history[np.isfinite(fastest.history)]) >= 0.0)
    assert fastest.history[-1] == fastest.value
    assert fastest.evaluations > 100


def test_a_binding_limit_is_met_where_bisection_puts_it(robot):
    """v_max and peak_F_A both grow with L2: the fastest robot under the limit has
    peak_F_A exactly at it, at the L2 that bisection on the sweep finds."""
    best = optimize(robot, GAIT, bounds={"L2": (0.30, 0.60)}, maximize="v_max", subject_to=LIMIT)
    low, high = 0.30, 0.60
    for _ in range(40):
        middle = 0.5 * (low + high)
        if quadsym.sweep(robot, GAIT, {"L2": [middle]}, at="v_max").peak_F_A[0] <= LIMIT["peak_F_A"]:
            low = middle
        else:
            high = middle
    assert best.x["L2"] == pytest.approx(low, abs=1e-7)
    assert best.scalars["peak_F_A"] == pytest.approx(LIMIT["peak_F_A"], rel=1e-7)
    assert best.value == pytest.approx(quadsym.limit_speed(robot.replace(L2=low), GAIT).v, rel=1e-7)


def test_minimising_a_gait_field_matches_a_dense_scan(robot):
    """The speed of least cost of transport on [0.05, 0.2] m/s: the slowest, at the
    bound, which the search approaches to its tolerance."""
    best = optimize(robot, GAIT, bounds={"v": (0.05, 0.2)}, minimize="cost_of_transport")
    scan = quadsym.sweep(robot, GAIT, {"v": np.linspace(0.05, 0.2, 301)})
    assert best.value <= np.min(scan.cost_of_transport) * (1.0 + 1e-9)
    assert best.gait.v == best.x["v"] == pytest.approx(0.05, abs=1e-9) and best.robot == robot


def test_the_search_is_reproducible(robot, fastest):
    again = optimize(robot, GAIT, bounds=BOUNDS, maximize="v_max", subject_to=LIMIT)
    assert again.x == fastest.x and again.value == fastest.value and again.evaluations == fastest.evaluations


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"bounds": {"mass": (1, 2)}, "maximize": "v_max"}, "unknown field 'mass' in bounds"),
        ({"bounds": {"swing_z": (0, 1)}, "maximize": "v_max"}, "swing_z is a choice of law"),
        ({"bounds": {"h": (0.2, 0.1)}, "maximize": "v_max"}, r"needs low < high"),
        ({"bounds": {"h": (-0.1, 0.2)}, "maximize": "v_max"}, r"leaves the field's range: Robot.h must be > 0"),
        ({"bounds": {"h": 0.15}, "maximize": "v_max"}, r"must be a pair"),
        ({"bounds": {}, "maximize": "v_max"}, "bounds must be a non-empty mapping"),
        ({"bounds": BOUNDS}, "give exactly one of maximize= and minimize="),
        ({"bounds": BOUNDS, "maximize": "v_max", "minimize": "peak_F_A"}, "exactly one"),
        ({"bounds": BOUNDS, "maximize": "limit_leg"}, "cannot optimise 'limit_leg'"),
        ({"bounds": BOUNDS, "maximize": "v_max", "subject_to": {"mass": 1}}, "cannot limit 'mass'"),
        ({"bounds": BOUNDS, "maximize": "v_max", "seed": 1.5}, "seed must be a whole number"),
        ({"bounds": BOUNDS, "maximize": "v_max", "threads": 0}, "threads must be a whole number >= 1"),
        ({"bounds": BOUNDS, "maximize": "v_max", "subject_to": {"peak_F_A": 10.0}, "generations": 3}, "no design"),
        ({"bounds": BOUNDS, "maximize": "v_max", "at": "fast"}, "at must be 'gait', 'v_max' or a fraction"),
        ({"bounds": BOUNDS, "maximize": "v_max", "at": 1.5}, r"a fraction of v_max in \(0, 1\], got 1.5"),
        ({"bounds": {"v": (0.05, 0.2)}, "minimize": "peak_F_A", "at": "v_max"}, "a bound on v and a speed"),
    ],
)
def test_bad_problems_are_refused_clearly(robot, kwargs, message):
    with pytest.raises(ValueError, match=message):
        optimize(robot, GAIT, **kwargs)


def test_the_fastest_design_meets_its_limit_at_its_own_limit_speed(robot, fastest):
    """maximize v_max takes the limits at each design's v_max: solving the optimum at
    that speed on a dense grid gives a peak F_A within the scalar sampling (1e-5) of
    the limit, and the gait's speed (0.12 m/s) plays no part."""
    assert fastest.at.startswith("at v_max") and fastest.speed == fastest.value == fastest.gait.v
    period = 4.0 * quadsym.solve(fastest.robot, fastest.gait, [0.0]).T
    dense = quadsym.solve(fastest.robot, fastest.gait, np.linspace(0.0, period, 40001))
    assert dense.F_A.max() == pytest.approx(LIMIT["peak_F_A"], rel=1e-5)
    assert dense.N[dense.support].min() > -1e-9 * robot.total_mass * robot.g  # it can walk there
    at_gait = optimize(robot, GAIT, bounds=BOUNDS, maximize="v_max", subject_to=LIMIT, at="gait")
    assert at_gait.at == "at the gait's speed v = 0.12 m/s" and at_gait.speed == GAIT.v
    # at the gait's slower speed the thrust is smaller: that optimum walks faster and breaks the limit there
    assert at_gait.value > fastest.value
    faster = at_gait.gait.__class__(v=at_gait.value, swing_z="septic")
    assert quadsym.sweep(at_gait.robot, faster, {"h": [at_gait.robot.h]}).peak_F_A[0] > LIMIT["peak_F_A"]


def test_an_optimum_on_a_bound_says_so(robot, fastest):
    """The fastest design under the thrust limit wants a lower body than the box allows."""
    assert fastest.on_bound == {"h": "low"} and fastest.x["h"] == pytest.approx(0.10, abs=1e-9)
    assert "h on its low bound" in repr(fastest)
    free = optimize(robot, GAIT, bounds={"L2": (0.30, 0.60)}, maximize="v_max", subject_to=LIMIT)
    assert free.on_bound == {}


def test_an_infeasible_problem_says_by_how_much_in_newtons(robot):
    """The thrust limit below what any L2 in the box needs: the message gives the
    closest design's peak F_A and its excess in N, which a solve at that design confirms."""
    with pytest.raises(ValueError) as caught:
        optimize(
            robot, GAIT, bounds={"L2": (0.30, 0.60)}, maximize="v_max", subject_to={"peak_F_A": 500.0}, generations=3
        )
    message = str(caught.value)
    assert "under peak_F_A <= 500 at v_max" in message and " N over its limit" in message
    closest_L2 = float(message.split("L2 = ")[1].split(")")[0])
    closest = quadsym.sweep(robot.replace(L2=closest_L2), GAIT, {"h": [robot.h]}, at="v_max").peak_F_A[0]
    assert f"peak_F_A = {closest:.4g} N, {closest - 500.0:.4g} N over its limit" in message


def test_an_optimum_with_scaled_masses_carries_them(robot):
    best = optimize(robot, GAIT, bounds={"L2": (0.30, 0.60)}, maximize="v_max", subject_to=LIMIT, scale_masses=True)
    assert best.robot == robot.replace(L2=best.x["L2"], scale_masses=True)
    alone = quadsym.sweep(best.robot, GAIT, {"h": [robot.h]}, at="v_max")
    assert alone.peak_F_A[0] == best.scalars["peak_F_A"] and alone.v_max[0] == best.value
