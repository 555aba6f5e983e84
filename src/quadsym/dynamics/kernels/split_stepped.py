"""The split over stepped ground (docs/model.md, "Steps and stairs"): feet on different
treads stand at different heights, so the friction's moments about x and y move the
normal forces, and N and F are solved together under the whole-robot equations.

Unknowns u = (N_1..N_4, F_1..F_4[, F_y,1..F_y,4]) of all four feet, a swing foot's
held at zero by equations of their own; the five (six) whole-robot equations with
every foot at its own height leave one free direction with three feet down (three
with lateral friction, or with four feet down).  The criterion is minimised over
them, then the tie-breaks of SPEC section 8 (``linalg.lexicographic_minimum``); inside
the friction cones by active sets (``cone.active_set_minimum``); the least mu any
split needs by bisection on mu, each step a feasibility test by active sets.
"""

from __future__ import annotations

import math

import numpy as np

from quadsym.dynamics.criteria import (
    ALL_LEG_SUM,
    COUNTS_F_A,
    FOOT_FORCES,
    MOTOR_POWER,
    OBJECTIVE,
    RATE_WEIGHTED,
    RATIO,
    THRUST_TIE_BREAK,
    THRUSTS,
)
from quadsym.dynamics.forces import XD, ZD, SplitTerms
from quadsym.dynamics.jit import kernel, outlined_kernel
from quadsym.dynamics.kernels.cone import active_set_minimum, largest_excess
from quadsym.dynamics.kernels.cone_lateral import FACE_SIGNS
from quadsym.dynamics.kernels.linalg import lexicographic_minimum, particular_and_null
from quadsym.dynamics.kernels.split_four import thrust_rows
from quadsym.dynamics.kernels.split_three import criterion_weights
from quadsym.dynamics.kernels.whole_robot import larger_of, support_thrusts
from quadsym.generated import leg_dynamics as dyn

# A split inside the friction cones may leave one by this fraction of the weight.
CONE_TOLERANCE = 1e-10
# The least mu is bisected to this fraction of itself.
RATIO_PRECISION = 1e-12
# Beyond this mu no split is sought: a foot is pulled off (N < 0 whatever the split).
LARGEST_RATIO = 1e9
# The most objectives a split minimises in turn (criterion, thrust tie-break, sum F_y^2, least norm).
MOST_STAGES = 4


@outlined_kernel
def stepped_constraints(terms, j, resultants, support, lateral: bool):
    """(A, b): the whole-robot equations with every foot at its own height, a swing foot's
    forces held at zero, and with lateral friction F_y's least squares given F (as the
    three-feet split on flat ground takes it: F_y in the span of (1, x) over the feet;
    through the heights F_y moves N, and a criterion that sees F_y only that way would
    otherwise drive it to 1e18 N).  About C, a ground force (F, F_y, N) at (x, y, z) has
    moments (y N - z F_y, z F - x N, x F_y - y F), so
      sum N = -R_z,  sum (y N - z F_y) = -M_x,  sum (x N - z F) = M_y,  sum F = -R_x,
    and sum y F = M_z, or with lateral friction sum F_y = -R_y and sum (x F_y - y F) = -M_z."""
    force_x, force_y, force_z, moment_x, moment_y, moment_z = resultants
    per_foot = 3 if lateral else 2
    swinging = 0
    for leg in range(4):
        swinging += 0 if support[leg] else 1
    lateral_rows = 4 - swinging - 2 if lateral else 0  # F_y's least squares: its null space
    rows = (6 if lateral else 5) + per_foot * swinging + lateral_rows
    size = 12 if lateral else 8
    a = np.zeros((rows, size))
    b = np.zeros(rows)
    for leg in range(4):
        x, y, z = terms[leg, dyn.FOOT_X, j], terms[leg, dyn.FOOT_Y, j], terms[leg, dyn.FOOT_Z, j]
        a[0, leg] = 1.0
        a[1, leg] = y
        a[2, leg], a[2, 4 + leg] = x, -z
        a[3, 4 + leg] = 1.0
        if lateral:
            a[1, 8 + leg] = -z
            a[4, 8 + leg] = 1.0
            a[5, 8 + leg], a[5, 4 + leg] = x, -y
        else:
            a[4, 4 + leg] = y
    b[0], b[1], b[2], b[3] = -force_z, -moment_x, moment_y, -force_x
    if lateral:
        b[4], b[5] = -force_y, -moment_z
    else:
        b[4] = moment_z
    row = 6 if lateral else 5
    for leg in range(4):
        if not support[leg]:
            for part in range(per_foot):
                a[row, 4 * part + leg] = 1.0
                row += 1
    if lateral:  # F_y in the span of (1, x) over the support feet: the least sum F_y^2 given F
        feet = np.empty(4, dtype=np.int64)
        count = 0
        for leg in range(4):
            if support[leg]:
                feet[count] = leg
                count += 1
        for extra in range(count - 2):
            first, second, third = feet[0], feet[1], feet[2 + extra]
            x1, x2, x3 = terms[first, dyn.FOOT_X, j], terms[second, dyn.FOOT_X, j], terms[third, dyn.FOOT_X, j]
            a[row, 8 + first], a[row, 8 + second], a[row, 8 + third] = x2 - x3, x3 - x1, x1 - x2
            row += 1
    return a, b


