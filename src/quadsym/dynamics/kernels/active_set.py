"""The lexicographic minimum of a sequence of convex quadratic objectives over a
polyhedron, by a primal active-set method (docs/model.md, "Friction the feet can
supply"): the splits inside the friction cones where enumerating every active set
would cost too much (lateral friction: 12 or 16 inequalities over 3 or 6 free
directions).  Nothing here knows the robot.

Each objective in turn is minimised over the minimisers of the ones before: for a
convex quadratic those share H u, so the next objective works in the directions the
last one does not see (``linalg.minimise_stage``).  Within an objective, from a
feasible point, the classic primal active-set iteration: minimise over the face of the
working set's inequalities; where the way there leaves the polyhedron, step to the
first inequality met and add it; at a face's minimiser, drop an inequality whose
multiplier is negative, or stop.  Every step is an exact solve, and the iteration ends
after finitely many (Bland's rule picks what to drop and add), not on a tolerance.
"""

from __future__ import annotations

import math

import numpy as np

from quadsym.dynamics.jit import outlined_kernel
from quadsym.dynamics.kernels.linalg import (
    apply_matrix,
    matrix_product,
    minimise_stage,
    particular_and_null,
    solve_linear,
)

# The most steps per objective before the caller falls back on enumeration.
MOST_STEPS = 200


@outlined_kernel
def face_basis(basis, rows, working, count: int):
    """(face directions, ok): the directions of ``basis`` along which the working
    inequalities rows[working[:count]] stay equalities (orthonormal, as ``basis``)."""
    if count == 0:
        return basis.copy(), True
    equations = np.empty((count, basis.shape[1]))
    for k in range(count):
        equations[k] = apply_matrix(basis, np.ascontiguousarray(rows[working[k]]), True)
    _, null, independent = particular_and_null(equations, np.zeros(count))
    return matrix_product(basis, null, False), independent


@outlined_kernel
def multipliers(hessian, gradient, u, basis, rows, working, count: int):
    """The multipliers lambda >= 0 would have at a face's minimiser u: the objective's
    gradient (H u - g, within ``basis``) = -sum lambda_k rows_k, by least squares."""
    lambdas = np.zeros(count)
    if count == 0:
        return lambdas
    slope = apply_matrix(basis, apply_matrix(hessian, u, False) - gradient, True)
    normals = np.empty((count, basis.shape[1]))
    for k in range(count):
        normals[k] = apply_matrix(basis, np.ascontiguousarray(rows[working[k]]), True)
    gram = matrix_product(normals, np.ascontiguousarray(normals.T), False)
    rhs = -apply_matrix(normals, slope, False)
    if solve_linear(gram, rhs):
        lambdas[:] = rhs
    return lambdas


@outlined_kernel
def stage_active_set(hessian, gradient, u, basis, rows, tolerance: float, scale: float) -> tuple:
    """(u, ok): the minimum of u^T H u - 2 g^T u over u + basis s with rows @ u <=
    tolerance, from a feasible u; ok False after MOST_STEPS steps or a singular face."""
    count_rows = rows.shape[0]
    working = np.empty(basis.shape[1] + 1, dtype=np.int64)
    count = 0
    u = u.copy()
    # the inequalities on their face at the start (within the tolerance of it), as
    # many as stay independent
    for row in range(count_rows):
        if count < basis.shape[1] and np.dot(rows[row], u) >= -tolerance:
            working[count] = row
            _, independent = face_basis(basis, rows, working, count + 1)
            if independent:
                count += 1
    for _ in range(MOST_STEPS):
        directions, independent = face_basis(basis, rows, working, count)
        if not independent:
            return u, False
        target, _ = minimise_stage(hessian, gradient, u, directions)
        step = target - u
        length = math.sqrt(np.dot(step, step))
        if length <= 1e-13 * (scale + math.sqrt(np.dot(u, u))):
            lambdas = multipliers(hessian, gradient, u, basis, rows, working, count)
            drop = -1  # Bland's rule: the lowest-numbered inequality with a negative multiplier
            largest = 0.0
            for k in range(count):
                largest = max(largest, abs(lambdas[k]))
            for k in range(count):
                if lambdas[k] < -1e-10 * largest and (drop < 0 or working[k] < working[drop]):
                    drop = k
            if drop < 0:
                return u, True
            for k in range(drop, count - 1):
                working[k] = working[k + 1]
            count -= 1
            continue
        fraction = 1.0  # the first inequality met on the way to the face's minimiser
        blocking = -1
        for row in range(count_rows):
            held = False
            for k in range(count):
                held = held or working[k] == row
            if held:
                continue
            rate = np.dot(rows[row], step)
            if rate > 1e-14 * length * math.sqrt(np.dot(rows[row], rows[row])):
                room = max(tolerance - np.dot(rows[row], u), 0.0) / rate
                if room < fraction or (room == fraction and blocking >= 0 and row < blocking):
                    fraction, blocking = room, row
        u = u + fraction * step
        if blocking >= 0:
            if count == working.shape[0]:
                return u, False
            working[count] = blocking
            count += 1
    return u, False


@outlined_kernel
def lexicographic_active_set(hessians, gradients, count: int, start, basis, rows, tolerance: float, scale: float):
    """(u, ok): the lexicographic minimum of the objectives (H, g) = (hessians[k],
    gradients[k]) over start + basis s with rows @ u <= tolerance, from a feasible
    ``start``; ok False where an objective's iteration did not finish."""
    u = start.copy()
    for stage in range(count):
        u, ok = stage_active_set(hessians[stage], gradients[stage], u, basis, rows, tolerance, scale)
        if not ok:
            return u, False
        # the next objectives work among this one's minimisers: the directions it does not see
        _, basis = minimise_stage(hessians[stage], gradients[stage], u, basis)
        if basis.shape[1] == 0:
            break
    return u, True
