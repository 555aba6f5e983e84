"""The four-feet split of a quadratic criterion without lateral friction, in closed
form and in scalars (docs/model.md, "Four feet down"): with four feet down this runs
at every point, so it allocates nothing.

All four feet stand on the ground plane, so the whole-robot equations part into three
for the normal forces and two for the friction (``split_four.whole_robot_constraints``):
- N = N_0 + t nu: nu spans the null space of the N equations (its entries are the
  signed doubled areas of the triangles the other three feet make), N_0 is the
  least-norm solution;
- F = F_0 + s_1 d_1 + s_2 d_2: d_1, d_2 are two of the triangles' friction nulls
  (sum F = 0 and sum y F = 0 on three feet), F_0 is the least-norm solution.

x_D moves a pantograph's foot horizontally, so F_D does not see t; on the ground
z_A' = 0, so the power criteria give F_A no weight.  Each stage of the criterion
(``split_four.split_stages``) is then a 2x2 or 3x3 least-squares solve in (s, t).
Where a stage is singular, or the feet are collinear, ``solved`` is False and
``split_four.lexicographic_split`` takes over.
"""

from __future__ import annotations

import math

from quadsym.dynamics.criteria import COUNTS_F_A, FOOT_FORCES, OBJECTIVE, RATE_WEIGHTED, THRUST_TIE_BREAK
from quadsym.dynamics.forces import XD, ZD, SplitTerms
from quadsym.dynamics.jit import kernel
from quadsym.generated import leg_dynamics as dyn

# A stage whose normal matrix has a determinant below this fraction of the product of
# its diagonal is singular (the eigen-decompositions of lexicographic_split then).
SINGULAR = 1e-12
# Feet whose triangles have doubled areas below this fraction of their span squared
# are collinear.
COLLINEAR = 1e-9


@kernel
def doubled_area(xa, ya, xb, yb, xc, yc) -> float:
    """det [[1, 1, 1], [y_a, y_b, y_c], [x_a, x_b, x_c]]."""
    return (yb - ya) * (xc - xa) - (yc - ya) * (xb - xa)


@kernel
def friction_null(y, excluded: int) -> tuple:
    """The friction null of the three feet other than ``excluded``: with the feet
    a < b < c, (y_b - y_c, y_c - y_a, y_a - y_b) keeps sum F and sum y F at zero."""
    y0, y1, y2, y3 = y
    if excluded == 0:
        return (0.0, y2 - y3, y3 - y1, y1 - y2)
    if excluded == 1:
        return (y2 - y3, 0.0, y3 - y0, y0 - y2)
    if excluded == 2:
        return (y1 - y3, y3 - y0, 0.0, y0 - y1)
    return (y1 - y2, y2 - y0, y0 - y1, 0.0)


@kernel
def dot4(first, second) -> float:
    return first[0] * second[0] + first[1] * second[1] + first[2] * second[2] + first[3] * second[3]


@kernel
def normal_parts(terms, j: int, resultants: tuple) -> tuple:
    """(N_0, nu, ok): the least-norm normal forces and the unit null direction of
    sum N = -R_z, sum y N = -M_x, sum x N = M_y - z_ground R_x."""
    x = (terms[0, dyn.FOOT_X, j], terms[1, dyn.FOOT_X, j], terms[2, dyn.FOOT_X, j], terms[3, dyn.FOOT_X, j])
    y = (terms[0, dyn.FOOT_Y, j], terms[1, dyn.FOOT_Y, j], terms[2, dyn.FOOT_Y, j], terms[3, dyn.FOOT_Y, j])
    z_ground = 0.0
    for leg in range(4):
        z_ground += 0.25 * terms[leg, dyn.FOOT_Z, j]
    force_x, force_z, moment_x, moment_y = resultants[0], resultants[2], resultants[3], resultants[4]
    total, moment_of_y, moment_of_x = -force_z, -moment_x, moment_y - z_ground * force_x
    # the cofactors of [[1, 1, 1, 1], y, x] along a repeated first row
    nu = (
        doubled_area(x[1], y[1], x[2], y[2], x[3], y[3]),
        -doubled_area(x[0], y[0], x[2], y[2], x[3], y[3]),
        doubled_area(x[0], y[0], x[1], y[1], x[3], y[3]),
        -doubled_area(x[0], y[0], x[1], y[1], x[2], y[2]),
    )
    span = 0.0
    for leg in range(4):
        span = max(span, abs(x[leg] - x[0]), abs(y[leg] - y[0]))
    length = math.sqrt(dot4(nu, nu))
    if not length > COLLINEAR * span * span:
        return (0.0, 0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 0.0), False
    # a particular solution on the largest triangle (Cramer's rule), the left-out foot
    # unloaded
    left_out = 0
    for leg in range(4):
        left_out = leg if abs(nu[leg]) > abs(nu[left_out]) else left_out
    a = 1 if left_out == 0 else 0
    b = 1 if left_out >= 2 else 2
    c = 2 if left_out == 3 else 3
    det = doubled_area(x[a], y[a], x[b], y[b], x[c], y[c])
    n_a = (total * (y[b] * x[c] - y[c] * x[b]) - moment_of_y * (x[c] - x[b]) + moment_of_x * (y[c] - y[b])) / det
    n_b = (total * (y[c] * x[a] - y[a] * x[c]) - moment_of_y * (x[a] - x[c]) + moment_of_x * (y[a] - y[c])) / det
    n_c = total - n_a - n_b
    unit = (nu[0] / length, nu[1] / length, nu[2] / length, nu[3] / length)
    loads = (
        n_a if a == 0 else 0.0,
        n_a if a == 1 else (n_b if b == 1 else 0.0),
        n_b if b == 2 else (n_c if c == 2 else 0.0),
        n_c if c == 3 else 0.0,
    )
    along = dot4(loads, unit)  # the least-norm solution has no part along nu
    least = (
        loads[0] - along * unit[0],
        loads[1] - along * unit[1],
        loads[2] - along * unit[2],
        loads[3] - along * unit[3],
    )
    return least, unit, True


