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
    return quadsym.sweep(robot, GAIT, {"L2": np.linspace(0.30, 0.60, 61), "h": np.linspace(0.10, 0.22, 49)})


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
        if quadsym.sweep(robot, GAIT, {"L2": [middle]}).peak_F_A[0] <= LIMIT["peak_F_A"]:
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
    ],
)
def test_bad_problems_are_refused_clearly(robot, kwargs, message):
    with pytest.raises(ValueError, match=message):
        optimize(robot, GAIT, **kwargs)
