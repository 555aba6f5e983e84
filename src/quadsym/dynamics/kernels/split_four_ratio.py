"""friction-ratio with four feet down and no lateral friction, exactly and without
allocating (docs/model.md, "Four feet down"): the least largest |F_i| / N_i, and
among equal minimisers the least sum (F_D^2 + F_A^2), then the least norm.

With N = N_0 + t nu (``split_four_closed.normal_parts``) and the friction bound only
by sum F = -R_x and sum y F = M_z, the conditions sigma_i F_i <= r N_i are linear in
(F, r, w = r t), and the least r is at a vertex of that polyhedron:
- four feet at their cone's edge (F_i = sigma_i r N_i, one sign per foot: 16
  patterns): the two friction equations then fix (r, w) by a 2x2 solve;
- or one foot unloaded and without friction (t puts its N at zero), two more at an
  edge and the fourth's friction free: a 2x2 solve in (r, F_4) (48 choices).
The minimisers form the face spanned by the vertices at the least ratio.  The
tie-break is a convex quadratic over that face, so its least is the point of the
vertices' hull nearest the origin in the eight thrusts (Wolfe's active-set
algorithm over the vertices, each step a small KKT solve).  ``solved`` False sends a point to ``split_four``'s active
sets: more tied vertices than MOST_TIED, a singular face, or no loaded vertex.
"""

from __future__ import annotations

import math

from quadsym.dynamics.jit import kernel, outlined_kernel
from quadsym.dynamics.kernels.linalg import solve_linear
from quadsym.dynamics.kernels.split_four_closed import friction_parts, normal_parts
from quadsym.generated import leg_dynamics as dyn

# Vertices this close (relative, in the ratio) tie: the tie-break decides.
RATIO_TIE = 1e-9
# The most tied vertices the hull search takes; beyond, the active sets.
MOST_TIED = 8
# Rows of the scratch table (SCRATCH_ROWS, 8): every candidate vertex (r, t, F_1..F_4,
# r = inf where it is not one), the tied vertices (r, t, F_1..F_4, the unloaded foot
# or -1), their thrust vectors, their Gram matrix, the KKT system of the
# active vertices and its right-hand side, the active vertices, their weights and
# their affine minimum's, and the weights of the nearest point.
VERTEX_COUNT = 16 + 48
CANDIDATES, VERTICES = 0, VERTEX_COUNT
THRUSTS, GRAM = VERTICES + MOST_TIED, VERTICES + 2 * MOST_TIED
SYSTEM = VERTICES + 3 * MOST_TIED
RHS, MEMBERS, LAMBDA, ALPHA, WEIGHTS = range(SYSTEM + 5, SYSTEM + 10)
SCRATCH_ROWS = SYSTEM + 10


@kernel
def other_feet(unloaded: int, pair: int) -> tuple:
    """(a, b, c): the feet other than ``unloaded``, a and b at an edge (pair 0..2 picks
    which two), c with free friction."""
    p = 1 if unloaded == 0 else 0
    q = 1 if unloaded >= 2 else 2
    s = 2 if unloaded == 3 else 3
    if pair == 0:
        return p, q, s
    if pair == 1:
        return p, s, q
    return q, s, p