@kernel
def friction_parts(terms, j: int, resultants: tuple) -> tuple:
    """(F_0, d_1, d_2, ok): the least-norm friction of sum F = -R_x, sum y F = M_z and
    two independent nulls (the pair of triangle nulls furthest from parallel)."""
    y = (terms[0, dyn.FOOT_Y, j], terms[1, dyn.FOOT_Y, j], terms[2, dyn.FOOT_Y, j], terms[3, dyn.FOOT_Y, j])
    total, moment = -resultants[0], resultants[5]
    mean_y = 0.25 * (y[0] + y[1] + y[2] + y[3])
    offsets = (y[0] - mean_y, y[1] - mean_y, y[2] - mean_y, y[3] - mean_y)
    spread = dot4(offsets, offsets)
    width = 0.0
    for leg in range(4):
        width = max(width, abs(offsets[leg]))
    if not spread > COLLINEAR * width * width or not width > 0.0:
        zero = (0.0, 0.0, 0.0, 0.0)
        return zero, zero, zero, False
    # F_i = alpha + beta (y_i - mean y): sum F = 4 alpha, sum y F = 4 alpha mean y + beta spread
    alpha = 0.25 * total
    beta = (moment - mean_y * total) / spread
    least = (alpha + beta * offsets[0], alpha + beta * offsets[1], alpha + beta * offsets[2], alpha + beta * offsets[3])
    best_first, best_second, best_gram = 0, 1, -1.0
    for first in range(4):
        for second in range(first + 1, 4):
            p, q = friction_null(y, first), friction_null(y, second)
            pp, qq, pq = dot4(p, p), dot4(q, q), dot4(p, q)
            gram = (pp * qq - pq * pq) / (pp * qq) if pp * qq > 0.0 else -1.0
            if gram > best_gram:
                best_first, best_second, best_gram = first, second, gram
    return least, friction_null(y, best_first), friction_null(y, best_second), best_gram > COLLINEAR


@kernel
def solve_two(m00, m01, m11, r0, r1) -> tuple:
    """(x0, x1, ok) of the symmetric 2x2 system, ok False where it is singular."""
    det = m00 * m11 - m01 * m01
    if not (m00 > 0.0 and m11 > 0.0 and abs(det) > SINGULAR * m00 * m11):
        return 0.0, 0.0, False
    return (r0 * m11 - r1 * m01) / det, (m00 * r1 - m01 * r0) / det, True


@kernel
def solve_three(m00, m01, m02, m11, m12, m22, r0, r1, r2) -> tuple:
    """(x0, x1, x2, ok) of the symmetric 3x3 system by Cramer's rule."""
    c00 = m11 * m22 - m12 * m12
    c01 = m02 * m12 - m01 * m22
    c02 = m01 * m12 - m02 * m11
    det = m00 * c00 + m01 * c01 + m02 * c02
    if not (m00 > 0.0 and m11 > 0.0 and m22 > 0.0 and abs(det) > SINGULAR * m00 * m11 * m22):
        return 0.0, 0.0, 0.0, False
    c11 = m00 * m22 - m02 * m02
    c12 = m01 * m02 - m00 * m12
    c22 = m00 * m11 - m01 * m01
    return (
        (c00 * r0 + c01 * r1 + c02 * r2) / det,
        (c01 * r0 + c11 * r1 + c12 * r2) / det,
        (c02 * r0 + c12 * r1 + c22 * r2) / det,
        True,
    )


