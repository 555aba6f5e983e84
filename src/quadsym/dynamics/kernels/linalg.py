"""Small dense linear algebra written out for numba: products, a linear solve, the
symmetric eigen-decomposition, the least-norm solution with its null space, and the
minimum of a quadratic over an affine subspace.  The four-feet split is built of these;
nothing here knows the robot."""

from __future__ import annotations

import math

import numpy as np

from quadsym.dynamics.jit import outlined_kernel

# Eigenvalues below this fraction of the largest count as zero: the direction is
# one the objective does not see (the power criteria's internal force mode).
RANK_TOLERANCE = 1e-10


@outlined_kernel
def matrix_product(first: np.ndarray, second: np.ndarray, transpose_first: bool) -> np.ndarray:
    """first @ second (first.T @ second with transpose_first) for small 2-D arrays, as
    loops: numba's @ warns on the strided views these products take."""
    rows = first.shape[1] if transpose_first else first.shape[0]
    inner = first.shape[0] if transpose_first else first.shape[1]
    result = np.zeros((rows, second.shape[1]))
    for i in range(rows):
        for k in range(inner):
            value = first[k, i] if transpose_first else first[i, k]
            for column in range(second.shape[1]):
                result[i, column] += value * second[k, column]
    return result


@outlined_kernel
def apply_matrix(matrix: np.ndarray, vector: np.ndarray, transpose: bool) -> np.ndarray:
    """matrix @ vector (matrix.T @ vector with transpose), as loops."""
    rows = matrix.shape[1] if transpose else matrix.shape[0]
    result = np.zeros(rows)
    for i in range(rows):
        for k in range(vector.shape[0]):
            result[i] += (matrix[k, i] if transpose else matrix[i, k]) * vector[k]
    return result


@outlined_kernel
def solve_linear(matrix: np.ndarray, rhs: np.ndarray) -> bool:
    """Solve matrix x = rhs in place (Gaussian elimination, partial pivoting): x
    into rhs; False where the matrix is singular."""
    n = matrix.shape[0]
    for column in range(n):
        pivot = column
        for row in range(column + 1, n):
            if abs(matrix[row, column]) > abs(matrix[pivot, column]):
                pivot = row
        if matrix[pivot, column] == 0.0:
            return False
        if pivot != column:
            for k in range(n):
                matrix[column, k], matrix[pivot, k] = matrix[pivot, k], matrix[column, k]
            rhs[column], rhs[pivot] = rhs[pivot], rhs[column]
        for row in range(column + 1, n):
            factor = matrix[row, column] / matrix[column, column]
            for k in range(column, n):
                matrix[row, k] -= factor * matrix[column, k]
            rhs[row] -= factor * rhs[column]
    for row in range(n - 1, -1, -1):
        total = rhs[row]
        for k in range(row + 1, n):
            total -= matrix[row, k] * rhs[k]
        rhs[row] = total / matrix[row, row]
    return True


@outlined_kernel
def symmetric_eigen(matrix: np.ndarray, vectors: np.ndarray) -> np.ndarray:
    """Eigenvalues of a small symmetric matrix (cyclic Jacobi; ``matrix`` is
    overwritten), the eigenvectors into the columns of ``vectors``."""
    n = matrix.shape[0]
    for i in range(n):
        for k in range(n):
            vectors[i, k] = 1.0 if i == k else 0.0
    for _ in range(50):
        off = 0.0
        scale = 0.0
        for i in range(n):
            scale += matrix[i, i] * matrix[i, i]
            for k in range(i + 1, n):
                off += matrix[i, k] * matrix[i, k]
        if off <= 1e-32 * scale or off == 0.0:
            break
        for p in range(n - 1):
            for q in range(p + 1, n):
                if matrix[p, q] == 0.0:
                    continue
                theta = (matrix[q, q] - matrix[p, p]) / (2.0 * matrix[p, q])
                t = (1.0 if theta >= 0.0 else -1.0) / (abs(theta) + math.sqrt(theta * theta + 1.0))
                c = 1.0 / math.sqrt(t * t + 1.0)
                s = t * c
                for k in range(n):  # columns p, q
                    mkp, mkq = matrix[k, p], matrix[k, q]
                    matrix[k, p], matrix[k, q] = c * mkp - s * mkq, s * mkp + c * mkq
                for k in range(n):  # rows p, q
                    mpk, mqk = matrix[p, k], matrix[q, k]
                    matrix[p, k], matrix[q, k] = c * mpk - s * mqk, s * mpk + c * mqk
                for k in range(n):
                    vkp, vkq = vectors[k, p], vectors[k, q]
                    vectors[k, p], vectors[k, q] = c * vkp - s * vkq, s * vkp + c * vkq
    values = np.empty(n)
    for i in range(n):
        values[i] = matrix[i, i]
    return values


