"""quadsym.limit_slope (docs/model.md, "The limit slope"): checked on dense grids on
both sides of the answer, against the statics bound tan(slope) <= mu, against linear
programmes over the forces at single instants, against a search that samples the
least friction a split needs, and on the paper's gait, which cannot stand on any slope."""

import dataclasses
import math
import warnings

import numpy as np
import pytest
import scipy.optimize

import quadsym
from tests.friction_need import searched_limit_slope
from tests.split_geometry import constraint_matrix

PAPER = quadsym.Robot.paper()
WEIGHT = PAPER.total_mass * PAPER.g


def _worst(gait, t):
    """(largest |F|/N any split needs, smallest N) over the support feet at times t."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", quadsym.GaitWarning)
        result = quadsym.solve(PAPER, gait, t, criterion="friction-ratio")
    need = np.max(np.where(result.support, result.mu_required, 0.0))
    normal = np.min(np.where(result.support, result.N, np.inf))
    return need, normal


def _period(gait) -> float:
    return PAPER.k * PAPER.l / (gait.duty * gait.v)


@pytest.mark.parametrize(
    ("duty", "mu", "direction", "reason"),
    [(0.9, 0.1, "up", "friction"), (0.85, 0.08, "down", "friction"), (0.8, 0.5, "up", "tipping")],
)
def test_the_limit_slope_is_exact_on_both_sides(duty, mu, direction, reason):
    gait = quadsym.Gait(v=0.12, swing_z="septic", duty=duty)
    limit = quadsym.limit_slope(PAPER, gait, mu=mu, direction=direction)
    assert limit.reason == reason and limit.mu == mu and limit.direction == direction
    sign = 1.0 if direction == "up" else -1.0
    assert sign * limit.slope > 0.0
    assert abs(limit.slope) <= math.atan(mu) + 1e-12  # statics: sum F / sum N = tan(slope)
    # 1e-6 rad flatter, no instant of a dense grid needs more than mu or pulls a foot off
    below = dataclasses.replace(gait, slope=limit.slope - sign * 1e-6)
    need, normal = _worst(below, np.linspace(0.0, 1.0, 20_001) * _period(below))
    assert need <= mu * (1.0 + 1e-9) and normal >= -1e-9 * WEIGHT
    # 1e-6 rad steeper it fails, at the instant and foot it names
    above = dataclasses.replace(gait, slope=limit.slope + sign * 1e-6)
    around = limit.t + np.linspace(-1e-3, 1e-3, 2001) * _period(above)
    need, normal = _worst(above, around)
    assert (need > mu) if reason == "friction" else (normal < 0.0)


def test_the_papers_gait_stands_on_no_slope():
    """Duty 3/4: at the diagonal changes of support the centre of mass lies on the line
    between two feet, so any slope pulls one off."""
    for direction in ("up", "down"):
        limit = quadsym.limit_slope(PAPER, quadsym.Gait(swing_z="septic"), direction=direction)
        assert limit.slope == 0.0 and limit.reason == "tipping"
    tilted = quadsym.Gait(swing_z="septic", slope=1e-4)
    assert _worst(tilted, np.linspace(0.0, 1.0, 4001) * _period(tilted))[1] < 0.0


@pytest.mark.parametrize("gait", [quadsym.Gait(swing_z="septic", duty=0.95), quadsym.Gait()])
def test_a_gait_too_fast_for_flat_ground_stands_on_no_slope_for_its_speed(gait):
    """At duty 0.95 (septic) and with the paper's quartic law, 0.12 m/s is above the
    flat ground's limit speed: no slope is walked, and the reason is the speed (with
    the foot and instant where the flat limit binds), not a tipping at slope 0."""
    flat = quadsym.limit_speed(PAPER, gait)
    assert flat.v < gait.v
    limit = quadsym.limit_slope(PAPER, gait, mu=0.5)
    assert limit.slope == 0.0 and limit.reason == "speed" and limit.leg == flat.leg and limit.t == flat.t
    assert "speed" in repr(limit)


def test_a_longer_stance_stands_on_steeper_ground():
    slopes = [
        quadsym.limit_slope(PAPER, quadsym.Gait(swing_z="septic", duty=duty), tolerance=1e-5).slope
        for duty in (0.8, 0.9)
    ]
    assert 0.0 < slopes[0] < slopes[1]


@pytest.mark.parametrize(
    ("changes", "words"),
    [
        ({"mu": -0.1}, "mu must be >= 0"),
        ({"direction": "sideways"}, "direction must be one of"),
        ({"tolerance": 0.0}, "tolerance must lie within"),
    ],
)
def test_bad_input_names_the_parameter(changes, words):
    with pytest.raises(ValueError, match=words):
        quadsym.limit_slope(PAPER, quadsym.Gait(duty=0.8), **changes)


def test_a_bank_or_an_acceleration_is_refused():
    with pytest.raises(ValueError, match="bank must be 0"):
        quadsym.limit_slope(PAPER, quadsym.Gait(duty=0.8, bank=0.1))
    with pytest.raises(ValueError, match="constant speed"):
        quadsym.limit_slope(PAPER, quadsym.Gait(v=0.1, a=0.01))


def _some_split_fits(gait, slope: float, t: float, mu) -> bool:
    """Whether at instant t on that slope some split keeps every support foot at N >= 0
    (and |F| <= mu N unless mu is None): a linear programme over the forces that the
    whole-robot equations allow (the reference geometry's matrix, the right side from a
    solve's own split)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", quadsym.GaitWarning)
        result = quadsym.solve(PAPER, dataclasses.replace(gait, slope=slope), [t])
    matrix = constraint_matrix(PAPER, result, 0, lateral=False)
    down = result.support[:, 0]
    forces = np.r_[np.where(down, result.N[:, 0], 0.0), np.where(down, result.F[:, 0], 0.0)]
    bounds = [(0.0, None) if d else (0.0, 0.0) for d in down] + [(None, None) if d else (0.0, 0.0) for d in down]
    cones = None
    if mu is not None:  # +-F_i - mu N_i <= 0
        cones = np.vstack([np.c_[-mu * np.eye(4), np.eye(4)], np.c_[-mu * np.eye(4), -np.eye(4)]])
    solution = scipy.optimize.linprog(
        np.zeros(8),
        A_ub=cones,
        b_ub=None if cones is None else np.zeros(8),
        A_eq=matrix,
        b_eq=matrix @ forces,
        bounds=bounds,
        method="highs",
    )
    return solution.status == 0


def _exit_by_programmes(gait, t: float, mu, sign: float) -> float:
    """The first slope (sign * angle) at which no split fits at instant t, by bisection
    of the linear programme's answer between flat ground and 1.4 rad."""
    low, high = 0.0, 1.4
    for _ in range(32):
        middle = 0.5 * (low + high)
        low, high = (middle, high) if _some_split_fits(gait, sign * middle, t, mu) else (low, middle)
    return low


@pytest.mark.parametrize(
    ("duty", "mu", "direction"), [(0.85, 0.08, "down"), (0.9, 0.2, "down"), (0.8, None, "up"), (0.9, 0.1, "up")]
)
def test_at_single_instants_linear_programmes_agree(duty, mu, direction):
    """At the instant where the limit binds, a linear programme's first failing slope is
    the limit (the report is the bisection's last passing slope, at most 1e-7 flatter);
    at other instants it is no flatter."""
    gait = quadsym.Gait(v=0.12, swing_z="septic", duty=duty)
    sign = 1.0 if direction == "up" else -1.0
    limit = quadsym.limit_slope(PAPER, gait, mu=mu, direction=direction)
    at_limit = _exit_by_programmes(gait, limit.t, mu, sign)
    assert abs(limit.slope) - 2e-8 <= at_limit <= abs(limit.slope) + 1e-7 + 2e-8
    for fraction in (0.03, 0.31, 0.47, 0.77):
        assert _exit_by_programmes(gait, fraction * _period(gait), mu, sign) >= abs(limit.slope) - 2e-8


def test_an_independent_search_over_sampled_needs_finds_the_same_slope():
    """A scan and bisection over slopes, each judged by the friction-ratio split's need
    sampled and refined over the period (the way the limit was first found), reports
    the same slope to 1e-9 rad: four feet down, friction binding, downhill."""
    gait = quadsym.Gait(v=0.12, swing_z="septic", duty=0.9)
    limit = quadsym.limit_slope(PAPER, gait, mu=0.2, direction="down")
    assert limit.reason == "friction"
    assert limit.slope == pytest.approx(searched_limit_slope(PAPER, gait, 0.2, "down"), abs=1e-9)


def test_unbounded_friction_leaves_only_tipping():
    """mu=None: only a foot pulled off limits the slope.  Where tipping binds at mu = 0.5
    the unbounded limit is the same; where friction binds it is steeper."""
    gait = quadsym.Gait(v=0.12, swing_z="septic", duty=0.8)
    unbounded = quadsym.limit_slope(PAPER, gait, mu=None)
    assert unbounded.reason == "tipping" and math.isinf(unbounded.mu)
    assert unbounded.slope == quadsym.limit_slope(PAPER, gait, mu=0.5).slope
    steep = quadsym.Gait(v=0.12, swing_z="septic", duty=0.9)
    assert quadsym.limit_slope(PAPER, steep, mu=None).slope > quadsym.limit_slope(PAPER, steep, mu=0.1).slope


def test_the_closed_form_first_violation_matches_a_dense_grid():
    """k + p cos(a) + q sin(a) first exceeds the slack where the kernel says, against a
    grid of 200 001 angles, for random coefficients."""
    from quadsym.dynamics.kernels.slope_limit import first_violation

    rng = np.random.default_rng(7)
    angles = np.linspace(0.0, 2.0 * math.pi, 200_001)
    for _ in range(200):
        k, p, q = rng.normal(size=3)
        slack = 0.01
        values = k + p * np.cos(angles) + q * np.sin(angles)
        over = np.nonzero(values > slack)[0]
        expected = angles[over[0]] if over.size else math.inf
        found = first_violation(k, p, q, slack)
        if math.isinf(expected):
            assert math.isinf(found) or found > 2.0 * math.pi - 1e-4
        else:
            assert found == pytest.approx(expected, abs=4e-5)
