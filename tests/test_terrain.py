"""quadsym.limit_slope (docs/model.md, "The limit slope"): checked on dense grids on
both sides of the answer, against the statics bound tan(slope) <= mu, and on the
paper's gait, which cannot stand on any slope."""

import dataclasses
import math
import warnings

import numpy as np
import pytest

import quadsym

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
