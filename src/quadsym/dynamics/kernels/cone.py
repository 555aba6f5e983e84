"""The least of a sequence of quadratic objectives over forces that satisfy linear
inequalities as well as the whole-robot equations, exactly, by active sets: the
four-feet split inside the friction cones (docs/model.md, "Friction the feet can
supply").  Nothing here knows the robot: the rows say which inequalities hold.

The objectives are convex, so the lexicographic minimum over the polyhedron lies in
the relative interior of one face, and it is the lexicographic minimum over that
face's affine hull: the equations with some of the inequalities held as equalities,
at most as many as the free directions.  Every such active set is solved, the
candidates that break an inequality are dropped, and the best of the rest is kept,
compared objective by objective.  With four feet down there are three free
directions and eight inequalities: at most 92 small solves, and only at points where
the unconstrained minimum leaves a cone.
"""

from __future__ import annotations

import numpy as np

from quadsym.dynamics.jit import outlined_kernel
from quadsym.dynamics.kernels.linalg import (
    apply_matrix,
    lexicographic_minimum,
    matrix_product,
    objective_values,
    particular_and_null,
)

# Two objective values within this fraction of each other are equal: the next
# objective decides (the tie-breaks of SPEC section 8).
TIE = 1e-9


@outlined_kernel
def largest_excess(rows, u) -> float:
    """The largest of rows @ u: <= 0 where every inequality holds."""
    largest = -np.inf
    for row in range(rows.shape[0]):
        value = 0.0
        for k in range(u.shape[0]):
            value += rows[row, k] * u[k]
        largest = max(largest, value)
    return largest


@outlined_kernel
def lexicographically_less(values, best, count: int) -> bool:
    """Whether objective values ``values`` beat ``best``: the first objective that
    differs by more than TIE decides."""
    for k in range(count):
        margin = TIE * (abs(values[k]) + abs(best[k])) + 1e-300
        if values[k] < best[k] - margin:
            return True
        if values[k] > best[k] + margin:
            return False
    return False


@outlined_kernel
def active_set_minimum(hessians, gradients, count: int, particular, basis, rows, tolerance: float):
    """(u, found): the lexicographic minimum of the objectives (``lexicographic_minimum``)
    over u = particular + basis s with rows @ u <= tolerance; found False where no u
    satisfies them."""
    free = basis.shape[1]
    count_rows = rows.shape[0]
    on_rows = matrix_product(rows, basis, False)
    offsets = apply_matrix(rows, particular, False)
    best_u = particular.copy()
    best = np.full(count, np.inf)
    found = False
    for mask in range(1, 1 << count_rows):
        active = 0
        for row in range(count_rows):
            active += (mask >> row) & 1
        if active > free:
            continue
        equations = np.empty((active, free))
        values = np.empty(active)
        held = 0
        for row in range(count_rows):
            if (mask >> row) & 1:
                equations[held] = on_rows[row]
                values[held] = -offsets[row]
                held += 1
        step, left, independent = particular_and_null(equations, values)
        if not independent:  # dependent rows: the same face as a smaller active set
            continue
        start = particular + apply_matrix(basis, step, False)
        u = lexicographic_minimum(hessians, gradients, count, start, matrix_product(basis, left, False))
        if largest_excess(rows, u) > tolerance:
            continue
        candidate = objective_values(hessians, gradients, count, u)
        if not found or lexicographically_less(candidate, best, count):
            best_u, best, found = u, candidate, True
    return best_u, found
