"""Per-time-point force resolution, inside numba (SPEC.md section 3).

At every time point:
1. each leg's slider state comes from the gait laws;
2. the generated ``leg_dynamics`` kernel gives the leg's inertia-plus-gravity
   resultant and moment about C and its Jourdain generalized forces;
3. the five whole-robot equations (sum F_x, F_z, M_x, M_y, M_z) in the six
   unknowns (N_i, F_i) of the support feet are solved in closed form: the
   normal forces from the support triangle, the friction up to one free
   direction, which is fixed by minimising the summed squared power of the
   horizontal motors on the double-support side;
4. the motor forces follow from Jourdain's principle for every leg.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from quadsym.generated import leg_dynamics as dyn

from ._jit import kernel, outlined_kernel, parallel_kernel
from .gait import DOUBLE_SUPPORT_FIRST, phase_of, slider_state

# Status codes per time point.
OK = 0
DEGENERATE_SUPPORT = 1  # support triangle collinear: normal forces not determined
CRITERION_SINGULAR = 2  # the criterion does not fix the friction split
UNREACHABLE = 3  # |AD| >= 2 L1 for some leg
NO_LEG_PLANE = 4  # rho = 0 for some leg: phi undefined
NOT_FINITE = 5  # a result is NaN or infinite (set after the kernel, outside fastmath)

# Criteria for the friction split (SPEC.md section 3 and the paper's alternatives).
MOTOR_POWER = 0  # sum over the double-support pair of (F_D x')^2  (the paper's)
ALL_MOTOR_POWER = 1  # sum over all legs of (F_D x')^2 + (F_A z')^2
ACTUATOR_FORCE = 2  # sum over all legs of F_D^2 + F_A^2
FOOT_FORCE = 3  # sum over the support feet of w_N N^2 + w_T F^2
FRICTION_RATIO = 4  # max over the feet with free friction of |F| / N
CRITERIA = {
    "motor-power": MOTOR_POWER,
    "all-motor-power": ALL_MOTOR_POWER,
    "actuator-force": ACTUATOR_FORCE,
    "foot-force": FOOT_FORCE,
    "friction-ratio": FRICTION_RATIO,
}


@outlined_kernel
def _edge_distance(px: float, py: float, qx: float, qy: float, rx: float, ry: float, cx: float, cy: float) -> float:
    """Distance of (cx, cy) to the line PQ, positive on the side of R."""
    ex, ey = qx - px, qy - py
    length = math.sqrt(ex * ex + ey * ey)
    side = ex * (cy - py) - ey * (cx - px)
    if ex * (ry - py) - ey * (rx - px) < 0.0:
        side = -side
    return side / length


@outlined_kernel
def _lateral_split(a, b, single, points, terms, j, force_x, force_y, moment_z, criterion, scale, work) -> None:
    """Friction F and lateral friction F_y of the support feet with sum F_y = -R_y added.

    Unknowns F, F_y of three feet; equations sum F = -R_x, sum F_y = -R_y and
    sum (x F_y - y F) = -M_z.  The actuator criteria involve F only (the feet do
    not move sideways); foot-force takes the least-norm (F, F_y); friction-ratio
    shares F in proportion to N.  F_y then follows by least squares: where a
    criterion leaves forces undetermined, sum F_y^2 is the tie-break.
    Reads N from work row 2, writes F and F_y to rows 1 and 3.
    """
    normal, f, fy, curvature, target = work[2], work[1], work[3], work[4], work[5]
    curvature[:] = 0.0
    target[:] = 0.0
    legs = (a, b, single)
    total_f = -force_x
    if criterion == FOOT_FORCE:
        # least-norm (F, F_y) of the three equations, through their 3x3 Gram matrix
        sx = 0.0
        sy = 0.0
        sr = 0.0
        for leg in legs:
            x, y = terms[leg, dyn.FOOT_X, j], terms[leg, dyn.FOOT_Y, j]
            sx += x
            sy += y
            sr += x * x + y * y
        # G = [[3, 0, -sy], [0, 3, sx], [-sy, sx, sr]], G lam = (-R_x, -R_y, -M_z)
        r0, r1, r2 = total_f, -force_y, -moment_z
        det = 3.0 * sr - sx * sx - sy * sy
        l2 = (3.0 * r2 + sy * r0 - sx * r1) / det if det != 0.0 else 0.0
        l0 = (r0 + sy * l2) / 3.0
        l1 = (r1 - sx * l2) / 3.0
        for leg in legs:
            x, y = terms[leg, dyn.FOOT_X, j], terms[leg, dyn.FOOT_Y, j]
            f[leg] = l0 - y * l2
            fy[leg] = l1 + x * l2
        return
    if criterion == FRICTION_RATIO:
        loaded = 0.0
        for leg in legs:
            if normal[leg] > 1e-9 * scale:
                loaded += normal[leg]
        for leg in legs:
            f[leg] = total_f * normal[leg] / loaded if normal[leg] > 1e-9 * scale and loaded > 0.0 else 0.0
    else:
        # sum over the criterion's terms of h_l (F_l - target_l)^2 with sum F = -R_x
        rates_squared = points[a, 1, j] ** 2 + points[b, 1, j] ** 2
        if criterion == ALL_MOTOR_POWER:
            for leg in range(4):
                rates_squared += points[leg, 1, j] ** 2 + points[leg, 4, j] ** 2
        rest = rates_squared <= 1e-24
        for index in range(3):
            leg = legs[index]
            w_d = 1.0 if rest else points[leg, 1, j] ** 2
            w_a = 1.0 if rest else points[leg, 4, j] ** 2
            if criterion == MOTOR_POWER and leg == single:
                continue
            if criterion == ACTUATOR_FORCE:
                w_d, w_a = 1.0, 1.0
            k_d, k_a = terms[leg, dyn.FOOT_VX_PER_XD, j], terms[leg, dyn.FOOT_VX_PER_ZD, j]
            alpha_d = -terms[leg, dyn.Q_X, j] - terms[leg, dyn.FOOT_VZ_PER_XD, j] * normal[leg]
            alpha_a = -terms[leg, dyn.Q_Z, j] - terms[leg, dyn.FOOT_VZ_PER_ZD, j] * normal[leg]
            h = w_d * k_d * k_d + w_a * k_a * k_a
            curvature[index] = h
            target[index] = (w_d * k_d * alpha_d + w_a * k_a * alpha_a) / h if h > 0.0 else 0.0
        free = 0
        for index in range(3):
            if not curvature[index] > 0.0:
                free += 1
        assigned = 0.0
        inverse_sum = 0.0
        for index in range(3):
            if curvature[index] > 0.0:
                assigned += target[index]
                inverse_sum += 1.0 / curvature[index]
        for index in range(3):
            leg = legs[index]
            if free > 0:
                # feet outside the criterion take the rest, equally (least squares)
                f[leg] = target[index] if curvature[index] > 0.0 else (total_f - assigned) / free
            else:
                f[leg] = target[index] + (total_f - assigned) / (curvature[index] * inverse_sum)
    # F_y: sum F_y = -R_y and sum x F_y = -M_z + sum y F, least squares
    sx = 0.0
    sxx = 0.0
    moment = -moment_z
    for leg in legs:
        x = terms[leg, dyn.FOOT_X, j]
        sx += x
        sxx += x * x
        moment += terms[leg, dyn.FOOT_Y, j] * f[leg]
    gram = 3.0 * sxx - sx * sx
    l0 = (sxx * -force_y - sx * moment) / gram
    l1 = (3.0 * moment + sx * force_y) / gram
    for leg in legs:
        fy[leg] = l0 + l1 * terms[leg, dyn.FOOT_X, j]


@outlined_kernel
def _friction_ratio_step(work: np.ndarray, support: np.ndarray, scale: float) -> float:
    """s minimising max |f_i + s null_i| / N_i over the feet whose friction is free.

    The maximum of a few |linear| / N_i is convex and piecewise linear in s: its
    minimum lies where one term vanishes or two meet, so checking those
    candidates is exact.  A free foot without load (N_i ~ 0, at a transition)
    can carry no friction: then s makes its friction zero.  work rows as in _resolve_point.
    """
    null, f, normal = work[0], work[1], work[2]
    largest = 0.0
    for leg in range(4):
        largest = max(largest, abs(null[leg]))
    if largest == 0.0:
        return 0.0
    for leg in range(4):
        if support[leg] and abs(null[leg]) > 1e-9 * largest and normal[leg] <= 1e-9 * scale:
            return -f[leg] / null[leg]
    best_step = 0.0
    best_value = np.inf
    for first in range(4):
        if not (support[first] and abs(null[first]) > 1e-9 * largest):
            continue
        for second in range(first, 4):
            if not (support[second] and abs(null[second]) > 1e-9 * largest):
                continue
            for sign in (1.0, -1.0):
                if first == second:
                    if sign < 0.0:
                        continue
                    candidate = -f[first] / null[first]
                else:
                    # (f1 + s n1)/N1 = sign (f2 + s n2)/N2
                    slope = null[first] / normal[first] - sign * null[second] / normal[second]
                    if slope == 0.0:
                        continue
                    candidate = (sign * f[second] / normal[second] - f[first] / normal[first]) / slope
                value = 0.0
                for leg in range(4):
                    if support[leg] and abs(null[leg]) > 1e-9 * largest:
                        value = max(value, abs(f[leg] + candidate * null[leg]) / normal[leg])
                if value < best_value:
                    best_value = value
                    best_step = candidate
    return best_step


# Time points per block: the leg kernels run vectorized over a block.
BLOCK = 128


@kernel
def _resolve_point(
    j: int,
    i: int,
    phase: int,
    points: np.ndarray,
    terms: np.ndarray,
    leg_geometry: np.ndarray,
    body_mass: float,
    g: float,
    a_C: float,
    criterion: int,
    tangential_stiffness: float,
    total_mass: float,
    lateral: bool,
    support: np.ndarray,
    normal: np.ndarray,
    friction: np.ndarray,
    friction_y: np.ndarray,
    thrust_x: np.ndarray,
    thrust_z: np.ndarray,
    margin: np.ndarray,
    mu: np.ndarray,
    min_normal: np.ndarray,
    checksum: np.ndarray,
    work: np.ndarray,
) -> int:
    """Forces at point j of the block (time index i); returns the status code.

    points: slider states (4, 6, BLOCK); terms: leg_dynamics outputs (4, N_OUTPUTS, BLOCK).
    """
    status = OK
    weight_scale = total_mass * g
    for leg in range(4):
        c = leg_geometry[leg]
        rho_squared = (points[leg, 0, j] - c[0]) ** 2 + (c[2] - c[1]) ** 2
        if rho_squared + (points[leg, 3, j] - c[3]) ** 2 >= 4.0 * c[4] * c[4]:
            status = UNREACHABLE
        elif rho_squared == 0.0:
            status = NO_LEG_PLANE

    # Resultants of body and legs (inertia plus gravity) and their moments about C.
    force_x = -body_mass * a_C
    force_y = 0.0
    force_z = -body_mass * g
    moment_x = 0.0
    moment_y = 0.0
    moment_z = 0.0
    for leg in range(4):
        force_x += terms[leg, dyn.FORCE_X, j]
        force_y += terms[leg, dyn.FORCE_Y, j]
        force_z += terms[leg, dyn.FORCE_Z, j]
        moment_x += terms[leg, dyn.MOMENT_X, j]
        moment_y += terms[leg, dyn.MOMENT_Y, j]
        moment_z += terms[leg, dyn.MOMENT_Z, j]

    # Support legs: the double-support pair a, b and the single leg on the other side.
    a = DOUBLE_SUPPORT_FIRST[phase]
    b = a + 2
    single = 1 - a if support[1 - a, i] else 3 - a
    xa, ya = terms[a, dyn.FOOT_X, j], terms[a, dyn.FOOT_Y, j]
    xb, yb = terms[b, dyn.FOOT_X, j], terms[b, dyn.FOOT_Y, j]
    xc, yc = terms[single, dyn.FOOT_X, j], terms[single, dyn.FOOT_Y, j]
    # All support feet stand on the ground plane, so sum z F = z_ground sum F and the
    # normal forces decouple from the friction:
    #   sum N = -R_z,  sum y N = -M_x,  sum x N = M_y - z_ground R_x.
    z_ground = (terms[a, dyn.FOOT_Z, j] + terms[b, dyn.FOOT_Z, j] + terms[single, dyn.FOOT_Z, j]) / 3.0
    total_n = -force_z
    # With lateral friction sum F_y = -R_y enters sum M_x through z F_y.
    moment_n_y = -moment_x - z_ground * force_y if lateral else -moment_x
    moment_n_x = moment_y - z_ground * force_x
    # Cramer's rule on [[1, 1, 1], [ya, yb, yc], [xa, xb, xc]].
    det = (yb - ya) * (xc - xa) - (yc - ya) * (xb - xa)
    span = max(abs(xa - xc), abs(xb - xc), abs(ya - yc), abs(yb - yc))
    if not abs(det) > 1e-9 * span * span:
        if status == OK:
            status = DEGENERATE_SUPPORT
        det = 1.0
    n_a = (total_n * (yb * xc - yc * xb) - moment_n_y * (xc - xb) + moment_n_x * (yc - yb)) / det
    n_b = (total_n * (yc * xa - ya * xc) - moment_n_y * (xa - xc) + moment_n_x * (ya - yc)) / det
    n_c = total_n - n_a - n_b

    # Friction: sum F = -R_x and sum y F = M_z leave one free direction
    # (yb - yc, yc - ya, ya - yb); start from the least-norm solution.
    total_f = -force_x
    moment_f = moment_z
    sum_y = ya + yb + yc
    sum_yy = ya * ya + yb * yb + yc * yc
    gram = 3.0 * sum_yy - sum_y * sum_y
    if not gram > 0.0:
        gram = 1.0
    lam0 = (sum_yy * total_f - sum_y * moment_f) / gram
    lam1 = (3.0 * moment_f - sum_y * total_f) / gram
    f_a = lam0 + lam1 * ya
    f_b = lam0 + lam1 * yb
    f_c = lam0 + lam1 * yc
    null_a = yb - yc
    null_b = yc - ya
    null_c = ya - yb

    # Fix the free direction s: F = f + s * null.
    # work rows: 0 null direction, 1 friction, 2 normal force, 3 lateral friction (per leg)
    for row in range(4):
        for leg in range(4):
            work[row, leg] = 0.0
    work[0, a], work[0, b], work[0, single] = null_a, null_b, null_c
    work[1, a], work[1, b], work[1, single] = f_a, f_b, f_c
    work[2, a], work[2, b], work[2, single] = n_a, n_b, n_c
    if lateral:
        _lateral_split(a, b, single, points, terms, j, force_x, force_y, moment_z, criterion, weight_scale, work)
        step = 0.0
    elif criterion == FRICTION_RATIO:
        step = _friction_ratio_step(work, support[:, i], weight_scale)
    else:
        # At rest the slider rates vanish together: the power criteria then weigh the
        # thrusts equally, their limit as the speeds go to zero.
        rates_squared = points[a, 1, j] ** 2 + points[b, 1, j] ** 2
        if criterion == ALL_MOTOR_POWER:
            for leg in range(4):
                rates_squared += points[leg, 1, j] ** 2 + points[leg, 4, j] ** 2
        rest = rates_squared <= 1e-24
        numerator = 0.0
        denominator = 0.0
        for leg in range(4):
            # F_D = alpha_d + s beta_d and F_A = alpha_a + s beta_a (Jourdain, eq 27)
            f_value, null_value, n_value = work[1, leg], work[0, leg], work[2, leg]
            alpha_d = (
                -terms[leg, dyn.Q_X, j]
                - terms[leg, dyn.FOOT_VX_PER_XD, j] * f_value
                - terms[leg, dyn.FOOT_VZ_PER_XD, j] * n_value
            )
            beta_d = -terms[leg, dyn.FOOT_VX_PER_XD, j] * null_value
            alpha_a = (
                -terms[leg, dyn.Q_Z, j]
                - terms[leg, dyn.FOOT_VX_PER_ZD, j] * f_value
                - terms[leg, dyn.FOOT_VZ_PER_ZD, j] * n_value
            )
            beta_a = -terms[leg, dyn.FOOT_VX_PER_ZD, j] * null_value
            w_d = 1.0 if rest else points[leg, 1, j] ** 2
            w_a = 1.0 if rest else points[leg, 4, j] ** 2
            if criterion == MOTOR_POWER:
                if leg == a or leg == b:
                    numerator += w_d * alpha_d * beta_d
                    denominator += w_d * beta_d * beta_d
            elif criterion == ALL_MOTOR_POWER:
                numerator += w_d * alpha_d * beta_d + w_a * alpha_a * beta_a
                denominator += w_d * beta_d * beta_d + w_a * beta_a * beta_a
            elif criterion == ACTUATOR_FORCE:
                numerator += alpha_d * beta_d + alpha_a * beta_a
                denominator += beta_d * beta_d + beta_a * beta_a
            else:  # FOOT_FORCE: w_N N^2 + w_T F^2 with N fixed
                numerator += tangential_stiffness * f_value * null_value
                denominator += tangential_stiffness * null_value * null_value
        # Should a criterion leave s free, keep the least-norm friction (s = 0).
        step = -numerator / denominator if denominator > 1e-30 * (1.0 + abs(numerator)) else 0.0

    # Stability margin: signed distance of the robot's centre of mass (ground
    # projection) to the nearest edge of the support triangle; > 0 inside.
    centre_x = 0.0
    centre_y = 0.0
    for leg in range(4):
        centre_x += terms[leg, dyn.MASS_MOMENT_X, j]
        centre_y += terms[leg, dyn.MASS_MOMENT_Y, j]
    centre_x /= total_mass
    centre_y /= total_mass
    margin[i] = min(
        _edge_distance(xa, ya, xb, yb, xc, yc, centre_x, centre_y),
        _edge_distance(xb, yb, xc, yc, xa, ya, centre_x, centre_y),
        _edge_distance(xc, yc, xa, ya, xb, yb, centre_x, centre_y),
    )

    smallest_normal = np.inf
    # The sum of every output: NaN or infinite exactly when one of them is.  Tested
    # outside the kernels, where no fastmath flag can fold the test away.
    total = margin[i]
    for leg in range(4):
        n_value = work[2, leg]
        f_value = work[1, leg] + step * work[0, leg]
        fy_value = work[3, leg]
        per_xd_f, per_xd_n = terms[leg, dyn.FOOT_VX_PER_XD, j], terms[leg, dyn.FOOT_VZ_PER_XD, j]
        per_zd_f, per_zd_n = terms[leg, dyn.FOOT_VX_PER_ZD, j], terms[leg, dyn.FOOT_VZ_PER_ZD, j]
        t_x = (
            -terms[leg, dyn.Q_X, j]
            - f_value * per_xd_f
            - fy_value * terms[leg, dyn.FOOT_VY_PER_XD, j]
            - n_value * per_xd_n
        )
        t_z = (
            -terms[leg, dyn.Q_Z, j]
            - f_value * per_zd_f
            - fy_value * terms[leg, dyn.FOOT_VY_PER_ZD, j]
            - n_value * per_zd_n
        )
        normal[leg, i] = n_value
        friction[leg, i] = f_value
        friction_y[leg, i] = fy_value
        # the friction coefficient the foot needs; NaN for a swing foot
        tangential = math.sqrt(f_value * f_value + fy_value * fy_value)
        if not support[leg, i]:
            mu[leg, i] = np.nan
        elif n_value <= 1e-9 * weight_scale:
            mu[leg, i] = 0.0 if tangential <= 1e-9 * weight_scale else np.inf
        else:
            mu[leg, i] = tangential / n_value
        if support[leg, i]:
            smallest_normal = min(smallest_normal, n_value)
        thrust_x[leg, i] = t_x
        thrust_z[leg, i] = t_z
        total += n_value + f_value + fy_value + t_x + t_z
    min_normal[i] = smallest_normal
    checksum[i] = total + smallest_normal
    return status


@outlined_kernel
def phase_grid(t: np.ndarray, laws: tuple, phase: np.ndarray, since: np.ndarray) -> None:
    """Global phase index and time since the phase started, for every time point (a few ns each)."""
    for i in range(t.shape[0]):
        phase[i], since[i] = phase_of(t[i], laws)


@kernel
def _resolve_range(
    start: int,
    stop: int,
    phase: np.ndarray,
    since: np.ndarray,
    laws: tuple,
    leg_geometry: np.ndarray,
    leg_weights: np.ndarray,
    body_mass: float,
    g: float,
    a_C: float,
    criterion: int,
    tangential_stiffness: float,
    total_mass: float,
    lateral: bool,
    normal: np.ndarray,
    friction: np.ndarray,
    friction_y: np.ndarray,
    thrust_x: np.ndarray,
    thrust_z: np.ndarray,
    margin: np.ndarray,
    mu: np.ndarray,
    min_normal: np.ndarray,
    checksum: np.ndarray,
    support: np.ndarray,
    status: np.ndarray,
) -> None:
    """Points start..stop-1 in blocks of BLOCK: slider states, then the four leg
    kernels vectorized over the block, then the per-point force solution."""
    points = np.empty((4, 6, BLOCK))
    terms = np.empty((4, dyn.N_OUTPUTS, BLOCK))
    work = np.empty((6, 4))
    for block_start in range(start, stop, BLOCK):
        size = min(BLOCK, stop - block_start)
        for j in range(BLOCK):
            i = block_start + min(j, size - 1)  # pad the last block with its last point
            for leg in range(4):
                support[leg, i] = slider_state(leg, phase[i], since[i], laws, points[leg, :, j])
        for leg in range(4):
            c = leg_geometry[leg]
            dyn.leg_dynamics_block(points[leg], c[0], c[1], c[2], c[3], c[4], leg_weights[leg], terms[leg])
        for j in range(size):
            i = block_start + j
            status[i] = _resolve_point(
                j,
                i,
                phase[i] % 4,
                points,
                terms,
                leg_geometry,
                body_mass,
                g,
                a_C,
                criterion,
                tangential_stiffness,
                total_mass,
                lateral,
                support,
                normal,
                friction,
                friction_y,
                thrust_x,
                thrust_z,
                margin,
                mu,
                min_normal,
                checksum,
                work,
            )


@parallel_kernel
def resolve_grid(
    phase: np.ndarray,
    since: np.ndarray,
    laws: tuple,
    leg_geometry: np.ndarray,
    leg_weights: np.ndarray,
    body_mass: float,
    g: float,
    a_C: float,
    criterion: int,
    tangential_stiffness: float,
    total_mass: float,
    lateral: bool,
    normal: np.ndarray,
    friction: np.ndarray,
    friction_y: np.ndarray,
    thrust_x: np.ndarray,
    thrust_z: np.ndarray,
    margin: np.ndarray,
    mu: np.ndarray,
    min_normal: np.ndarray,
    checksum: np.ndarray,
    support: np.ndarray,
    status: np.ndarray,
    chunks: int,
) -> None:
    """Solve every point, given as (phase index, time since the phase started);
    outputs are (4, n) arrays, a row per leg.  ``chunks`` contiguous pieces run
    in parallel."""
    n = phase.shape[0]
    chunks = max(1, min(n, chunks))
    for chunk in numba.prange(chunks):
        _resolve_range(
            chunk * n // chunks,
            (chunk + 1) * n // chunks,
            phase,
            since,
            laws,
            leg_geometry,
            leg_weights,
            body_mass,
            g,
            a_C,
            criterion,
            tangential_stiffness,
            total_mass,
            lateral,
            normal,
            friction,
            friction_y,
            thrust_x,
            thrust_z,
            margin,
            mu,
            min_normal,
            checksum,
            support,
            status,
        )
