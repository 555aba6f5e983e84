"""The friction split's optimality conditions from the independent reference geometry
(tests/reference.py): the whole-robot equations' matrix from its feet, the thrusts'
gradients in the ground forces by central differences of its legs (virtual work), and
each criterion as a weighted sum of squares of affine values, from its table row."""

import numpy as np

from quadsym.dynamics.criteria import FOOT_FORCES, PAIR, criterion_named
from tests.reference import leg_points


def jacobians(robot, result, i: int) -> np.ndarray:
    """(4, 2, 3): d(foot C5)/d(x_D) and d(foot)/d(z_A) of each leg at point i, by
    central differences of the reference geometry (virtual work: F_D = -Q_x - J_x . f)."""
    out = np.empty((4, 2, 3))
    step = 1e-6
    x_D, z_A = result.sliders[:, 0, i], result.sliders[:, 3, i]
    for leg in range(4):
        for column, (dx, dz) in enumerate(((step, 0.0), (0.0, step))):
            plus = leg_points(robot, leg, np.array([x_D[leg] + dx]), np.array([z_A[leg] + dz]))["C5"][0]
            minus = leg_points(robot, leg, np.array([x_D[leg] - dx]), np.array([z_A[leg] - dz]))["C5"][0]
            out[leg, column] = (plus - minus) / (2.0 * step)
    return out


def constraint_matrix(robot, result, i: int, lateral: bool) -> np.ndarray:
    """The whole-robot equations' matrix in u = (N, F[, F_y]) from the reference's feet."""
    feet = np.array(
        [
            leg_points(robot, leg, result.sliders[leg, 0, i : i + 1], result.sliders[leg, 3, i : i + 1])["C5"][0]
            for leg in range(4)
        ]
    )
    x, y = feet[:, 0], feet[:, 1]
    zero, one = np.zeros(4), np.ones(4)
    rows = [np.r_[one, zero], np.r_[y, zero], np.r_[x, zero], np.r_[zero, one]]
    if not lateral:
        return np.array([*rows, np.r_[zero, y]])
    rows = [np.r_[row, zero] for row in rows]
    return np.array([*rows, np.r_[zero, zero, one], np.r_[zero, -y, x]])


def thrust_gradients(jacobians, lateral: bool) -> np.ndarray:
    """(4, 2, size): d F_D / du and d F_A / du of each leg."""
    size = 12 if lateral else 8
    out = np.zeros((4, 2, size))
    for leg in range(4):
        for column in range(2):
            out[leg, column, leg] = -jacobians[leg, column, 2]  # N along z
            out[leg, column, 4 + leg] = -jacobians[leg, column, 0]  # F along x
            if lateral:
                out[leg, column, 8 + leg] = -jacobians[leg, column, 1]
    return out


def objective_terms(criterion, result, i, gradients, stiffness=1.0):
    """(values (k,), their gradients (k, size), weights (k,)): the criterion as
    sum weight * value^2 of affine values, at point i, from the criterion's table row
    (with four feet down both sides are pairs: a pair criterion counts all four legs;
    with three down, the two support legs on the side opposite the swing leg)."""
    row = criterion_named(criterion)
    swinging = np.flatnonzero(~result.support[:, i])
    legs = np.ones(4)
    if swinging.size and row.legs == PAIR:
        legs = (np.arange(4) % 2 != swinging[0] % 2).astype(float)
    if row.objective == FOOT_FORCES:
        size = gradients.shape[2]
        values = np.r_[result.N[:, i], result.F[:, i], result.F_y[:, i]][:size]
        weights = np.r_[np.ones(4), np.full(size - 4, stiffness)]
        return values, np.eye(size), weights
    values = np.r_[result.F_D[:, i], result.F_A[:, i]]
    rows = np.concatenate([gradients[:, 0], gradients[:, 1]])
    counted = np.r_[legs, legs * (1.0 if row.counts_f_a else 0.0)]
    if not row.rate_weighted:
        return values, rows, counted
    rates = np.r_[result.xd[:, i], result.zd[:, i]]
    return values, rows, counted * rates**2  # z' = 0 on the ground: F_A has no weight, counted or not


def gradient_and_hessian(values, rows, weights):
    return 2.0 * (weights * values) @ rows, 2.0 * (rows.T * weights) @ rows
