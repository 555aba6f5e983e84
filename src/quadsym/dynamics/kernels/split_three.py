"""The friction split with three feet down, per criterion: the five whole-robot
equations leave the friction one free direction (three with lateral friction), and
the criterion fixes it exactly at every point (docs/model.md, "Friction split")."""

from __future__ import annotations

import math

import numpy as np

from quadsym.dynamics.criteria import ALL_LEG_SUM, COUNTS_F_A, FOOT_FORCES, OBJECTIVE, RATE_WEIGHTED, RATIO
from quadsym.dynamics.forces import (
    CURVATURE,
    FRICTION,
    LATERAL,
    NORMAL,
    NULL,
    TARGET,
    XD,
    ZD,
    SplitTerms,
)
from quadsym.dynamics.jit import kernel, outlined_kernel
from quadsym.dynamics.kernels.whole_robot import jourdain_thrusts, support_thrusts
from quadsym.generated import leg_dynamics as dyn


@kernel
def unit_weights_of(points: np.ndarray, j: int, a: int, b: int, all_rates: bool, unit_weighted: bool) -> bool:
    """Every criterion weight is 1: for a criterion without rate weights, and for the power criteria at rest,
    where all their slider rates vanish together (the limit t -> 0+ of a start from rest)."""
    rate_a, rate_b = points[a, XD, j], points[b, XD, j]
    rates_squared = rate_a * rate_a + rate_b * rate_b
    x0, x1, x2, x3 = points[0, XD, j], points[1, XD, j], points[2, XD, j], points[3, XD, j]
    z0, z1, z2, z3 = points[0, ZD, j], points[1, ZD, j], points[2, ZD, j], points[3, ZD, j]
    every_rate = (x0 * x0 + z0 * z0) + (x1 * x1 + z1 * z1)
    every_rate += (x2 * x2 + z2 * z2) + (x3 * x3 + z3 * z3)
    rates_squared = rates_squared + every_rate if all_rates else rates_squared
    return unit_weighted or rates_squared <= 1e-24


@kernel
def criterion_weights(points: np.ndarray, j: int, leg: int, unit_weights: bool, counts_f_a: bool) -> tuple:
    """Weights (w_d, w_a) of a support leg's F_D^2 and F_A^2 in the criterion: the
    squared slider rates for the power criteria, else 1; F_A's weight is 0 where the
    criterion counts F_D only (motor-power)."""
    rate_x, rate_z = points[leg, XD, j], points[leg, ZD, j]  # loaded outside the selects
    w_d = 1.0 if unit_weights else rate_x * rate_x
    w_a = 1.0 if unit_weights else rate_z * rate_z
    return w_d, (w_a if counts_f_a else 0.0)


@kernel
def least_norm_friction(ya: float, yb: float, yc: float, total_f: float, moment_f: float) -> tuple:
    """Least-norm friction (F_a, F_b, F_c) of sum F = total_f and sum y F = moment_f;
    the free direction is (yb - yc, yc - ya, ya - yb)."""
    sum_y = ya + yb + yc
    sum_yy = ya * ya + yb * yb + yc * yc
    gram = 3.0 * sum_yy - sum_y * sum_y
    gram = gram if gram > 0.0 else 1.0
    lam0 = (sum_yy * total_f - sum_y * moment_f) / gram
    lam1 = (3.0 * moment_f - sum_y * total_f) / gram
    return lam0 + lam1 * ya, lam0 + lam1 * yb, lam0 + lam1 * yc


@kernel
def store_least_norm_friction(terms: np.ndarray, j: int, legs: tuple, total_f: float, moment_f: float, work) -> None:
    """least_norm_friction of the support legs and the free direction: work rows FRICTION and NULL."""
    a, b, single = legs
    ya, yb, yc = terms[a, dyn.FOOT_Y, j], terms[b, dyn.FOOT_Y, j], terms[single, dyn.FOOT_Y, j]
    work[FRICTION, a], work[FRICTION, b], work[FRICTION, single] = least_norm_friction(ya, yb, yc, total_f, moment_f)
    work[NULL, a], work[NULL, b], work[NULL, single] = yb - yc, yc - ya, ya - yb


@kernel
def friction_ratio(tangential: float, normal: float, small: float) -> float:
    """The friction coefficient a support foot needs: |friction| / N; for an unloaded
    foot (N <= small) 0 without friction and inf with it."""
    unloaded = 0.0 if tangential <= small else np.inf
    return unloaded if normal <= small else tangential / normal


