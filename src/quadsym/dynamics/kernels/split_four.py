"""The split with four feet down (docs/model.md, "Four feet down"): the whole-robot
equations no longer fix the normal forces, and the criterion fixes N and F together.

Unknowns u = (N_1..N_4, F_1..F_4), and F_y,1..F_y,4 with lateral friction; the five
(six) whole-robot equations A u = b leave three (six) free directions u = u_p + Z s.
The quadratic criteria are minimised over s exactly, one objective after another:
the criterion, then the SPEC's tie-break sum (F_D^2 + F_A^2), then sum F_y^2, then
the least-norm u, each over the minimisers of the ones before.  Without lateral
friction the structure gives each stage in closed form (``split_four_closed``), and
friction-ratio its vertices (``split_four_ratio``); ``resolve_four_feet`` takes those.
Here is what they fall back on (``general_four_feet``): ``lexicographic_split`` does
the stages for any criterion by eigen-decompositions (with lateral friction, and where
a closed-form stage is singular), ``inside_cones`` the splits inside the friction
cones by active sets, and ``friction_ratio_split`` friction-ratio over the vertices
of its linear-fractional programme with the active sets' tie-break.
"""

from __future__ import annotations

import math

import numpy as np

from quadsym.dynamics.criteria import (
    COUNTS_F_A,
    FOOT_FORCES,
    OBJECTIVE,
    QUADRATIC,
    RATE_WEIGHTED,
    RATIO,
    THRUST_TIE_BREAK,
    THRUSTS,
)
from quadsym.dynamics.forces import (
    P_CHECKSUM,
    P_MARGIN,
    XD,
    ZD,
    LegTerms,
    SplitTerms,
)
from quadsym.dynamics.jit import outlined_kernel
from quadsym.dynamics.kernels.cone import active_set_minimum, largest_excess
from quadsym.dynamics.kernels.cone_lateral import inside_pyramids
from quadsym.dynamics.kernels.linalg import lexicographic_minimum, particular_and_null, solve_linear
from quadsym.dynamics.kernels.split_four_closed import closed_form_split, inside_all_cones
from quadsym.dynamics.kernels.split_four_ratio import ratio_split
from quadsym.dynamics.kernels.whole_robot import (
    body_constants,
    four_feet_margin,
    robot_resultants,
    store_leg_forces,
)
from quadsym.dynamics.status import DEGENERATE_SUPPORT, OK
from quadsym.generated import leg_dynamics as dyn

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
def least_inside(hessians, gradients, count: int, particular, basis, rows, tolerance: float) -> tuple:
    """(u, found): the lexicographic minimum of the objectives with rows @ u <= tolerance:
    the unconstrained one where it satisfies them, else by active sets."""
    u = lexicographic_minimum(hessians, gradients, count, particular, basis)
    if largest_excess(rows, u) <= tolerance:
        return u, True
    return active_set_minimum(hessians, gradients, count, particular, basis, rows, tolerance)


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
    return constrained if found else friction_ratio_split(points, terms, j, particular, basis, scale)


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


# Friction-ratio vertices this close (relative, in the ratio) tie: the tie-break decides.
RATIO_TIE = 1e-9


