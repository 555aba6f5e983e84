"""What a solve over stepped ground reports beyond the forces (docs/model.md, "Steps and
stairs"): the motion over the treads, the footholds, each swing's clearance over the
risers, the reach test along the crossing, and the warnings about edges and risers."""

from __future__ import annotations

import math

import numpy as np

from quadsym.dynamics.engine import ground_terms
from quadsym.dynamics.kernels.stepped import stepped_slider_rows
from quadsym.dynamics.validation import stroke_message, unreachable_message
from quadsym.generated.leg_dynamics import STATE_X, STATE_Z
from quadsym.model.gait import Schedule
from quadsym.model.ground import Foothold, SwingClearance, edge_distance
from quadsym.model.robot import LEGS, Robot

# Samples per swing for its clearance, and per phase for the reach test.
SWING_SAMPLES = 2001
REACH_SAMPLES_PER_PHASE = 500
# At most this many samples in a reach test (a long crossing is sampled more sparsely).
MOST_REACH_SAMPLES = 2_000_000


def stepped_motion(robot: Robot, plan: Schedule, t: np.ndarray) -> tuple:
    """(sliders (4, 6, n), support (4, n), body (3, n)): the slider states over stepped
    ground, and the body's height above flat ground, its rate and its acceleration."""
    t = np.ascontiguousarray(t, dtype=np.float64)
    rows = np.empty((4, 6, t.size))
    support = np.empty((4, t.size), dtype=np.bool_)
    body = np.empty((3, t.size))
    x_A = np.ascontiguousarray(robot.x_A, dtype=np.float64)
    stepped_slider_rows(t, plan.laws, ground_terms(plan), x_A, rows, support, body)
    return rows, support, body


def foot_world(robot: Robot, plan: Schedule, t: np.ndarray, rows: np.ndarray, body: np.ndarray) -> tuple:
    """(X, Z) (4, n): every foot's world position from its sliders (the pantograph:
    foot - A = k (D - A)) and the body's, C at X = v t and h + z_b above flat ground."""
    k = plan.laws.ratio
    x_A = np.asarray(robot.x_A)[:, None]
    X = plan.laws.phase_speed[0] * t[None, :] + x_A + k * (rows[:, STATE_X] - x_A)
    Z = robot.h + body[0][None, :] + k * robot.z_D - (k - 1.0) * rows[:, STATE_Z]
    return X, Z


def stance_times(plan: Schedule, leg: int, t0: float, t1: float) -> np.ndarray:
    """Touch-down times of leg ``leg``'s stances that overlap [t0, t1], including a stance
    begun before t0: swings start with the leg's phase and last swing_T."""
    T, swing_T = float(plan.laws.phase_T[0]), float(plan.laws.swing_T[0])
    offset = plan.swing_phases[leg] * T + swing_T
    first = math.floor((t0 - offset) / (4.0 * T))
    last = math.floor((t1 - offset) / (4.0 * T))
    return offset + 4.0 * T * np.arange(first, last + 1)


def footholds(robot: Robot, plan: Schedule, t0: float, t1: float) -> tuple:
    """Every stance overlapping [t0, t1], in time order: the leg, its touch-down time and
    the foothold, at the front end of the stroke on the tread under it."""
    k, v = plan.laws.ratio, float(plan.laws.phase_speed[0])
    stances = []
    for leg in range(4):
        front = plan.laws.rear_end[leg] + plan.laws.l
        x_A = robot.x_A[leg]
        for touch_down in stance_times(plan, leg, t0, t1):
            X = v * touch_down + x_A + k * (front - x_A)
            stances.append(Foothold(LEGS[leg], float(touch_down), float(X), float(plan.ground.tread_height(X))))
    return tuple(sorted(stances, key=lambda stance: (stance.t, stance.leg)))


