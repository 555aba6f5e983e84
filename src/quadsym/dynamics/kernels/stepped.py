"""The solve over stepped ground (docs/model.md, "Steps and stairs"): the sliders from
the footholds and the body's height, the body's vertical acceleration in every mass,
and the split of ``split_stepped``, point by point.

At constant speed every position is a function of the body's world position X_C = v t:
- the body's height z_b(X_C) blends each edge over the ramp length R (C2), and its
  vertical acceleration a_z = z_b'' v^2 acts on every mass like an extra share of
  gravity (g -> g + a_z);
- a support foot stands on the tread under its foothold, where it touched down at the
  front end of its stroke, so z_A = z0 + (z_b - Z_f) / (k - 1);
- a swing foot moves in the world from the tread it leaves to the one it lands on,
  Z(u) = Z_lift + (Z_land - Z_lift) sigma(u) + H f(u), and z_A = z0 + (z_b - Z) / (k - 1).
The horizontal sliders and the support flags are flat ground's (``sliders``).
"""

from __future__ import annotations

import numba
import numpy as np

from quadsym.dynamics.criteria import QUADRATIC
from quadsym.dynamics.forces import BLOCK, P_CHECKSUM, P_MARGIN, GroundTerms, LegTerms, SplitTerms
from quadsym.dynamics.jit import kernel, outlined_kernel, parallel_kernel, serial_kernel
from quadsym.dynamics.kernels.friction_limit import speed_interval
from quadsym.dynamics.kernels.reach import reach_status
from quadsym.dynamics.kernels.sliders import landed, phase_of, slider_state, store_slider_rows
from quadsym.dynamics.kernels.split_stepped import stepped_split, three_feet_coupled
from quadsym.dynamics.kernels.whole_robot import (
    body_constants,
    four_feet_margin,
    leg_sum,
    robot_resultants,
    store_leg_forces,
    support_roles,
    triangle_margin,
)
from quadsym.dynamics.status import DEGENERATE_SUPPORT, OK
from quadsym.generated import leg_dynamics as dyn
from quadsym.generated import leg_lift as lift
from quadsym.model.gait import SliderLaws


@kernel
def smooth_blend(s: float) -> tuple:
    """(sigma, sigma', sigma'') of the C2 smoothstep 10 s^3 - 15 s^4 + 6 s^5, clamped to [0, 1]."""
    s = min(max(s, 0.0), 1.0)
    value = s * s * s * (10.0 + s * (-15.0 + 6.0 * s))
    first = 30.0 * s * s * (1.0 - s) * (1.0 - s)
    second = 60.0 * s * (1.0 - s) * (1.0 - 2.0 * s)
    return value, first, second


@kernel
def tread_height(ground: GroundTerms, X: float) -> float:
    """z_g(X): the sum of the rises of the edges at or behind X."""
    height = 0.0
    for edge in range(ground.edges.shape[0]):
        if X >= ground.edges[edge]:
            height += ground.rises[edge]
    return height


@kernel
def body_height(ground: GroundTerms, X_C: float) -> tuple:
    """(z_b, dz_b/dX, d2z_b/dX2) at body position X_C."""
    ramp = ground.ramp
    height = 0.0
    slope = 0.0
    curvature = 0.0
    for edge in range(ground.edges.shape[0]):
        value, first, second = smooth_blend((X_C - ground.edges[edge] + 0.5 * ramp) / ramp)
        rise = ground.rises[edge]
        height += rise * value
        slope += rise * first / ramp
        curvature += rise * second / (ramp * ramp)
    return height, slope, curvature


@kernel
def touch_downs(leg: int, k: int, since: float, laws: SliderLaws) -> tuple:
    """(swinging, t_lift, t_land): whether leg ``leg`` is in the air in phase k (``since``
    into it), and the touch-down times of the stance it left last and of the one it is in
    or lands on next (at constant speed: the leg's swing starts with its phase and lasts
    swing_T)."""
    T, swing_T = laws.phase_T[0], laws.swing_T[0]
    back = (k - laws.swing_phase[leg]) % 4  # whole phases since its last swing began
    start = k - back
    swinging = back == 0 and not landed(0, since, laws)
    land = start * T + swing_T
    return swinging, land - 4.0 * T, land


