"""The crawl gait with three feet always down (SPEC.md section 2).

``Gait`` holds the user's choices; ``Schedule`` turns robot plus gait into the
numbers the slider laws need (phase duration, swing coefficients, ...), and
``slider_state`` evaluates x_D, z_A and their derivatives inside numba.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass

import numpy as np

from ._jit import kernel
from .robot import Robot

SWING_LAWS = ("quartic", "septic")

# Phase in which each leg swings (B1..B4) and the double-support side per phase.
SWING_PHASE = (3, 1, 2, 0)
# Double-support pair per phase: right (B1, B3) in phases 0-1, left (B2, B4) in 2-3.
DOUBLE_SUPPORT_FIRST = (0, 0, 1, 1)  # B1 or B2; the partner is two legs further (B3, B4)
# Front legs stroke over [b, b + l], rear legs over [-(b + l), -b].
IS_FRONT = np.array([True, True, False, False])

# Times within this fraction of T after a phase boundary belong to the new phase.
BOUNDARY_TOLERANCE = 1e-9


@dataclass(frozen=True)
class Gait:
    """Body speed v [m/s], peak swing-foot height ``clearance`` [m], swing z-law."""

    v: float = 0.12
    clearance: float = 0.05
    swing_z: str = "quartic"

    def __post_init__(self):
        for name in ("v", "clearance"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, numbers.Real) or not math.isfinite(value):
                raise ValueError(f"Gait.{name} must be a finite number, got {value!r}")
            object.__setattr__(self, name, float(value))
        if not self.v > 0:
            raise ValueError(f"Gait.v must be > 0 (the body speed), got {self.v!r}")
        if self.clearance < 0:
            raise ValueError(f"Gait.clearance must be >= 0, got {self.clearance!r}")
        if self.swing_z not in SWING_LAWS:
            raise ValueError(f"Gait.swing_z must be one of {', '.join(SWING_LAWS)}, got {self.swing_z!r}")


@dataclass(frozen=True)
class Schedule:
    """Numbers shared by all slider laws for one robot and gait."""

    T: float  # phase duration [s]
    l: float  # support stroke [m]
    support_rate: float  # dx_D/dt of a support leg [m/s]
    z0: float  # z_A of a support leg [m]
    swing_lambda: float  # lambda of the swing z-law
    septic: bool
    swing_coefficients: np.ndarray  # A1..A6 of eq 14, for the distance from the rear end
    rear_end: np.ndarray  # x_D at the rear end of each leg's stroke [m]

    @property
    def tau(self) -> float:
        return 4.0 * self.T

    @property
    def laws(self) -> tuple:
        """The slider laws' numbers as one tuple, the form the numba loops take."""
        return (self.T, self.l, self.support_rate, self.z0, self.swing_lambda, self.septic,
                self.swing_coefficients, self.rear_end)  # fmt: skip


def schedule(robot: Robot, gait: Gait) -> Schedule:
    k = robot.k
    T = k * robot.l / (3.0 * gait.v)
    support_rate = -gait.v / k
    if gait.swing_z == "quartic":
        swing_lambda = -16.0 * gait.clearance / ((k - 1.0) * T**4)
    else:
        swing_lambda = -gait.clearance / ((k - 1.0) * T**7 * (6912.0 / 823543.0))
    rear_end = np.where(IS_FRONT, robot.b, -(robot.b + robot.l))
    return Schedule(
        T=T,
        l=robot.l,
        support_rate=support_rate,
        z0=robot.z0,
        swing_lambda=swing_lambda,
        septic=gait.swing_z == "septic",
        swing_coefficients=swing_x_coefficients(T, robot.l, support_rate, support_rate, 0.0, 0.0),
        rear_end=rear_end.astype(np.float64),
    )


def swing_x_coefficients(T, l, rate_start, rate_end, acc_start, acc_end) -> np.ndarray:
    """A1..A6 of eq 14 from the six boundary conditions of eq 13.

    The unknown is the distance from the rear end, d(s) = sum_n A_(2n-1) sin(n w s)
    + A_(2n) cos(n w s) with w = pi / 2T: d goes from 0 to l, and its rate and
    acceleration match the support legs' at both ends.
    """
    w = math.pi / (2.0 * T)
    # In x = w s the rows are d, d', d'' at x = 0 and x = pi/2: d/ds = w d/dx.
    rhs = np.array([0.0, rate_start / w, acc_start / w**2, l, rate_end / w, acc_end / w**2])
    return _BOUNDARY_INVERSE @ rhs


