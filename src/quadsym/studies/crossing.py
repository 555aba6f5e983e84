"""Studies over stepped ground (docs/model.md, "Steps and stairs"): the crossing's span,
its limit speed, its motor work, and the highest single step a gait still crosses.

At constant speed every position over stepped ground is a function of the body's world
position X_C alone: rates scale with v and accelerations with v^2, so at each X_C the
whole-robot resultants are affine in w = v^2, and the speeds at which some split keeps
every support foot down (inside its cone with mu) are one interval of w, whose ends a
small linear programme gives exactly (``kernels.friction_limit.speed_interval`` with
every foot at its own height).  Over the crossing the limit is the least upper end,
sampled densely in X_C (both sides of every phase boundary and touch-down) and refined
around the sampled minimum; the flat ground before and after the crossing has flat
ground's limit.
"""

from __future__ import annotations

import dataclasses
import math
import warnings
from dataclasses import dataclass

import numpy as np

from quadsym.dynamics.engine import (
    check_robot_and_gait,
    friction_coefficient,
    ground_terms,
    leg_terms,
    public_entry,
)
from quadsym.dynamics.kernels.cases import REFERENCE_SPEEDS
from quadsym.dynamics.kernels.stepped import stepped_speed_bounds, stepped_whole_robot
from quadsym.dynamics.legs import leg_lift_constants
from quadsym.dynamics.stepped import stepped_motion, swing_clearances
from quadsym.dynamics.validation import phase_points
from quadsym.generated.leg_dynamics import STATE_X, STATE_Z
from quadsym.model.gait import Gait, schedule
from quadsym.model.ground import Ground
from quadsym.model.inputs import choice, real
from quadsym.model.robot import LEGS, Robot

# Samples per phase of the crossing (each side of a boundary sampled too), and the
# refinement around the sampled minimum: rounds, and points per round.
SAMPLES_PER_PHASE = 200
REFINE_ROUNDS = 8
REFINE_POINTS = 16
# The limit step is bisected to this many metres, and looked for up to this rise.
STEP_PRECISION = 1e-5
LARGEST_STEP = 1.0
# Where a step goes when the gait has no ground [m]: past the paper robot's front feet
# (1.02 m ahead at t = 0) and half a ramp, between two of its footholds.
DEFAULT_STEP_AT = 1.55


def crossing_span(robot: Robot, gait: Gait) -> tuple:
    """(X_start, X_end) [m]: body positions before which and after which the ground
    under every foot and the body's height are those of one tread: from a stride and
    half a ramp before the front feet reach the first edge until a stride and half a
    ramp after the rear feet's stances leave the last one."""
    plan = schedule(robot, gait)
    k = plan.laws.ratio
    x_A = np.asarray(robot.x_A)
    rear = plan.laws.rear_end
    front_reach = float(np.max(x_A + k * (rear + robot.l - x_A)))
    rear_reach = float(np.min(x_A + k * (rear - x_A)))
    stride = gait.v * plan.tau
    margin = stride + 0.5 * plan.ramp
    edges = [x for x, rise in gait.ground.steps if rise != 0.0]
    return min(edges) - front_reach - margin, max(edges) - rear_reach + margin


# Samples keep this fraction of a phase from a phase boundary or a touch-down: there a
# just-landed foot's N and its v^2 part vanish together, and their ratio is noise; a
# limit binding there is the slope's, which samples this close give to about 1e-7.
EVENT_GAP = 1e-7


def away_from_events(times: np.ndarray, plan) -> np.ndarray:
    """The times moved, where they lie within EVENT_GAP T of a phase boundary or a
    touch-down within a phase, to EVENT_GAP T from it on the same side."""
    T, swing_T = float(plan.laws.phase_T[0]), float(plan.laws.swing_T[0])
    events = [0.0, swing_T] if plan.four_feet else [0.0]
    gap = EVENT_GAP * T
    moved = np.asarray(times, dtype=np.float64).copy()
    for offset in events:
        nearest = offset + T * np.round((moved - offset) / T)
        close = np.abs(moved - nearest) < gap
        side = np.where(moved >= nearest, 1.0, -1.0)
        moved = np.where(close, nearest + side * gap, moved)
    return moved


def crossing_times(robot: Robot, gait: Gait, per_phase: int = SAMPLES_PER_PHASE) -> np.ndarray:
    """Times at the gait's speed over the crossing: evenly per phase, and both sides of
    every phase boundary and every touch-down within a phase (EVENT_GAP from them)."""
    plan = schedule(robot, gait)
    X_start, X_end = crossing_span(robot, gait)
    T, swing_T = float(plan.laws.phase_T[0]), float(plan.laws.swing_T[0])
    first, last = math.floor(X_start / gait.v / T), math.ceil(X_end / gait.v / T)
    starts = T * np.arange(first, last)
    u = np.linspace(0.0, 1.0, per_phase, endpoint=False)
    times = [(starts[:, None] + T * u).ravel(), starts + T * (1.0 - EVENT_GAP)]
    if plan.four_feet:
        times += [starts + swing_T, starts + swing_T - EVENT_GAP * T]
    return away_from_events(np.sort(np.concatenate(times)), plan)