@outlined_kernel
def friction_ratios(normal, friction, friction_y, support, small: float, ratio, smallest_normal) -> None:
    """The friction coefficient each support foot needs (NaN for a swing foot) into
    ``ratio`` (4, n), and the smallest normal force of the support feet into
    ``smallest_normal`` (n,), from a solve's N, F, F_y and support flags."""
    for i in range(normal.shape[1]):
        smallest = np.inf
        for leg in range(4):
            f, fy, n = friction[leg, i], friction_y[leg, i], normal[leg, i]
            down = support[leg, i]
            ratio[leg, i] = friction_ratio(math.sqrt(f * f + fy * fy), n, small) if down else np.nan
            smallest = min(smallest, n) if down else smallest
        smallest_normal[i] = smallest


@outlined_kernel
def lateral_split(points, terms, j, legs, resultants, split, scale, work) -> None:
    """Friction F and lateral friction F_y of the support feet with sum F_y = -R_y added.

    Unknowns F, F_y of three feet; equations sum F = -R_x, sum F_y = -R_y and
    sum (x F_y - y F) = -M_z.  The actuator criteria involve F only (the feet do
    not move sideways); foot-force takes the least-norm (F, F_y); friction-ratio
    shares F in proportion to N.  F_y then follows by least squares: where a
    criterion leaves forces undetermined, sum F_y^2 is the tie-break.
    Reads N from work row NORMAL, writes F and F_y to rows FRICTION and LATERAL.
    """
    a, b, single = legs
    force_x, force_y, _, _, _, moment_z = resultants
    objective = OBJECTIVE[split.criterion]
    normal, f, fy, curvature, target = work[NORMAL], work[FRICTION], work[LATERAL], work[CURVATURE], work[TARGET]
    curvature[:] = 0.0
    target[:] = 0.0
    total_f = -force_x
    if objective == FOOT_FORCES:
        _least_norm_lateral(terms, j, legs, total_f, -force_y, -moment_z, f, fy)
        return
    if objective == RATIO:
        loaded = 0.0
        for leg in legs:
            if normal[leg] > 1e-9 * scale:
                loaded += normal[leg]
        for leg in legs:
            f[leg] = total_f * normal[leg] / loaded if normal[leg] > 1e-9 * scale and loaded > 0.0 else 0.0
    else:
        # sum over the criterion's terms of h_l (F_l - target_l)^2 with sum F = -R_x
        counts_f_a, all_legs, all_rates, unit_weighted, _, _ = criterion_terms(split)
        unit_weights = unit_weights_of(points, j, a, b, all_rates, unit_weighted)
        for index in range(3):
            leg = legs[index]
            if not all_legs and leg == single:
                continue
            w_d, w_a = criterion_weights(points, j, leg, unit_weights, counts_f_a)
            k_d, k_a = terms[leg, dyn.FOOT_VX_PER_XD, j], terms[leg, dyn.FOOT_VX_PER_ZD, j]
            alpha_d, alpha_a = jourdain_thrusts(terms, leg, j, 0.0, 0.0, normal[leg])
            h = w_d * k_d * k_d + w_a * k_a * k_a
            curvature[index] = h
            target[index] = (w_d * k_d * alpha_d + w_a * k_a * alpha_a) / h if h > 0.0 else 0.0
        _share_friction(legs, total_f, curvature, target, f)
    _lateral_least_squares(terms, j, legs, force_y, moment_z, f, fy)


@kernel
def _least_norm_lateral(terms, j, legs, r0, r1, r2, f, fy) -> None:
    """Least-norm (F, F_y) of sum F = r0, sum F_y = r1, sum (x F_y - y F) = r2 (3x3 Gram matrix)."""
    sx = 0.0
    sy = 0.0
    sr = 0.0
    for leg in legs:
        x, y = terms[leg, dyn.FOOT_X, j], terms[leg, dyn.FOOT_Y, j]
        sx += x
        sy += y
        sr += x * x + y * y
    # G = [[3, 0, -sy], [0, 3, sx], [-sy, sx, sr]], G lam = (r0, r1, r2)
    det = 3.0 * sr - sx * sx - sy * sy
    l2 = (3.0 * r2 + sy * r0 - sx * r1) / det if det != 0.0 else 0.0
    l0 = (r0 + sy * l2) / 3.0
    l1 = (r1 - sx * l2) / 3.0
    for leg in legs:
        x, y = terms[leg, dyn.FOOT_X, j], terms[leg, dyn.FOOT_Y, j]
        f[leg] = l0 - y * l2
        fy[leg] = l1 + x * l2


