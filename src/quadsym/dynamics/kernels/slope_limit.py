"""The steepest slope a gait can walk, from the structure of the forces (docs/model.md,
"The limit slope").

At a fixed gait fraction the slider motion does not depend on the slope, and gravity
enters the whole-robot resultants only through its body-frame parts g cos(slope)
along -z and g sin(slope) along -x, linearly.  So the support feet's forces are
u = u0 + cos(slope) u_c + sin(slope) u_s + Z z over the equations' free directions z,
and every condition on them (N_i >= 0, +-F_i <= mu N_i) is a row
``G z + k + p cos(slope) + q sin(slope) <= 0``.

Such rows have a solution z exactly when every non-negative combination lambda of
them with lambda^T G = 0 keeps ``lambda . (k + p cos + q sin) <= 0`` (Farkas).  The
extreme combinations have at most dim(z) + 1 rows, and on dim(z) + 1 rows lambda is
the vector of signed minors of G (smaller supports show up inside larger choices, as
zero weights): every such choice of rows whose minors share one sign is a
certificate, and each is violated first at a slope found in closed form from
K + P cos + Q sin = 0.  The least of these slopes is the exact limit at that instant
(``exit_slope``); a certificate of normal forces alone means a foot pulled off
whatever the split ("tipping"), one with a cone in it that friction binds.  Over the
period the limit is the least, sampled on every segment and refined around the
sampled minima as the limit speeds are (``slope_limit``).
"""

from __future__ import annotations

import math

import numpy as np

from quadsym.dynamics.forces import LegTerms
from quadsym.dynamics.jit import checked_kernel, kernel, outlined_kernel
from quadsym.dynamics.kernels.brackets import (
    B_AT,
    B_KIND,
    B_LEG,
    B_SEGMENT,
    B_VALUE,
    bracket_points,
    least_bracket,
    narrow_brackets,
    sampled_brackets,
)
from quadsym.dynamics.kernels.cases import REFINE_MARGIN, REFINE_ROUNDS, REFINE_SAMPLES, segment_point
from quadsym.dynamics.kernels.friction_limit import equations, whole_robot_terms
from quadsym.dynamics.kernels.linalg import particular_and_null

# The steepest slope looked at [rad]: beyond about 80 deg no crawl can stand.
STEEPEST = 1.4
# A row may be exceeded by this fraction of the weight (rounding).
ROW_SLACK = 1e-9
# A certificate's weights may leave their sign by this fraction of the largest (rounding).
SIGN_SLACK = 1e-9
# Kinds of limit.
FRICTION, TIPPING = range(2)


@kernel
def determinant_3(g, a: int, b: int, c: int) -> float:
    """The determinant of rows a, b and c of the 3-column g."""
    return (
        g[a, 0] * (g[b, 1] * g[c, 2] - g[b, 2] * g[c, 1])
        - g[a, 1] * (g[b, 0] * g[c, 2] - g[b, 2] * g[c, 0])
        + g[a, 2] * (g[b, 0] * g[c, 1] - g[b, 1] * g[c, 0])
    )


@outlined_kernel
def first_violation(k: float, p: float, q: float, slack: float) -> float:
    """The least alpha >= 0 with k + p cos(alpha) + q sin(alpha) > slack; inf if none."""
    if k + p > slack:
        return 0.0
    radius = math.hypot(p, q)
    if radius == 0.0:
        return math.inf
    level = (slack - k) / radius
    if level >= 1.0:
        return math.inf
    if level <= -1.0:
        return 0.0
    # k + radius cos(alpha - phase) rises through slack where alpha - phase = -arccos(level)
    alpha = math.atan2(q, p) - math.acos(level)
    alpha = alpha - 2.0 * math.pi * math.floor(alpha / (2.0 * math.pi))
    return alpha


