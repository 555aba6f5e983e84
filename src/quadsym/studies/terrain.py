"""The steepest slope a gait can walk (docs/model.md, "The limit slope").

On a slope the robot needs friction to hold it and a normal force at every support
foot.  At each instant the slopes at which some split keeps every support foot at
N >= 0 and |F| <= mu N end at an angle found in closed form from the structure of
the forces (``kernels.slope_limit``); the least over the period is the limit, which
is reported as the scan and bisection of a search to ``tolerance`` would find it.
"""

from __future__ import annotations

import dataclasses
import math
import warnings
from dataclasses import dataclass

from quadsym.dynamics.api import GaitWarning, solve
from quadsym.dynamics.engine import check_robot_and_gait, public_entry
from quadsym.dynamics.jit import announce_compilation, mark_compiled
from quadsym.dynamics.kernels.cases import SAMPLES
from quadsym.dynamics.kernels.slope_limit import STEEPEST, TIPPING, gravity_variants, slope_limit
from quadsym.dynamics.legs import leg_geometry, leg_weights
from quadsym.model.gait import PAPER_DUTY, Gait, schedule
from quadsym.model.inputs import choice, real
from quadsym.model.robot import LEGS, Robot

# The scan from flat ground in steps of this slope [rad] before the bisection.
SCAN_STEP = 0.02


