"""The steepest slope a gait can walk (docs/model.md, "The limit slope").

On a slope the robot needs friction to hold it and a normal force at every support
foot.  At each instant the least friction coefficient any split of the forces needs
is what the friction-ratio criterion gives (exactly, with three feet down or four);
``limit_slope`` finds the steepest slope at which that need stays within mu and no
support foot is pulled off, at every instant of the gait.
"""

from __future__ import annotations

import dataclasses
import math
import warnings
from dataclasses import dataclass

import numpy as np

from quadsym.dynamics.api import GaitWarning, solve
from quadsym.dynamics.criteria import FRICTION_RATIO
from quadsym.dynamics.engine import DEFAULT_SPLIT, check_robot_and_gait, public_entry, raise_on_status, resolve
from quadsym.dynamics.kernels.split_three import friction_ratios
from quadsym.dynamics.validation import phase_points
from quadsym.model.gait import Gait, schedule
from quadsym.model.inputs import choice, real
from quadsym.model.robot import LEGS, Robot

# Samples per part of a phase (the swing, and four feet down), both ends included.
SAMPLES_PER_SEGMENT = 65
# A sampled need within this fraction of its limit is refined between its neighbours.
REFINE_WITHIN = 0.05
# The scan from flat ground in steps of this slope [rad] before the bisection.
SCAN_STEP = 0.02
# The steepest slope looked at [rad]: beyond about 80 deg no crawl can stand.
STEEPEST = 1.4
FRICTION_RATIO_SPLIT = DEFAULT_SPLIT._replace(criterion=FRICTION_RATIO)
# How close to a phase end the one-sided end samples sit (a fraction of a phase).
END_OFFSET = 1e-8


@dataclass(frozen=True)
class LimitSlope:
    """The steepest slope and how it binds.

    slope: signed [rad], > 0 uphill (direction "up"), < 0 downhill; 0 when the gait
    cannot stand on any slope in that direction.  leg: the foot where it binds; t
    [s]: the instant; reason: "friction" (the foot needs more than mu) or "tipping"
    (a support foot is pulled off whatever the split), or "none" when the gait walks
    up to STEEPEST (80 deg); mu: the friction coefficient; v: the gait's speed [m/s].
    """

    slope: float
    leg: str
    t: float
    reason: str
    mu: float
    direction: str
    v: float

    @property
    def degrees(self) -> float:
        return math.degrees(self.slope)


@public_entry
def limit_slope(
    robot: Robot, gait: Gait, mu: float = 0.5, direction: str = "up", tolerance: float = 1e-7
) -> LimitSlope:
    """Steepest slope [rad] at which some split keeps every support foot at N >= 0 and
    |F| <= mu N at every instant of the gait, walking uphill or downhill at gait.v
    (gait.slope is replaced; the gait must be flat across, bank = 0).

    The slope is found to ``tolerance`` [rad] by bisection, after a scan from flat
    ground in steps of SCAN_STEP (the first slope that fails, not a later one).  At
    each slope the inner check does not miss a short violation: every part of every
    phase (the swing, and four feet down) is sampled SAMPLES_PER_SEGMENT times from
    end to end, both one-sided ends included (the forces jump at lift-off and
    touch-down, and the worst instant is often there); within a part the forces are
    smooth in time (the slider laws are polynomials and sinusoids of low degree), so
    a maximum between samples lies next to the largest sample, and every sampled need
    within REFINE_WITHIN of its limit is refined between its neighbours to rounding.
    """
    return limit_slopes(robot, gait, [mu], direction, tolerance)[0]


def limit_slopes(robot: Robot, gait: Gait, mus, direction: str = "up", tolerance: float = 1e-7) -> list:
    """``limit_slope`` at each friction coefficient in ``mus``: the slopes a search
    visits are evaluated once for all of them."""
    check_robot_and_gait(robot, gait)
    mus = [real("mu", mu) for mu in mus]
    for mu in mus:
        if not mu >= 0.0:
            raise ValueError(f"mu must be >= 0 (the friction coefficient), got {mu!r}")
    choice("direction", direction, ("up", "down"))
    tolerance = real("tolerance", tolerance)
    if not 0.0 < tolerance <= 0.01:
        raise ValueError(f"tolerance must lie within (0, 0.01] rad, got {tolerance!r}")
    if not gait.periodic:
        raise ValueError(f"limit_slope needs a constant speed (Gait.a = 0), got a = {gait.a:g} m/s^2")
    if gait.bank != 0.0:
        raise ValueError(f"limit_slope walks straight up or down: Gait.bank must be 0, got {gait.bank!r}")
    check = _SlopeCheck(robot, gait)
    return [_search(check, mu, 1.0 if direction == "up" else -1.0, tolerance, direction) for mu in mus]