def swing_clearances(robot: Robot, plan: Schedule, t0: float, t1: float) -> tuple:
    """Every swing overlapping [t0, t1]: the foot's smallest height above the risers it
    passes (at each edge it crosses, above the riser's top) and above the treads between
    the one it leaves and the one it lands on (< 0: it would hit them); inf for a swing
    that passes no riser.  Over its own two treads the foot only leaves and lands: the
    path's blend may dip a few micrometres into the landing tread just before a septic
    touch-down, which is not counted."""
    T, swing_T = float(plan.laws.phase_T[0]), float(plan.laws.swing_T[0])
    ground = plan.ground
    edges = np.array([x for x, rise in ground.steps if rise != 0.0])
    u = np.linspace(0.0, 1.0, SWING_SAMPLES)[1:-1]
    swings = []
    for leg in range(4):
        offset = plan.swing_phases[leg] * T  # the leg's first lift-off
        first = math.floor((t0 - swing_T - offset) / (4.0 * T))
        last = math.floor((t1 - offset) / (4.0 * T))
        for lift in offset + 4.0 * T * np.arange(first, last + 1):
            touch_down = lift + swing_T
            if lift > t1 or touch_down < t0:
                continue
            times = lift + swing_T * u
            rows, _, body = stepped_motion(robot, plan, times)
            X, Z = foot_world(robot, plan, times, rows, body)
            X, Z = X[leg], Z[leg]
            heights = Z - ground.tread_height(X)
            on_tread = np.searchsorted(edges, X, side="right")
            between = (on_tread > on_tread[0]) & (on_tread < on_tread[-1])
            values, at_times, at_X = [heights[between]], [times[between]], [X[between]]
            for edge in edges[(edges > X[0]) & (edges <= X[-1])]:
                top = max(float(ground.tread_height(edge - 1e-9)), float(ground.tread_height(edge)))
                values.append(np.array([np.interp(edge, X, Z) - top]))
                at_times.append(np.array([np.interp(edge, X, times)]))
                at_X.append(np.array([edge]))
            values, at_times, at_X = np.concatenate(values), np.concatenate(at_times), np.concatenate(at_X)
            if values.size:
                lowest = int(np.argmin(values))
                clearance, where = float(values[lowest]), (float(at_times[lowest]), float(at_X[lowest]))
            else:
                clearance, where = math.inf, (math.nan, math.nan)
            swings.append(SwingClearance(LEGS[leg], float(lift), float(touch_down), clearance, *where))
    return tuple(sorted(swings, key=lambda swing: (swing.t_lift, swing.leg)))


def check_reachable_stepped(robot: Robot, plan: Schedule, times: np.ndarray) -> None:
    """Raise, with the leg and the instant, where a leg cannot reach its sliders over the
    crossing (|AD| >= 2 L1), and where a vertical slider travels beyond Robot.z_stroke:
    at the given times and densely between their ends."""
    t0, t1 = float(np.min(times)), float(np.max(times))
    T = float(plan.laws.phase_T[0])
    count = int(min(MOST_REACH_SAMPLES, max(2, math.ceil((t1 - t0) / T * REACH_SAMPLES_PER_PHASE) + 1)))
    samples = np.sort(np.concatenate([np.asarray(times, dtype=np.float64), np.linspace(t0, t1, count)]))
    rows, _, _ = stepped_motion(robot, plan, samples)
    x_D, z_A = rows[:, STATE_X], rows[:, STATE_Z]
    rho_squared = (x_D - np.asarray(robot.x_A)[:, None]) ** 2 + ((np.asarray(robot.y_D) - robot.y_A)[:, None]) ** 2
    reach_squared = rho_squared + (z_A - robot.z_D) ** 2
    bad = reach_squared >= 4.0 * robot.L1 * robot.L1
    travel = np.ptp(z_A, axis=1)
    if not bad.any() and travel.max() > robot.z_stroke:
        raise ValueError(stroke_message(robot, "z", float(travel.max()), " over the stepped ground (rise / (k - 1))"))
    if not bad.any():
        return
    point = int(np.argmax(bad.any(axis=0)))
    leg = int(np.argmax(bad[:, point]))
    raise ValueError(
        unreachable_message(robot, leg, float(samples[point]), float(x_D[leg, point]), float(z_A[leg, point]))
        + " over the stepped ground: lower the rise, or lengthen Ground.ramp"
    )


def stepped_notes(footholds_: tuple, swings: tuple, ground) -> list:
    """One line each: footholds within the ground's edge margin of an edge, and swings
    whose foot would hit a riser or cut into a tread."""
    notes = []
    near = [stance for stance in footholds_ if edge_distance(ground, stance.X) < ground.edge_margin]
    if near:
        stance = min(near, key=lambda stance: float(edge_distance(ground, stance.X)))
        names = ", ".join(sorted({stance.leg for stance in near}))
        notes.append(
            f"{len(near)} foothold(s) ({names}) land within Ground.edge_margin = {ground.edge_margin:g} m of an edge; "
            f"the nearest: {stance.leg} at X = {stance.X:.4g} m (t = {stance.t:.4g} s), "
            f"{float(edge_distance(ground, stance.X)):.3g} m from it: move the steps or change the speed or duty"
        )
    hits = [swing for swing in swings if swing.clearance < 0.0]
    if hits:
        worst = min(hits, key=lambda swing: swing.clearance)
        names = ", ".join(sorted({swing.leg for swing in hits}))
        notes.append(
            f"{len(hits)} swing(s) ({names}) would hit a riser or cut into a tread: the worst, {worst.leg} "
            f"lifting off at t = {worst.t_lift:.4g} s, passes {-worst.clearance:.3g} m below the edge at "
            f"X = {worst.X_lowest:.4g} m (t = {worst.t_lowest:.4g} s): raise the clearance"
        )
    return notes
