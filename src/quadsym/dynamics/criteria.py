"""The friction-split criteria as data (docs/model.md, "Friction split").

Each criterion is one row of ``CRITERION_TABLE``: what it minimises and the
properties the split code reads, the three-feet split, the four-feet split, the
choice of loop and the checks alike.  The kernels read the properties from the
arrays below, indexed by criterion id (numba freezes them as constants).

A new quadratic criterion in the slider thrusts is one row here plus its
documentation: which thrusts it counts (F_D, or F_D and F_A), over which legs
(the double-support pair, or every leg), and whether each thrust squared is
weighted by its slider rate squared (a power).  tests/test_criteria.py and
tests/test_four_feet.py run every row through the optimality checks.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

# What a criterion minimises: a quadratic in the slider thrusts, a quadratic in the
# foot forces (N, F), or the largest friction ratio |F| / N (not quadratic).
THRUSTS, FOOT_FORCES, RATIO = range(3)
# The legs a thrust criterion sums over: the double-support pair (with four feet down
# both sides are pairs, so all four), or every leg.
PAIR, ALL_LEGS = range(2)
# Tie-breaks among equal minimisers (SPEC section 8).
LEAST_THRUSTS = "least sum of F_D^2 + F_A^2 over the legs on the ground"
STRICTLY_CONVEX = "none needed: the minimiser is unique"
LEAST_NORM = "the least-norm friction along the free direction"


class Criterion(NamedTuple):
    """One friction-split criterion and the properties the split code reads."""

    id: int
    name: str
    minimises: str
    objective: int  # THRUSTS, FOOT_FORCES or RATIO
    counts_f_a: bool  # a THRUSTS criterion counts F_A as well as F_D
    legs: int  # PAIR or ALL_LEGS (THRUSTS)
    rate_weighted: bool  # each thrust squared weighted by its slider rate squared (a power)
    tie_break: str  # among equal minimisers (with four feet down, or where the criterion leaves s free)
    four_feet: bool  # offered with four feet down
    four_feet_lateral: bool  # offered with four feet down and lateral friction

    @property
    def quadratic(self) -> bool:
        """Minimised exactly by one linear solve along the free directions."""
        return self.objective != RATIO


MOTOR_POWER, ALL_MOTOR_POWER, ACTUATOR_FORCE, FOOT_FORCE, FRICTION_RATIO = range(5)
CRITERION_TABLE = (
    Criterion(
        MOTOR_POWER,
        "motor-power",
        "(F_D,a x'_a)^2 + (F_D,b x'_b)^2 over the double-support pair (eq 24)",
        THRUSTS, False, PAIR, True, LEAST_THRUSTS, True, True,
    ),
    Criterion(
        ALL_MOTOR_POWER,
        "all-motor-power",
        "sum over all legs of (F_D x')^2 + (F_A z')^2",
        THRUSTS, True, ALL_LEGS, True, LEAST_THRUSTS, True, True,
    ),
    Criterion(
        ACTUATOR_FORCE,
        "actuator-force",
        "sum over all legs of F_D^2 + F_A^2",
        THRUSTS, True, ALL_LEGS, False, LEAST_NORM, True, True,
    ),
    Criterion(
        FOOT_FORCE,
        "foot-force",
        "sum over the support feet of w_N N^2 + w_T F^2",
        FOOT_FORCES, True, ALL_LEGS, False, STRICTLY_CONVEX, True, True,
    ),
    Criterion(
        FRICTION_RATIO,
        "friction-ratio",
        "max over the feet whose friction is free of abs(F) / N",
        RATIO, False, ALL_LEGS, False, LEAST_NORM, True, False,
    ),
)  # fmt: skip
CRITERIA = {criterion.name: criterion.id for criterion in CRITERION_TABLE}
# Not a criterion: only the normal forces (the limit speed needs nothing else); the
# other outputs are left unset and the checksum covers the normal forces alone.
NORMAL_FORCES_ONLY = -1

# The properties as the kernels read them, indexed by criterion id.  A quadratic
# criterion with unit weights counts every thrust it counts with weight 1.
OBJECTIVE = np.array([row.objective for row in CRITERION_TABLE], dtype=np.int64)
COUNTS_F_A = np.array([row.counts_f_a for row in CRITERION_TABLE])
ALL_LEG_SUM = np.array([row.legs == ALL_LEGS for row in CRITERION_TABLE])
RATE_WEIGHTED = np.array([row.rate_weighted for row in CRITERION_TABLE])
THRUST_TIE_BREAK = np.array([row.tie_break == LEAST_THRUSTS for row in CRITERION_TABLE])
QUADRATIC = np.array([row.quadratic for row in CRITERION_TABLE])

if [row.id for row in CRITERION_TABLE] != list(range(len(CRITERION_TABLE))):
    raise ImportError("the criterion ids must be 0, 1, ... in the table's order")


def criterion_named(name: str) -> Criterion:
    """The table's row of criterion ``name``."""
    return CRITERION_TABLE[CRITERIA[name]]
