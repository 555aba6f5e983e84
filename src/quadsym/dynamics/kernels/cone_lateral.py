"""Splits inside the friction cones with lateral friction (docs/model.md, "Friction the
feet can supply"): the circular cone sqrt(F^2 + F_y^2) <= mu N is replaced by the
square pyramid inscribed in it, |F| + |F_y| <= mu N (four inequalities per foot), so
every split it admits holds on the real cone, and the programme stays a quadratic
one, solved exactly.

Forces u = (N_1..N_m, F_1..F_m, F_y,1..F_y,m) of the m support feet.  Where the
criterion's own split leaves a pyramid:
1. ``least_ratio``: the least mu any split needs, min r with |F_i| + |F_y,i| <= r N_i,
   a linear programme (with N = N_p + t nu, w = r t makes it linear), exactly at a
   vertex: every choice of equalities, at most three per foot, is solved;
2. from that split, which lies inside the pyramids at any mu >= r, the criterion and
   its tie-breaks by ``active_set.lexicographic_active_set``: at mu where r <= mu, at
   r where no split fits (the split then needs the least mu, and slips).
"""

from __future__ import annotations

import math

import numpy as np

from quadsym.dynamics.criteria import FOOT_FORCES, OBJECTIVE, THRUSTS
from quadsym.dynamics.forces import CURVATURE, FRICTION, LATERAL, NORMAL, TARGET, SplitTerms
from quadsym.dynamics.jit import outlined_kernel
from quadsym.dynamics.kernels.active_set import lexicographic_active_set
from quadsym.dynamics.kernels.cone import active_set_minimum, largest_excess
from quadsym.dynamics.kernels.linalg import particular_and_null, solve_linear
from quadsym.generated import leg_dynamics as dyn

# The pyramid's faces: sign of F and of F_y in each of a foot's four inequalities.
FACE_SIGNS = ((1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0))
# The sets of a foot's inequalities that can hold as equalities together at a vertex
# (bits over its four faces): none, one face, two faces that meet in an edge of the
# pyramid, or three (the apex: the foot unloaded and without friction).
FOOT_PATTERNS = np.array([0, 1, 2, 4, 8, 3, 5, 10, 12, 7], dtype=np.int64)
PATTERN_SIZES = np.array([0, 1, 1, 1, 1, 2, 2, 2, 2, 3], dtype=np.int64)
# Vertices of the least-ratio programme within this fraction tie; a split of the
# least ratio is taken inside the pyramids widened by it.
RATIO_TIE = 1e-9
# The most objectives a three-feet split minimises in turn.
MOST_OBJECTIVES = 4


@outlined_kernel
def pyramid_rows(mu: float, feet: int):
    """Rows C (4 m, 3 m) with C u <= 0 exactly when every foot keeps |F_i| + |F_y,i| <= mu N_i."""
    rows = np.zeros((4 * feet, 3 * feet))
    for foot in range(feet):
        for face in range(4):
            sign_f, sign_y = FACE_SIGNS[face]
            row = 4 * foot + face
            rows[row, foot], rows[row, feet + foot], rows[row, 2 * feet + foot] = -mu, sign_f, sign_y
    return rows


@outlined_kernel
def least_ratio(particular, basis, feet: int) -> tuple:
    """(u, r, ok): a split needing the least mu for the pyramids, and that mu.

    The basis columns are either pure normal forces (the mode nu, with four feet) or
    pure friction (the N equations separate from the F ones).  Unknowns x = (s, r[, w]):
    s along the friction columns, w = r t along the mode; each face is then linear,
    sign_f F_i + sign_y F_y,i - r N_p,i - w nu_i <= 0."""
    size, free = basis.shape
    modes = np.zeros(size)
    friction_columns = np.empty((size, free))
    count_friction = 0
    has_mode = False
    for column in range(free):
        weight = 0.0
        for foot in range(feet):
            weight += basis[foot, column] * basis[foot, column]
        if weight > 0.5:
            modes[:] = basis[:, column]
            has_mode = True
        else:
            friction_columns[:, count_friction] = basis[:, column]
            count_friction += 1
    unknowns = count_friction + (2 if has_mode else 1)
    rows = pyramid_rows(0.0, feet)  # the friction parts of the faces
    count_rows = rows.shape[0]
    matrix = np.zeros((count_rows, unknowns))
    offsets = np.zeros(count_rows)
    for row in range(count_rows):
        foot = row // 4
        for column in range(count_friction):
            value = 0.0
            for k in range(size):
                value += rows[row, k] * friction_columns[k, column]
            matrix[row, column] = value
        value = 0.0
        for k in range(size):
            value += rows[row, k] * particular[k]
        offsets[row] = value
        matrix[row, count_friction] = -particular[foot]
        if has_mode:
            matrix[row, count_friction + 1] = -modes[foot]
    scale = 0.0
    for row in range(count_rows):
        scale = max(scale, abs(offsets[row]))
    best = np.zeros(unknowns)
    best_ratio = math.inf
    system = np.empty((unknowns, unknowns))
    rhs = np.empty(unknowns)
    choice = np.zeros(feet, dtype=np.int64)
    combos = 1
    for _ in range(feet):
        combos *= FOOT_PATTERNS.shape[0]
    for combo in range(combos):
        rest = combo
        total = 0
        for foot in range(feet):
            choice[foot] = rest % FOOT_PATTERNS.shape[0]
            rest //= FOOT_PATTERNS.shape[0]
            total += PATTERN_SIZES[choice[foot]]
        if total != unknowns:
            continue
        held = 0
        for foot in range(feet):
            pattern = FOOT_PATTERNS[choice[foot]]
            for face in range(4):
                if (pattern >> face) & 1:
                    row = 4 * foot + face
                    system[held] = matrix[row]
                    rhs[held] = -offsets[row]
                    held += 1
        if not solve_linear(system, rhs):
            continue
        ratio = rhs[count_friction]
        if not (ratio >= 0.0 and ratio < best_ratio):
            continue
        feasible = True
        for row in range(count_rows):
            value = offsets[row]
            for column in range(unknowns):
                value += matrix[row, column] * rhs[column]
            feasible = feasible and value <= 1e-9 * scale
        if feasible:
            best[:] = rhs
            best_ratio = ratio
    if not math.isfinite(best_ratio) or (has_mode and not best_ratio > 0.0):
        return particular.copy(), math.inf, False
    u = particular.copy()
    for column in range(count_friction):
        for k in range(size):
            u[k] += best[column] * friction_columns[k, column]
    if has_mode:
        t = best[count_friction + 1] / best_ratio
        for k in range(size):
            u[k] += t * modes[k]
    return u, best_ratio, True


