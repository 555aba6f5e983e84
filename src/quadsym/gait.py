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
    """Body speed v [m/s] at t = 0, constant body acceleration a [m/s^2], peak
    swing-foot height ``clearance`` [m] and the swing z-law.

    With a = 0 the gait is periodic; v = 0 with a > 0 starts from rest.
    """

    v: float = 0.12
    clearance: float = 0.05
    swing_z: str = "quartic"
    a: float = 0.0

    def __post_init__(self):
        for name in ("v", "clearance", "a"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, numbers.Real) or not math.isfinite(value):
                raise ValueError(f"Gait.{name} must be a finite number, got {value!r}")
            object.__setattr__(self, name, float(value))
        if self.a == 0.0 and not self.v > 0:
            raise ValueError(f"Gait.v must be > 0 (the body speed), got {self.v!r}")
        if self.v < 0:
            raise ValueError(f"Gait.v must be >= 0 (the body speed at t = 0), got {self.v!r}")
        if self.v == 0.0 and self.a <= 0:
            raise ValueError(f"Gait.a must be > 0 to start from rest (v = 0), got {self.a!r}")
        if self.clearance < 0:
            raise ValueError(f"Gait.clearance must be >= 0, got {self.clearance!r}")
        if self.swing_z not in SWING_LAWS:
            raise ValueError(f"Gait.swing_z must be one of {', '.join(SWING_LAWS)}, got {self.swing_z!r}")

    @property
    def periodic(self) -> bool:
        return self.a == 0.0


# At most this many phases are tabulated for an accelerating gait.
MAX_PHASES = 1_000_000


@dataclass(frozen=True)
class Schedule:
    """Numbers shared by all slider laws for one robot and gait.

    Phase k starts at phase_start[k], lasts phase_T[k] and starts at body speed
    phase_speed[k]; the leg swinging in it follows phase_coefficients[k] (eq 14)
    and phase_lambda[k] (its z-law).  A periodic gait (a = 0) has one row that
    serves every phase.
    """

    periodic: bool
    a: float  # body acceleration [m/s^2]
    k: float  # pantograph ratio
    l: float  # support stroke [m]
    z0: float  # z_A of a support leg [m]
    septic: bool
    rear_end: np.ndarray  # x_D at the rear end of each leg's stroke [m]
    phase_start: np.ndarray  # (K + 1,) [s]
    phase_T: np.ndarray  # (K,) [s]
    phase_speed: np.ndarray  # (K,) [m/s]
    phase_coefficients: np.ndarray  # (K, 6)
    phase_lambda: np.ndarray  # (K,)

    @property
    def T(self) -> float:
        """Duration of the first phase [s] (of every phase at constant speed)."""
        return float(self.phase_T[0])

    @property
    def tau(self) -> float:
        """The gait period at constant speed; the first four phases otherwise [s]."""
        return 4.0 * self.T if self.periodic else float(self.phase_start[min(4, self.phase_T.size)])

    @property
    def support_rate(self) -> float:
        """dx_D/dt of a support leg at t = 0 [m/s]."""
        return float(-self.phase_speed[0] / self.k)

    @property
    def swing_lambda(self) -> float:
        return float(self.phase_lambda[0])

    @property
    def laws(self) -> tuple:
        """The slider laws' numbers as one tuple, the form the numba loops take."""
        return (self.periodic, self.phase_start, self.phase_T, self.phase_speed, self.phase_coefficients,
                self.phase_lambda, self.l, self.z0, self.septic, self.rear_end, self.a, self.k)  # fmt: skip


