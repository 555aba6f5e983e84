"""The paper's statements (docs/model.md, "Findings"; statements 1-4) for the paper's robot at 0.12 m/s."""

import numpy as np
import pytest

import quadsym

BOUNDARIES = {"0": 0.0, "tau/4": 2.0, "tau/2": 4.0, "3tau/4": 6.0}
BEFORE = 1e-6  # s; the phase that ends at t_k is sampled this far before it


def _jumps(robot, gait):
    """Largest jump over the legs, per quantity and boundary."""
    jumps = {}
    for label, tk in BOUNDARIES.items():
        left = quadsym.solve(robot, gait, [tk - BEFORE])
        right = quadsym.solve(robot, gait, [tk])
        for q in ("N", "F", "F_D", "F_A"):
            jumps[q, label] = float(np.max(np.abs(getattr(right, q) - getattr(left, q))))
    return jumps


def test_statement_1_phase_and_period(robot):
    result = quadsym.solve(robot, quadsym.Gait(v=0.12), [0.0])
    assert result.T == pytest.approx(2.0, rel=1e-12) and result.tau == pytest.approx(8.0, rel=1e-12)


def test_statement_2_jumps_exactly_where_the_paper_says_septic(robot, weight):
    """With the septic swing law (smooth lift-off) the jumps sit exactly where the paper says."""
    jumps = _jumps(robot, quadsym.Gait(v=0.12, swing_z="septic"))
    for q in ("N", "F_A"):
        assert jumps[q, "tau/4"] > 0.15 * weight and jumps[q, "3tau/4"] > 0.15 * weight
        assert jumps[q, "0"] < 1e-6 * weight and jumps[q, "tau/2"] < 1e-6 * weight
    for q in ("F", "F_D"):
        assert jumps[q, "0"] > 0.005 * weight and jumps[q, "tau/2"] > 0.005 * weight
        assert jumps[q, "tau/4"] < 1e-6 * weight and jumps[q, "3tau/4"] < 1e-6 * weight


def test_statement_2_quartic_adds_only_small_jumps(robot):
    """The printed quartic law lifts off with a nonzero acceleration: every boundary
    then jumps a little, but the paper's jumps stay the dominant ones."""
    jumps = _jumps(robot, quadsym.Gait(v=0.12, swing_z="quartic"))
    for q, main, minor in (("N", "tau/4", "0"), ("F_A", "tau/4", "0"), ("F", "0", "tau/4"), ("F_D", "0", "tau/4")):
        paper = min(jumps[q, main], jumps[q, "3tau/4" if main == "tau/4" else "tau/2"])
        other = max(jumps[q, minor], jumps[q, "tau/2" if minor == "0" else "3tau/4"])
        assert other < 0.2 * paper, q
        assert other > 0.0, q


@pytest.mark.parametrize("law", ["quartic", "septic"])
def test_statement_2_continuous_within_phases(robot, law):
    """Inside a phase the largest step between samples shrinks in proportion to the spacing."""
    gait = quadsym.Gait(v=0.12, swing_z=law)
    steps = []
    for n in (4000, 40000):
        t = np.concatenate([np.linspace(k * 2.0, (k + 1) * 2.0, n, endpoint=False) for k in range(4)])
        result = quadsym.solve(robot, gait, t)
        inside = np.diff(t) > 0
        inside[n - 1 :: n] = False  # drop the steps across a boundary
        steps.append({q: np.max(np.abs(np.diff(getattr(result, q), axis=1))[:, inside]) for q in "N F F_D F_A".split()})
    for q in steps[0]:
        assert steps[1][q] < 0.15 * steps[0][q], q


@pytest.mark.parametrize("law", ["quartic", "septic"])
def test_statement_3_friction_is_small(robot, weight, law):
    result = quadsym.solve(robot, quadsym.Gait(v=0.12, swing_z=law), np.linspace(0, 8, 8001))
    assert np.max(np.abs(result.F)) < 0.02 * weight  # about 0.9 % of the weight


@pytest.mark.parametrize("law", ["quartic", "septic"])
def test_statement_4_horizontal_thrusts_much_smaller(robot, law):
    result = quadsym.solve(robot, quadsym.Gait(v=0.12, swing_z=law), np.linspace(0, 8, 8001))
    assert np.max(np.abs(result.F_D)) < 0.1 * np.max(np.abs(result.F_A))


def test_minimum_motor_power_gives_equal_thrusts_on_double_support_side(robot):
    """At constant speed the criterion reduces to F_D,a = F_D,b (paper eq 25)."""
    t = np.linspace(0, 8, 801, endpoint=False)
    result = quadsym.solve(robot, quadsym.Gait(v=0.12), t)
    right = result.phase <= 1
    np.testing.assert_allclose(result.F_D[0, right], result.F_D[2, right], atol=1e-9)
    np.testing.assert_allclose(result.F_D[1, ~right], result.F_D[3, ~right], atol=1e-9)