@kernel
def foothold_height(leg: int, touch_down: float, laws: SliderLaws, ground: GroundTerms, x_A: float) -> float:
    """The tread height under the foothold of a stance that began at ``touch_down``: the
    foot lands at the front end of its stroke, X_f = v t + x_A + k (x_D - x_A)."""
    front = laws.rear_end[leg] + laws.l
    X = laws.phase_speed[0] * touch_down + x_A + laws.ratio * (front - x_A)
    return tread_height(ground, X)


@kernel
def stepped_slider_state(leg: int, k: int, since: float, laws: SliderLaws, ground: GroundTerms, x_A: float) -> tuple:
    """slider_state over stepped ground: flat ground's x_D and support flag, z_A from the
    footholds and the body's height."""
    supports, x, xd, xdd, z, zd, zdd = slider_state(leg, k, since, laws)
    v = laws.phase_speed[0]
    height, slope, curvature = body_height(ground, v * (k * laws.phase_T[0] + since))
    inverse = 1.0 / (laws.ratio - 1.0)
    swinging, lift_time, land_time = touch_downs(leg, k, since, laws)
    landing = foothold_height(leg, land_time, laws, ground, x_A)
    if not swinging:
        z_rate = slope * v * inverse
        return supports, x, xd, xdd, laws.z0 + (height - landing) * inverse, z_rate, curvature * v * v * inverse
    leaving = foothold_height(leg, lift_time, laws, ground, x_A)
    swing_T = laws.swing_T[0]
    blend, blend_rate, blend_acceleration = smooth_blend(since / swing_T)
    change = landing - leaving
    # flat ground's z_A is z0 - H f(u) / (k - 1): add the body's height and the treads
    z = z + (height - leaving - change * blend) * inverse
    zd = zd + (slope * v - change * blend_rate / swing_T) * inverse
    zdd = zdd + (curvature * v * v - change * blend_acceleration / (swing_T * swing_T)) * inverse
    return supports, x, xd, xdd, z, zd, zdd


@kernel
def body_acceleration(k: int, since: float, laws: SliderLaws, ground: GroundTerms) -> float:
    """a_z = z_b'' v^2, the body's vertical acceleration [m/s^2]."""
    v = laws.phase_speed[0]
    _, _, curvature = body_height(ground, v * (k * laws.phase_T[0] + since))
    return curvature * v * v


@outlined_kernel
def stepped_block(block_start, size, phase, since, laws, robot: LegTerms, ground, lift_constants, blocks, support):
    """Slider states of the block's points (the columns beyond ``size`` repeat its last
    point), the leg kernels over the block, and the body's vertical acceleration in the
    legs' Jourdain forces: every mass carries -m a_z k, which changes Q by -a_z sum m dz/dq.
    blocks: (points, terms, lifts, accelerations)."""
    points, terms, lifts, accelerations = blocks
    for j in range(BLOCK):
        i = block_start + min(j, size - 1)
        k, time_in_phase = phase[i], since[i]
        for leg in range(4):
            state = stepped_slider_state(leg, k, time_in_phase, laws, ground, robot.geometry[leg, dyn.GEOMETRY_X_A])
            support[leg, i] = store_slider_rows(state, points, j, leg)
        accelerations[j] = body_acceleration(k, time_in_phase, laws, ground)
    for leg in range(4):
        dyn.leg_dynamics_block(points[leg], robot.geometry[leg], robot.weights[leg], terms[leg])
        lift.leg_lift_block(points[leg], lift_constants[leg], lifts[leg])
    for leg in range(4):
        for j in range(BLOCK):
            terms[leg, dyn.Q_X, j] -= accelerations[j] * lifts[leg, lift.MASS_VZ_PER_XD, j]
            terms[leg, dyn.Q_Z, j] -= accelerations[j] * lifts[leg, lift.MASS_VZ_PER_ZD, j]


