"""The split with four feet down (docs/model.md, "Four feet down"): the whole-robot
equations no longer fix the normal forces, and the criterion fixes N and F together.

Unknowns u = (N_1..N_4, F_1..F_4), and F_y,1..F_y,4 with lateral friction; the five
(six) whole-robot equations A u = b leave three (six) free directions u = u_p + Z s.
The quadratic criteria are minimised over s exactly, one objective after another
(``lexicographic_split``): the criterion, then the SPEC's tie-break sum (F_D^2 + F_A^2),
then sum F_y^2, then the least-norm u, each over the minimisers of the ones before.
friction-ratio minimises the largest |F| / N (``friction_ratio_split``).

Everything here is small dense linear algebra written out for numba: a point with
four feet down costs a few microseconds, against a fifth of one for three feet.
"""

from __future__ import annotations

import math

import numpy as np

from quadsym.dynamics.criteria import (
    COUNTS_F_A,
    FOOT_FORCES,
    OBJECTIVE,
    RATE_WEIGHTED,
    RATIO,
    THRUST_TIE_BREAK,
    THRUSTS,
)
from quadsym.dynamics.forces import (
    P_CHECKSUM,
    P_FRICTION,
    P_LATERAL,
    P_MARGIN,
    P_NORMAL,
    P_THRUST_X,
    P_THRUST_Z,
    XD,
    ZD,
    LegTerms,
    SplitTerms,
)
from quadsym.dynamics.jit import outlined_kernel
from quadsym.dynamics.kernels.cone import active_set_minimum, largest_excess
from quadsym.dynamics.kernels.linalg import lexicographic_minimum, particular_and_null, solve_linear
from quadsym.dynamics.kernels.whole_robot import (
    body_constants,
    centre_of_mass,
    edge_distance,
    jourdain_thrusts,
    robot_resultants,
)
from quadsym.dynamics.status import DEGENERATE_SUPPORT, OK
from quadsym.generated import leg_dynamics as dyn

# Golden-section steps of friction-ratio's search along the normal forces' free mode:
# 0.618^64 ~ 4e-14 of the interval (the ratio, flat at its minimum, to rounding).
GOLDEN_STEPS = 64
# A split inside the friction cones may leave one by this fraction of the weight
# (rounding on a face of the cones).
CONE_TOLERANCE = 1e-10


@outlined_kernel
def whole_robot_constraints(terms, j, resultants, lateral: bool):
    """(A, b) of the whole-robot equations in u = (N, F[, F_y]) of the four feet.

    All feet stand on the ground plane (z = z_ground), so the moments of the
    tangential forces about x and y follow from their sums:
      sum N = -R_z,  sum y N = -M_x (- z_ground R_y),  sum x N = M_y - z_ground R_x,
      sum F = -R_x,  and sum y F = M_z, or with lateral friction
      sum F_y = -R_y and sum (x F_y - y F) = -M_z.
    """
    force_x, force_y, force_z, moment_x, moment_y, moment_z = resultants
    rows = 6 if lateral else 5
    size = 12 if lateral else 8
    a = np.zeros((rows, size))
    b = np.zeros(rows)
    z_ground = 0.0
    for leg in range(4):
        z_ground += 0.25 * terms[leg, dyn.FOOT_Z, j]
    for leg in range(4):
        x, y = terms[leg, dyn.FOOT_X, j], terms[leg, dyn.FOOT_Y, j]
        a[0, leg], a[1, leg], a[2, leg] = 1.0, y, x
        a[3, 4 + leg] = 1.0
        if lateral:
            a[4, 8 + leg] = 1.0
            a[5, 8 + leg], a[5, 4 + leg] = x, -y
        else:
            a[4, 4 + leg] = y
    b[0] = -force_z
    b[1] = -moment_x - z_ground * force_y if lateral else -moment_x
    b[2] = moment_y - z_ground * force_x
    b[3] = -force_x
    if lateral:
        b[4], b[5] = -force_y, -moment_z
    else:
        b[4] = moment_z
    return a, b


@outlined_kernel
def thrust_rows(terms, j, leg: int, size: int):
    """(d_x, J_x, d_z, J_z): F_D = d_x - J_x . u and F_A = d_z - J_z . u of a leg (eq 27)."""
    j_x = np.zeros(size)
    j_z = np.zeros(size)
    j_x[leg], j_z[leg] = terms[leg, dyn.FOOT_VZ_PER_XD, j], terms[leg, dyn.FOOT_VZ_PER_ZD, j]
    j_x[4 + leg], j_z[4 + leg] = terms[leg, dyn.FOOT_VX_PER_XD, j], terms[leg, dyn.FOOT_VX_PER_ZD, j]
    if size == 12:
        j_x[8 + leg], j_z[8 + leg] = terms[leg, dyn.FOOT_VY_PER_XD, j], terms[leg, dyn.FOOT_VY_PER_ZD, j]
    return -terms[leg, dyn.Q_X, j], j_x, -terms[leg, dyn.Q_Z, j], j_z


