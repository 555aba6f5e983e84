"""An independent check of the limits with friction: the least friction coefficient a
gait needs, and where no split can keep a foot on the ground, from solves.

At each instant the least mu any split needs is what the friction-ratio criterion
gives (exactly, with three feet down or four).  ``FrictionNeed`` samples one gait's
period so that no short violation is missed, and refines the samples near a limit;
the tests bisect over speeds and slopes with it, against ``limit_speed(mu=...)`` and
``limit_slope``, which find their limits from the structure of the forces instead.
"""

from __future__ import annotations

import warnings

import numpy as np

from quadsym.dynamics.api import GaitWarning, solve
from quadsym.dynamics.criteria import FRICTION_RATIO
from quadsym.dynamics.engine import DEFAULT_SPLIT, raise_on_status, resolve
from quadsym.dynamics.kernels.split_three import friction_ratios
from quadsym.dynamics.validation import phase_points
from quadsym.model.gait import Gait, schedule
from quadsym.model.robot import Robot

# Samples per part of a phase (the swing, and four feet down), both ends included.
SAMPLES_PER_SEGMENT = 65
# A sampled need within this fraction of its limit is refined between its neighbours.
REFINE_WITHIN = 0.05
FRICTION_RATIO_SPLIT = DEFAULT_SPLIT._replace(criterion=FRICTION_RATIO)
# How close to a phase end the one-sided end samples sit (a fraction of a phase).
END_OFFSET = 1e-8
FRICTION, TIPPING = range(2)
REASONS = ("friction", "tipping")


class FrictionNeed:
    """Whether one gait (its slope and speed included) can be walked with feet of
    friction coefficient mu, and where it fails: the sampled and refined worst instants.

    Every part of every phase (the swing, and four feet down) is sampled
    SAMPLES_PER_SEGMENT times from end to end, both one-sided ends included (the
    forces jump at lift-off and touch-down, and the worst instant is often there);
    within a part the forces are smooth in time (the slider laws are polynomials and
    sinusoids of low degree), so a maximum between samples lies next to the largest
    sample, and every sampled need within REFINE_WITHIN of its limit is refined
    between its neighbours to rounding.
    """

    def __init__(self, robot: Robot, gait: Gait):
        self.robot, self.gait = robot, gait
        self.weight = robot.total_mass * robot.g
        with warnings.catch_warnings():  # every input check, errors in words
            warnings.simplefilter("ignore", GaitWarning)
            solve(robot, gait, [0.0], criterion="friction-ratio")
        self.plan = schedule(robot, gait)
        tau = robot.k * robot.l / (gait.duty * gait.v)
        quarter, swing = tau / 4.0, (1.0 - gait.duty) * tau
        within = np.linspace(0.0, 1.0, SAMPLES_PER_SEGMENT)
        segments = [(0.0, swing)] + ([(swing, quarter)] if gait.four_feet else [])
        times, bounds = [], []
        for phase in range(4):
            for start, stop in segments:
                first = phase * quarter + start
                last = phase * quarter + stop - END_OFFSET * quarter  # the one-sided end
                times.append(first + within * (last - first))
                bounds.append((first, last))
        self.times, self.bounds = np.concatenate(times), bounds
        self.sampled = self.measures_at(self.times)
        self._refinements = {}  # (segment, kind) -> (value, t) of the refined maximum

    def measures_at(self, t) -> tuple:
        """(need, leg) and (pull, leg) per time: the largest |F|/N over the support feet
        under the split that needs the least, and the smallest N as a fraction of the
        weight, negated."""
        t = np.asarray(t, dtype=np.float64)
        phase, since, _ = phase_points(self.plan, t)
        forces = resolve(self.robot, self.plan, phase, since, FRICTION_RATIO_SPLIT)
        raise_on_status(forces, t, self.robot, self.plan, self.gait)
        ratio, smallest = np.empty_like(forces.normal), np.empty(t.size)
        small = 1e-9 * self.weight
        friction_ratios(forces.normal, forces.friction, forces.friction_y, forces.support, small, ratio, smallest)
        ratio = np.where(forces.support, ratio, -np.inf)
        normal = np.where(forces.support, forces.normal, np.inf)
        return (
            (np.max(ratio, axis=0), np.argmax(ratio, axis=0)),
            (-np.min(normal, axis=0) / self.weight, np.argmin(normal, axis=0)),
        )

    def violation(self, mu: float):
        """None where the gait can be walked at mu, else (leg, t, reason) of the worst
        failure: "friction" (a foot needs more than mu) or "tipping" (a support foot is
        pulled off whatever the split)."""
        per = SAMPLES_PER_SEGMENT
        worst = None
        for index, (first, last) in enumerate(self.bounds):
            part = slice(index * per, (index + 1) * per)
            for kind, limit in ((FRICTION, mu), (TIPPING, 1e-9)):
                values = self.sampled[kind][0][part]
                sample = int(np.argmax(values))
                value, where = values[sample], self.times[part][sample]
                if not value > limit:
                    if value < limit - REFINE_WITHIN * max(limit, 1.0):
                        continue
                    key = (index, kind)
                    if key not in self._refinements:
                        self._refinements[key] = self._refined(kind, first, last, where)
                    value, where = self._refinements[key]
                    if not value > limit:
                        continue
                leg = int(self.measures_at([where])[kind][1][0])
                excess = (value - limit) / max(limit, 1e-9)
                if worst is None or excess > worst[0]:
                    worst = (excess, (leg, where, REASONS[kind]))
        return None if worst is None else worst[1]

    def _refined(self, kind: int, first, last, where) -> tuple:
        """(value, t) of a measure's maximum between the neighbours of the sample at ``where``."""
        step = (last - first) / (SAMPLES_PER_SEGMENT - 1)
        low, high = max(first, where - step), min(last, where + step)

        import scipy.optimize  # here, not at import: quadsym's import stays light

        def negated(t):
            return -self.measures_at([t])[kind][0][0]

        found = scipy.optimize.minimize_scalar(
            negated, bounds=(low, high), method="bounded", options={"xatol": 1e-10 * step}
        )
        return max((-found.fun, found.x), (-negated(where), where))


# The scan of the slope search [rad], its bisection's default tolerance, the steepest slope looked at.
SCAN_STEP, TOLERANCE, STEEPEST = 0.02, 1e-7, 1.4


def searched_limit_slope(robot: Robot, gait: Gait, mu: float, direction: str) -> float:
    """The steepest slope [rad, signed] by a scan from flat ground in steps of SCAN_STEP
    and a bisection to TOLERANCE, judging each slope by the sampled and refined least-mu
    need of its gait (0 when flat ground fails already)."""
    import dataclasses

    sign = 1.0 if direction == "up" else -1.0

    def walks(angle: float) -> bool:
        return FrictionNeed(robot, dataclasses.replace(gait, slope=sign * angle)).violation(mu) is None

    if not walks(0.0):
        return 0.0
    passed, angle = 0.0, SCAN_STEP
    while angle <= STEEPEST and walks(angle):
        passed, angle = angle, angle + SCAN_STEP
    if angle > STEEPEST:
        return sign * STEEPEST
    failed = angle
    while failed - passed > TOLERANCE:
        middle = 0.5 * (passed + failed)
        passed, failed = (middle, failed) if walks(middle) else (passed, middle)
    return sign * passed