@kernel
def vertex(index: int, least_n, nu, y, total: float, moment: float) -> tuple:
    """(valid, r, t, F) of candidate vertex ``index`` (0..15: four feet at an edge;
    16..63: one unloaded); valid False where it is singular or infeasible."""
    zero = (0.0, 0.0, 0.0, 0.0)
    if index < 16:
        a11 = a12 = a21 = a22 = 0.0
        for leg in range(4):
            sign = -1.0 if (index >> leg) & 1 else 1.0
            a11 += sign * least_n[leg]
            a12 += sign * nu[leg]
            a21 += sign * y[leg] * least_n[leg]
            a22 += sign * y[leg] * nu[leg]
        det = a11 * a22 - a12 * a21
        scale = (abs(a11) + abs(a12)) * (abs(a21) + abs(a22))
        if not abs(det) > 1e-12 * scale:
            return False, 0.0, 0.0, zero
        r = (total * a22 - a12 * moment) / det
        if not r > 0.0:
            return False, 0.0, 0.0, zero
        t = (a11 * moment - a21 * total) / det / r
        loads = (
            least_n[0] + t * nu[0],
            least_n[1] + t * nu[1],
            least_n[2] + t * nu[2],
            least_n[3] + t * nu[3],
        )
        if not (loads[0] >= 0.0 and loads[1] >= 0.0 and loads[2] >= 0.0 and loads[3] >= 0.0):
            return False, 0.0, 0.0, zero
        return (
            True,
            r,
            t,
            (
                (-1.0 if index & 1 else 1.0) * r * loads[0],
                (-1.0 if index & 2 else 1.0) * r * loads[1],
                (-1.0 if index & 4 else 1.0) * r * loads[2],
                (-1.0 if index & 8 else 1.0) * r * loads[3],
            ),
        )
    choice = index - 16
    unloaded, pair, pattern = choice // 12, (choice % 12) // 4, choice % 4
    if nu[unloaded] == 0.0:
        return False, 0.0, 0.0, zero
    t = -least_n[unloaded] / nu[unloaded]
    loads = (
        0.0 if unloaded == 0 else least_n[0] + t * nu[0],
        0.0 if unloaded == 1 else least_n[1] + t * nu[1],
        0.0 if unloaded == 2 else least_n[2] + t * nu[2],
        0.0 if unloaded == 3 else least_n[3] + t * nu[3],
    )
    if not (loads[0] >= 0.0 and loads[1] >= 0.0 and loads[2] >= 0.0 and loads[3] >= 0.0):
        return False, 0.0, 0.0, zero
    a, b, c = other_feet(unloaded, pair)
    sign_a = -1.0 if pattern & 1 else 1.0
    sign_b = -1.0 if pattern & 2 else 1.0
    # r (sign_a N_a + sign_b N_b) + F_c = total and r (sign_a y_a N_a + sign_b y_b N_b) + y_c F_c = moment
    edge = sign_a * loads[a] + sign_b * loads[b]
    edge_moment = sign_a * y[a] * loads[a] + sign_b * y[b] * loads[b]
    det = edge * y[c] - edge_moment
    if not abs(det) > 1e-12 * (abs(edge * y[c]) + abs(edge_moment)):
        return False, 0.0, 0.0, zero
    r = (total * y[c] - moment) / det
    free = total - r * edge
    if not (r >= 0.0 and abs(free) <= r * loads[c] * (1.0 + RATIO_TIE)):
        return False, 0.0, 0.0, zero
    forces = (
        0.0 if unloaded == 0 else (sign_a * r * loads[0] if a == 0 else (sign_b * r * loads[0] if b == 0 else free)),
        0.0 if unloaded == 1 else (sign_a * r * loads[1] if a == 1 else (sign_b * r * loads[1] if b == 1 else free)),
        0.0 if unloaded == 2 else (sign_a * r * loads[2] if a == 2 else (sign_b * r * loads[2] if b == 2 else free)),
        0.0 if unloaded == 3 else (sign_a * r * loads[3] if a == 3 else (sign_b * r * loads[3] if b == 3 else free)),
    )
    return True, r, t, forces


@kernel
def thrust_vector(terms, j: int, least_n, nu, t: float, forces, out) -> None:
    """The eight thrusts (F_D, F_A of each leg, eq 27) of split (N_0 + t nu, F) into out."""
    for leg in range(4):
        load = least_n[leg] + t * nu[leg]
        out[2 * leg] = -terms[leg, dyn.Q_X, j] - forces[leg] * terms[leg, dyn.FOOT_VX_PER_XD, j]
        out[2 * leg] -= load * terms[leg, dyn.FOOT_VZ_PER_XD, j]
        out[2 * leg + 1] = -terms[leg, dyn.Q_Z, j] - forces[leg] * terms[leg, dyn.FOOT_VX_PER_ZD, j]
        out[2 * leg + 1] -= load * terms[leg, dyn.FOOT_VZ_PER_ZD, j]