def schedule(robot: Robot, gait: Gait, horizon: float = 0.0) -> Schedule:
    """The slider laws for robot and gait; an accelerating gait is tabulated
    phase by phase until ``horizon`` [s] (at least four phases)."""
    k = robot.k
    step = k * robot.l / 3.0  # body displacement per phase
    speeds, durations = [gait.v], []
    if gait.periodic:
        durations.append(step / gait.v)
    else:
        start = 0.0
        while start <= horizon or len(durations) < 4:
            v = speeds[-1]
            squared = v * v + 2.0 * gait.a * step
            if squared <= 0.0 or (v == 0.0 and gait.a < 0.0):
                if start > horizon:
                    break  # the body stops later than asked about: fewer than four phases
                stop = start + v / -gait.a
                raise ValueError(
                    f"the body stops at t = {stop:.6g} s (v = {gait.v:g} m/s, a = {gait.a:g} m/s^2), inside "
                    f"the phase that starts at t = {start:.6g} s, which it cannot complete; "
                    f"the time grid must end before {start:.6g} s"
                )
            v_next = math.sqrt(squared)
            durations.append(2.0 * step / (v + v_next))  # eq 12, free of cancellation
            speeds.append(v_next)
            start += durations[-1]
            if len(durations) > MAX_PHASES:
                raise ValueError(f"the time grid spans more than {MAX_PHASES} phases; shorten it")
    phase_T = np.array(durations)
    phase_speed = np.array(speeds[: phase_T.size])
    end_speed = np.array(speeds[1:] if not gait.periodic else speeds)
    rate_start, rate_end = -phase_speed / k, -end_speed / k
    coefficients = np.array([
        swing_x_coefficients(T, robot.l, r0, r1, -gait.a / k, -gait.a / k)
        for T, r0, r1 in zip(phase_T, rate_start, rate_end)
    ])  # fmt: skip
    if gait.swing_z == "quartic":
        lam = -16.0 * gait.clearance / ((k - 1.0) * phase_T**4)
    else:
        lam = -gait.clearance / ((k - 1.0) * phase_T**7 * (6912.0 / 823543.0))
    rear_end = np.where(IS_FRONT, robot.b, -(robot.b + robot.l)).astype(np.float64)
    return Schedule(
        periodic=gait.periodic, a=gait.a, k=k, l=robot.l, z0=robot.z0, septic=gait.swing_z == "septic",
        rear_end=rear_end, phase_start=np.concatenate([[0.0], np.cumsum(phase_T)]), phase_T=phase_T,
        phase_speed=phase_speed, phase_coefficients=coefficients, phase_lambda=lam,
    )  # fmt: skip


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
def phase_of(t: float, laws: tuple) -> tuple:
    """(global phase index k, time since phase k started) for a time t.

    A time within BOUNDARY_TOLERANCE * T after or before a boundary belongs to
    the phase that starts there.
    """
    periodic, phase_start, phase_T = laws[0], laws[1], laws[2]
    if periodic:
        T = phase_T[0]
        k = math.floor(t / T + BOUNDARY_TOLERANCE)
        since = t - k * T
        return int(k), max(since, 0.0)
    k = np.searchsorted(phase_start, t, side="right") - 1
    k = min(max(k, 0), phase_T.shape[0] - 1)
    if k + 1 < phase_T.shape[0] and phase_start[k + 1] - t <= BOUNDARY_TOLERANCE * phase_T[k + 1]:
        k += 1
    return int(k), max(t - phase_start[k], 0.0)


@kernel
def slider_state(leg: int, k: int, since: float, laws: tuple, out: np.ndarray) -> bool:
    """Write x, xd, xdd, z, zd, zdd of one leg in phase k into ``out``; return True if it supports.

    ``laws`` is ``Schedule.laws``.  Hot loops unpack it once and call ``slider_state_of``.
    """
    periodic, phase_start, phase_T, phase_speed, coefficients, lambdas, l, z0, septic, rear_end, a, ratio = laws
    return slider_state_of(leg, k, since, periodic, phase_start, phase_T, phase_speed, coefficients, lambdas, l, z0,
                           septic, rear_end, a, ratio, out)  # fmt: skip


@kernel
def slider_state_of(leg, k, since, periodic, phase_start, phase_T, phase_speed, phase_coefficients, phase_lambda, l,
                    z0, septic, rear_end, a, ratio, out) -> bool:
    """slider_state with the laws unpacked (no tuple handling per call)."""
    row = 0 if periodic else k
    phase = k % 4
    T = phase_T[row]
    if phase != SWING_PHASE[leg]:
        # Support: the leg has done j = 0, 1, 2 full support phases since touch-down.
        done = (phase - SWING_PHASE[leg] - 1) % 4
        speed = phase_speed[row]
        out[0] = rear_end[leg] + l - done * l / 3.0 - (speed * since + 0.5 * a * since * since) / ratio
        out[1] = -(speed + a * since) / ratio
        out[2] = -a / ratio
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
    A = phase_coefficients[row]
    distance = A[0] * s1 + A[1] * c1 + A[2] * s2 + A[3] * c2 + A[4] * s3 + A[5] * c3
    rate = w * (A[0] * c1 - A[1] * s1 + 2.0 * (A[2] * c2 - A[3] * s2) + 3.0 * (A[4] * c3 - A[5] * s3))
    acceleration = -w * w * (A[0] * s1 + A[1] * c1 + 4.0 * (A[2] * s2 + A[3] * c2) + 9.0 * (A[4] * s3 + A[5] * c3))
    out[0] = rear_end[leg] + distance
    out[1] = rate
    out[2] = acceleration
    swing_lambda = phase_lambda[row]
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