@outlined_kernel
def thrust_objective(points, terms, j, size: int, power: bool, counts_f_a: bool):
    """(H, g) of sum over the legs of w_d F_D^2 + w_a F_A^2: the squared slider rates
    as weights for the power criteria, else 1 (0 for F_A where the criterion counts F_D
    alone).  With four feet down every leg is on the ground, where z' = 0: a power
    criterion gives F_A no weight whether it counts F_A or not, and a pair criterion
    sums over both pairs, all four legs (SPEC section 8)."""
    hessian = np.zeros((size, size))
    gradient = np.zeros(size)
    for leg in range(4):
        d_x, j_x, d_z, j_z = thrust_rows(terms, j, leg, size)
        rate_x, rate_z = points[leg, XD, j], points[leg, ZD, j]
        w_d = rate_x * rate_x if power else 1.0
        w_a = rate_z * rate_z if power else (1.0 if counts_f_a else 0.0)
        for row in range(size):
            for column in range(size):
                hessian[row, column] += w_d * j_x[row] * j_x[column] + w_a * j_z[row] * j_z[column]
        gradient += w_d * d_x * j_x + w_a * d_z * j_z
    return hessian, gradient


# The most objectives a split minimises in turn: the criterion, the SPEC's tie-break,
# sum F_y^2 and the least-norm forces.
MOST_STAGES = 4


@outlined_kernel
def split_stages(points, terms, j, size: int, split: SplitTerms):
    """(hessians, gradients, count): the objectives a quadratic criterion's split
    minimises in turn (``linalg.lexicographic_minimum``): the criterion, then the SPEC's
    tie-break sum (F_D^2 + F_A^2), then sum F_y^2, then the least-norm u."""
    hessians = np.zeros((MOST_STAGES, size, size))
    gradients = np.zeros((MOST_STAGES, size))
    count = 0
    criterion = split.criterion
    objective = OBJECTIVE[criterion] if criterion >= 0 else -1  # -1: the normal forces alone
    if objective == FOOT_FORCES:
        for k in range(size):
            hessians[count, k, k] = 1.0 if k < 4 else split.tangential_stiffness
        count += 1
    elif objective == THRUSTS:
        hessian, gradient = thrust_objective(points, terms, j, size, RATE_WEIGHTED[criterion], COUNTS_F_A[criterion])
        hessians[count], gradients[count] = hessian, gradient
        count += 1
        if THRUST_TIE_BREAK[criterion]:  # the SPEC's tie-break among the power criteria's minimisers
            hessian, gradient = thrust_objective(points, terms, j, size, False, True)
            hessians[count], gradients[count] = hessian, gradient
            count += 1
    if size == 12:  # least lateral friction where the criterion leaves it free
        for k in range(8, 12):
            hessians[count, k, k] = 1.0
        count += 1
    # whatever is still free: the least-norm forces
    for k in range(size):
        hessians[count, k, k] = 1.0
    return hessians, gradients, count + 1


@outlined_kernel
def lexicographic_split(points, terms, j, particular, basis, split: SplitTerms):
    """u minimising the criterion over the feasible set, then the tie-breaks in turn."""
    hessians, gradients, count = split_stages(points, terms, j, particular.shape[0], split)
    return lexicographic_minimum(hessians, gradients, count, particular, basis)


@outlined_kernel
def cone_rows(mu: float, size: int):
    """Rows C with C u <= 0 exactly when every foot's |F_i| <= mu N_i (so N_i >= 0):
    F_i - mu N_i and -F_i - mu N_i."""
    rows = np.zeros((8, size))
    for leg in range(4):
        rows[2 * leg, 4 + leg], rows[2 * leg, leg] = 1.0, -mu
        rows[2 * leg + 1, 4 + leg], rows[2 * leg + 1, leg] = -1.0, -mu
    return rows


@outlined_kernel
def inside_cones(points, terms, j, particular, basis, split: SplitTerms, u, scale: float):
    """The quadratic criterion's split ``u`` if it keeps every foot inside its friction
    cone, else the criterion's least inside the cones (``cone.active_set_minimum``,
    the same tie-breaks after it), else, where no split fits them, the split that needs
    the least mu (``friction_ratio_split``)."""
    rows = cone_rows(split.mu, particular.shape[0])
    tolerance = CONE_TOLERANCE * scale
    if largest_excess(rows, u) <= tolerance:
        return u
    hessians, gradients, count = split_stages(points, terms, j, particular.shape[0], split)
    constrained, found = active_set_minimum(hessians, gradients, count, particular, basis, rows, tolerance)
    return constrained if found else friction_ratio_split(particular, basis)