@kernel
def climbing_resultants(terms, j: int, robot: LegTerms, a_z: float) -> tuple:
    """Resultant force and moment about C of body and legs with the body's vertical
    acceleration: -M a_z along z, and the legs' mass moments' -a_z (y, -x) about C."""
    force_x, force_y, force_z, moment_x, moment_y, moment_z = robot_resultants(terms, j, body_constants(robot))
    force_z -= robot.total_mass * a_z
    moment_x -= a_z * leg_sum(terms, dyn.MASS_MOMENT_Y, j, 0.0)
    moment_y += a_z * leg_sum(terms, dyn.MASS_MOMENT_X, j, 0.0)
    return force_x, force_y, force_z, moment_x, moment_y, moment_z


@outlined_kernel
def resolve_stepped_point(j, i, swing, points, terms, a_z, robot: LegTerms, split: SplitTerms, support, outputs):
    """Every output at point j of the block (time index i); the point's status.
    outputs: (per_leg, per_point)."""
    per_leg, per_point = outputs
    status = OK
    for leg in range(4):
        leg_status = reach_status(points[leg, dyn.STATE_X, j], points[leg, dyn.STATE_Z, j], robot.geometry, leg)
        status = leg_status if status == OK else status
    resultants = climbing_resultants(terms, j, robot, a_z)
    scale = robot.total_mass * robot.g
    four_down = support[0, i] and support[1, i] and support[2, i] and support[3, i]
    quadratic = split.criterion < 0 or QUADRATIC[split.criterion]
    total = 0.0
    if not four_down and quadratic and not split.lateral and not split.mu < np.inf:
        roles = support_roles(swing)
        normals, frictions, collinear = three_feet_coupled(points, terms, j, roles, resultants, split)
        if collinear and status == OK:
            status = DEGENERATE_SUPPORT
        for index in range(3):
            total += store_leg_forces(terms, j, i, roles[index], normals[index], frictions[index], 0.0, per_leg)
        total += store_leg_forces(terms, j, i, swing, 0.0, 0.0, 0.0, per_leg)
    else:
        down = np.empty(4, dtype=np.bool_)
        for leg in range(4):
            down[leg] = support[leg, i]
        u, ok = stepped_split(points, terms, j, resultants, down, swing, split, scale)
        if not ok and status == OK:
            status = DEGENERATE_SUPPORT
        for leg in range(4):
            if down[leg]:
                lateral = u[8 + leg] if split.lateral else 0.0
                total += store_leg_forces(terms, j, i, leg, u[leg], u[4 + leg], lateral, per_leg)
            else:
                total += store_leg_forces(terms, j, i, leg, 0.0, 0.0, 0.0, per_leg)
    if four_down:
        margin = four_feet_margin(terms, j, robot.total_mass)
    else:
        a, b, single, _ = support_roles(swing)
        margin = triangle_margin(terms, j, (a, b, single), robot.total_mass)
    per_point[P_MARGIN, i] = margin
    per_point[P_CHECKSUM, i] = total + margin
    return status


@serial_kernel
def resolve_stepped(
    start,
    stop,
    phase,
    since,
    laws: SliderLaws,
    robot: LegTerms,
    split: SplitTerms,
    ground,
    lift_constants,
    per_leg,
    per_point,
    support,
    status,
) -> None:
    """Points start..stop-1 over stepped ground, any split, in blocks of BLOCK: slider
    states, the leg kernels, then the split point by point, into the output tables of
    a ``Forces`` (plain arrays, as ``loops`` takes them)."""
    points = np.empty((4, len(dyn.STATE), BLOCK))
    terms = np.empty((4, dyn.N_OUTPUTS, BLOCK))
    lifts = np.empty((4, lift.N_OUTPUTS, BLOCK))
    accelerations = np.empty(BLOCK)
    blocks = (points, terms, lifts, accelerations)
    outputs = (per_leg, per_point)
    for block_start in range(start, stop, BLOCK):
        size = min(BLOCK, stop - block_start)
        stepped_block(block_start, size, phase, since, laws, robot, ground, lift_constants, blocks, support)
        for j in range(size):
            i = block_start + j
            swing = laws.swing_leg[phase[i] % 4]
            status[i] = resolve_stepped_point(
                j, i, swing, points, terms, accelerations[j], robot, split, support, outputs
            )