@outlined_kernel
def exit_slope(a, b_none, b_c, b_s, count: int, mu: float, sign: float, weight: float) -> tuple:
    """(alpha, foot, kind): the least alpha >= 0 at which, on the slope sign * alpha, no
    split of the support feet's forces keeps every N >= 0 and |F| <= mu N (A u =
    b_none + cos b_c + sin b_s; mu = inf: N >= 0 alone); the support foot (an index
    among them) and the kind (FRICTION or TIPPING) of the certificate that binds.
    (0, 0, TIPPING) where the support feet are collinear."""
    sides = 3  # rows per foot: -N <= 0, then F - mu N <= 0 and -F - mu N <= 0
    if math.isinf(mu):  # F is free: only the normal forces' equations (rows 0-2, in N) bind
        sides = 1
        a = np.ascontiguousarray(a[:3, :count])
        b_none, b_c, b_s = b_none[:3].copy(), b_c[:3].copy(), b_s[:3].copy()
    u_none, basis, independent = particular_and_null(a, b_none)
    if not independent:
        return 0.0, 0, TIPPING
    u_c = particular_and_null(a, b_c)[0]  # the same A: the same basis
    u_s = particular_and_null(a, b_s)[0]
    free = basis.shape[1]
    rows = sides * count
    g = np.empty((rows, free))
    coefficients = np.empty((rows, 3))  # k, p, q of each row
    for foot in range(count):
        for side in range(sides):
            row = sides * foot + side
            along = 0.0 if side == 0 else (1.0 if side == 1 else -1.0)
            normal = 1.0 if side == 0 else mu
            for column in range(free):
                g[row, column] = -normal * basis[foot, column]
                if side != 0:
                    g[row, column] += along * basis[count + foot, column]
            for part, u in ((0, u_none), (1, u_c), (2, u_s)):
                coefficients[row, part] = -normal * u[foot]
                if side != 0:
                    coefficients[row, part] += along * u[count + foot]
    best = (math.inf, 0, TIPPING)
    chosen = np.empty(4, dtype=np.int64)
    weights = np.empty(4)
    slack = ROW_SLACK * weight
    if free == 0:  # three feet down, F free: each normal force alone
        for first in range(rows):
            chosen[0], weights[0] = first, 1.0
            best = certificate_slope(chosen, weights, 1, sides, coefficients, sign, slack, best)
        return best
    if free == 1:  # pairs of rows, weights (g_b, -g_a)
        for first in range(rows):
            for second in range(first + 1, rows):
                chosen[0], chosen[1] = first, second
                weights[0], weights[1] = g[second, 0], -g[first, 0]
                best = certificate_slope(chosen, weights, 2, sides, coefficients, sign, slack, best)
        return best
    # four feet down, inside the cones: quadruples of rows, weights the signed 3 x 3 minors
    minors = np.empty((rows, rows, rows))
    for r0 in range(rows):
        for r1 in range(r0 + 1, rows):
            for r2 in range(r1 + 1, rows):
                minors[r0, r1, r2] = determinant_3(g, r0, r1, r2)
    for r0 in range(rows):
        for r1 in range(r0 + 1, rows):
            for r2 in range(r1 + 1, rows):
                for r3 in range(r2 + 1, rows):
                    chosen[0], chosen[1], chosen[2], chosen[3] = r0, r1, r2, r3
                    weights[0], weights[1] = minors[r1, r2, r3], -minors[r0, r2, r3]
                    weights[2], weights[3] = minors[r0, r1, r3], -minors[r0, r1, r2]
                    best = certificate_slope(chosen, weights, 4, sides, coefficients, sign, slack, best)
    return best


@kernel
def certificate_slope(
    chosen, weights, size: int, sides: int, coefficients, sign: float, slack: float, best: tuple
) -> tuple:
    """``best`` = (alpha, foot, kind), or the certificate of rows chosen[:size] with
    weights[:size] where it is one-signed and violated at a flatter slope (on a tie,
    one of normal forces alone: a foot pulled off whatever the split); ``sides`` rows
    per foot, the first of each its normal force's."""
    largest = 0.0
    for index in range(size):
        if abs(weights[index]) > abs(largest):
            largest = weights[index]
    if largest == 0.0:
        return best
    for index in range(size):
        if weights[index] / largest < -SIGN_SLACK:
            return best
    k = p = q = total = 0.0
    kind = TIPPING
    for index in range(size):
        weight = max(weights[index] / largest, 0.0)  # the largest becomes 1
        weights[index] = weight
        row = chosen[index]
        k += weight * coefficients[row, 0]
        p += weight * coefficients[row, 1]
        q += weight * coefficients[row, 2]
        total += weight
        if row % sides != 0 and weight > SIGN_SLACK:
            kind = FRICTION
    alpha = first_violation(k, p, sign * q, slack * total)
    if not (alpha < best[0] or (alpha == best[0] and kind == TIPPING and best[2] != TIPPING)):
        return best
    heaviest = -1  # the foot: the heaviest row of the certificate's kind
    for index in range(size):
        if (chosen[index] % sides != 0) == (kind == FRICTION):
            if heaviest < 0 or weights[index] > weights[heaviest]:
                heaviest = index
    return alpha, chosen[heaviest] // sides, kind