def speed_bounds(robot: Robot, gait: Gait, times: np.ndarray, mu: float) -> np.ndarray:
    """(3, n): the least and largest v^2 at each instant (as a body position, the times at
    the gait's speed) at which some split keeps every support foot down (inside its cone
    with a finite mu), and the leg whose constraint binds at the largest."""
    results, feet, support = [], np.empty((4, 3, times.size)), np.empty((4, times.size), dtype=np.bool_)
    for speed in REFERENCE_SPEEDS:
        at_speed = dataclasses.replace(gait, v=speed)
        plan = schedule(robot, at_speed)
        phase, since, _ = phase_points(plan, np.ascontiguousarray(times * (gait.v / speed)))
        resultants = np.empty((6, times.size))
        stepped_whole_robot(
            phase,
            since,
            plan.laws,
            leg_terms(robot),
            ground_terms(plan),
            leg_lift_constants(robot).copy(),
            resultants,
            feet,
            support,
        )
        results.append(resultants)
    bounds = np.empty((3, times.size))
    scale = robot.total_mass * robot.g
    stepped_speed_bounds(results[0], results[1], REFERENCE_SPEEDS, feet, support, mu, scale, bounds)
    return bounds


def split_bounds(robot: Robot, gait: Gait, times: np.ndarray, split) -> np.ndarray:
    """speed_bounds under one quadratic criterion's own split (SPEC section 9): at each
    instant, as a body position, that split's normal forces are N = N0 + v^2 N2 (its
    free step is affine in v^2: the criterion's weights scale with v^2 together), so each
    support foot keeps N >= 0 for the w = v^2 of one interval, from N at two speeds.
    Where four feet are down, any split's (speed_bounds), as on flat ground."""
    from quadsym.dynamics.engine import resolve
    from quadsym.dynamics.forces import P_NORMAL

    normals = []
    for speed in REFERENCE_SPEEDS:  # the solver's loop alone: no footholds, warnings or reach test per call
        plan = schedule(robot, dataclasses.replace(gait, v=speed))
        phase, since, _ = phase_points(plan, np.ascontiguousarray(times * (gait.v / speed)))
        forces = resolve(robot, plan, phase, since, split.terms)
        normals.append(forces.per_leg[P_NORMAL])
    support = forces.support
    v1, v2 = REFERENCE_SPEEDS
    slope = (normals[1] - normals[0]) / (v2 * v2 - v1 * v1)  # N2
    rest = normals[0] - v1 * v1 * slope  # N0
    small = UNLOADED * robot.total_mass * robot.g
    with np.errstate(divide="ignore", invalid="ignore"):
        root = -rest / slope
    falling = slope < -small
    high = np.where(falling, root, np.where(rest < -small, -1.0, np.inf))
    low = np.where((slope > small) & (rest < -small), root, 0.0)
    high = np.where(support, high, np.inf)
    low = np.where(support, low, 0.0)
    bounds = np.empty((3, times.size))
    bounds[0], bounds[1] = np.max(low, axis=0), np.min(high, axis=0)
    bounds[2] = np.where(np.isfinite(bounds[1]), np.argmin(high, axis=0), -1)
    four = support.all(axis=0)
    if four.any():
        bounds[:, four] = speed_bounds(robot, gait, times[four], math.inf)
    return bounds


# A normal force, or its v^2 part, within this fraction of the weight of zero is zero
# (a just-landed foot's, away from the events by EVENT_GAP).
UNLOADED = 1e-9


def refined_limit(robot: Robot, gait: Gait, times: np.ndarray, bounds: np.ndarray, bounds_at) -> tuple:
    """(w, leg, t): the least upper end of the speed intervals, refined between the
    neighbours of the sampled minimum (a boundary's one-sided samples are kept);
    bounds_at(times) gives the bounds at other times."""
    best = int(np.argmin(bounds[1]))
    w, leg, t = float(bounds[1, best]), int(bounds[2, best]), float(times[best])
    low = times[max(best - 1, 0)]
    high = times[min(best + 1, times.size - 1)]
    plan = schedule(robot, gait)
    for _ in range(REFINE_ROUNDS):
        trial = away_from_events(np.linspace(low, high, REFINE_POINTS), plan)
        found = bounds_at(trial)
        index = int(np.argmin(found[1]))
        if found[1, index] < w:
            w, leg, t = float(found[1, index]), int(found[2, index]), float(trial[index])
        low, high = trial[max(index - 1, 0)], trial[min(index + 1, trial.size - 1)]
    return w, leg, t