@outlined_kernel
def ratio_vertices(normal, mode, friction, directions) -> tuple:
    """(r, t, s1, s2, unloaded, ties): the least largest |F_i| / N_i over N = N_p + t nu >= 0 and
    F = F_p + D s, exactly, the foot it unloads (-1: none) and the number of distinct
    vertices within RATIO_TIE of it.

    With w = r t the conditions sigma_i F_i <= r N_i = r N_p,i + w nu_i are linear in
    (s1, s2, r, w), and the least r is at a vertex: either one sign's condition of each
    of the four feet holds with equality (four linear equations, one system per choice
    of signs), or one foot is unloaded and without friction (both its conditions hold:
    t puts its N at zero) and two others bind (three equations in s1, s2, r)."""
    found = np.full((16, 5), -1.0)  # r, t, s1, s2 and the unloaded foot (-1: none) of each feasible vertex
    count = 0
    matrix = np.empty((4, 4))
    rhs = np.empty(4)
    for pattern in range(16):
        for leg in range(4):
            sign = -1.0 if (pattern >> leg) & 1 else 1.0
            # sign (F_p + D s)_i = r N_p,i + w nu_i, multiplied through by sign
            matrix[leg, 0], matrix[leg, 1] = directions[leg, 0], directions[leg, 1]
            matrix[leg, 2], matrix[leg, 3] = -sign * normal[leg], -sign * mode[leg]
            rhs[leg] = -friction[leg]
        if not solve_linear(matrix, rhs) or not rhs[2] > 0.0:
            continue
        t = rhs[3] / rhs[2]
        largest = 0.0
        for leg in range(4):
            load = normal[leg] + t * mode[leg]
            force = friction[leg] + directions[leg, 0] * rhs[0] + directions[leg, 1] * rhs[1]
            largest = max(largest, abs(force) / load if load > 0.0 else np.inf)
        if largest <= rhs[2] * (1.0 + RATIO_TIE):  # every foot inside the cones at r
            found[count, 0], found[count, 1], found[count, 2], found[count, 3] = largest, t, rhs[0], rhs[1]
            count += 1
    # vertices where one foot is unloaded and without friction (both its conditions hold):
    # t puts N_i at zero, and two of the other feet bind with one sign each
    found = np.concatenate((found[:count], np.full((48, 5), -1.0)))
    small = np.empty((3, 3))
    values = np.empty(3)
    loads = np.empty(4)
    for unloaded in range(4):
        if mode[unloaded] == 0.0:
            continue
        t = -normal[unloaded] / mode[unloaded]
        for leg in range(4):
            loads[leg] = 0.0 if leg == unloaded else normal[leg] + t * mode[leg]
        for first in range(4):
            for second in range(first + 1, 4):
                if first == unloaded or second == unloaded:
                    continue
                for pattern in range(4):
                    for row, leg in enumerate((unloaded, first, second)):
                        sign = -1.0 if row > 0 and (pattern >> (row - 1)) & 1 else 1.0
                        small[row, 0], small[row, 1] = directions[leg, 0], directions[leg, 1]
                        small[row, 2] = 0.0 if row == 0 else -sign * loads[leg]
                        values[row] = -friction[leg]
                    if not solve_linear(small, values) or not values[2] >= 0.0:
                        continue
                    largest = 0.0
                    for leg in range(4):
                        if leg != unloaded:
                            force = friction[leg] + directions[leg, 0] * values[0] + directions[leg, 1] * values[1]
                            largest = max(largest, abs(force) / loads[leg] if loads[leg] > 0.0 else np.inf)
                    if largest <= values[2] * (1.0 + RATIO_TIE):
                        found[count, 0], found[count, 1] = largest, t
                        found[count, 2], found[count, 3], found[count, 4] = values[0], values[1], unloaded
                        count += 1
    if count == 0:
        return np.inf, 0.0, 0.0, 0.0, -1, 0
    best = 0
    for k in range(count):
        if found[k, 0] < found[best, 0]:
            best = k
    ties = 0  # distinct vertices at the least ratio
    for k in range(count):
        if found[k, 0] <= found[best, 0] * (1.0 + RATIO_TIE):
            same = True
            for column in range(1, 4):
                gap = abs(found[k, column] - found[best, column])
                same = same and gap <= RATIO_TIE * (1.0 + abs(found[best, column]))
            ties += 0 if same and k != best else 1
    return found[best, 0], found[best, 1], found[best, 2], found[best, 3], int(found[best, 4]), ties


@outlined_kernel
def friction_ratio_split(points, terms, j, particular, basis, scale: float) -> np.ndarray:
    """u = (N, F) minimising the largest |F_i| / N_i (no lateral friction), exactly
    (``ratio_vertices``); among equal minimisers the one with the least sum
    (F_D^2 + F_A^2) over the legs, then the least norm: those objectives inside the
    cones at the least ratio (``least_inside``).  Where no split loads all four feet
    the most balanced normal forces are taken and friction by least norm."""
    normal, mode, directions = normal_mode(particular, basis)
    friction = particular[4:8].copy()
    low, high = normal_interval(normal, mode)
    u = particular.copy()
    if not low < high or not math.isfinite(low) or not math.isfinite(high):
        t = most_balanced(normal, mode)
        for leg in range(4):
            u[leg] = normal[leg] + t * mode[leg]
        return u
    r, t, s1, s2, unloaded, ties = ratio_vertices(normal, mode, friction, directions)
    if math.isfinite(r):
        for leg in range(4):
            u[leg] = normal[leg] + t * mode[leg]
            u[4 + leg] = friction[leg] + directions[leg, 0] * s1 + directions[leg, 1] * s2
        if unloaded >= 0:  # exactly, not to rounding: no load and no friction
            u[unloaded], u[4 + unloaded] = 0.0, 0.0
        if ties <= 1:
            return u
    # several minimisers (or none found at a vertex): the tie-breaks inside the cones at r
    size = particular.shape[0]
    hessians = np.zeros((2, size, size))
    gradients = np.zeros((2, size))
    hessians[0], gradients[0] = thrust_objective(points, terms, j, size, False, True)
    for k in range(size):
        hessians[1, k, k] = 1.0
    at = r * (1.0 + RATIO_TIE) if math.isfinite(r) else largest_ratio(u)
    found, inside = least_inside(hessians, gradients, 2, particular, basis, cone_rows(at, size), CONE_TOLERANCE * scale)
    return found if inside else u