@kernel
def _share_friction(legs, total_f, curvature, target, f) -> None:
    """Minimise sum h_l (F_l - target_l)^2 subject to sum F = total_f; feet outside
    the criterion (h = 0) take the rest equally (least squares)."""
    free = 0
    assigned = 0.0
    inverse_sum = 0.0
    for index in range(3):
        if curvature[index] > 0.0:
            assigned += target[index]
            inverse_sum += 1.0 / curvature[index]
        else:
            free += 1
    for index in range(3):
        leg = legs[index]
        if free > 0:
            f[leg] = target[index] if curvature[index] > 0.0 else (total_f - assigned) / free
        else:
            f[leg] = target[index] + (total_f - assigned) / (curvature[index] * inverse_sum)


@kernel
def _lateral_least_squares(terms, j, legs, force_y, moment_z, f, fy) -> None:
    """F_y from sum F_y = -R_y and sum x F_y = -M_z + sum y F, least squares."""
    sx = 0.0
    sxx = 0.0
    moment = -moment_z
    for leg in legs:
        x = terms[leg, dyn.FOOT_X, j]
        sx += x
        sxx += x * x
        moment += terms[leg, dyn.FOOT_Y, j] * f[leg]
    gram = 3.0 * sxx - sx * sx
    l0 = (sxx * -force_y - sx * moment) / gram
    l1 = (3.0 * moment + sx * force_y) / gram
    for leg in legs:
        fy[leg] = l0 + l1 * terms[leg, dyn.FOOT_X, j]


@outlined_kernel
def friction_ratio_step(work: np.ndarray, support: np.ndarray, i: int, scale: float) -> float:
    """s minimising max |f_i + s null_i| / N_i over the feet whose friction is free.

    The maximum of a few |linear| / N_i is convex and piecewise linear in s: its
    minimum lies where one term vanishes or two meet, so checking those
    candidates is exact.  A free foot without load (N_i ~ 0, at a transition)
    can carry no friction: then s makes its friction zero.  ``work`` rows as in ``resolve_point``;
    ``support[:, i]`` the support flags.
    """
    null, f, normal = work[0], work[1], work[2]
    largest = 0.0
    for leg in range(4):
        largest = max(largest, abs(null[leg]))
    if largest == 0.0:
        return 0.0
    for leg in range(4):
        if support[leg, i] and abs(null[leg]) > 1e-9 * largest and normal[leg] <= 1e-9 * scale:
            return -f[leg] / null[leg]
    best_step = 0.0
    best_value = np.inf
    for first in range(4):
        if not (support[first, i] and abs(null[first]) > 1e-9 * largest):
            continue
        for second in range(first, 4):
            if not (support[second, i] and abs(null[second]) > 1e-9 * largest):
                continue
            for sign in (1.0, -1.0):
                if first == second:
                    if sign < 0.0:
                        continue
                    candidate = -f[first] / null[first]
                else:
                    # (f1 + s n1)/N1 = sign (f2 + s n2)/N2
                    slope = null[first] / normal[first] - sign * null[second] / normal[second]
                    if slope == 0.0:
                        continue
                    candidate = (sign * f[second] / normal[second] - f[first] / normal[first]) / slope
                value = 0.0
                for leg in range(4):
                    if support[leg, i] and abs(null[leg]) > 1e-9 * largest:
                        value = max(value, abs(f[leg] + candidate * null[leg]) / normal[leg])
                if value < best_value:
                    best_value = value
                    best_step = candidate
    return best_step


@kernel
def _role_sums(points, terms, j, leg, least_norm, null, normal, unit_weights, counts_f_a) -> tuple:
    """A support leg's terms of the numerator and denominator of the criterion step s:
    with F = least_norm + s null, F_D = alpha_d + s beta_d and F_A = alpha_a + s beta_a,
    the criterion sum w_d F_D^2 + w_a F_A^2 is least at s = -numerator / denominator."""
    alpha_d, alpha_a = support_thrusts(terms, leg, j, least_norm, 0.0, normal)
    beta_d = -terms[leg, dyn.FOOT_VX_PER_XD, j] * null
    beta_a = -terms[leg, dyn.FOOT_VX_PER_ZD, j] * null
    w_d, w_a = criterion_weights(points, j, leg, unit_weights, counts_f_a)
    return w_d * alpha_d * beta_d + w_a * alpha_a * beta_a, w_d * beta_d * beta_d + w_a * beta_a * beta_a