@dataclass(frozen=True)
class CrossingLimit:
    """The crossing's own limit: v [m/s] (0 when some instant has no split even at rest),
    the leg whose constraint binds, the instant t at the gait's speed [s] and the body's
    world position X [m] there, and whether it binds even at rest."""

    v: float
    leg: str
    t: float
    X: float
    at_rest: bool


def lowest_foot(robot: Robot, gait: Gait, t: float) -> str:
    """The support foot with the least N at time t under the split that keeps the feet
    down where any can (the solver's, inside cones no foot needs): the one pulled off."""
    from quadsym.dynamics.api import GaitWarning, solve

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GaitWarning)
        result = solve(robot, gait, [t], mu=1e6)
    return LEGS[int(np.argmin(np.where(result.support[:, 0], result.N[:, 0], np.inf)))]


def crossing_limit(robot: Robot, gait: Gait, mu: float = math.inf, split=None) -> CrossingLimit:
    """The largest speed at which, at every instant of the crossing, the support feet
    stay down: under ``split``'s own forces (a quadratic criterion, unbounded friction:
    SPEC section 9's N = N0 + v^2 N2, with four feet down any split's as on flat ground),
    or where ``split`` is None (or mu is finite) under some split (inside its cone with
    a finite mu)."""
    times = crossing_times(robot, gait)
    if split is None or mu < math.inf:

        def bounds_at(at):
            return speed_bounds(robot, gait, at, mu)
    else:

        def bounds_at(at):
            return split_bounds(robot, gait, at, split)

    bounds = bounds_at(times)
    stuck = (bounds[0] > 1e-12) | (bounds[1] < 0.0)  # no split (or not this one) even at rest
    if stuck.any():
        i = int(np.argmax(stuck))
        t = float(times[i])
        if split is None or mu < math.inf or bounds[2, i] < 0:
            leg = lowest_foot(robot, gait, t)
        else:
            leg = LEGS[int(bounds[2, i])]
        return CrossingLimit(0.0, leg, t, gait.v * t, True)
    w, leg, t = refined_limit(robot, gait, times, bounds, bounds_at)
    return CrossingLimit(math.sqrt(max(w, 0.0)), LEGS[leg] if leg >= 0 else "", t, gait.v * t, False)


def crossing_grid(robot: Robot, gait: Gait) -> tuple:
    """(times, weights, duration [s]) of Gauss-Legendre quadrature over the whole periods
    that cover the crossing, each phase (and its part with four feet down) on its own."""
    from quadsym.model.quadrature import quadrature

    plan = schedule(robot, gait)
    X_start, X_end = crossing_span(robot, gait)
    first, last = math.floor(X_start / gait.v / plan.tau), math.ceil(X_end / gait.v / plan.tau)
    t, w = quadrature(plan)
    shifts = plan.tau * np.arange(first, last)
    return (shifts[:, None] + t[None, :]).ravel(), np.tile(w, shifts.size), (last - first) * plan.tau


@dataclass(frozen=True)
class LimitStep:
    """The highest single step the gait still crosses.

    rise [m] (> 0; a step down's depth for direction "down"), bisected to 1e-5 m;
    direction: "up" or "down"; at: the edge's world X [m]; reason: what binds just
    above it, one of "pulled-off" (no split keeps every support foot down at the gait's
    speed), "riser" (a swing foot would hit the riser), "stroke" (a vertical slider
    would travel beyond Robot.z_stroke), "reach" (a leg cannot reach, |AD| >= 2 L1);
    leg and t [s]: where it binds; text: the reason in words.  rise is inf where none
    binds up to 1 m.
    """

    rise: float
    direction: str
    at: float
    reason: str
    leg: str
    t: float
    text: str


def step_gait(gait: Gait, at: float, rise: float) -> Gait:
    ramp = gait.ground.ramp if gait.ground is not None else None
    margin = gait.ground.edge_margin if gait.ground is not None else 0.02
    return dataclasses.replace(gait, ground=Ground(steps=((at, rise),), ramp=ramp, edge_margin=margin))


def crossing_failure(robot: Robot, gait: Gait, mu: float) -> tuple | None:
    """(reason, leg, t, words) of the first thing that stops the gait crossing its ground
    at its speed, or None: reach, stroke, a riser, a foot pulled off."""
    times = crossing_times(robot, gait)
    failure = geometry_failure(robot, gait, times)
    if failure is not None:
        return failure
    bounds = speed_bounds(robot, gait, times, mu)
    w = gait.v * gait.v
    off = (bounds[0] > w + 1e-12) | (bounds[1] < w)
    if off.any():
        i = int(np.argmax(off))
        leg = LEGS[int(bounds[2, i])] if bounds[2, i] >= 0 else "a support foot"
        cone = "inside its friction cone" if mu < math.inf else "on the ground"
        words = f"no split keeps every support foot {cone} at v = {gait.v:g} m/s ({leg} at t = {times[i]:.4g} s)"
        return "pulled-off", leg, float(times[i]), words
    return None


