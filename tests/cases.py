"""The cases the independent checks run over: every criterion, lateral friction,
accelerating gaits, both swing-x laws, named and custom height laws, and random
robots.  Each case: (name, robot, gait, options of ``quadsym.solve``)."""

import warnings

import numpy as np

import quadsym
from quadsym.dynamics.criteria import CRITERIA as CRITERION_NAMES
from quadsym.model.gait import schedule

PAPER = quadsym.Robot.paper()
# An asymmetric robot, so that no symmetry hides an error.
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
CRITERIA = list(CRITERION_NAMES)  # every row of the criterion table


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
            quadsym.solve(robot, gait, case_times(robot, gait))
        except ValueError:
            continue  # a robot that cannot reach its stroke
        cases.append((f"random-{len(cases)}", robot, gait, {"criterion": str(rng.choice(CRITERIA))}))
    return cases


def case_times(robot, gait) -> np.ndarray:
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
    ("slope-up", ASYMMETRIC, quadsym.Gait(v=0.1, clearance=0.05, swing_z="septic", slope=0.12), {}),
    (
        "slope-banked",
        ASYMMETRIC,
        quadsym.Gait(v=0.1, clearance=0.05, swing_z="septic", slope=-0.08, bank=0.06),
        {"criterion": "foot-force", "lateral": True},
    ),
    (
        "slope-banked-ratio",
        PAPER,
        quadsym.Gait(v=0.08, clearance=0.04, swing_z="septic", swing_x="quintic", slope=0.05, bank=-0.1),
        {"criterion": "friction-ratio", "lateral": True},
    ),
    # four feet down after each touch-down, and the swing orders
    *[(f"duty-{c}", ASYMMETRIC, quadsym.Gait(v=0.1, swing_z="septic", duty=0.85), {"criterion": c}) for c in CRITERIA],
    (
        "duty-lateral-slope",
        ASYMMETRIC,
        quadsym.Gait(v=0.15, swing_z="septic", swing_x="quintic", duty=0.9, slope=0.1, bank=0.05),
        {"criterion": "all-motor-power", "lateral": True},
    ),
    ("duty-lateral-foot", PAPER, quadsym.Gait(v=0.12, duty=0.8), {"criterion": "foot-force", "lateral": True}),
    ("order-reversed", ASYMMETRIC, quadsym.Gait(v=0.12, swing_z="septic", order=("B1", "B3", "B2", "B4")), {}),
    (
        "order-duty-ratio",
        ASYMMETRIC,
        quadsym.Gait(v=0.1, swing_z="septic", duty=0.8, order=("B4", "B1", "B3", "B2"), slope=-0.07),
        {"criterion": "friction-ratio"},
    ),
    *_random_cases(4),
]


def quiet_solve(robot, gait, t, **options):
    """quadsym.solve without its GaitWarnings (the tests that read them call solve)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", quadsym.GaitWarning)
        return quadsym.solve(robot, gait, t, **options)


def gait_period(robot, gait) -> float:
    """The period tau = k l / (duty v) of a constant-speed gait [s]."""
    return robot.k * robot.l / (gait.duty * gait.v)