@outlined_kernel
def counted_legs(support, swing: int, criterion: int):
    """Whether each leg's thrusts count in the criterion: every leg for an all-legs
    criterion and with four feet down (both sides are pairs); with three feet down, the
    double-support pair on the side opposite the swing leg for a pair criterion."""
    counted = np.ones(4, dtype=np.bool_)
    four_down = support[0] and support[1] and support[2] and support[3]
    if not ALL_LEG_SUM[criterion] and not four_down:
        pair = 1 - swing % 2  # B1, B3 on the right or B2, B4 on the left
        for leg in range(4):
            counted[leg] = leg % 2 == pair
    return counted


@outlined_kernel
def stepped_objective(points, terms, j, size: int, power: bool, counts_f_a: bool, counted):
    """(H, g) of sum over the counted legs of w_d F_D^2 + w_a F_A^2: the squared slider
    rates for a power (support legs move vertically here, so F_A counts where the
    criterion counts it), else 1; F_A's weight 0 where the criterion counts F_D alone.
    Lateral friction's own term in the thrusts is left out, as the three-feet split on
    flat ground leaves it (F_y follows F by least squares, ``stepped_constraints``)."""
    hessian = np.zeros((size, size))
    gradient = np.zeros(size)
    for leg in range(4):
        if not counted[leg]:
            continue
        d_x, j_x, d_z, j_z = thrust_rows(terms, j, leg, size)
        if size == 12:  # as with three feet on flat ground, F_y reaches the thrusts through N alone
            j_x[8 + leg], j_z[8 + leg] = 0.0, 0.0
        rate_x, rate_z = points[leg, XD, j], points[leg, ZD, j]
        w_d = rate_x * rate_x if power else 1.0
        w_a = (rate_z * rate_z if power else 1.0) if counts_f_a else 0.0
        for row in range(size):
            for column in range(size):
                hessian[row, column] += w_d * j_x[row] * j_x[column] + w_a * j_z[row] * j_z[column]
        gradient += w_d * d_x * j_x + w_a * d_z * j_z
    return hessian, gradient


@outlined_kernel
def stepped_stages(points, terms, j, size: int, criterion: int, stiffness: float, counted):
    """(hessians, gradients, count): the criterion, then the tie-breaks of SPEC section 8
    (sum F_D^2 + F_A^2 over the legs on the ground for the power criteria, sum F_y^2,
    the least-norm forces), minimised in turn.  friction-ratio takes only the tie-breaks."""
    hessians = np.zeros((MOST_STAGES, size, size))
    gradients = np.zeros((MOST_STAGES, size))
    count = 0
    objective = OBJECTIVE[criterion]
    if objective == FOOT_FORCES:
        for k in range(size):
            hessians[count, k, k] = 1.0 if k < 4 else stiffness
        count += 1
    elif objective == THRUSTS:
        hessian, gradient = stepped_objective(
            points, terms, j, size, RATE_WEIGHTED[criterion], COUNTS_F_A[criterion], counted
        )
        hessians[count], gradients[count] = hessian, gradient
        count += 1
        if THRUST_TIE_BREAK[criterion]:
            every_leg = np.ones(4, dtype=np.bool_)
            hessian, gradient = stepped_objective(points, terms, j, size, False, True, every_leg)
            hessians[count], gradients[count] = hessian, gradient
            count += 1
    if size == 12:
        for k in range(8, 12):
            hessians[count, k, k] = 1.0
        count += 1
    for k in range(size):
        hessians[count, k, k] = 1.0
    return hessians, gradients, count + 1


@outlined_kernel
def friction_rows(mu: float, size: int, support):
    """Rows C with C u <= 0 exactly when every support foot keeps |F| <= mu N, or with
    lateral friction the inscribed pyramid |F| + |F_y| <= mu N (so N >= 0 too)."""
    lateral = size == 12
    per_foot = 4 if lateral else 2
    feet = 0
    for leg in range(4):
        feet += 1 if support[leg] else 0
    rows = np.zeros((per_foot * feet, size))
    row = 0
    for leg in range(4):
        if not support[leg]:
            continue
        for face in range(per_foot):
            sign_f, sign_y = FACE_SIGNS[face] if lateral else (1.0 - 2.0 * face, 0.0)
            rows[row, leg], rows[row, 4 + leg] = -mu, sign_f
            if lateral:
                rows[row, 8 + leg] = sign_y
            row += 1
    return rows


@outlined_kernel
def least_norm_inside(particular, basis, rows, tolerance: float) -> tuple:
    """(u, found): the least-norm forces with rows @ u <= tolerance."""
    size = particular.shape[0]
    hessians = np.zeros((1, size, size))
    for k in range(size):
        hessians[0, k, k] = 1.0
    return active_set_minimum(hessians, np.zeros((1, size)), 1, particular, basis, rows, tolerance)


