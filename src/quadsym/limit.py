"""The exact limit speed of tripod walking (docs/model.md, "Margins and limit speed").

At constant speed the slider positions at a fixed fraction of the gait period
do not depend on v, their rates scale as v and their accelerations as v^2.
Every inertia term, and so every normal force, is therefore

    N_i(sigma) = N0_i(sigma) + v^2 N2_i(sigma)

at gait fraction sigma.  N0 and N2 come exactly from two solves at two
speeds.  The limit speed is the largest v with N_i >= 0 for every support
foot at every instant:  v_max = inf over (leg, sigma) with N2 < 0 of
sqrt(-N0 / N2).  The infimum is found by sampling every support interval,
including both one-sided ends of each phase, and refining the best bracket
by repeated subdivision; where N0 and N2 both vanish at a phase boundary (a
foot that touches down or lifts off unloaded) the one-sided limit of the
ratio is taken by extrapolation.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from .engine import (
    DEFAULT_SPLIT,
    cause_text,
    check_robot_and_gait,
    likely_causes,
    quiet_numpy,
    raise_on_status,
    resolve,
)
from .gait import Gait, phase_step, schedule
from .inputs import flag
from .robot import LEGS, Robot
from .validation import check_reachable

# Reference speeds of the decomposition; any two distinct speeds give the same N0, N2.
REFERENCE_SPEEDS = (0.5, 1.0)
SAMPLES_PER_PHASE = 129
REFINE_SAMPLES = 65
REFINE_ROUNDS = 2
# Brackets whose sampled minimum is within this factor of the best candidate are refined.
REFINE_MARGIN = 1.02
# Limit speeds this close (relative) count as a tie.
TIE = 1e-9
# A normal force this small against the weight counts as an unloaded foot.
UNLOADED = 1e-10


@dataclass(frozen=True)
class LimitSpeed:
    """The limit speed and where it binds.

    v: largest speed [m/s] with every support normal force >= 0 (0 when none);
    leg: the limiting leg, "B1".."B4"; phase: its phase index 0..3;
    fraction: the limiting instant as a fraction of the period (speed independent);
    t: that instant in seconds at speed v (at the gait's own speed when v = 0);
    reason: how the limit binds, in words; swing_x: the horizontal swing law.
    """

    v: float
    leg: str
    t: float
    phase: int
    fraction: float
    swing_z: str | tuple
    clearance: float
    reason: str
    swing_x: str = "paper"


class NormalForceParts:
    """N = N0 + v^2 N2 for one robot, swing law and clearance, at any gait points."""

    def __init__(self, robot: Robot, gait: Gait, lateral: bool = False):
        self.robot, self.gait, self.lateral = robot, gait, lateral
        self.plans = [schedule(robot, dataclasses.replace(gait, v=v, a=0.0)) for v in REFERENCE_SPEEDS]
        self.split = DEFAULT_SPLIT._replace(lateral=lateral)  # N depends on lateral friction only
        self.scale = robot.total_mass * robot.g

    def __call__(self, phase: np.ndarray, fraction_in_phase: np.ndarray):
        """(N0, N2, support), each (4, n), at points given as phase index and fraction of the phase."""
        phase = np.ascontiguousarray(phase, dtype=np.int8)
        parts = []
        for plan in self.plans:
            since = np.ascontiguousarray(fraction_in_phase * plan.T)
            forces = resolve(self.robot, plan, phase, since, self.split)
            raise_on_status(forces, (phase + fraction_in_phase) * plan.T, self.robot, plan, self.gait)
            support = forces.support
            parts.append(forces.normal)
        v1, v2 = REFERENCE_SPEEDS
        n2 = (parts[1] - parts[0]) / (v2**2 - v1**2)
        n0 = parts[0] - v1**2 * n2
        if not (np.isfinite(np.sum(n0)) and np.isfinite(np.sum(n2))):
            raise ValueError("the normal forces are not finite: " + cause_text(likely_causes(self.robot, self.gait)))
        return n0, n2, support

    def critical_speed(self, n0, n2):
        """sqrt(N0 / -N2) where the foot can be pulled off (N2 < 0), inf where never.

        -1 where N0 < 0 (the foot pulls even at rest); NaN where N0 and N2 both
        vanish (an unloaded foot at a phase boundary: see ``boundary_limit``).
        """
        tiny = UNLOADED * self.scale
        n0 = np.where(np.abs(n0) <= tiny, 0.0, n0)  # an unloaded foot at rest: exactly zero
        with np.errstate(divide="ignore", invalid="ignore"):
            speed = np.where(n2 < 0.0, np.sqrt(np.maximum(n0, 0.0) / -n2), np.inf)
        speed = np.where(n0 < -tiny, -1.0, speed)
        return np.where((n0 == 0.0) & (np.abs(n2) <= tiny), np.nan, speed)


@quiet_numpy
def limit_speed(robot: Robot, gait: Gait, lateral: bool = False) -> LimitSpeed:
    """Exact limit speed of the crawl gait for this robot, swing laws and clearance.

    ``gait.v`` is used only to express the limiting instant in seconds when
    the limit speed is zero.  ``lateral=True`` models lateral friction, which
    changes the normal forces (the friction-split criterion does not).
    """
    check_robot_and_gait(robot, gait)
    lateral = flag("lateral", lateral)
    if not gait.periodic:
        raise ValueError(f"limit_speed needs a constant speed (Gait.a = 0), got a = {gait.a:g} m/s^2")
    parts = NormalForceParts(robot, gait, lateral)
    check_reachable(robot, parts.plans[0])  # slider positions at a gait fraction do not depend on v
    within = np.linspace(0.0, 1.0, SAMPLES_PER_PHASE)  # both ends of every phase
    phase = np.repeat(np.arange(4, dtype=np.int8), within.size)
    fraction = np.tile(within, 4)
    n0, n2, support = parts(phase, fraction)
    speed = np.where(support, parts.critical_speed(n0, n2), np.inf).reshape(4, 4, within.size)  # leg, phase, sample

    # Statically infeasible anywhere: the limit is zero.
    if np.any(speed == -1.0):
        leg, p, k = np.argwhere(speed == -1.0)[0]
        return _result(
            robot, gait, 0.0, leg, p, within[k], f"{LEGS[leg]} would need a negative normal force even at rest"
        )

    candidates = []  # (speed, leg, phase, fraction in phase)
    # Unloaded phase ends: one-sided limits, all in one evaluation.
    ends = [(leg, p, k) for leg, p, k in np.argwhere(np.isnan(speed)) if k in (0, within.size - 1)]
    if ends:
        candidates += _boundary_limits(parts, ends, within)
    # Interior: refine the brackets of the sampled minima that may hold the infimum.
    sampled = np.where(np.isnan(speed), np.inf, speed)
    best_sampled = min([np.min(sampled)] + [c[0] for c in candidates])
    if np.isfinite(best_sampled):
        brackets = []
        for leg in range(4):
            for p in range(4):
                k = int(np.argmin(sampled[leg, p]))
                if sampled[leg, p, k] <= REFINE_MARGIN * best_sampled:
                    brackets.append(
                        [
                            leg,
                            p,
                            within[max(k - 1, 0)],
                            within[min(k + 1, within.size - 1)],
                            sampled[leg, p, k],
                            within[k],
                        ]
                    )
        if brackets:
            candidates += _refine(parts, brackets)
    if not candidates:
        return LimitSpeed(
            math.inf,
            "",
            math.nan,
            -1,
            math.nan,
            gait.swing_z,
            gait.clearance,
            "no support foot is ever pulled off the ground",
            gait.swing_x,
        )
    # Ties within rounding (the paper's robot is symmetric) go to the lowest leg, then the earliest instant.
    best = min(c[0] for c in candidates)
    tied = [c for c in candidates if c[0] <= best + TIE * max(abs(best), 1e-300)]
    value, leg, p, at = min(tied, key=lambda c: (c[1], c[2], c[3]))
    value = min(value, best)
    value = max(value, 0.0)
    if at < 1e-6:
        moment = "just after its touch-down"
    elif at > 1.0 - 1e-6:
        moment = "just before its lift-off"
    else:
        moment = "during its support"
    if value == 0.0:
        reason = f"{LEGS[leg]} is pulled off the ground {moment} at any speed"
    else:
        reason = f"the normal force of {LEGS[leg]} reaches zero {moment}"
    return _result(robot, gait, value, leg, p, at, reason)


def _result(robot, gait, v, leg, p, at, reason) -> LimitSpeed:
    at_speed = v if v > 0 else gait.v
    T = phase_step(robot) / at_speed  # eq 12 at constant speed
    return LimitSpeed(
        v=float(v),
        leg=LEGS[int(leg)],
        t=float((p + at) * T),
        phase=int(p),
        fraction=float((p + at) / 4.0),
        swing_z=gait.swing_z,
        clearance=gait.clearance,
        reason=reason,
        swing_x=gait.swing_x,
    )


def _refine(parts: NormalForceParts, brackets) -> list:
    """Shrink every bracket around its minimum, all brackets in one evaluation per round."""
    for _ in range(REFINE_ROUNDS):
        phase = np.concatenate([np.full(REFINE_SAMPLES, b[1], dtype=np.int8) for b in brackets])
        fraction = np.concatenate([np.linspace(b[2], b[3], REFINE_SAMPLES) for b in brackets])
        n0, n2, _ = parts(phase, fraction)
        speed = parts.critical_speed(n0, n2)
        for index, bracket in enumerate(brackets):
            leg = bracket[0]
            rows = slice(index * REFINE_SAMPLES, (index + 1) * REFINE_SAMPLES)
            trial = np.where(np.isnan(speed[leg, rows]), np.inf, speed[leg, rows])
            j = int(np.argmin(trial))
            if trial[j] <= bracket[4]:
                bracket[4], bracket[5] = float(trial[j]), float(fraction[rows][j])
            step = (bracket[3] - bracket[2]) / (REFINE_SAMPLES - 1)
            bracket[2], bracket[3] = max(bracket[5] - step, 0.0), min(bracket[5] + step, 1.0)
    return [(b[4], b[0], b[1], b[5]) for b in brackets]


def _boundary_limits(parts: NormalForceParts, ends, within) -> list:
    """lim sqrt(N0 / -N2) at phase ends where both vanish (Richardson on the slopes)."""
    offsets = np.array([1e-4, 2e-4])
    phase, fraction = [], []
    for _, p, k in ends:
        sign = 1.0 if k == 0 else -1.0
        phase += [p, p]
        fraction += list(within[k] + sign * offsets)
    n0, n2, _ = parts(np.array(phase, dtype=np.int8), np.array(fraction))
    limits = []
    tiny = UNLOADED * parts.scale * offsets[0]
    for index, (leg, p, k) in enumerate(ends):
        a, b = 2 * index, 2 * index + 1
        # N0 and N2 vanish at the end: N = slope * offset + O(offset^2).
        slope0 = 2.0 * n0[leg, a] - 0.5 * n0[leg, b]
        slope2 = 2.0 * n2[leg, a] - 0.5 * n2[leg, b]
        if slope0 < -tiny:
            limits.append((0.0, leg, p, within[k]))  # loads negatively even at rest
        elif slope2 < -tiny:
            limits.append((math.sqrt(max(slope0, 0.0) / -slope2), leg, p, within[k]))
    return limits