def _search(check, mu: float, sign: float, tolerance: float, direction: str) -> LimitSlope:
    """The scan from flat ground, then the bisection."""
    failure = check.violation(0.0, mu)
    if failure is not None:
        return _result(0.0, failure, mu, direction, check.gait)
    passed, failed = 0.0, None
    angle = SCAN_STEP
    while angle <= STEEPEST:
        failure = check.violation(sign * angle, mu)
        if failure is not None:
            failed = angle
            break
        passed, angle = angle, angle + SCAN_STEP
    if failed is None:
        return _result(sign * STEEPEST, (-1, math.nan, "none"), mu, direction, check.gait)
    while failed - passed > tolerance:
        middle = 0.5 * (passed + failed)
        found = check.violation(sign * middle, mu)
        if found is None:
            passed = middle
        else:
            failed, failure = middle, found
    return _result(sign * passed if passed else 0.0, failure, mu, direction, check.gait)


def _result(slope, failure, mu, direction, gait) -> LimitSlope:
    leg, t, reason = failure
    return LimitSlope(
        slope=float(slope),
        leg=LEGS[leg] if leg >= 0 else "",
        t=float(t),
        reason=reason,
        mu=float(mu),
        direction=direction,
        v=gait.v,
    )


class _SlopeCheck:
    """Whether a slope fails, and where: the sampled and refined worst instants."""

    def __init__(self, robot: Robot, gait: Gait):
        self.robot, self.gait = robot, gait
        self.weight = robot.total_mass * robot.g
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
        self._plans = {}
        self._sampled = {}  # slope -> the sampled measures
        self._refinements = {}  # (slope, segment, kind) -> (value, t) of the refined maximum

    def _measures_at(self, slope: float, t) -> tuple:
        """``_measures`` at times t: the first time at a slope through ``solve`` (every
        input check, errors in words), then straight through the solver."""
        if slope not in self._plans:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", GaitWarning)
                solve(self.robot, dataclasses.replace(self.gait, slope=slope), t[:1], criterion="friction-ratio")
            self._plans = {slope: schedule(self.robot, dataclasses.replace(self.gait, slope=slope))}
        t = np.asarray(t, dtype=np.float64)
        plan = self._plans[slope]
        phase, since, _ = phase_points(plan, t)
        forces = resolve(self.robot, plan, phase, since, FRICTION_RATIO_SPLIT)
        raise_on_status(forces, t, self.robot, plan, self.gait)
        ratio, _ = np.empty_like(forces.normal), np.empty(t.size)
        small = 1e-9 * self.weight
        friction_ratios(forces.normal, forces.friction, forces.friction_y, forces.support, small, ratio, _)
        return self._measures(forces.support, ratio, forces.normal)

    def _measures(self, support, ratio, normal) -> tuple:
        """(need, leg) and (pull, leg) per point: the largest |F|/N over the support feet,
        and the smallest N as a fraction of the weight, negated."""
        ratio = np.where(support, ratio, -np.inf)
        normal = np.where(support, normal, np.inf)
        return (
            (np.max(ratio, axis=0), np.argmax(ratio, axis=0)),
            (-np.min(normal, axis=0) / self.weight, np.argmin(normal, axis=0)),
        )

    def violation(self, slope: float, mu: float):
        """None where the slope can be walked, else (leg, t, reason) of the worst failure."""
        if slope not in self._sampled:
            self._sampled[slope] = self._measures_at(slope, self.times)
        measures = self._sampled[slope]
        per = SAMPLES_PER_SEGMENT
        worst = None
        for index, (first, last) in enumerate(self.bounds):
            part = slice(index * per, (index + 1) * per)
            for kind, limit in ((0, mu), (1, 1e-9)):
                values = measures[kind][0][part]
                sample = int(np.argmax(values))
                value, where = values[sample], self.times[part][sample]
                if not value > limit:
                    if value < limit - REFINE_WITHIN * max(limit, 1.0):
                        continue
                    key = (slope, index, kind)
                    if key not in self._refinements:
                        self._refinements[key] = self._refined(slope, kind, first, last, where)
                    value, where = self._refinements[key]
                    if not value > limit:
                        continue
                leg = int(self._measures_at(slope, [where])[kind][1][0])
                excess = (value - limit) / max(limit, 1e-9)
                if worst is None or excess > worst[0]:
                    worst = (excess, (leg, where, ("friction", "tipping")[kind]))
        return None if worst is None else worst[1]

    def _refined(self, slope, kind: int, first, last, where) -> tuple:
        """(value, t) of a measure's maximum between the neighbours of the sample at ``where``."""
        step = (last - first) / (SAMPLES_PER_SEGMENT - 1)
        low, high = max(first, where - step), min(last, where + step)

        import scipy.optimize  # here, not at import: quadsym's import stays light

        def negated(t):
            return -self._measures_at(slope, [t])[kind][0][0]

        found = scipy.optimize.minimize_scalar(
            negated, bounds=(low, high), method="bounded", options={"xatol": 1e-10 * step}
        )
        return max((-found.fun, found.x), (-negated(where), where))
