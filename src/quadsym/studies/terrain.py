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
from dataclasses import dataclass

from quadsym.dynamics.engine import check_robot_and_gait, public_entry
from quadsym.model.gait import Gait
from quadsym.model.inputs import choice, real
from quadsym.model.robot import LEGS, Robot
from quadsym.studies.friction_need import FrictionNeed

# The scan from flat ground in steps of this slope [rad] before the bisection.
SCAN_STEP = 0.02
# The steepest slope looked at [rad]: beyond about 80 deg no crawl can stand.
STEEPEST = 1.4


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
    phase (the swing, and four feet down) is sampled friction_need.SAMPLES_PER_SEGMENT times from
    end to end, both one-sided ends included (the forces jump at lift-off and
    touch-down, and the worst instant is often there); within a part the forces are
    smooth in time (the slider laws are polynomials and sinusoids of low degree), so
    a maximum between samples lies next to the largest sample, and every sampled need
    within friction_need.REFINE_WITHIN of its limit is refined between its neighbours to rounding.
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


class _SlopeCheck:
    """A FrictionNeed per slope a search visits, kept for the next mu."""

    def __init__(self, robot: Robot, gait: Gait):
        self.robot, self.gait = robot, gait
        self._needs = {}

    def violation(self, slope: float, mu: float):
        if slope not in self._needs:
            self._needs[slope] = FrictionNeed(self.robot, dataclasses.replace(self.gait, slope=slope))
        return self._needs[slope].violation(mu)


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
