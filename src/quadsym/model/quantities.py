"""The output quantities: one table that the tables, figures, files and sweeps read.

A force quantity names a ``Result`` field; a sweep scalar names a ``SweepResult``
field.  Adding an output is one entry here plus the code that computes it.
"""

from __future__ import annotations

from typing import NamedTuple


class Quantity(NamedTuple):
    name: str  # the field name
    unit: str
    label: str  # plain text, for tables and headers
    math: str  # matplotlib mathtext, for axes
    description: str
    objective: bool = False  # a sweep scalar an optimisation can aim at or limit


# Forces per leg (Result fields), in the order the paper's Figs 7-10 show them.
FORCES = (
    Quantity("N", "N", "normal force N", "$N$", "normal ground force (> 0 pushes the foot up)"),
    Quantity("F", "N", "friction F", "$F$", "friction along x (> 0 pushes the foot forward)"),
    Quantity("F_D", "N", "horizontal thrust F_D", "$F_D$", "motor force on the horizontal slider (> 0 forward)"),
    Quantity("F_A", "N", "vertical thrust F_A", "$F_A$", "motor force on the vertical slider (> 0 up)"),
)
FORCE_NAMES = tuple(q.name for q in FORCES)

# Scalars per case of a sweep (SweepResult fields).
SWEEP_SCALARS = (
    Quantity("v_max", "m/s", "limit speed v_max", "$v_{max}$", "exact limit speed", objective=True),
    Quantity("limit_leg", "", "limiting leg", "", "the leg whose normal force reaches zero first"),
    Quantity("limit_t", "s", "limiting instant", "", "the instant the limit binds, at speed v_max"),
    Quantity(
        "peak_F_D", "N", "peak abs(F_D)", "peak $|F_D|$", "largest horizontal thrust over a period", objective=True
    ),
    Quantity("peak_F_A", "N", "peak F_A", "peak $F_A$", "largest vertical thrust over a period", objective=True),
    Quantity("peak_power", "W", "peak motor power", "peak $|P|$", "largest power of the eight motors", objective=True),
    Quantity(
        "peak_friction_ratio",
        "",
        "peak abs(F)/N",
        "peak $|F|/N$",
        "largest friction ratio of a support foot (inf where an unloaded foot is given friction)",
        objective=True,
    ),
    Quantity(
        "friction_ratio_unbounded",
        "",
        "friction ratio unbounded",
        "",
        "an unloaded foot is given friction: peak_friction_ratio is inf",
    ),
    Quantity(
        "min_N_settled",
        "N",
        "smallest settled normal force",
        "min $N$ (settled)",
        "smallest N of the feet down for at least a settle fraction of T since touch-down and before lift-off",
        objective=True,
    ),
    Quantity("speed", "m/s", "speed of the figures", "", "the body speed at which the figures other than v_max hold"),
    Quantity(
        "cost_of_transport", "", "cost of transport", "CoT", "positive motor work / (M g distance)", objective=True
    ),
    Quantity(
        "energy_per_metre", "J/m", "energy per metre", "$E/d$", "positive motor work per metre walked", objective=True
    ),
)
# Scalars an optimisation can aim at or limit: every design figure of a sweep.
OBJECTIVES = tuple(q.name for q in SWEEP_SCALARS if q.objective)
# Where and whether, not design figures: not expected to vary over a grid.
DESCRIPTORS = tuple(q.name for q in SWEEP_SCALARS if not q.objective)
PLOTTABLE_SCALARS = {q.name: q for q in SWEEP_SCALARS if q.math}


def with_unit(quantity: Quantity, text: str | None = None) -> str:
    """'label [unit]' (or the given text with the unit)."""
    text = quantity.label if text is None else text
    return f"{text} [{quantity.unit}]" if quantity.unit else text