@kernel
def affine_least(scratch, members, size: int) -> bool:
    """The affine weights (summing to 1) of the vertices members[:size] whose
    combination of thrust vectors is shortest, into row ALPHA; False where singular."""
    matrix = scratch[SYSTEM : SYSTEM + size + 1, : size + 1]
    rhs = scratch[RHS, : size + 1]
    for row in range(size):
        for column in range(size):
            matrix[row, column] = scratch[GRAM + int(members[row]), int(members[column])]
        matrix[row, size], matrix[size, row], rhs[row] = 1.0, 1.0, 0.0
    matrix[size, size], rhs[size] = 0.0, 1.0
    if not solve_linear(matrix, rhs):
        return False
    for row in range(size):
        scratch[ALPHA, row] = rhs[row]
    return True


@outlined_kernel
def nearest_in_hull(scratch, count: int) -> bool:
    """The point of the hull of the thrust vectors (rows THRUSTS..) nearest the origin,
    by Wolfe's algorithm (an active-set method, finite: each step either adds the
    vertex that most lowers the norm or drops one whose weight reaches zero): its
    convex weights, one per vertex, into row WEIGHTS; False where a step is singular."""
    largest = 0.0
    for k in range(count):  # the Gram matrix of the thrust vectors
        for l in range(count):
            value = 0.0
            for e in range(8):
                value += scratch[THRUSTS + k, e] * scratch[THRUSTS + l, e]
            scratch[GRAM + k, l] = value
        largest = max(largest, scratch[GRAM + k, k])
    members = scratch[MEMBERS]  # the active vertices, and their weights in row LAMBDA
    weights = scratch[LAMBDA]
    first = 0
    for k in range(count):
        first = k if scratch[GRAM + k, k] < scratch[GRAM + first, first] else first
    members[0], weights[0], size = first, 1.0, 1
    converged = False
    for _ in range(4 * MOST_TIED):
        # the vertex j with the least x . rho_j, x the current point
        norm = 0.0
        for a in range(size):
            for b in range(size):
                norm += weights[a] * weights[b] * scratch[GRAM + int(members[a]), int(members[b])]
        best, best_dot = -1, math.inf
        for k in range(count):
            dot = 0.0
            for a in range(size):
                dot += weights[a] * scratch[GRAM + int(members[a]), k]
            if dot < best_dot:
                best, best_dot = k, dot
        if best_dot >= norm - 1e-12 * largest:
            converged = True  # no vertex lowers the norm: x is the nearest point
            break
        for a in range(size):
            if int(members[a]) == best:
                return False  # rounding: the active vertices' own minimum is not reached
        if size == 4:
            return False
        members[size], weights[size] = best, 0.0
        size += 1
        while True:  # the affine minimum of the active vertices, dropping any that leave the hull
            if not affine_least(scratch, members, size):
                return False
            alpha = scratch[ALPHA]
            inside = True
            for a in range(size):
                inside = inside and alpha[a] > 0.0
            if inside:
                for a in range(size):
                    weights[a] = alpha[a]
                break
            step = 1.0  # the furthest move towards alpha that keeps every weight >= 0
            for a in range(size):
                if alpha[a] <= 0.0 and weights[a] - alpha[a] > 0.0:
                    step = min(step, weights[a] / (weights[a] - alpha[a]))
            kept = 0
            for a in range(size):
                weight = (1.0 - step) * weights[a] + step * alpha[a]
                if weight > 1e-15:
                    members[kept], weights[kept] = members[a], weight
                    kept += 1
            size = kept
            if size == 0:
                return False
    if not converged:
        return False
    result = scratch[WEIGHTS]
    for k in range(count):
        result[k] = 0.0
    for a in range(size):
        result[int(members[a])] = weights[a]
    return True