@outlined_kernel
def chebyshev_friction(friction, directions, normal) -> tuple:
    """(largest |F_i| / N_i, step s) minimising max_i |friction_i + directions_i . s| / N_i
    over s in R^2, exactly: the optimum of this linear programme in (s, r) is a vertex
    where three of the eight constraints +-(F_i) <= r N_i hold with equality, so every
    choice of three feet and signs is solved and the best feasible one kept."""
    best_value, best_1, best_2 = np.inf, 0.0, 0.0
    matrix = np.empty((3, 3))
    rhs = np.empty(3)
    for skip in range(4):
        for pattern in range(4):  # the third sign fixed: +-(all three) is one vertex
            row = 0
            for leg in range(4):
                if leg == skip:
                    continue
                sign = 1.0
                if row < 2 and (pattern >> row) & 1:
                    sign = -1.0
                matrix[row, 0] = sign * directions[leg, 0] / normal[leg]
                matrix[row, 1] = sign * directions[leg, 1] / normal[leg]
                matrix[row, 2] = -1.0
                rhs[row] = -sign * friction[leg] / normal[leg]
                row += 1
            if not solve_linear(matrix, rhs):
                continue
            value = 0.0
            for leg in range(4):
                value = max(
                    value, abs(friction[leg] + directions[leg, 0] * rhs[0] + directions[leg, 1] * rhs[1]) / normal[leg]
                )
            if value < best_value:
                best_value, best_1, best_2 = value, rhs[0], rhs[1]
    return best_value, best_1, best_2


@outlined_kernel
def normal_mode(particular, basis):
    """(N_p, nu, directions): the normal forces as N_p + t nu, nu the free mode of the N
    equations (unit length), and the friction's free directions (4, 2) without lateral
    friction: the basis columns with no N part."""
    normal = particular[:4].copy()
    mode = np.zeros(4)
    directions = np.zeros((4, 2))
    column = 0
    for k in range(basis.shape[1]):
        weight = 0.0
        for leg in range(4):
            weight += basis[leg, k] * basis[leg, k]
        if weight > 0.5:  # the N equations decouple from F: a column is one or the other
            mode[:] = basis[:4, k]
        elif column < 2:
            directions[:, column] = basis[4:8, k]
            column += 1
    return normal, mode, directions


@outlined_kernel
def normal_interval(normal, mode) -> tuple:
    """(t_low, t_high) where every N_p + t nu > 0 (t_low > t_high where no split keeps
    all four feet loaded), and the t of the largest smallest N."""
    low, high = -np.inf, np.inf
    for leg in range(4):
        if mode[leg] > 0.0:
            low = max(low, -normal[leg] / mode[leg])
        elif mode[leg] < 0.0:
            high = min(high, -normal[leg] / mode[leg])
        elif normal[leg] <= 0.0:
            low, high = np.inf, -np.inf
    return low, high


@outlined_kernel
def friction_ratio_split(particular, basis) -> np.ndarray:
    """u = (N, F) minimising the largest |F_i| / N_i (no lateral friction).

    For fixed normal forces the least ratio is a linear programme in the friction's
    two free directions (``chebyshev_friction``, exact).  Along the normal forces'
    one free mode t the least ratio g(t) is quasi-convex (each sublevel set is the
    projection of a convex set), so a golden-section search on the interval where
    every N > 0 finds its minimum to rounding.  Where no split loads all four feet
    the most balanced normal forces are taken and friction by least norm.
    """
    normal, mode, directions = normal_mode(particular, basis)
    friction = particular[4:8].copy()
    low, high = normal_interval(normal, mode)
    u = particular.copy()
    if not low < high or not math.isfinite(low) or not math.isfinite(high):
        t = most_balanced(normal, mode)
        for leg in range(4):
            u[leg] = normal[leg] + t * mode[leg]
        return u
    ratio = 0.5 * (3.0 - math.sqrt(5.0))
    left, right = low, high
    inner_1 = left + ratio * (right - left)
    inner_2 = right - ratio * (right - left)
    value_1 = ratio_at(inner_1, normal, mode, friction, directions)[0]
    value_2 = ratio_at(inner_2, normal, mode, friction, directions)[0]
    for _ in range(GOLDEN_STEPS):
        if value_1 <= value_2:
            right, inner_2, value_2 = inner_2, inner_1, value_1
            inner_1 = left + ratio * (right - left)
            value_1 = ratio_at(inner_1, normal, mode, friction, directions)[0]
        else:
            left, inner_1, value_1 = inner_1, inner_2, value_2
            inner_2 = right - ratio * (right - left)
            value_2 = ratio_at(inner_2, normal, mode, friction, directions)[0]
    t = inner_1 if value_1 <= value_2 else inner_2
    _, s1, s2 = ratio_at(t, normal, mode, friction, directions)
    for leg in range(4):
        u[leg] = normal[leg] + t * mode[leg]
        u[4 + leg] = friction[leg] + directions[leg, 0] * s1 + directions[leg, 1] * s2
    return u