def _boundary_basis() -> np.ndarray:
    """The eq-13 matrix at w = 1: d^r/dx^r of sin(n x), cos(n x) at x = 0 and x = pi/2."""
    rows = []
    for x in (0.0, math.pi / 2.0):
        for derivative in range(3):
            row = []
            for n in (1, 2, 3):
                shift = derivative * math.pi / 2.0  # d/dx sin(n x) = n sin(n x + pi/2)
                row += [n**derivative * math.sin(n * x + shift), n**derivative * math.cos(n * x + shift)]
            rows.append(row)
    return np.array(rows)


_BOUNDARY_INVERSE = np.linalg.inv(_boundary_basis())


@kernel
def phase_of(t: float, T: float) -> tuple:
    """(phase index 0..3, time since the phase started) for any time t."""
    tau = 4.0 * T
    cycle = t - tau * math.floor(t / tau)
    phase = int(math.floor(cycle / T + BOUNDARY_TOLERANCE))
    if phase >= 4:
        phase = 0
        cycle = 0.0
    since = cycle - phase * T
    if since < 0.0:
        since = 0.0
    return phase, since


@kernel
def slider_state(leg: int, phase: int, since: float, laws: tuple, out: np.ndarray) -> bool:
    """Write x, xd, xdd, z, zd, zdd of one leg into ``out``; return True if it supports.

    ``laws`` is ``Schedule.laws``: (T, l, support_rate, z0, swing_lambda, septic,
    swing coefficients, rear ends).
    """
    T, l, support_rate, z0, swing_lambda, septic, coefficients, rear_end = laws
    if phase != SWING_PHASE[leg]:
        # Support: the leg has done j = 0, 1, 2 full support phases since touch-down.
        done = (phase - SWING_PHASE[leg] - 1) % 4
        out[0] = rear_end[leg] + l - done * l / 3.0 + support_rate * since
        out[1] = support_rate
        out[2] = 0.0
        out[3] = z0
        out[4] = 0.0
        out[5] = 0.0
        return True
    w = math.pi / (2.0 * T)
    # Harmonics 2 and 3 from the first by the angle-sum formulas: two trig calls.
    s1 = math.sin(w * since)
    c1 = math.cos(w * since)
    s2 = 2.0 * s1 * c1
    c2 = c1 * c1 - s1 * s1
    s3 = s2 * c1 + c2 * s1
    c3 = c2 * c1 - s2 * s1
    A = coefficients
    distance = A[0] * s1 + A[1] * c1 + A[2] * s2 + A[3] * c2 + A[4] * s3 + A[5] * c3
    rate = w * (A[0] * c1 - A[1] * s1 + 2.0 * (A[2] * c2 - A[3] * s2) + 3.0 * (A[4] * c3 - A[5] * s3))
    acceleration = -w * w * (A[0] * s1 + A[1] * c1 + 4.0 * (A[2] * s2 + A[3] * c2) + 9.0 * (A[4] * s3 + A[5] * c3))
    out[0] = rear_end[leg] + distance
    out[1] = rate
    out[2] = acceleration
    s = since
    r = since - T
    if septic:
        # z - z0 = lambda s^3 r^4
        out[3] = z0 + swing_lambda * s**3 * r**4
        out[4] = swing_lambda * (3.0 * s**2 * r**4 + 4.0 * s**3 * r**3)
        out[5] = swing_lambda * (6.0 * s * r**4 + 24.0 * s**2 * r**3 + 12.0 * s**3 * r**2)
    else:
        # z - z0 = lambda s^2 r^2
        out[3] = z0 + swing_lambda * s**2 * r**2
        out[4] = swing_lambda * (2.0 * s * r**2 + 2.0 * s**2 * r)
        out[5] = swing_lambda * (2.0 * r**2 + 8.0 * s * r + 2.0 * s**2)
    return False