@outlined_kernel
def inside_pyramids(hessians, gradients, count: int, particular, basis, u, mu: float, feet: int, scale: float):
    """The criterion's split ``u`` if it keeps every foot inside its pyramid, else the
    lexicographic minimum of the objectives inside the pyramids at mu (at the least mu
    any split needs where none fits at mu); ``u`` where no split keeps the feet loaded."""
    tolerance = 1e-10 * scale
    if largest_excess(pyramid_rows(mu, feet), u) <= tolerance:
        return u
    start, ratio, ok = least_ratio(particular, basis, feet)
    if not ok:
        return u
    at = mu if ratio <= mu else ratio * (1.0 + RATIO_TIE)
    rows = pyramid_rows(at, feet)
    tolerance = max(tolerance, largest_excess(rows, start))
    found, solved = lexicographic_active_set(hessians, gradients, count, start, basis, rows, tolerance, scale)
    if solved:
        return found
    # an iteration that did not finish: every active set (exact, and slow)
    found, inside = active_set_minimum(hessians, gradients, count, particular, basis, rows, tolerance)
    return found if inside else start


@outlined_kernel
def three_feet_pyramids(terms, j, legs, resultants, split: SplitTerms, scale: float, work) -> None:
    """The split of three support feet with lateral friction kept inside the pyramids
    (work rows as ``split_three.lateral_split`` leaves them: its split in FRICTION and
    LATERAL, a thrust criterion's curvature and target per support index).

    u = (N, F, F_y) of legs (a, b, single): N fixed at the support triangle's, then
    sum F = -R_x, sum F_y = -R_y, sum (x F_y - y F) = -M_z.  The objectives in turn,
    as ``lateral_split`` minimises them without the pyramids: a thrust criterion's
    sum h (F - target)^2, then the least sum F^2 of the feet it leaves out; foot-force
    the least sum (F^2 + F_y^2); friction-ratio the least sum (F - its share)^2; then
    the least sum F_y^2 and the least-norm u."""
    force_x, force_y, _, _, _, moment_z = resultants
    a = np.zeros((6, 9))
    b = np.zeros(6)
    u = np.zeros(9)
    for index in range(3):
        leg = legs[index]
        x, y = terms[leg, dyn.FOOT_X, j], terms[leg, dyn.FOOT_Y, j]
        a[index, index] = 1.0
        b[index] = work[NORMAL, leg]
        a[3, 3 + index], a[4, 6 + index] = 1.0, 1.0
        a[5, 6 + index], a[5, 3 + index] = x, -y
        u[index], u[3 + index], u[6 + index] = work[NORMAL, leg], work[FRICTION, leg], work[LATERAL, leg]
    b[3], b[4], b[5] = -force_x, -force_y, -moment_z
    if largest_excess(pyramid_rows(split.mu, 3), u) <= 1e-10 * scale:
        return
    particular, basis, ok = particular_and_null(a, b)
    if not ok:
        return
    hessians = np.zeros((MOST_OBJECTIVES, 9, 9))
    gradients = np.zeros((MOST_OBJECTIVES, 9))
    count = 0
    objective = OBJECTIVE[split.criterion]
    if objective == THRUSTS:
        left_out = False
        for index in range(3):
            h = work[CURVATURE, index]
            hessians[0, 3 + index, 3 + index] = h
            gradients[0, 3 + index] = h * work[TARGET, index]
            if not h > 0.0:
                hessians[1, 3 + index, 3 + index] = 1.0
                left_out = True
        count = 2 if left_out else 1
    else:
        for index in range(3):
            hessians[0, 3 + index, 3 + index] = 1.0
            if objective == FOOT_FORCES:
                hessians[0, 6 + index, 6 + index] = 1.0
            else:  # friction-ratio: nearest its own share of the friction
                gradients[0, 3 + index] = u[3 + index]
        count = 1
    for index in range(3):
        hessians[count, 6 + index, 6 + index] = 1.0
    count += 1
    for k in range(9):
        hessians[count, k, k] = 1.0
    count += 1
    found = inside_pyramids(hessians, gradients, count, particular, basis, u, split.mu, 3, scale)
    for index in range(3):
        leg = legs[index]
        work[FRICTION, leg], work[LATERAL, leg] = found[3 + index], found[6 + index]
