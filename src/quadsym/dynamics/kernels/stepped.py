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
from quadsym.dynamics.forces import (
    BLOCK,
    P_CHECKSUM,
    P_FRICTION,
    P_LATERAL,
    P_MARGIN,
    P_NORMAL,
    P_THRUST_X,
    P_THRUST_Z,
    GroundTerms,
    LegTerms,
    SplitTerms,
)
from quadsym.dynamics.jit import block_kernel, kernel, outlined_kernel, parallel_kernel, serial_kernel
from quadsym.dynamics.kernels.blocks import leg_reach, phase_uniform, prepare_sliders
from quadsym.dynamics.kernels.friction_limit import speed_interval
from quadsym.dynamics.kernels.reach import reach_status
from quadsym.dynamics.kernels.sliders import phase_of, slider_state, store_slider_rows, swing_ended
from quadsym.dynamics.kernels.split_stepped import coupled_sums, stepped_split, triangle_normals
from quadsym.dynamics.kernels.split_three import criterion_terms, least_norm_friction, unit_weights_of
from quadsym.dynamics.kernels.whole_robot import (
    body_constants,
    edge_distance_of,
    four_feet_margin,
    leg_sum,
    robot_resultants,
    store_leg_forces,
    support_feet,
    support_roles,
    support_thrusts,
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
def walk_constants(laws: SliderLaws) -> tuple:
    """(v, T, swing_T, k, z0, l): the constant-speed laws' scalars the climb reads, taken
    out of the bundle once (a helper called per point and leg that takes the bundle pays
    a reference count per array in it, which made the climb cost 5x the flat solve)."""
    return laws.phase_speed[0], laws.phase_T[0], laws.swing_T[0], laws.ratio, laws.z0, laws.l


@kernel
def touch_downs(k: int, since: float, swing_phase: int, walk: tuple) -> tuple:
    """(swinging, t_lift, t_land): whether the leg that swings in phase ``swing_phase``
    is in the air in phase k (``since`` into it), and the touch-down times of the stance
    it left last and of the one it is in or lands on next (at constant speed: the leg's
    swing starts with its phase and lasts swing_T).  walk: walk_constants."""
    T, swing_T = walk[1], walk[2]
    back = (k - swing_phase) % 4  # whole phases since its last swing began
    start = k - back
    swinging = back == 0 and not swing_ended(since, swing_T, T)
    land = start * T + swing_T
    return swinging, land - 4.0 * T, land


@kernel
def foothold_height(touch_down: float, rear_end: float, x_A: float, walk: tuple, ground: GroundTerms) -> float:
    """The tread height under the foothold of a stance that began at ``touch_down``: the
    foot lands at the front end of its stroke, X_f = v t + x_A + k (x_D - x_A), x_D =
    rear_end + l.  walk: walk_constants."""
    v, ratio, l = walk[0], walk[3], walk[5]
    X = v * touch_down + x_A + ratio * (rear_end + l - x_A)
    return tread_height(ground, X)


@kernel
def climbed_z(k: int, since: float, leg: tuple, walk: tuple, ground: GroundTerms, body, flat) -> tuple:
    """(z, zd, zdd) of z_A over stepped ground from flat ground's ``flat`` = (z, zd, zdd)
    and the body's ``body`` = (z_b, dz_b/dX, d2z_b/dX2): a support foot on its
    foothold's tread, a swing foot on its world path between two treads.  leg:
    (swing phase, rear end of its stroke, x_A); walk: walk_constants."""
    height, slope, curvature = body
    z, zd, zdd = flat
    swing_phase, rear_end, x_A = leg
    v, swing_T, ratio, z0 = walk[0], walk[2], walk[3], walk[4]
    inverse = 1.0 / (ratio - 1.0)
    swinging, lift_time, land_time = touch_downs(k, since, swing_phase, walk)
    landing = foothold_height(land_time, rear_end, x_A, walk, ground)
    if not swinging:
        return z0 + (height - landing) * inverse, slope * v * inverse, curvature * v * v * inverse
    leaving = foothold_height(lift_time, rear_end, x_A, walk, ground)
    blend, blend_rate, blend_acceleration = smooth_blend(since / swing_T)
    change = landing - leaving
    # flat ground's z_A is z0 - H f(u) / (k - 1): add the body's height and the treads
    z = z + (height - leaving - change * blend) * inverse
    zd = zd + (slope * v - change * blend_rate / swing_T) * inverse
    zdd = zdd + (curvature * v * v - change * blend_acceleration / (swing_T * swing_T)) * inverse
    return z, zd, zdd


@kernel
def stepped_slider_state(leg: int, k: int, since: float, laws: SliderLaws, ground: GroundTerms, x_A: float) -> tuple:
    """slider_state over stepped ground: flat ground's x_D and support flag, z_A from the
    footholds and the body's height (``climbed_z``)."""
    supports, x, xd, xdd, z, zd, zdd = slider_state(leg, k, since, laws)
    walk = walk_constants(laws)
    body = body_height(ground, walk[0] * (k * walk[1] + since))
    leg_terms = (laws.swing_phase[leg], laws.rear_end[leg], x_A)
    z, zd, zdd = climbed_z(k, since, leg_terms, walk, ground, body, (z, zd, zdd))
    return supports, x, xd, xdd, z, zd, zdd


@kernel
def vertical_acceleration(curvature: float, v: float) -> float:
    """a_z = z_b'' v^2, the body's vertical acceleration [m/s^2]."""
    return curvature * v * v


@kernel
def climb_sliders(block_start, size, phase, since, laws: SliderLaws, ground, geometry, points, accelerations):
    """Flat ground's slider states of the block turned into stepped ground's
    (``climbed_z``), and the body's vertical acceleration at each point."""
    walk = walk_constants(laws)
    v, T = walk[0], walk[1]
    legs = (
        (laws.swing_phase[0], laws.rear_end[0], geometry[0, dyn.GEOMETRY_X_A]),
        (laws.swing_phase[1], laws.rear_end[1], geometry[1, dyn.GEOMETRY_X_A]),
        (laws.swing_phase[2], laws.rear_end[2], geometry[2, dyn.GEOMETRY_X_A]),
        (laws.swing_phase[3], laws.rear_end[3], geometry[3, dyn.GEOMETRY_X_A]),
    )
    for j in range(BLOCK):
        i = block_start + min(j, size - 1)
        k, time_in_phase = phase[i], since[i]
        body = body_height(ground, v * (k * T + time_in_phase))
        accelerations[j] = vertical_acceleration(body[2], v)
        for leg in range(4):
            flat = (points[leg, dyn.STATE_Z, j], points[leg, dyn.STATE_ZD, j], points[leg, dyn.STATE_ZDD, j])
            z, zd, zdd = climbed_z(k, time_in_phase, legs[leg], walk, ground, body, flat)
            points[leg, dyn.STATE_Z, j] = z
            points[leg, dyn.STATE_ZD, j] = zd
            points[leg, dyn.STATE_ZDD, j] = zdd


@outlined_kernel
def stepped_block(
    block_start, size, phase, since, laws, robot: LegTerms, ground, lift_constants, points, terms, lifts, accelerations,
    scratch, support,
):  # fmt: skip
    """Slider states of the block's points (flat ground's, vectorized where they share a
    phase, then ``climb_sliders``), the leg kernels over the block, and the body's
    vertical acceleration in the legs' Jourdain forces: every mass carries -m a_z k,
    which changes Q by -a_z sum m dz/dq.  Plain arrays: writes through arrays held in a
    tuple are slow."""
    prepare_sliders(block_start, size, phase, since, laws, points, scratch, support)
    climb_sliders(block_start, size, phase, since, laws, ground, robot.geometry, points, accelerations)
    for leg in range(4):
        dyn.leg_dynamics_block(points[leg], robot.geometry[leg], robot.weights[leg], terms[leg])
        lift.leg_lift_block(points[leg], lift_constants[leg], lifts[leg])
    for leg in range(4):
        for j in range(BLOCK):
            terms[leg, dyn.Q_X, j] -= accelerations[j] * lifts[leg, lift.MASS_VZ_PER_XD, j]
            terms[leg, dyn.Q_Z, j] -= accelerations[j] * lifts[leg, lift.MASS_VZ_PER_ZD, j]


@kernel
def climbing_resultants(terms, j: int, body, a_z: float) -> tuple:
    """Resultant force and moment about C of body and legs with the body's vertical
    acceleration: -M a_z along z, and the legs' mass moments' -a_z (y, -x) about C.
    body: whole_robot.body_constants."""
    force_x, force_y, force_z, moment_x, moment_y, moment_z = robot_resultants(terms, j, body)
    force_z -= body[2] * a_z
    moment_x -= a_z * leg_sum(terms, dyn.MASS_MOMENT_Y, j, 0.0)
    moment_y += a_z * leg_sum(terms, dyn.MASS_MOMENT_X, j, 0.0)
    return force_x, force_y, force_z, moment_x, moment_y, moment_z


@block_kernel
def stepped_forces(
    start, first, count, roles, points, terms, accelerations, geometry, body, criterion, per_leg, per_point, status
):  # fmt: skip
    """Points j = first..first+count-1 of the block (output index start + j) with three
    feet down, a quadratic criterion and no lateral friction, in closed form (as
    block_forces on flat ground, with every foot at its own height): sum F = -R_x and
    sum y F = M_z leave F = f + s null (f the least-norm friction); the feet's heights
    make the normal forces N0 + s dN, with sum x N = M_y + sum z F; the criterion is a
    quadratic in s, least at s = -numerator / denominator (s = 0 where it leaves s free:
    the least-norm friction, as on flat ground)."""
    a, b, single, swing = roles
    counts_f_a, all_legs, all_rates, unit_weighted, foot_force, stiffness = criterion
    for j in range(first, first + count):
        i = np.uint64(start + j)
        force_x, _, force_z, moment_x, moment_y, moment_z = climbing_resultants(terms, j, body, accelerations[j])
        feet = support_feet(terms, j, (a, b, single))
        xa, ya, za, xb, yb, zb, xc, yc, zc = feet
        fa, fb, fc = least_norm_friction(ya, yb, yc, -force_x, moment_z)
        null_a, null_b, null_c = yb - yc, yc - ya, ya - yb  # the free direction
        n_a, n_b, n_c, collinear = triangle_normals(feet, -force_z, -moment_x, moment_y + za * fa + zb * fb + zc * fc)
        d_a, d_b, d_c, _ = triangle_normals(feet, 0.0, 0.0, za * null_a + zb * null_b + zc * null_c)
        unit_weights = unit_weights_of(points, j, a, b, all_rates, unit_weighted)
        sum_a = coupled_sums(points, terms, j, a, fa, null_a, n_a, d_a, unit_weights, counts_f_a)
        sum_b = coupled_sums(points, terms, j, b, fb, null_b, n_b, d_b, unit_weights, counts_f_a)
        sum_c = coupled_sums(points, terms, j, single, fc, null_c, n_c, d_c, unit_weights, counts_f_a)
        numerator = sum_a[0] + sum_b[0] + (sum_c[0] if all_legs else 0.0)
        denominator = sum_a[1] + sum_b[1] + (sum_c[1] if all_legs else 0.0)
        # foot-force: w_N N^2 + w_T F^2, N moving with s
        foot_numerator = (n_a * d_a + n_b * d_b + n_c * d_c) + stiffness * (fa * null_a + fb * null_b + fc * null_c)
        foot_denominator = (d_a * d_a + d_b * d_b + d_c * d_c) + stiffness * (
            null_a * null_a + null_b * null_b + null_c * null_c
        )
        numerator = foot_numerator if foot_force else numerator
        denominator = foot_denominator if foot_force else denominator
        step = -numerator / denominator if denominator > 1e-30 * (1.0 + abs(numerator)) else 0.0
        n_a, n_b, n_c = n_a + step * d_a, n_b + step * d_b, n_c + step * d_c
        f_a, f_b, f_c = fa + step * null_a, fb + step * null_b, fc + step * null_c
        thrust_xa, thrust_za = support_thrusts(terms, a, j, f_a, 0.0, n_a)
        thrust_xb, thrust_zb = support_thrusts(terms, b, j, f_b, 0.0, n_b)
        thrust_xc, thrust_zc = support_thrusts(terms, single, j, f_c, 0.0, n_c)
        thrust_xs, thrust_zs = support_thrusts(terms, swing, j, 0.0, 0.0, 0.0)
        status_0, status_1 = leg_reach(points, geometry, j, 0), leg_reach(points, geometry, j, 1)
        status_2, status_3 = leg_reach(points, geometry, j, 2), leg_reach(points, geometry, j, 3)
        point_status = DEGENERATE_SUPPORT if collinear else OK
        point_status = status_3 if status_3 != OK else point_status
        point_status = status_2 if status_2 != OK else point_status
        point_status = status_1 if status_1 != OK else point_status
        status[i] = status_0 if status_0 != OK else point_status
        total_mass = body[2]
        centre_x = leg_sum(terms, dyn.MASS_MOMENT_X, j, 0.0) / total_mass
        centre_y = leg_sum(terms, dyn.MASS_MOMENT_Y, j, 0.0) / total_mass
        margin = min(
            min(
                edge_distance_of(xa, ya, xb, yb, xc, yc, centre_x, centre_y),
                edge_distance_of(xb, yb, xc, yc, xa, ya, centre_x, centre_y),
            ),
            edge_distance_of(xc, yc, xa, ya, xb, yb, centre_x, centre_y),
        )
        per_leg[P_NORMAL, a, i] = n_a
        per_leg[P_NORMAL, b, i] = n_b
        per_leg[P_NORMAL, single, i] = n_c
        per_leg[P_NORMAL, swing, i] = 0.0
        per_leg[P_FRICTION, a, i] = f_a
        per_leg[P_FRICTION, b, i] = f_b
        per_leg[P_FRICTION, single, i] = f_c
        per_leg[P_FRICTION, swing, i] = 0.0
        per_leg[P_LATERAL, a, i] = 0.0
        per_leg[P_LATERAL, b, i] = 0.0
        per_leg[P_LATERAL, single, i] = 0.0
        per_leg[P_LATERAL, swing, i] = 0.0
        per_leg[P_THRUST_X, a, i] = thrust_xa
        per_leg[P_THRUST_X, b, i] = thrust_xb
        per_leg[P_THRUST_X, single, i] = thrust_xc
        per_leg[P_THRUST_X, swing, i] = thrust_xs
        per_leg[P_THRUST_Z, a, i] = thrust_za
        per_leg[P_THRUST_Z, b, i] = thrust_zb
        per_leg[P_THRUST_Z, single, i] = thrust_zc
        per_leg[P_THRUST_Z, swing, i] = thrust_zs
        per_point[P_MARGIN, i] = margin
        # The sum of every output: NaN or infinite exactly when one of them is.
        total = (
            (n_a + f_a + thrust_xa + thrust_za)
            + (n_b + f_b + thrust_xb + thrust_zb)
            + (n_c + f_c + thrust_xc + thrust_zc)
            + (thrust_xs + thrust_zs)
        )
        per_point[P_CHECKSUM, i] = total + margin


@outlined_kernel
def resolve_stepped_point(
    j, i, swing, points, terms, a_z, robot: LegTerms, split: SplitTerms, support, per_leg, per_point
):
    """Every output at point j of the block (time index i) by the general split
    (``split_stepped.stepped_split``); the point's status."""
    status = OK
    for leg in range(4):
        leg_status = reach_status(points[leg, dyn.STATE_X, j], points[leg, dyn.STATE_Z, j], robot.geometry, leg)
        status = leg_status if status == OK else status
    resultants = climbing_resultants(terms, j, body_constants(robot), a_z)
    scale = robot.total_mass * robot.g
    down = np.empty(4, dtype=np.bool_)
    for leg in range(4):
        down[leg] = support[leg, i]
    u, ok = stepped_split(points, terms, j, resultants, down, swing, split, scale)
    if not ok and status == OK:
        status = DEGENERATE_SUPPORT
    total = 0.0
    for leg in range(4):
        if down[leg]:
            lateral = u[8 + leg] if split.lateral else 0.0
            total += store_leg_forces(terms, j, i, leg, u[leg], u[4 + leg], lateral, per_leg)
        else:
            total += store_leg_forces(terms, j, i, leg, 0.0, 0.0, 0.0, per_leg)
    if down[0] and down[1] and down[2] and down[3]:
        margin = four_feet_margin(terms, j, robot.total_mass)
    else:
        a, b, single, _ = support_roles(swing)
        margin = triangle_margin(terms, j, (a, b, single), robot.total_mass)
    per_point[P_MARGIN, i] = margin
    per_point[P_CHECKSUM, i] = total + margin
    return status


@kernel
def closed_form_split(split: SplitTerms) -> bool:
    """Whether three feet down take ``stepped_forces``: a quadratic criterion (or the
    normal forces alone, which take motor-power's split), no lateral friction, no cone."""
    quadratic = split.criterion < 0 or QUADRATIC[split.criterion]
    return quadratic and not split.lateral and not split.mu < np.inf


@kernel
def three_feet_only(support, start: int, size: int) -> bool:
    """Whether no point of start..start+size-1 has four feet down."""
    for i in range(start, start + size):
        if support[0, i] and support[1, i] and support[2, i] and support[3, i]:
            return False
    return True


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
    states and the leg kernels, then three feet down under a quadratic criterion in
    closed form over the block (``stepped_forces``, at once where the points share a
    support phase), every other point by the general split, into the output tables of
    a ``Forces`` (plain arrays, as ``loops`` takes them)."""
    points = np.empty((4, len(dyn.STATE), BLOCK))
    terms = np.empty((4, dyn.N_OUTPUTS, BLOCK))
    lifts = np.empty((4, lift.N_OUTPUTS, BLOCK))
    accelerations, scratch = np.empty(BLOCK), np.empty(BLOCK)
    geometry, body, criterion = robot.geometry, body_constants(robot), criterion_terms(split)
    closed = closed_form_split(split)
    for block_start in range(start, stop, BLOCK):
        size = min(BLOCK, stop - block_start)
        stepped_block(
            block_start, size, phase, since, laws, robot, ground, lift_constants, points, terms, lifts,
            accelerations, scratch, support,
        )  # fmt: skip
        if closed and three_feet_only(support, block_start, size) and phase_uniform(phase, block_start, size):
            roles = support_roles(laws.swing_leg[phase[block_start] % 4])
            stepped_forces(
                block_start, 0, size, roles, points, terms, accelerations, geometry, body, criterion, per_leg,
                per_point, status,
            )  # fmt: skip
            continue
        for j in range(size):
            i = block_start + j
            swing = laws.swing_leg[phase[i] % 4]
            four_down = support[0, i] and support[1, i] and support[2, i] and support[3, i]
            if closed and not four_down:
                stepped_forces(
                    block_start, j, 1, support_roles(swing), points, terms, accelerations, geometry, body,
                    criterion, per_leg, per_point, status,
                )  # fmt: skip
            else:
                status[i] = resolve_stepped_point(
                    j, i, swing, points, terms, accelerations[j], robot, split, support, per_leg, per_point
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
    accelerations, scratch = np.empty(BLOCK), np.empty(BLOCK)
    body = body_constants(robot)
    for start in range(0, n, BLOCK):
        size = min(BLOCK, n - start)
        stepped_block(
            start, size, phase, since, laws, robot, ground, lift_constants, points, terms, lifts, accelerations,
            scratch, support,
        )  # fmt: skip
        for j in range(size):
            parts = climbing_resultants(terms, j, body, accelerations[j])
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
