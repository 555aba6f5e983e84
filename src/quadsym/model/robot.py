"""Robot parameters: a frozen dataclass in SI units (docs/model.md, "Mechanism")."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from quadsym.model.inputs import clip, real, real_sequence

LEGS = ("B1", "B2", "B3", "B4")
PER_LEG_FIELDS = ("x_A", "y_A", "y_D", "d9", "d10")
MASS_FIELDS = ("m1", "m2", "m3", "m4", "m5", "m6", "m7", "m8", "m9", "m10")

# The paper's mechanical range of each leg-plane angle phi in degrees, B1..B4
# (docs/model.md, "Mechanism").
PHI_RANGE = ((335.0, 360.0), (0.0, 25.0), (180.0, 205.0), (155.0, 180.0))

# Units of every field (SI).
FIELD_UNITS = {"m": "kg", **{name: "kg" for name in MASS_FIELDS}, "g": "m/s^2"}
FIELD_UNITS.update({name: "m" for name in ("L1", "L2", "l", "b", "h", "z_D", *PER_LEG_FIELDS)})

# Lower limits for fields that cannot be negative; the rest may be any finite number.
_POSITIVE = ("m", "L1", "L2", "l", "h")
_NON_NEGATIVE = (*MASS_FIELDS, "b", "g")


@dataclass(frozen=True)
class Robot:
    """The quadruped's parameters.  ``Robot.paper()`` is the paper's machine.

    Per-leg fields are 4-tuples ordered B1 (right front), B2 (left front),
    B3 (right rear), B4 (left rear).
    """

    m: float = 51.0
    m1: float = 1.17
    m2: float = 1.37
    m3: float = 0.48
    m4: float = 0.88
    m5: float = 0.6
    m6: float = 0.2
    m7: float = 0.2
    m8: float = 0.2
    m9: float = 3.95
    m10: float = 1.42
    L1: float = 0.15
    L2: float = 0.45
    l: float = 0.18
    b: float = 0.12
    h: float = 0.15
    g: float = 9.81
    x_A: tuple = field(default=(0.06, 0.06, -0.06, -0.06))
    y_A: tuple = field(default=(-0.25, 0.25, -0.25, 0.25))
    y_D: tuple = field(default=(-0.28, 0.28, -0.28, 0.28))
    d9: tuple = field(default=(0.09, -0.09, 0.09, -0.09))
    d10: tuple = field(default=(0.06, -0.06, 0.06, -0.06))
    z_D: float = -0.05

    def __post_init__(self):
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if f.name in PER_LEG_FIELDS:
                object.__setattr__(self, f.name, real_sequence(f"Robot.{f.name}", value, 4, " (B1..B4)"))
            else:
                object.__setattr__(self, f.name, real(f"Robot.{f.name}", value))
        for name in _POSITIVE:
            if not getattr(self, name) > 0:
                raise ValueError(f"Robot.{name} must be > 0, got {getattr(self, name)!r}")
        for name in _NON_NEGATIVE:
            if getattr(self, name) < 0:
                raise ValueError(f"Robot.{name} must be >= 0, got {getattr(self, name)!r}")

    @classmethod
    def paper(cls) -> Robot:
        """The robot of Yang and Le (1991), docs/model.md "Mechanism"."""
        return cls()

    def replace(self, **changes) -> Robot:
        """A copy with some fields changed, validated like a new robot."""
        names = {f.name for f in dataclasses.fields(self)}
        unknown = sorted(set(changes) - names)
        if unknown:
            unknown_text = clip(", ".join(unknown))
            raise ValueError(f"unknown Robot field(s): {unknown_text}; known: {', '.join(sorted(names))}")
        return dataclasses.replace(self, **changes)

    @property
    def k(self) -> float:
        """Pantograph ratio (L1 + L2) / L1."""
        return pantograph_ratio(self.L1, self.L2)

    @property
    def z0(self) -> float:
        """Vertical slider position of a support leg: puts the foot at height -h."""
        return support_slider_height(self.k, self.z_D, self.h)

    @property
    def leg_masses(self) -> tuple:
        return tuple(getattr(self, name) for name in MASS_FIELDS)

    @property
    def total_mass(self) -> float:
        return whole_mass(self.m, self.leg_masses)


# The quantities derived from the robot's fields, written once: for a Robot's floats
# and, operation for operation, for the arrays of many designs (dynamics/batch.py).


def pantograph_ratio(L1, L2):
    """k = (L1 + L2) / L1."""
    return (L1 + L2) / L1


def support_slider_height(k, z_D, h):
    """z_A of a support leg, (k z_D + h) / (k - 1): the foot at height -h."""
    return (k * z_D + h) / (k - 1.0)


def whole_mass(m, leg_masses):
    """The body and four legs of masses ``leg_masses`` (summed in order) [kg]."""
    legs = 0
    for mass in leg_masses:
        legs = legs + mass
    return m + 4.0 * legs


def phi_in_range(phi_deg: np.ndarray, lo: float, hi: float, tolerance: float = 1e-9) -> np.ndarray:
    """phi in [lo, hi] degrees on the circle (phi in [0, 360); 360 and 0 are the same angle)."""
    inside = (phi_deg >= lo - tolerance) & (phi_deg <= hi + tolerance)
    if hi >= 360.0:
        inside |= phi_deg <= hi - 360.0 + tolerance
    if lo <= 0.0:
        inside |= phi_deg >= 360.0 + lo - tolerance
    return inside
