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
from quadsym.gait import schedule
from quadsym.kinematics import slider_states
from tests.reference import virtual_power_terms

# |runtime - reference| <= RTOL * (sum of the absolute terms), at every point.  The
# reference is good to about 1e-12 of that sum (1e-9 N on the 1.5 kN of a support
# leg's F_A), the kernels to rounding.
RTOL = 1e-9
# A term whose largest value stays below this fraction of the largest sum is zero
# by construction (for example gravity along a horizontal partial velocity).
STRUCTURAL_ZERO = 1e-10
SEEN = 1e-4  # the size of a single-term error the comparison must see

PAPER = quadsym.Robot.paper()
ASYMMETRIC = PAPER.replace(
    m=60.0,
    m2=2.0,
    m5=1.1,
    m9=4.5,
    L2=0.42,
    x_A=(0.07, 0.05, -0.04, -0.08),
    y_D=(-0.3, 0.27, -0.29, 0.26),
    d9=(0.1, -0.05, 0.08, -0.11),
    z_D=-0.04,
    h=0.16,
)
SEPTIC = quadsym.Gait(v=0.12, clearance=0.05, swing_z="septic")
CUSTOM_Z = (0, 0, 0, 64, -192, 192, -64)  # 64 u^3 (1 - u)^3
CRITERIA = ["motor-power", "all-motor-power", "actuator-force", "foot-force", "friction-ratio"]


def _random_cases(count: int, seed: int = 23) -> list:
    """Robots with every field within +-30 % of the paper's (per-leg fields leg by
    leg) and a random constant-speed gait, each one that can walk."""
    rng = np.random.default_rng(seed)
    scalars = [name for name in ("m", "L1", "L2", "l", "b", "h", "z_D", "g") + tuple(f"m{j}" for j in range(1, 11))]
    cases = []
    while len(cases) < count:
        changes = {name: getattr(PAPER, name) * rng.uniform(0.7, 1.3) for name in scalars}
        for name in ("x_A", "y_A", "y_D", "d9", "d10"):
            changes[name] = tuple(value * rng.uniform(0.7, 1.3) for value in getattr(PAPER, name))
        robot = PAPER.replace(**changes)
        gait = quadsym.Gait(
            v=rng.uniform(0.05, 0.3),
            clearance=rng.uniform(0.0, 0.1),
            swing_x=str(rng.choice(["paper", "quintic"])),
            swing_z=str(rng.choice(["quartic", "septic"])),
        )
        try:
            quadsym.solve(robot, gait, _times(robot, gait))
        except ValueError:
            continue  # a robot that cannot reach its stroke
        cases.append((f"random-{len(cases)}", robot, gait, {"criterion": str(rng.choice(CRITERIA))}))
    return cases


def _times(robot, gait) -> np.ndarray:
    """Every phase: its start (the new phase applies), its inside, and just before its end."""
    plan = schedule(robot, gait, horizon=0.0)
    inside = np.array([0.0, 1e-6, 0.07, 0.23, 0.5, 0.61, 0.88, 1.0 - 1e-6])
    return np.concatenate([plan.phase_start[k] + inside * plan.phase_T[k] for k in range(4)])


CASES = [
    *[(f"criterion-{c}", PAPER, SEPTIC, {"criterion": c}) for c in CRITERIA],
    *[(f"lateral-{c}", ASYMMETRIC, SEPTIC, {"criterion": c, "lateral": True}) for c in CRITERIA],
    ("foot-force-stiff", ASYMMETRIC, SEPTIC, {"criterion": "foot-force", "stiffness": (1.0, 2.5)}),
    ("quartic-fast", PAPER, quadsym.Gait(v=0.25, clearance=0.10, swing_z="quartic"), {}),
    ("quintic-x", ASYMMETRIC, quadsym.Gait(v=0.12, clearance=0.05, swing_z="septic", swing_x="quintic"), {}),
    ("custom-z", ASYMMETRIC, quadsym.Gait(v=0.2, clearance=0.08, swing_z=CUSTOM_Z, swing_x="quintic"), {}),
    ("startup", PAPER, quadsym.Gait(v=0.0, a=0.12**2 / (8 * 0.24), clearance=0.05, swing_z="septic"), {}),
    ("speeding-up", PAPER, quadsym.Gait(v=0.1, a=0.01, clearance=0.05, swing_z="quartic"), {}),
    ("braking", ASYMMETRIC, quadsym.Gait(v=0.2, a=-0.004, clearance=0.05, swing_z="septic"), {}),
    *_random_cases(4),
]


@pytest.fixture(scope="module", params=CASES, ids=[case[0] for case in CASES])
def case(request):
    _, robot, gait, options = request.param
    t = _times(robot, gait)
    result = quadsym.solve(robot, gait, t, **options)
    states, _, _ = slider_states(schedule(robot, gait, horizon=float(t.max())), t)
    return robot, gait, result, states


OUTPUTS = {"x": "F_D", "z": "F_A"}


@pytest.mark.parametrize("coordinate", list(OUTPUTS))
def test_each_slider_force_is_the_virtual_power_of_the_rest(case, coordinate):
    robot, gait, result, states = case
    for leg in range(4):
        terms = virtual_power_terms(robot, gait.a, result, states[:, leg], leg, coordinate)
        reference = -sum(terms.values())
        scale = sum(np.abs(term) for term in terms.values())
        error = getattr(result, OUTPUTS[coordinate])[leg] - reference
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
    robot, gait, result, states = case
    for leg in range(4):
        terms = virtual_power_terms(robot, gait.a, result, states[:, leg], leg, coordinate)
        reference = -sum(terms.values())
        scale = sum(np.abs(term) for term in terms.values())
        error = getattr(result, OUTPUTS[coordinate])[leg] - reference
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
    t = _times(PAPER, SEPTIC)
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