@kernel
def criterion_terms(split: SplitTerms) -> tuple:
    """The criterion as the per-point code reads it, from the criterion table: (F_A
    counts, the third support leg counts, every slider rate counts, unit weights,
    foot-force, w_T / w_N).  Taken out of ``split`` once per block: compared inside
    the loop, the criterion id becomes a switch, which LLVM cannot vectorize."""
    row = max(split.criterion, 0)  # the normal forces alone read no criterion
    all_legs = ALL_LEG_SUM[row]
    return (
        COUNTS_F_A[row],
        all_legs,
        RATE_WEIGHTED[row] and all_legs,
        not RATE_WEIGHTED[row],
        OBJECTIVE[row] == FOOT_FORCES,
        split.tangential_stiffness,
    )


@kernel
def support_step(points, terms, j, roles, criterion: tuple, normals, least_norm, nulls) -> float:
    """s of F = least_norm + s null minimising the criterion, exactly (its minimum along s)."""
    a, b, single, _ = roles
    counts_f_a, all_legs, all_rates, unit_weighted, foot_force, stiffness = criterion
    unit_weights = unit_weights_of(points, j, a, b, all_rates, unit_weighted)
    sum_a = _role_sums(points, terms, j, a, least_norm[0], nulls[0], normals[0], unit_weights, counts_f_a)
    sum_b = _role_sums(points, terms, j, b, least_norm[1], nulls[1], normals[1], unit_weights, counts_f_a)
    sum_c = _role_sums(points, terms, j, single, least_norm[2], nulls[2], normals[2], unit_weights, counts_f_a)
    numerator = sum_a[0] + sum_b[0] + (sum_c[0] if all_legs else 0.0)
    denominator = sum_a[1] + sum_b[1] + (sum_c[1] if all_legs else 0.0)
    if foot_force:  # w_N N^2 + w_T F^2 with N fixed
        numerator = stiffness * (least_norm[0] * nulls[0] + least_norm[1] * nulls[1] + least_norm[2] * nulls[2])
        denominator = stiffness * (nulls[0] * nulls[0] + nulls[1] * nulls[1] + nulls[2] * nulls[2])
    # Should a criterion leave s free, keep the least-norm friction (s = 0).
    return -numerator / denominator if denominator > 1e-30 * (1.0 + abs(numerator)) else 0.0


@kernel
def cone_interval(work, legs, mu: float) -> tuple:
    """(low, high, loaded): the steps s for which every support foot's friction
    f + s null stays inside its cone |F| <= mu N (empty where low > high); loaded is
    False where a foot has N < 0, which no friction can hold."""
    low, high = -np.inf, np.inf
    loaded = True
    for leg in legs:
        normal, least_norm, null = work[NORMAL, leg], work[FRICTION, leg], work[NULL, leg]
        loaded = loaded and normal >= 0.0
        bound = mu * max(normal, 0.0)
        if null == 0.0:
            if abs(least_norm) > bound:
                low, high = np.inf, -np.inf
        else:
            first, second = (-bound - least_norm) / null, (bound - least_norm) / null
            low, high = max(low, min(first, second)), min(high, max(first, second))
    return low, high, loaded


@outlined_kernel
def cone_step(points, terms, j, roles, split: SplitTerms, work, support, i, scale: float) -> float:
    """s of a quadratic criterion's minimum inside every support foot's friction cone.

    The criterion is a convex quadratic in s and the cones leave an interval of s, so
    the constrained minimiser is the unconstrained one clipped to it (where the
    criterion leaves s free, s = 0 clipped: the least-norm friction inside the cones).
    Where no s keeps every foot inside its cone, the s that needs the least mu
    (``friction_ratio_step``); where a foot is pulled off (N < 0), the criterion's own.
    """
    a, b, single, _ = roles
    normals = (work[NORMAL, a], work[NORMAL, b], work[NORMAL, single])
    least_norm = (work[FRICTION, a], work[FRICTION, b], work[FRICTION, single])
    nulls = (work[NULL, a], work[NULL, b], work[NULL, single])
    step = support_step(points, terms, j, roles, criterion_terms(split), normals, least_norm, nulls)
    low, high, loaded = cone_interval(work, (a, b, single), split.mu)
    if low <= high:
        return min(max(step, low), high)
    return friction_ratio_step(work, support, i, scale) if loaded else step
