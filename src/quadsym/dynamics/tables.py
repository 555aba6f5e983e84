"""The batch kernels' output tables, by named column (as generated/ names its
outputs): a limit table, a scalar table and a failure table, a row per case."""

from __future__ import annotations

# The limit table: the limit speed, its leg, phase and fraction of the phase, and how it binds.
LIMIT_COLUMNS = ("v", "leg", "phase", "at", "kind")
L_V, L_LEG, L_PHASE, L_AT, L_KIND = range(len(LIMIT_COLUMNS))
# How a limit binds (column L_KIND): no foot is ever pulled off; one is even at rest;
# one is above the limit; with mu, no split keeps a foot inside its friction cone even
# at rest, or above the limit.
NO_LIMIT, NEGATIVE_AT_REST, BINDS, FRICTION_AT_REST, FRICTION_BINDS = range(5)

# The scalar table: the figures of a case at its own speed.
SCALAR_COLUMNS = (
    "peak_F_D",
    "peak_F_A",
    "peak_power",
    "peak_friction_ratio",
    "friction_ratio_unbounded",
    "min_N_settled",
    "positive_work",
    "distance",
)
(
    S_PEAK_F_D,
    S_PEAK_F_A,
    S_PEAK_POWER,
    S_PEAK_FRICTION_RATIO,
    S_UNBOUNDED,
    S_MIN_N_SETTLED,
    S_POSITIVE_WORK,
    S_DISTANCE,
) = range(len(SCALAR_COLUMNS))

# The failure table: a status code (dynamics.status; OK = 0), the leg, the support feet
# as a bit mask, the time [s] and the slider positions there.
FAILURE_COLUMNS = ("status", "leg", "support", "t", "x_D", "z_A")
F_STATUS, F_LEG, F_SUPPORT, F_T, F_X, F_Z = range(len(FAILURE_COLUMNS))

LIMIT_WIDTH, SCALAR_WIDTH, FAILURE_WIDTH = len(LIMIT_COLUMNS), len(SCALAR_COLUMNS), len(FAILURE_COLUMNS)