@kernel
def closed_form_split(points, terms, j: int, resultants: tuple, split: SplitTerms) -> tuple:
    """(N, F, solved): the quadratic criterion's split with four feet down and no
    lateral friction, each a 4-tuple.  foot-force: the least-norm N and F (sum N^2 and
    sum F^2 do not mix).  A thrust criterion that gives F_A no weight (the powers): s
    from F_D alone, then t from the tie-break sum F_A^2 (SPEC section 8) or the
    least-norm N; one that counts F_A: (s, t) together."""
    least_n, nu, normal_ok = normal_parts(terms, j, resultants)
    least_f, null_1, null_2, friction_ok = friction_parts(terms, j, resultants)
    if not (normal_ok and friction_ok):
        return least_n, least_f, False
    s1 = s2 = t = 0.0
    criterion = split.criterion
    if OBJECTIVE[criterion] != FOOT_FORCES:
        power, counts_f_a = RATE_WEIGHTED[criterion], COUNTS_F_A[criterion]
        # the normal equations of sum w_d F_D^2 + w_a F_A^2 in (s1, s2, t), with
        # F_D = e - (g1 s1 + g2 s2 + g3 t) and F_A = h - (k1 s1 + k2 s2 + k3 t)
        m00 = m01 = m02 = m11 = m12 = m22 = r0 = r1 = r2 = 0.0
        f00 = f01 = f11 = q0 = q1 = 0.0  # F_D's part alone
        tie_top = tie_bottom = 0.0
        sees_f_a = False
        for leg in range(4):
            rate_x, rate_z = points[leg, XD, j], points[leg, ZD, j]
            w_d = rate_x * rate_x if power else 1.0
            w_a = rate_z * rate_z if power else (1.0 if counts_f_a else 0.0)
            sees_f_a = sees_f_a or w_a > 0.0
            f_x, n_x = terms[leg, dyn.FOOT_VX_PER_XD, j], terms[leg, dyn.FOOT_VZ_PER_XD, j]
            f_z, n_z = terms[leg, dyn.FOOT_VX_PER_ZD, j], terms[leg, dyn.FOOT_VZ_PER_ZD, j]
            e = -terms[leg, dyn.Q_X, j] - n_x * least_n[leg] - f_x * least_f[leg]
            h = -terms[leg, dyn.Q_Z, j] - n_z * least_n[leg] - f_z * least_f[leg]
            g1, g2, g3 = f_x * null_1[leg], f_x * null_2[leg], n_x * nu[leg]
            k1, k2, k3 = f_z * null_1[leg], f_z * null_2[leg], n_z * nu[leg]
            f00 += w_d * g1 * g1
            f01 += w_d * g1 * g2
            f11 += w_d * g2 * g2
            q0 += w_d * g1 * e
            q1 += w_d * g2 * e
            m00 += w_d * g1 * g1 + w_a * k1 * k1
            m01 += w_d * g1 * g2 + w_a * k1 * k2
            m02 += w_d * g1 * g3 + w_a * k1 * k3
            m11 += w_d * g2 * g2 + w_a * k2 * k2
            m12 += w_d * g2 * g3 + w_a * k2 * k3
            m22 += w_d * g3 * g3 + w_a * k3 * k3
            r0 += w_d * g1 * e + w_a * k1 * h
            r1 += w_d * g2 * e + w_a * k2 * h
            r2 += w_d * g3 * e + w_a * k3 * h
        if sees_f_a:
            s1, s2, t, solved = solve_three(m00, m01, m02, m11, m12, m22, r0, r1, r2)
            if not solved:
                return least_n, least_f, False
        else:
            s1, s2, solved = solve_two(f00, f01, f11, q0, q1)
            if not solved:
                return least_n, least_f, False
            if THRUST_TIE_BREAK[criterion]:  # t: the least sum F_A^2 (F_D is fixed by s)
                for leg in range(4):
                    f_z, n_z = terms[leg, dyn.FOOT_VX_PER_ZD, j], terms[leg, dyn.FOOT_VZ_PER_ZD, j]
                    column = n_z * nu[leg]
                    rest = -terms[leg, dyn.Q_Z, j] - n_z * least_n[leg]
                    rest -= f_z * (least_f[leg] + null_1[leg] * s1 + null_2[leg] * s2)
                    tie_top += column * rest
                    tie_bottom += column * column
                if not tie_bottom > 0.0:
                    return least_n, least_f, False
                t = tie_top / tie_bottom
    normals = (
        least_n[0] + t * nu[0],
        least_n[1] + t * nu[1],
        least_n[2] + t * nu[2],
        least_n[3] + t * nu[3],
    )
    frictions = (
        least_f[0] + s1 * null_1[0] + s2 * null_2[0],
        least_f[1] + s1 * null_1[1] + s2 * null_2[1],
        least_f[2] + s1 * null_1[2] + s2 * null_2[2],
        least_f[3] + s1 * null_1[3] + s2 * null_2[3],
    )
    return normals, frictions, True


@kernel
def inside_all_cones(normals: tuple, frictions: tuple, mu: float, tolerance: float) -> bool:
    """Whether every foot keeps |F_i| <= mu N_i (to ``tolerance``, a force)."""
    inside = True
    for leg in range(4):
        inside = inside and abs(frictions[leg]) - mu * normals[leg] <= tolerance
    return inside
