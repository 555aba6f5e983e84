"""Robot parameters: a frozen dataclass in SI units (docs/model.md, "Mechanism")."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

from quadsym.model.inputs import clip, real, real_sequence

LEGS = ("B1", "B2", "B3", "B4")
PER_LEG_FIELDS = ("x_A", "y_A", "y_D", "d9", "d10", "phi_min", "phi_max")
MASS_FIELDS = ("m1", "m2", "m3", "m4", "m5", "m6", "m7", "m8", "m9", "m10")

# The paper's mechanical range of each leg-plane angle phi in degrees, B1..B4
# (docs/model.md, "Mechanism"): the defaults of Robot.phi_min and phi_max.
PHI_RANGE = ((335.0, 360.0), (0.0, 25.0), (180.0, 205.0), (155.0, 180.0))
# Fields that bound the motion rather than shape the dynamics: checked once per run,
# never swept.
RANGE_FIELDS = ("phi_min", "phi_max", "phi_slack", "x_stroke", "z_stroke")
# Slider strokes [m]: inf where the robot does not state one.
STROKE_FIELDS = ("x_stroke", "z_stroke")

# Units of every field (SI).
FIELD_UNITS = {"m": "kg", **{name: "kg" for name in MASS_FIELDS}, "g": "m/s^2"}
FIELD_UNITS.update({name: "m" for name in ("L1", "L2", "l", "b", "h", "z_D", "x_A", "y_A", "y_D", "d9", "d10")})
FIELD_UNITS.update({name: "rad" for name in ("phi_min", "phi_max", "phi_slack")})
FIELD_UNITS.update({name: "m" for name in STROKE_FIELDS})

# Lower limits for fields that cannot be negative; the rest may be any finite number.
_POSITIVE = ("m", "L1", "L2", "l", "h", "x_stroke", "z_stroke")
_NON_NEGATIVE = (*MASS_FIELDS, "b", "g", "phi_slack")


@dataclass(frozen=True)
class Robot:
    """The quadruped's parameters.  ``Robot.paper()`` is the paper's machine.

    Per-leg fields are 4-tuples ordered B1 (right front), B2 (left front),
    B3 (right rear), B4 (left rear).

    phi_min, phi_max [rad]: the mechanical range of each leg-plane angle phi (on the
    circle, from phi_min counter-clockwise to phi_max); phi_slack [rad]: how far
    beyond it a solve lets a leg plane turn before it warns.  The paper's ranges
    are given to 5 deg and are narrower than its own stroke: its B1 reaches 333.4
    deg at the rear end of the stroke against 335-360 deg, and about 331.8 deg in
    the swing; the paper robot's slack, 4 deg, accepts that (docs/model.md, "phi
    ranges").

    x_stroke, z_stroke [m]: the travel of the horizontal and vertical sliders, where
    the robot states one (inf, the default, where it does not: the paper gives the
    support stroke l but not the sliders' travel).  A gait that needs more is refused.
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
    phi_min: tuple = field(default=tuple(math.radians(lo) for lo, _ in PHI_RANGE))
    phi_max: tuple = field(default=tuple(math.radians(hi) for _, hi in PHI_RANGE))
    phi_slack: float = math.radians(4.0)
    x_stroke: float = math.inf
    z_stroke: float = math.inf

    def __post_init__(self):
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if f.name in PER_LEG_FIELDS:
                object.__setattr__(self, f.name, real_sequence(f"Robot.{f.name}", value, 4, " (B1..B4)"))
            elif f.name in STROKE_FIELDS and value is not None and value == math.inf:
                object.__setattr__(self, f.name, math.inf)  # unset
            else:
                object.__setattr__(self, f.name, real(f"Robot.{f.name}", value))
        for name in _POSITIVE:
            if not getattr(self, name) > 0:
                raise ValueError(f"Robot.{name} must be > 0, got {getattr(self, name)!r}")
        for name in _NON_NEGATIVE:
            if getattr(self, name) < 0:
                raise ValueError(f"Robot.{name} must be >= 0, got {getattr(self, name)!r}")
        for leg, (low, high) in enumerate(zip(self.phi_min, self.phi_max)):
            if not low <= high <= low + 2.0 * math.pi:
                raise ValueError(
                    f"Robot.phi_min and phi_max of {LEGS[leg]} must satisfy phi_min <= phi_max <= phi_min + 2 pi "
                    f"[rad], got {low!r} and {high!r}"
                )

    @classmethod
    def paper(cls) -> Robot:
        """The robot of Yang and Le (1991), docs/model.md "Mechanism"."""
        return cls()

    def replace(self, scale_masses: bool = False, **changes) -> Robot:
        """A copy with some fields changed, validated like a new robot.

        scale_masses=True keeps each bar's mass per metre when L1 or L2 changes: the
        bar masses m1..m4 follow their lengths (BAR_LENGTHS; docs/model.md, "Mass
        elements"), unless ``changes`` sets them too.  The joints, foot and sliders keep
        their masses."""
        names = {f.name for f in dataclasses.fields(self)}
        unknown = sorted(set(changes) - names)
        if unknown:
            unknown_text = clip(", ".join(unknown))
            raise ValueError(f"unknown Robot field(s): {unknown_text}; known: {', '.join(sorted(names))}")
        if not isinstance(scale_masses, (bool, np.bool_)):
            raise ValueError(f"scale_masses must be True or False, got {scale_masses!r}")
        if scale_masses:
            L1, L2 = (real(f"Robot.{name}", changes.get(name, getattr(self, name))) for name in ("L1", "L2"))
            scaled = scaled_bar_masses(self, L1, L2)
            changes = {**{name: scaled[name] for name in scaled if name not in changes}, **changes}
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


# Each bar's length in units of (L1, L2), by its mass field (docs/model.md, "Mass elements").
BAR_LENGTHS = {"m1": (1.0, 1.0), "m2": (1.0, 1.0), "m3": (1.0, 0.0), "m4": (0.0, 1.0)}


def bar_length(name: str, L1, L2):
    """The length [m] of the bar whose mass is field ``name`` (floats or arrays)."""
    per_L1, per_L2 = BAR_LENGTHS[name]
    return per_L1 * L1 + per_L2 * L2


def scaled_bar_masses(robot: Robot, L1, L2) -> dict:
    """m1..m4 of ``robot`` at link lengths L1, L2 (floats or arrays) with each bar's
    mass per metre kept: one formula for a Robot and for a sweep's arrays."""
    return {
        name: getattr(robot, name) * (bar_length(name, L1, L2) / bar_length(name, robot.L1, robot.L2))
        for name in BAR_LENGTHS
    }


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


def phi_beyond_range(phi: np.ndarray, low: float, high: float) -> np.ndarray:
    """How far [rad] each angle phi lies outside [low, high] on the circle (0 inside)."""
    span = high - low
    offset = np.mod(np.asarray(phi) - low, 2.0 * np.pi)  # 0 at low, counter-clockwise
    above = np.maximum(offset - span, 0.0)
    below = 2.0 * np.pi - offset
    return np.where(offset <= span, 0.0, np.minimum(above, below))