@dataclass(frozen=True)
class LimitSlope:
    """The steepest slope and how it binds.

    slope: signed [rad], > 0 uphill (direction "up"), < 0 downhill; 0 when the gait
    cannot stand on any slope in that direction.  leg: the foot where it binds; t
    [s]: the instant; reason: "friction" (the foot needs more than mu) or "tipping"
    (a support foot is pulled off whatever the split), "speed" (the slope is 0 because
    gait.v is above the gait's limit speed on flat ground at that mu; leg and t are then
    where that limit binds), or "none" when the gait walks up to STEEPEST (80 deg); mu:
    the friction coefficient (inf: unbounded); v: the gait's speed [m/s].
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

    def __repr__(self) -> str:
        friction = "unbounded friction" if math.isinf(self.mu) else f"mu = {self.mu:g}"
        where = f", binds at {self.leg}, t = {self.t:.4g} s" if self.leg else ""
        return (
            f"LimitSlope({self.direction} {abs(self.degrees):.4f} deg = {self.slope:.6g} rad at {friction} "
            f"and v = {self.v:g} m/s: {self.reason}{where})"
        )


@public_entry
def limit_slope(
    robot: Robot, gait: Gait, mu: float | None = 0.5, direction: str = "up", tolerance: float = 1e-7
) -> LimitSlope:
    """Steepest slope [rad] at which some split keeps every support foot at N >= 0 and
    |F| <= mu N at every instant of the gait, walking uphill or downhill at gait.v
    (gait.slope is replaced; the gait must be flat across, bank = 0).  mu=None:
    unbounded friction, where only a foot pulled off limits the slope.

    At each instant the limit is exact (``kernels.slope_limit``).  Every part of every
    phase (the swing, and four feet down) is sampled from end to end, both one-sided
    ends included (the forces jump at lift-off and touch-down, and the worst instant
    is often there), and refined around each part's least limit; within a part the
    forces are smooth in time.  The slope is reported to ``tolerance`` [rad] as a
    scan from flat ground in steps of SCAN_STEP (the first slope that fails) and a
    bisection find it: the largest slope they pass.
    """
    return limit_slopes(robot, gait, [mu], direction, tolerance)[0]


# The most friction coefficients one limit_slopes call takes (10 to 40 ms each).
MAX_FRICTION_COEFFICIENTS = 10_000


def limit_slopes(robot: Robot, gait: Gait, mus, direction: str = "up", tolerance: float = 1e-7) -> list:
    """``limit_slope`` at each friction coefficient in ``mus`` (the input checks and
    the robot's terms once for all of them; at most MAX_FRICTION_COEFFICIENTS)."""
    check_robot_and_gait(robot, gait, "limit_slope")
    if hasattr(mus, "__len__") and len(mus) > MAX_FRICTION_COEFFICIENTS:
        raise ValueError(f"mus holds {len(mus):,} friction coefficients; at most {MAX_FRICTION_COEFFICIENTS:,}")
    mus = [math.inf if mu is None else real("mu", mu) for mu in mus]
    for mu in mus:
        if not mu >= 0.0:
            raise ValueError(f"mu must be >= 0 (the friction coefficient) or None (unbounded), got {mu!r}")
    choice("direction", direction, ("up", "down"))
    tolerance = real("tolerance", tolerance)
    if not 0.0 < tolerance <= 0.01:
        raise ValueError(f"tolerance must lie within (0, 0.01] rad, got {tolerance!r}")
    if not gait.periodic:
        raise ValueError(f"limit_slope needs a constant speed (Gait.a = 0), got a = {gait.a:g} m/s^2")
    if gait.bank != 0.0:
        raise ValueError(f"limit_slope walks straight up or down: Gait.bank must be 0, got {gait.bank!r}")
    flat = dataclasses.replace(gait, slope=0.0)
    with warnings.catch_warnings():  # every input check, errors in words
        warnings.simplefilter("ignore", GaitWarning)
        solve(robot, flat, [0.0])
    laws = schedule(robot, flat).laws
    samples = SAMPLES[0] if gait.duty == PAPER_DUTY else SAMPLES[1]
    terms = gravity_variants(
        leg_geometry(robot).copy(),
        lambda along, down: leg_weights(robot, along, (down, 0.0)),
        robot.m,
        robot.total_mass,
        robot.g,
    )
    sign = 1.0 if direction == "up" else -1.0
    announce_compilation("limit_slope")
    results = []
    for mu in mus:
        alpha, leg, t, kind = slope_limit(samples, laws, terms, mu, sign)
        results.append(_searched(alpha, (leg, t, "tipping" if kind == TIPPING else "friction"), mu, sign, tolerance))
    mark_compiled("limit_slope")
    return [
        _result(slope, _cause(robot, flat, slope, failure, mu), mu, direction, gait)
        for (slope, failure), mu in zip(results, mus)
    ]


def _cause(robot: Robot, flat: Gait, slope: float, failure: tuple, mu: float) -> tuple:
    """The failure of a limit slope of zero, with its real cause: where the gait's speed
    is above its limit speed on flat ground (at that mu), no slope is walked because
    flat ground is not, and the reason is "speed"."""
    from quadsym.studies.limit import limit_speed

    if slope != 0.0 or failure[2] == "none" or mu == 0.0:
        return failure
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GaitWarning)
        on_flat = limit_speed(robot, flat, mu=None if math.isinf(mu) else mu)
    if on_flat.v < flat.v:
        leg = LEGS.index(on_flat.leg) if on_flat.leg in LEGS else failure[0]
        return leg, on_flat.t, "speed"
    return failure


def _searched(limit: float, failure, mu: float, sign: float, tolerance: float) -> tuple:
    """(slope, failure): the slope that a scan from flat ground in steps of SCAN_STEP
    (the first slope that fails) and a bisection to ``tolerance`` report, for the
    exact limit ``limit`` [rad] (every slope up to it passes, every steeper one fails)."""
    if limit == 0.0:
        return 0.0, failure
    passed, failed = 0.0, None
    angle = SCAN_STEP
    while angle <= STEEPEST:
        if angle > limit:
            failed = angle
            break
        passed, angle = angle, angle + SCAN_STEP
    if failed is None:
        return sign * STEEPEST, (-1, math.nan, "none")
    while failed - passed > tolerance:
        middle = 0.5 * (passed + failed)
        if middle <= limit:
            passed = middle
        else:
            failed = middle
    return (sign * passed if passed else 0.0), failure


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
