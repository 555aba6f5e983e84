"""The motor forces F_D and F_A of every leg, one generalized coordinate at a time.

Jourdain's principle with the body frozen, for x_D alone and then for z_A alone:
the motor force along a slider coordinate is minus the virtual power of all
other forces on the leg per unit virtual rate of that coordinate.  The partial
velocities of the ten mass elements, the rod axes and the foot, and the
accelerations, all come from finite differences of the independent closed-form
positions (``tests/reference.py``, ``virtual_power_terms``), never from derive/.

This sees what the power balance along the actual motion cannot: a support leg
has z' = 0, so its F_A does no power there, and the whole-robot equations do not
involve the thrusts at all.  The comparison holds at every time point, phase
boundaries included (no time differences are taken), and to a tolerance that a
1e-4 error in any single term of the virtual power would break
(``test_the_tolerance_sees_every_term``).
"""

import numpy as np
import pytest

import quadsym
from quadsym.dynamics.kinematics import slider_states
from quadsym.model.gait import schedule
from tests.cases import CASES, PAPER, SEPTIC, case_times
from tests.reference import virtual_power_terms

# |runtime - reference| <= RTOL * (sum of the absolute terms), at every point.  The
# reference is good to about 1e-12 of that sum (1e-9 N on the 1.5 kN of a support
# leg's F_A), the kernels to rounding.
RTOL = 1e-9
# A term whose largest value stays below this fraction of the largest sum is zero
# by construction (for example gravity along a horizontal partial velocity).
STRUCTURAL_ZERO = 1e-10
SEEN = 1e-4  # the size of a single-term error the comparison must see


@pytest.fixture(scope="module", params=CASES, ids=[case[0] for case in CASES])
def case(request):
    _, robot, gait, options = request.param
    t = case_times(robot, gait)
    result = quadsym.solve(robot, gait, t, **options)
    states, _, _ = slider_states(schedule(robot, gait, horizon=float(t.max())), t)
    return robot, gait, result, states


OUTPUTS = {"x": "F_D", "z": "F_A"}


def _against_reference(case, leg: int, coordinate: str) -> tuple[dict, np.ndarray, np.ndarray]:
    """(the terms of the virtual power, the runtime's motor force minus the reference's,
    the sum of the terms' sizes) of one leg along one coordinate."""
    robot, gait, result, states = case
    terms = virtual_power_terms(robot, gait.a, result, states[:, leg], leg, coordinate)
    error = getattr(result, OUTPUTS[coordinate])[leg] + sum(terms.values())
    return terms, error, sum(np.abs(term) for term in terms.values())


@pytest.mark.parametrize("coordinate", list(OUTPUTS))
def test_each_slider_force_is_the_virtual_power_of_the_rest(case, coordinate):
    result = case[2]
    for leg in range(4):
        _, error, scale = _against_reference(case, leg, coordinate)
        worst = int(np.argmax(np.abs(error) / scale))
        assert np.all(np.abs(error) <= RTOL * scale), (
            f"{OUTPUTS[coordinate]} of B{leg + 1} at t = {result.t[worst]:.6g} s: off by {error[worst]:.3g} N "
            f"(terms sum to {scale[worst]:.4g} N in size)"
        )


@pytest.mark.parametrize("coordinate", list(OUTPUTS))
def test_the_tolerance_sees_every_term(case, coordinate):
    """Scaling any one term that is not zero by construction by 1 + 1e-4 moves the
    reference outside the tolerance at some point of every case: no term, however
    small, hides under it."""
    for leg in range(4):
        terms, error, scale = _against_reference(case, leg, coordinate)
        for name, term in terms.items():
            if np.max(np.abs(term)) < STRUCTURAL_ZERO * np.max(scale):
                continue
            seeded = error + SEEN * term  # the reference with this term scaled by 1 + 1e-4
            assert np.any(np.abs(seeded) > RTOL * scale), f"B{leg + 1} {coordinate}: {name}"


def test_support_legs_have_z_thrusts_the_power_balance_cannot_see(case):
    """Why the per-coordinate test is needed: on the ground z' = 0, so a support
    leg's F_A does no power, while it is the largest motor force of all."""
    robot, _, result, states = case
    down = result.support
    assert np.all(states[:, :, 4].T[down] == 0.0)
    assert np.max(np.abs(result.F_A[down])) > 0.3 * robot.total_mass * robot.g


def test_structural_zeros_are_the_expected_ones():
    """The terms skipped as zero by construction are exactly those the mechanism makes
    zero: gravity along x_D (horizontal), and the elements a coordinate does not move
    (the S_ix slider along z_A, the S_iz slider along x_D)."""
    t = case_times(PAPER, SEPTIC)
    result = quadsym.solve(PAPER, SEPTIC, t)
    states, _, _ = slider_states(schedule(PAPER, SEPTIC, horizon=float(t.max())), t)
    expected = {
        "x": {f"gravity {j}" for j in (5, 9, 10)} | {"inertia 10"},
        "z": {"inertia 9", "gravity 9"},
    }
    for coordinate in OUTPUTS:
        for leg in range(4):
            terms = virtual_power_terms(PAPER, 0.0, result, states[:, leg], leg, coordinate)
            scale = np.max(sum(np.abs(term) for term in terms.values()))
            zeros = {name for name, term in terms.items() if np.max(np.abs(term)) < STRUCTURAL_ZERO * scale}
            assert zeros == expected[coordinate], (coordinate, leg)