def geometry_failure(robot: Robot, gait: Gait, times: np.ndarray) -> tuple | None:
    """(reason, leg, t, words) of the first pose the crossing cannot take at the times
    (crossing_times), whatever the forces: reach, stroke, a swing foot hitting a riser;
    or None."""
    plan = schedule(robot, gait)
    rows, _, body = stepped_motion(robot, plan, times)
    x_D, z_A = rows[:, STATE_X], rows[:, STATE_Z]
    reach = np.hypot(
        np.hypot(x_D - np.asarray(robot.x_A)[:, None], (np.asarray(robot.y_D) - robot.y_A)[:, None]), z_A - robot.z_D
    )
    if (reach >= 2.0 * robot.L1).any():
        leg, i = np.unravel_index(np.argmax(reach >= 2.0 * robot.L1), reach.shape)
        words = f"leg {LEGS[leg]} cannot reach at t = {times[i]:.4g} s (|AD| = {reach[leg, i]:.4g} m >= 2 L1)"
        return "reach", LEGS[leg], float(times[i]), words
    travel = np.ptp(z_A, axis=1)
    if (travel > robot.z_stroke).any():
        leg = int(np.argmax(travel))
        i = int(np.argmax(np.abs(z_A[leg] - plan.laws.z0)))
        words = (
            f"the vertical slider of {LEGS[leg]} travels {travel[leg]:.4g} m, beyond z_stroke = {robot.z_stroke:g} m"
        )
        return "stroke", LEGS[leg], float(times[i]), words
    swings = swing_clearances(robot, plan, float(times[0]), float(times[-1]))
    hits = [swing for swing in swings if swing.clearance < 0.0]
    if hits:
        worst = min(hits, key=lambda swing: swing.clearance)
        words = (
            f"the swing foot of {worst.leg} passes {-worst.clearance:.3g} m below the riser's top "
            f"at t = {worst.t_lowest:.4g} s"
        )
        return "riser", worst.leg, worst.t_lowest, words
    return None


@public_entry
def limit_step(
    robot: Robot,
    gait: Gait,
    direction: str = "up",
    at: float | None = None,
    mu: float | None = None,
) -> LimitStep:
    """The highest single step, up or down, with its edge at world X ``at`` [m] (the
    gait's ground's first edge, else DEFAULT_STEP_AT), that the gait crosses at its speed:
    every pose within reach and the vertical strokes, no swing foot hitting the riser, and
    at every instant some split that keeps every support foot down (inside its friction
    cone |F| <= mu N with a finite ``mu``).  Bisected to 1e-5 m from the rises that cross;
    the reason that binds just above, with the leg and the instant."""
    check_robot_and_gait(robot, gait)
    choice("direction", direction, ("up", "down"))
    if not gait.periodic or gait.slope != 0.0 or gait.bank != 0.0:
        raise ValueError("limit_step needs a constant speed on level ground (Gait.a = slope = bank = 0)")
    if at is not None:
        at = real("at", at)
        if not abs(at) <= 1e6:
            raise ValueError(f"at (the step's world X) must lie within +-1e6 m, got {at!r}")
    mu = friction_coefficient(mu)
    sign = 1.0 if direction == "up" else -1.0
    if at is None:
        at = gait.ground.steps[0][0] if gait.ground is not None and gait.ground.steps else DEFAULT_STEP_AT
    low = 0.0
    failure = crossing_failure(robot, step_gait(gait, at, sign * STEP_PRECISION), mu)
    if failure is not None:
        return LimitStep(0.0, direction, at, *failure)
    high = 0.02
    failure = crossing_failure(robot, step_gait(gait, at, sign * high), mu)
    while failure is None and high < LARGEST_STEP:
        low, high = high, min(2.0 * high, LARGEST_STEP)
        failure = crossing_failure(robot, step_gait(gait, at, sign * high), mu)
    if failure is None:
        return LimitStep(math.inf, direction, at, "", "", math.nan, f"no step up to {LARGEST_STEP:g} m stops it")
    while high - low > STEP_PRECISION:
        middle = 0.5 * (low + high)
        found = crossing_failure(robot, step_gait(gait, at, sign * middle), mu)
        if found is None:
            low = middle
        else:
            high, failure = middle, found
    return LimitStep(low, direction, at, *failure)


__all__ = ["CrossingLimit", "LimitStep", "crossing_limit", "crossing_span", "limit_step"]
