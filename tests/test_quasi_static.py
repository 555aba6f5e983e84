"""docs/model.md, "Checks": as v -> 0 the normal forces tend to the statics of the support triangle."""

import numpy as np
import pytest

import quadsym
from tests.reference import static_normal_forces


@pytest.mark.parametrize("law", ["quartic", "septic"])
def test_normal_forces_tend_to_support_triangle_statics(robot, weight, law):
    # Same slider positions at every speed: sample at the same fractions of the period.
    fractions = np.linspace(0.0, 1.0, 97, endpoint=False)
    slow = quadsym.Gait(v=1e-4, swing_z=law)
    T_slow = quadsym.solve(robot, slow, [0.0]).T
    t = fractions * 4 * T_slow
    statics = static_normal_forces(robot, slow, t)
    result = quadsym.solve(robot, slow, t)
    assert np.max(np.abs(result.N - statics)) < 1e-6 * weight
    # the net friction vanishes with the speed (the double-support pair may still
    # squeeze the ground: gravity loads their horizontal sliders differently)
    assert np.max(np.abs(result.F.sum(axis=0))) < 1e-6 * weight


def test_dynamic_part_grows_as_speed_squared(robot):
    """At a_C = 0 every inertia term scales as v^2 at a fixed gait fraction."""
    fractions = np.linspace(0.0, 1.0, 41, endpoint=False) + 0.003
    deviations = []
    for v in (0.05, 0.10):
        gait = quadsym.Gait(v=v)
        T = quadsym.solve(robot, gait, [0.0]).T
        t = fractions * 4 * T
        deviations.append(quadsym.solve(robot, gait, t).N - static_normal_forces(robot, gait, t))
    ratio = np.linalg.norm(deviations[1]) / np.linalg.norm(deviations[0])
    assert ratio == pytest.approx(4.0, rel=1e-6)