@parallel_kernel
def stepped_slider_rows(t, laws: SliderLaws, ground, x_A, rows, support, body):
    """Slider states (4, 6, n) and support flags (4, n) over stepped ground at the times
    t, and the body's height, rate and acceleration (3, n) [m, m/s, m/s^2]."""
    v = laws.phase_speed[0]
    for i in numba.prange(t.shape[0]):
        k, since = phase_of(t[i], laws)
        for leg in range(4):
            support[leg, i] = store_slider_rows(
                stepped_slider_state(leg, k, since, laws, ground, x_A[leg]), rows, i, leg
            )
        height, slope, curvature = body_height(ground, v * (k * laws.phase_T[0] + since))
        body[0, i], body[1, i], body[2, i] = height, slope * v, curvature * v * v


@outlined_kernel
def stepped_whole_robot(phase, since, laws, robot: LegTerms, ground, lift_constants, resultants, feet, support) -> None:
    """The resultants of body and legs about C with the body's vertical acceleration (6, n),
    the feet (4, 3, n) and the support flags (4, n) at the points (phase, since)."""
    n = phase.shape[0]
    points = np.empty((4, len(dyn.STATE), BLOCK))
    terms = np.empty((4, dyn.N_OUTPUTS, BLOCK))
    lifts = np.empty((4, lift.N_OUTPUTS, BLOCK))
    accelerations = np.empty(BLOCK)
    blocks = (points, terms, lifts, accelerations)
    for start in range(0, n, BLOCK):
        size = min(BLOCK, n - start)
        stepped_block(start, size, phase, since, laws, robot, ground, lift_constants, blocks, support)
        for j in range(size):
            parts = climbing_resultants(terms, j, robot, accelerations[j])
            for k in range(6):
                resultants[k, start + j] = parts[k]
            for leg in range(4):
                feet[leg, 0, start + j] = terms[leg, dyn.FOOT_X, j]
                feet[leg, 1, start + j] = terms[leg, dyn.FOOT_Y, j]
                feet[leg, 2, start + j] = terms[leg, dyn.FOOT_Z, j]


@outlined_kernel
def stepped_equations(feet, support, i: int, resultants_0, resultants_2):
    """(A, b0, b2, legs, count): the whole-robot equations A u = b0 + w b2 in u = (N, F)
    of the support feet at point i, every foot at its own height:
      sum N = -R_z,  sum y N = -M_x,  sum (x N - z F) = M_y,  sum F = -R_x,  sum y F = M_z."""
    legs = np.empty(4, dtype=np.int64)
    count = 0
    for leg in range(4):
        if support[leg, i]:
            legs[count] = leg
            count += 1
    a = np.zeros((5, 2 * count))
    for index in range(count):
        x, y, z = feet[legs[index], 0, i], feet[legs[index], 1, i], feet[legs[index], 2, i]
        a[0, index], a[1, index], a[2, index] = 1.0, y, x
        a[2, count + index] = -z
        a[3, count + index], a[4, count + index] = 1.0, y
    b0 = np.empty(5)
    b2 = np.empty(5)
    for b, parts in ((b0, resultants_0), (b2, resultants_2)):
        b[0], b[1], b[2] = -parts[2], -parts[3], parts[4]
        b[3], b[4] = -parts[0], parts[5]
    return a, b0, b2, legs, count


@outlined_kernel
def stepped_speed_bounds(resultants_1, resultants_2, speeds, feet, support, mu: float, scale: float, bounds) -> None:
    """bounds (3, n): the least and largest v^2 at which some split keeps every support
    foot's N >= 0 (inside its cone with a finite mu), and the leg whose constraint is
    active at the largest (-1 where none is), from the resultants at two speeds."""
    v1, v2 = speeds
    parts_0 = np.empty(6)
    parts_2 = np.empty(6)
    for i in range(bounds.shape[1]):
        for k in range(6):
            parts_2[k] = (resultants_2[k, i] - resultants_1[k, i]) / (v2 * v2 - v1 * v1)
            parts_0[k] = resultants_1[k, i] - v1 * v1 * parts_2[k]
        a, b0, b2, legs, count = stepped_equations(feet, support, i, parts_0, parts_2)
        low, high, foot = speed_interval(a, b0, b2, count, mu, scale)
        bounds[0, i], bounds[1, i] = low, high
        bounds[2, i] = legs[foot] if foot >= 0 else -1