@outlined_kernel
def particular_and_null(a: np.ndarray, b: np.ndarray):
    """(u_p, Z, ok): the least-norm solution of A u = b and an orthonormal basis Z
    (columns) of A's null space, from the projector I - A^T (A A^T)^-1 A by
    Gram-Schmidt with pivoting; ok False where A loses rank (collinear feet)."""
    rows, size = a.shape
    gram = matrix_product(a, np.ascontiguousarray(a.T), False)
    solution = b.copy()
    if not solve_linear(gram.copy(), solution):
        return np.zeros(size), np.zeros((size, size - rows)), False
    particular = apply_matrix(a, solution, True)
    projector = np.eye(size)
    for column in range(size):
        unit = a[:, column].copy()
        if not solve_linear(gram.copy(), unit):
            return particular, np.zeros((size, size - rows)), False
        projector[:, column] -= apply_matrix(a, unit, True)
    basis = np.zeros((size, size - rows))
    for k in range(size - rows):
        best, best_norm = -1, 0.0
        for column in range(size):
            norm = 0.0
            for i in range(size):
                norm += projector[i, column] * projector[i, column]
            if norm > best_norm:
                best, best_norm = column, norm
        if best < 0 or best_norm < 1e-20:
            return particular, basis, False
        chosen = projector[:, best] / math.sqrt(best_norm)
        basis[:, k] = chosen
        for column in range(size):  # remove the chosen direction from every column
            dot = 0.0
            for i in range(size):
                dot += chosen[i] * projector[i, column]
            for i in range(size):
                projector[i, column] -= dot * chosen[i]
    return particular, basis, True


@outlined_kernel
def minimise_stage(hessian, gradient, particular, basis):
    """Minimise u^T H u - 2 g^T u over u = particular + basis s: the minimiser
    along the directions H sees, and the directions it leaves free (the new basis)."""
    free_count = basis.shape[1]
    if free_count == 0:
        return particular, basis
    reduced = matrix_product(basis, matrix_product(hessian, basis, False), True)
    rhs = apply_matrix(basis, gradient - apply_matrix(hessian, particular, False), True)
    vectors = np.empty((free_count, free_count))
    values = symmetric_eigen(reduced, vectors)
    largest = 0.0
    for value in values:
        largest = max(largest, abs(value))
    if largest == 0.0:
        return particular, basis
    step = np.zeros(free_count)
    left = 0
    for k in range(free_count):
        if values[k] > RANK_TOLERANCE * largest:
            along = 0.0
            for i in range(free_count):
                along += vectors[i, k] * rhs[i]
            for i in range(free_count):
                step[i] += along / values[k] * vectors[i, k]
        else:
            left += 1
    remaining = np.empty((basis.shape[0], left))
    column = 0
    for k in range(free_count):
        if not values[k] > RANK_TOLERANCE * largest:
            remaining[:, column] = apply_matrix(basis, np.ascontiguousarray(vectors[:, k]), False)
            column += 1
    return particular + apply_matrix(basis, step, False), remaining


@outlined_kernel
def lexicographic_minimum(hessians, gradients, count: int, particular, basis):
    """u minimising objective 0 (u^T H u - 2 g^T u, ``minimise_stage``) over u =
    particular + basis s, then objective 1 over its minimisers, and so on through
    objective count - 1: (H, g) = (hessians[k], gradients[k])."""
    for k in range(count):
        particular, basis = minimise_stage(hessians[k], gradients[k], particular, basis)
    return particular


@outlined_kernel
def objective_values(hessians, gradients, count: int, u):
    """u^T H u - 2 g^T u of each objective at u."""
    values = np.empty(count)
    for k in range(count):
        product = apply_matrix(hessians[k], u, False)
        value = 0.0
        for i in range(u.shape[0]):
            value += u[i] * product[i] - 2.0 * gradients[k, i] * u[i]
        values[k] = value
    return values