@outlined_kernel
def least_ratio(particular, basis, support, tolerance: float) -> tuple:
    """(u, mu, found): the least mu any split needs, |F| <= mu N at every support foot
    (the pyramids with lateral friction), bisected to RATIO_PRECISION, and the least-norm
    split that needs it; found False where every split pulls a foot off (N < 0)."""
    size = particular.shape[0]
    high = 1.0
    u, found = least_norm_inside(particular, basis, friction_rows(high, size, support), tolerance)
    while not found and high < LARGEST_RATIO:
        high *= 4.0
        u, found = least_norm_inside(particular, basis, friction_rows(high, size, support), tolerance)
    if not found:
        return particular.copy(), math.inf, False
    low = 0.0
    while high - low > RATIO_PRECISION * high:
        middle = 0.5 * (low + high)
        trial, inside = least_norm_inside(particular, basis, friction_rows(middle, size, support), tolerance)
        if inside:
            high, u = middle, trial
        else:
            low = middle
    return u, high, True


@outlined_kernel
def stepped_split(points, terms, j, resultants, support, swing: int, split: SplitTerms, scale: float) -> tuple:
    """(u, ok): the forces of every foot; ok False where the equations lose rank.

    A quadratic criterion's lexicographic minimum, kept where it stays inside the friction
    cones at mu, else the least inside them; where no split fits, the criterion's least
    inside the cones at the least mu any split needs (it slips); where every split pulls a
    foot off, the criterion's own.  friction-ratio: the least-mu split, the least-norm
    forces among those.  The normal forces alone (the limit speed) take motor-power's split.
    """
    lateral = split.lateral
    a, b = stepped_constraints(terms, j, resultants, support, lateral)
    particular, basis, ok = particular_and_null(a, b)
    if not ok:
        return particular, False
    criterion = split.criterion if split.criterion >= 0 else MOTOR_POWER
    counted = counted_legs(support, swing, criterion)
    size = particular.shape[0]
    hessians, gradients, count = stepped_stages(points, terms, j, size, criterion, split.tangential_stiffness, counted)
    tolerance = CONE_TOLERANCE * scale
    ratio_criterion = OBJECTIVE[criterion] == RATIO
    if not ratio_criterion:
        u = lexicographic_minimum(hessians, gradients, count, particular, basis)
        if not split.mu < np.inf:
            return u, True
        rows = friction_rows(split.mu, size, support)
        if largest_excess(rows, u) <= tolerance:
            return u, True
        inside, found = active_set_minimum(hessians, gradients, count, particular, basis, rows, tolerance)
        if found:
            return inside, True
    start, ratio, found = least_ratio(particular, basis, support, tolerance)
    if not found:  # a foot is pulled off whatever the split
        return lexicographic_minimum(hessians, gradients, count, particular, basis), True
    rows = friction_rows(ratio * (1.0 + 1e-9), size, support)
    inside, found = active_set_minimum(hessians, gradients, count, particular, basis, rows, tolerance)
    return (inside if found else start), True


@kernel
def triangle_normals(feet: tuple, total: float, moment_y: float, moment_x: float) -> tuple:
    """(N_a, N_b, N_c, collinear): sum N = total, sum y N = moment_y, sum x N = moment_x
    at feet (x_a, y_a, z_a, x_b, ...) by Cramer's rule."""
    xa, ya, _, xb, yb, _, xc, yc, _ = feet
    det = (yb - ya) * (xc - xa) - (yc - ya) * (xb - xa)
    span = larger_of(larger_of(abs(xa - xc), abs(xb - xc)), larger_of(abs(ya - yc), abs(yb - yc)))
    collinear = not abs(det) > 1e-9 * span * span
    det = 1.0 if collinear else det
    n_a = (total * (yb * xc - yc * xb) - moment_y * (xc - xb) + moment_x * (yc - yb)) / det
    n_b = (total * (yc * xa - ya * xc) - moment_y * (xa - xc) + moment_x * (ya - yc)) / det
    return n_a, n_b, total - n_a - n_b, collinear


@kernel
def coupled_sums(points, terms, j, leg, friction, null, normal, normal_null, unit_weights, counts_f_a) -> tuple:
    """A support leg's terms of the criterion step s with F = f + s null and
    N = N0 + s dN: F_D = alpha_d + s beta_d, F_A = alpha_a + s beta_a."""
    alpha_d, alpha_a = support_thrusts(terms, leg, j, friction, 0.0, normal)
    beta_d = -terms[leg, dyn.FOOT_VX_PER_XD, j] * null - terms[leg, dyn.FOOT_VZ_PER_XD, j] * normal_null
    beta_a = -terms[leg, dyn.FOOT_VX_PER_ZD, j] * null - terms[leg, dyn.FOOT_VZ_PER_ZD, j] * normal_null
    w_d, w_a = criterion_weights(points, j, leg, unit_weights, counts_f_a)
    return w_d * alpha_d * beta_d + w_a * alpha_a * beta_a, w_d * beta_d * beta_d + w_a * beta_a * beta_a