@outlined_kernel
def ratio_at(t, normal, mode, friction, directions) -> tuple:
    loads = np.empty(4)
    for leg in range(4):
        loads[leg] = normal[leg] + t * mode[leg]
    return chebyshev_friction(friction, directions, loads)


@outlined_kernel
def most_balanced(normal, mode) -> float:
    """t maximising min_i (N_p,i + t nu_i): where two of the lines meet, or at a
    free end."""
    best_t, best_value = 0.0, -np.inf
    for first in range(4):
        for second in range(first + 1, 4):
            if mode[first] == mode[second]:
                continue
            t = (normal[second] - normal[first]) / (mode[first] - mode[second])
            value = np.inf
            for leg in range(4):
                value = min(value, normal[leg] + t * mode[leg])
            if value > best_value:
                best_t, best_value = t, value
    return best_t


@outlined_kernel
def four_feet_margin(terms, j, total_mass: float) -> float:
    """Signed distance of the centre of mass (ground projection) to the nearest edge of
    the support polygon of four feet, the convex hull's edges; > 0 inside."""
    centre_x, centre_y = centre_of_mass(terms, j, total_mass)
    margin = np.inf
    for p in range(4):
        for q in range(p + 1, 4):
            px, py = terms[p, dyn.FOOT_X, j], terms[p, dyn.FOOT_Y, j]
            qx, qy = terms[q, dyn.FOOT_X, j], terms[q, dyn.FOOT_Y, j]
            sides = 0.0
            other = -1
            hull_edge = True
            for r in range(4):
                if r == p or r == q:
                    continue
                side = (qx - px) * (terms[r, dyn.FOOT_Y, j] - py) - (qy - py) * (terms[r, dyn.FOOT_X, j] - px)
                if sides * side < 0.0:
                    hull_edge = False
                sides = side if sides == 0.0 else sides
                other = r
            if hull_edge and other >= 0:
                rx, ry = terms[other, dyn.FOOT_X, j], terms[other, dyn.FOOT_Y, j]
                margin = min(margin, edge_distance(px, py, qx, qy, rx, ry, centre_x, centre_y))
    return margin


@outlined_kernel
def resolve_four_feet(j, i, points, terms, robot: LegTerms, split: SplitTerms, per_leg, per_point) -> int:
    """Every output at point j of the block (time index i) with four feet down; the
    point's status (DEGENERATE_SUPPORT where the equations lose rank)."""
    lateral = split.lateral
    resultants = robot_resultants(terms, j, body_constants(robot))
    a, b = whole_robot_constraints(terms, j, resultants, lateral)
    particular, basis, ok = particular_and_null(a, b)
    normals_only = split.criterion < 0  # criteria.NORMAL_FORCES_ONLY
    if not normals_only and OBJECTIVE[split.criterion] == RATIO and not lateral:
        u = friction_ratio_split(particular, basis)
    elif normals_only:
        # the least-norm normal forces, linear in the resultants (N = N0 + v^2 N2 at a
        # gait fraction) and, in the friction row, their free mode (kernels.cases.edge_parts)
        u = particular.copy()
        u[4:8] = normal_mode(particular, basis)[1]
    else:
        u = lexicographic_split(points, terms, j, particular, basis, split)
        if split.mu < np.inf:
            u = inside_cones(points, terms, j, particular, basis, split, u, robot.total_mass * robot.g)
    total = 0.0
    for leg in range(4):
        n_value, f_value = u[leg], u[4 + leg]
        fy_value = u[8 + leg] if lateral else 0.0
        thrust_x, thrust_z = jourdain_thrusts(terms, leg, j, f_value, fy_value, n_value)
        per_leg[P_NORMAL, leg, i] = n_value
        per_leg[P_FRICTION, leg, i] = f_value
        per_leg[P_LATERAL, leg, i] = fy_value
        per_leg[P_THRUST_X, leg, i] = thrust_x
        per_leg[P_THRUST_Z, leg, i] = thrust_z
        total += n_value + f_value + fy_value + thrust_x + thrust_z
    margin = four_feet_margin(terms, j, robot.total_mass)
    per_point[P_MARGIN, i] = margin
    per_point[P_CHECKSUM, i] = total + margin
    return OK if ok else DEGENERATE_SUPPORT
