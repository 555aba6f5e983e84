"""The exact limit speed of tripod walking (docs/model.md, "Margins and limit speed").

At constant speed every normal force is N = N0 + v^2 N2 at a fixed gait
fraction, and the limit speed is the infimum of sqrt(-N0 / N2) over the
support feet and instants.  The batch kernels compute it (``batch``), one case
here or many in a sweep, with the same compiled code; this module words it.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from quadsym.dynamics import batch, criteria, failures
from quadsym.dynamics import tables as columns
from quadsym.dynamics.criteria import CRITERIA, QUADRATIC
from quadsym.dynamics.engine import DEFAULT_SPLIT, check_bank, check_robot_and_gait, public_entry
from quadsym.dynamics.kernels import cases as cases_kernels
from quadsym.dynamics.split import DEFAULT_CRITERION, DEFAULT_STIFFNESS, Split, chosen_split
from quadsym.dynamics.validation import check_strokes
from quadsym.model.gait import Gait, phase_step
from quadsym.model.inputs import flag
from quadsym.model.robot import LEGS, Robot


@dataclass(frozen=True)
class LimitSpeed:
    """The limit speed and where it binds.

    v: largest speed [m/s] with every support normal force >= 0 (0 when none); with
    four feet down, the largest at which some split keeps all four N >= 0;
    leg: the limiting leg, "B1".."B4" (with four feet down the support polygon's edge
    the centre of pressure reaches, e.g. "B1-B2"); phase: its phase index 0..3;
    fraction: the limiting instant as a fraction of the period (speed independent);
    t: that instant in seconds at speed v (at the gait's own speed when v = 0);
    reason: how the limit binds, in words; swing_x: the horizontal swing law;
    mu: the feet's friction coefficient the limit honours (None: unbounded friction,
    the limit of the normal forces alone).  Over stepped ground the limit covers the
    whole crossing: where the crossing binds, X is the body's world position there and
    t the instant at speed v (phase and fraction as the period's); where the flat ground
    before and after it binds, the flat limit's fields.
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
    mu: float | None = None
    X: float = math.nan  # over stepped ground: the body's world position at the limiting instant [m]


@public_entry
def limit_speed(
    robot: Robot,
    gait: Gait,
    lateral: bool = False,
    mu: float | None = None,
    split: Split | None = None,
    *,
    criterion: str = DEFAULT_CRITERION,
    stiffness: tuple = DEFAULT_STIFFNESS,
    any_split: bool = False,
) -> LimitSpeed:
    """Exact limit speed of the crawl gait for this robot, swing laws and clearance.

    ``gait.v`` is used only to express the limiting instant in seconds when
    the limit speed is zero.  ``lateral=True`` models lateral friction, which
    changes the normal forces (the friction-split criterion does not).

    ``mu``, the feet's friction coefficient: the speed above which some instant has
    no split with every support foot inside its friction cone |F| <= mu N (and so
    N >= 0); the criterion does not matter.  At each instant, as a fraction of the
    period, the forces are affine in v^2, so the speeds some split can walk form one
    interval whose ends a small linear programme gives exactly; the least upper end
    over the period is sampled and refined as the limit of the normal forces is.
    ``split=quadsym.Split(...)`` gives lateral and mu as one value.

    Over stepped ground the feet stand at different heights and N depends on the split:
    the limit is that of the criterion's own split (``criterion``, ``stiffness``, or
    ``split``'s), whose N = N0 + v^2 N2 at each body position (SPEC section 9), with four
    feet down any split's as on flat ground.  ``any_split=True`` gives instead the
    largest speed at which some split keeps every support foot down, the limit of what
    any controller could walk (at least the criterion's; the one friction-ratio, which
    is not quadratic, and a finite mu always take).
    """
    check_robot_and_gait(robot, gait)
    chosen = chosen_split(split, criterion, stiffness, lateral, mu)
    any_split = flag("any_split", any_split)
    lateral = chosen.lateral
    if gait.stepped:
        return stepped_limit_speed(robot, gait, chosen, any_split)
    if not gait.periodic:
        raise ValueError(f"limit_speed needs a constant speed (Gait.a = 0), got a = {gait.a:g} m/s^2")
    check_bank(gait.bank, lateral)
    check_strokes(robot, gait, None)
    mu = math.inf if chosen.mu is None else chosen.mu
    table, failure = batch.limits(batch.designs(robot, gait), limit_split(lateral, mu), threads=1)
    if failure[0, columns.F_STATUS] != 0:
        raise ValueError(failures.failure_message(failure[0], robot, gait))
    return limit_result(table[0], robot, gait, chosen.mu)


def limit_split(lateral: bool, mu: float = math.inf):
    """The normal forces depend on lateral friction only, not on the split criterion;
    with a finite mu the limit honours the friction cones too (any split may be taken).
    Not offered with lateral friction and mu: the limit's vertices would need the
    pyramids' faces over six free directions."""
    if lateral and mu < math.inf:
        raise ValueError(
            "the limit speed with mu and lateral friction is not available (nor sweeps or optimize, which "
            "need it): pass mu=None for the limit of the normal forces, or lateral=False"
        )
    return DEFAULT_SPLIT._replace(criterion=criteria.NORMAL_FORCES_ONLY, lateral=lateral, mu=float(mu))


def limit_result(row: np.ndarray, robot: Robot, gait: Gait, mu: float | None = None) -> LimitSpeed:
    """A row of the batch kernels' limit table as a LimitSpeed, the reason in words."""
    mu = None if mu is None or math.isinf(mu) else float(mu)
    result = _limit_result(row, robot, gait, mu)
    return dataclasses.replace(result, mu=mu) if mu is not None else result


def _limit_result(row: np.ndarray, robot: Robot, gait: Gait, mu) -> LimitSpeed:
    kind = int(row[columns.L_KIND])
    if kind == columns.NO_LIMIT:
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
    value, leg, p, at = (
        float(row[columns.L_V]),
        int(row[columns.L_LEG]),
        int(row[columns.L_PHASE]),
        float(row[columns.L_AT]),
    )
    if kind in (columns.FRICTION_AT_REST, columns.FRICTION_BINDS):
        return _friction_result(robot, gait, value, leg, p, at, kind == columns.FRICTION_AT_REST, mu)
    if gait.four_feet and at >= 4.0 * (1.0 - gait.duty):  # four feet down: leg is an edge
        return _edge_result(robot, gait, value, leg, p, at, kind == columns.NEGATIVE_AT_REST)
    if kind == columns.NEGATIVE_AT_REST:
        return _result(robot, gait, 0.0, leg, p, at, f"{LEGS[leg]} would need a negative normal force even at rest")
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


def _friction_result(robot, gait, v, leg, p, at, at_rest: bool, mu) -> LimitSpeed:
    """A limit where no split keeps a support foot inside its friction cone."""
    cause = f"no split keeps {LEGS[leg]} inside the friction cone mu = {mu:g}"
    reason = f"{cause} even at rest" if at_rest else f"above it {cause}"
    if gait.four_feet and not at_rest:
        reason += " with four feet down" if at >= 4.0 * (1.0 - gait.duty) else " with three feet down"
    return _result(robot, gait, 0.0 if at_rest else v, leg, p, at, reason)


def _edge_result(robot, gait, v, edge, p, at, at_rest: bool) -> LimitSpeed:
    """A limit that binds with four feet down: no split keeps every foot loaded once
    the centre of pressure crosses an edge of the support polygon."""
    name = cases_kernels.EDGE_NAMES[edge]
    if at_rest:
        reason = f"with four feet down, no split keeps every foot on the ground even at rest ({name} edge)"
    elif v == 0.0:
        reason = f"with four feet down, no split keeps every foot on the ground at any speed ({name} edge)"
    else:
        reason = f"with four feet down, the centre of pressure reaches the {name} edge of the support polygon"
    first, second = cases_kernels.EDGES[edge]
    return _result(robot, gait, 0.0 if at_rest else v, f"{LEGS[first]}-{LEGS[second]}", p, at, reason)


def _result(robot, gait, v, leg, p, at, reason) -> LimitSpeed:
    at_speed = v if v > 0 else gait.v
    T = phase_step(robot, gait.duty) / at_speed  # eq 12 at constant speed
    return LimitSpeed(
        v=float(v),
        leg=leg if isinstance(leg, str) else LEGS[int(leg)],
        t=float((p + at) * T),
        phase=int(p),
        fraction=float((p + at) / 4.0),
        swing_z=gait.swing_z,
        clearance=gait.clearance,
        reason=reason,
        swing_x=gait.swing_x,
    )


def stepped_limit_speed(robot: Robot, gait: Gait, chosen: Split, any_split: bool = False) -> LimitSpeed:
    """The limit over stepped ground: the lower of flat ground's (before and after the
    crossing) and the crossing's own, at which the criterion's split (or with
    ``any_split``, or mu, some split) keeps every support foot down (inside its cone
    with mu) at every instant (``studies.crossing``)."""
    from quadsym.studies.crossing import crossing_limit

    if chosen.lateral:
        raise ValueError(
            "the limit speed over stepped ground is not available with lateral friction: pass lateral=False"
        )
    check_strokes(robot, gait, None)
    flat = limit_speed(robot, dataclasses.replace(gait, ground=None), mu=chosen.mu)
    mu = math.inf if chosen.mu is None else chosen.mu
    own = not any_split and chosen.mu is None and bool(QUADRATIC[CRITERIA[chosen.criterion]])
    crossing = crossing_limit(robot, gait, mu, chosen if own else None)
    if crossing.v >= flat.v:
        return flat
    cone = f"inside the friction cone mu = {mu:g}" if chosen.mu is not None else "on the ground"
    where = f"over the stepped ground (body at X = {crossing.X:.4g} m)"
    keeper = f"the {chosen.criterion} split" if own else "no split"
    if crossing.at_rest and own:
        reason = f"{keeper} pulls {crossing.leg} off the ground {where} even at rest"
    elif crossing.at_rest:
        reason = f"no split keeps every support foot {cone} {where} even at rest ({crossing.leg})"
    elif own:
        reason = f"above it {keeper} pulls {crossing.leg} off the ground {where}"
    else:
        reason = f"above it no split keeps {crossing.leg} {cone} {where}"
    if crossing.at_rest and not gait.four_feet:
        reason += ": at duty 3/4 the foot landing at a diagonal transition is unloaded; use duty > 0.75"
    at_speed = crossing.v if crossing.v > 0 else gait.v
    t = crossing.X / at_speed
    T = phase_step(robot, gait.duty) / at_speed
    phase = math.floor(t / T + 1e-9)
    return LimitSpeed(
        v=float(crossing.v),
        leg=crossing.leg,
        t=float(t),
        phase=int(phase % 4),
        fraction=float((t / (4.0 * T)) % 1.0),
        swing_z=gait.swing_z,
        clearance=gait.clearance,
        reason=reason,
        swing_x=gait.swing_x,
        mu=chosen.mu,
        X=float(crossing.X),
    )