@outlined_kernel
def largest_ratio(u) -> float:
    """The largest |F_i| / N_i of u (inf where a foot is not loaded)."""
    largest = 0.0
    for leg in range(4):
        largest = max(largest, abs(u[4 + leg]) / u[leg] if u[leg] > 0.0 else np.inf)
    return largest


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
def general_four_feet(terms, j, points, resultants, split: SplitTerms, scale: float) -> tuple:
    """(u, ok): the split from the equations' particular solution and null space: lateral
    friction, friction-ratio, the normal forces alone, the splits inside the friction
    cones where the closed form leaves one, and the closed form's singular stages; ok
    False where the equations lose rank."""
    lateral = split.lateral
    a, b = whole_robot_constraints(terms, j, resultants, lateral)
    particular, basis, ok = particular_and_null(a, b)
    if split.criterion < 0:  # criteria.NORMAL_FORCES_ONLY
        # the least-norm normal forces, linear in the resultants (N = N0 + v^2 N2 at a
        # gait fraction) and, in the friction row, their free mode (kernels.cases.edge_parts)
        u = particular.copy()
        u[4:8] = normal_mode(particular, basis)[1]
        return u, ok
    if OBJECTIVE[split.criterion] == RATIO and not lateral:
        return friction_ratio_split(points, terms, j, particular, basis, scale), ok
    u = lexicographic_split(points, terms, j, particular, basis, split)
    if split.mu < np.inf and lateral:  # inside the pyramids |F| + |F_y| <= mu N
        hessians, gradients, count = split_stages(points, terms, j, particular.shape[0], split)
        u = inside_pyramids(hessians, gradients, count, particular, basis, u, split.mu, 4, scale)
    elif split.mu < np.inf:
        u = inside_cones(points, terms, j, particular, basis, split, u, scale)
    return u, ok


@outlined_kernel
def resolve_four_feet(j, i, points, terms, robot: LegTerms, split: SplitTerms, per_leg, per_point, scratch) -> int:
    """Every output at point j of the block (time index i) with four feet down; the
    point's status (DEGENERATE_SUPPORT where the equations lose rank).  Without lateral
    friction, a quadratic criterion in closed form (``split_four_closed``), kept where it
    stays inside the friction cones, and friction-ratio by its vertices
    (``split_four_ratio``, ``scratch`` its table); anything else, and where those are
    singular, by ``general_four_feet``."""
    lateral = split.lateral
    resultants = robot_resultants(terms, j, body_constants(robot))
    scale = robot.total_mass * robot.g
    ok = True
    solved = False
    total = 0.0
    if not lateral and split.criterion >= 0 and QUADRATIC[split.criterion]:
        normals, frictions, solved = closed_form_split(points, terms, j, resultants, split)
        if solved and split.mu < np.inf:
            solved = inside_all_cones(normals, frictions, split.mu, CONE_TOLERANCE * scale)
    elif not lateral and split.criterion >= 0:
        normals, frictions, solved = ratio_split(terms, j, resultants, scratch)
    else:
        normals, frictions = (0.0, 0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 0.0)
    if solved:
        for leg in range(4):
            total += store_leg_forces(terms, j, i, leg, normals[leg], frictions[leg], 0.0, per_leg)
    else:
        u, ok = general_four_feet(terms, j, points, resultants, split, scale)
        for leg in range(4):
            fy_value = u[8 + leg] if lateral else 0.0
            total += store_leg_forces(terms, j, i, leg, u[leg], u[4 + leg], fy_value, per_leg)
    margin = four_feet_margin(terms, j, robot.total_mass)
    per_point[P_MARGIN, i] = margin
    per_point[P_CHECKSUM, i] = total + margin
    return OK if ok else DEGENERATE_SUPPORT