@outlined_kernel
def slope_exits(segment, fraction, laws, terms, mu: float, sign: float, segments: int, exits) -> None:
    """exits (3, n): (alpha, leg, kind) of ``exit_slope`` at each point.  terms: the
    robot with gravity (down, along -x) = (g, 0), (0, g) and (0, 0)."""
    n = segment.shape[0]
    resultants = np.empty((3, 6, n))
    feet = np.empty((4, 3, n))
    support = np.empty((4, n), dtype=np.bool_)
    for variant in range(3):
        whole_robot_terms(segment, fraction, laws, terms[variant], segments, resultants[variant], feet, support)
    weight = terms[0].total_mass * terms[0].g
    parts_c = np.empty(6)
    parts_s = np.empty(6)
    parts_none = np.empty(6)
    for i in range(n):
        for k in range(6):
            parts_none[k] = resultants[2, k, i]
            parts_c[k] = resultants[0, k, i] - parts_none[k]
            parts_s[k] = resultants[1, k, i] - parts_none[k]
        a, b_c, b_s, legs, count = equations(feet, support, i, parts_c, parts_s)
        b_none = equations(feet, support, i, parts_none, parts_none)[1]
        alpha, foot, kind = exit_slope(a, b_none, b_c, b_s, count, mu, sign, weight)
        exits[0, i], exits[1, i], exits[2, i] = alpha, legs[foot], kind


@checked_kernel
def slope_limit(samples, laws, terms, mu: float, sign: float) -> tuple:
    """(alpha, leg, t, kind): the steepest slope sign * alpha [rad] (alpha up to
    STEEPEST, inf beyond) at which some split keeps every support foot at N >= 0 and
    |F| <= mu N at every instant, the leg and instant [s] where it binds and how."""
    segments = samples.segments
    n = samples.limit_fraction.shape[0]
    exits = np.empty((3, n))
    slope_exits(samples.limit_phase, samples.limit_fraction, laws, terms, mu, sign, segments, exits)
    brackets = sampled_brackets(exits[0], exits[1], exits[2], samples.limit_fraction, segments, REFINE_MARGIN, STEEPEST)
    if brackets.shape[0] == 0:
        return math.inf, -1, math.nan, TIPPING
    per_round = brackets.shape[0] * REFINE_SAMPLES
    segment = np.empty(per_round, dtype=np.int64)
    fraction = np.empty(per_round)
    found = np.empty((3, per_round))
    for _ in range(REFINE_ROUNDS):
        if brackets[least_bracket(brackets), B_VALUE] == 0.0:
            break  # not even on flat ground
        bracket_points(brackets, segment, fraction)
        slope_exits(segment, fraction, laws, terms, mu, sign, segments, found)
        narrow_brackets(brackets, found[0], found[1], found[2], fraction)
    row = brackets[least_bracket(brackets)]
    phase, since = segment_point(int(row[B_SEGMENT]), row[B_AT], laws, segments)
    t = phase * laws.phase_T[0] + since
    return row[B_VALUE], int(row[B_LEG]), t, int(row[B_KIND])


def gravity_variants(geometry, weights_of, body_mass: float, total_mass: float, g: float) -> tuple:
    """The robot's three LegTerms with gravity (down, along -x) = (g, 0), (0, g) and
    (0, 0); weights_of(along_x, down) gives the leg weights."""
    return tuple(
        LegTerms(geometry, weights_of(along, down).copy(), body_mass, total_mass, down, along, 0.0)
        for down, along in ((g, 0.0), (0.0, g), (0.0, 0.0))
    )