@outlined_kernel
def ratio_split(terms, j: int, resultants: tuple, scratch) -> tuple:
    """(N, F, solved): friction-ratio's split with four feet down, each a 4-tuple."""
    least_n, nu, normal_ok = normal_parts(terms, j, resultants)
    least_f, _, _, friction_ok = friction_parts(terms, j, resultants)
    zero = (0.0, 0.0, 0.0, 0.0)
    if not (normal_ok and friction_ok):
        return zero, zero, False
    y = (terms[0, dyn.FOOT_Y, j], terms[1, dyn.FOOT_Y, j], terms[2, dyn.FOOT_Y, j], terms[3, dyn.FOOT_Y, j])
    total, moment = -resultants[0], resultants[5]
    least = math.inf
    for index in range(VERTEX_COUNT):
        valid, r, t, forces = vertex(index, least_n, nu, y, total, moment)
        row = scratch[CANDIDATES + index]
        row[0], row[1] = r if valid else math.inf, t
        for leg in range(4):
            row[2 + leg] = forces[leg]
        if valid and r < least:
            least = r
    if not math.isfinite(least):
        return zero, zero, False
    count = 0
    for index in range(VERTEX_COUNT):
        row = scratch[CANDIDATES + index]
        r, t = row[0], row[1]
        if not r <= least * (1.0 + RATIO_TIE):
            continue
        forces = (row[2], row[3], row[4], row[5])
        repeated = False
        for k in range(count):
            same = abs(scratch[VERTICES + k, 1] - t) <= RATIO_TIE * (1.0 + abs(t))
            for leg in range(4):
                same = same and abs(scratch[VERTICES + k, 2 + leg] - forces[leg]) <= RATIO_TIE * (1.0 + abs(total))
            repeated = repeated or same
        if repeated:
            continue
        if count == MOST_TIED:
            return zero, zero, False
        scratch[VERTICES + count, 0], scratch[VERTICES + count, 1] = r, t
        scratch[VERTICES + count, 6] = -1.0 if index < 16 else (index - 16) // 12
        for leg in range(4):
            scratch[VERTICES + count, 2 + leg] = forces[leg]
        thrust_vector(terms, j, least_n, nu, t, forces, scratch[THRUSTS + count])
        count += 1
    weights = scratch[WEIGHTS]
    if count == 1:
        weights[0] = 1.0
    elif not nearest_in_hull(scratch, count):
        return zero, zero, False
    t = 0.0
    f0 = f1 = f2 = f3 = 0.0
    for k in range(count):
        weight = weights[k]
        t += weight * scratch[VERTICES + k, 1]
        f0 += weight * scratch[VERTICES + k, 2]
        f1 += weight * scratch[VERTICES + k, 3]
        f2 += weight * scratch[VERTICES + k, 4]
        f3 += weight * scratch[VERTICES + k, 5]
    # a foot every weighted vertex unloads carries exactly nothing, not rounding
    unloaded = -2.0
    for k in range(count):
        if weights[k] > 0.0:
            foot = scratch[VERTICES + k, 6]
            unloaded = foot if unloaded == -2.0 or unloaded == foot else -1.0
    n0, n1, n2, n3 = least_n[0] + t * nu[0], least_n[1] + t * nu[1], least_n[2] + t * nu[2], least_n[3] + t * nu[3]
    n0, f0 = (0.0, 0.0) if unloaded == 0.0 else (n0, f0)
    n1, f1 = (0.0, 0.0) if unloaded == 1.0 else (n1, f1)
    n2, f2 = (0.0, 0.0) if unloaded == 2.0 else (n2, f2)
    n3, f3 = (0.0, 0.0) if unloaded == 3.0 else (n3, f3)
    return (n0, n1, n2, n3), (f0, f1, f2, f3), True
