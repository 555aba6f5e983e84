"""The limit speed that honours the feet's friction, for one design case inside numba
(docs/model.md, "The limit speed with friction").

At a fixed gait fraction the slider positions do not depend on v, and the whole-robot
resultants are affine in w = v^2 (rates scale as v, accelerations as v^2).  The support
feet's forces u = (N, F) satisfy the five whole-robot equations A u = b0 + w b2, so
u = u0 + w u2 + Z z over the equations' free directions z (one with three feet down,
three with four), and each friction cone +-F_i <= mu N_i is a linear inequality in
(z, w).  The speeds at which some split keeps every support foot inside its cone are
therefore one interval of w at each instant, and its ends are vertices of that small
polyhedron: every choice of as many active inequalities as unknowns is solved, and the
feasible vertices give the least and the largest w exactly (``speed_interval``).  Over
the period the limit is the least upper end, sampled on every segment of every phase
and refined around the sampled minima (``friction_limit``).
"""

from __future__ import annotations

import math

import numpy as np

from quadsym.dynamics.forces import BLOCK, LegTerms
from quadsym.dynamics.jit import checked_helper, outlined_kernel
from quadsym.dynamics.kernels.blocks import prepare_block
from quadsym.dynamics.kernels.brackets import (
    B_AT,
    B_LEG,
    B_SEGMENT,
    B_VALUE,
    bracket_points,
    least_bracket,
    narrow_brackets,
    sampled_brackets,
)
from quadsym.dynamics.kernels.cases import (
    REFERENCE_SPEEDS,
    REFINE_MARGIN,
    REFINE_ROUNDS,
    REFINE_SAMPLES,
    segment_point,
)
from quadsym.dynamics.kernels.linalg import particular_and_null, solve_linear
from quadsym.dynamics.kernels.whole_robot import body_constants, robot_resultants
from quadsym.generated import leg_dynamics as dyn

# The largest v^2 looked at [m^2/s^2] (10 m/s): no crawl walks faster.
W_CAP = 100.0
# A cone may be left by this fraction of the weight at a vertex (rounding).
CONE_SLACK = 1e-9
# Outcomes of ``friction_limit``.
NO_FRICTION_LIMIT, FRICTION_AT_REST, FRICTION_BINDS = range(3)


@outlined_kernel
def whole_robot_terms(segment, fraction, laws, robot: LegTerms, segments: int, resultants, feet, support) -> None:
    """The resultants of body and legs about C (6, n), the feet (4, 3, n) and the support
    flags (4, n) at the points (segment, fraction of it) at the laws' speed."""
    n = segment.shape[0]
    phase = np.empty(n, dtype=np.int64)
    since = np.empty(n)
    for i in range(n):
        phase[i], since[i] = segment_point(segment[i], fraction[i], laws, segments)
    points = np.empty((4, len(dyn.STATE), BLOCK))
    terms = np.empty((4, dyn.N_OUTPUTS, BLOCK))
    scratch = np.empty(BLOCK)
    body = body_constants(robot)
    for start in range(0, n, BLOCK):
        size = min(BLOCK, n - start)
        prepare_block(start, size, phase, since, laws, robot, points, terms, scratch, support)
        for j in range(size):
            parts = robot_resultants(terms, j, body)
            for k in range(6):
                resultants[k, start + j] = parts[k]
            for leg in range(4):
                feet[leg, 0, start + j] = terms[leg, dyn.FOOT_X, j]
                feet[leg, 1, start + j] = terms[leg, dyn.FOOT_Y, j]
                feet[leg, 2, start + j] = terms[leg, dyn.FOOT_Z, j]


@outlined_kernel
def equations(feet, support, i: int, resultants_0, resultants_2):
    """(A, b0, b2, legs, count): the whole-robot equations A u = b0 + w b2 in u = (N, F)
    of the support feet at point i (the same rows as the split's):
      sum N = -R_z,  sum y N = -M_x,  sum x N = M_y - z_ground R_x,  sum F = -R_x,  sum y F = M_z."""
    legs = np.empty(4, dtype=np.int64)
    count = 0
    z_ground = 0.0
    for leg in range(4):
        if support[leg, i]:
            legs[count] = leg
            count += 1
            z_ground += feet[leg, 2, i]
    z_ground /= count
    a = np.zeros((5, 2 * count))
    for index in range(count):
        x, y = feet[legs[index], 0, i], feet[legs[index], 1, i]
        a[0, index], a[1, index], a[2, index] = 1.0, y, x
        a[3, count + index], a[4, count + index] = 1.0, y
    b0 = np.empty(5)
    b2 = np.empty(5)
    for b, parts in ((b0, resultants_0), (b2, resultants_2)):
        b[0], b[1] = -parts[2], -parts[3]
        b[2] = parts[4] - z_ground * parts[0]
        b[3], b[4] = -parts[0], parts[5]
    return a, b0, b2, legs, count


@outlined_kernel
def speed_interval(a, b0, b2, count: int, mu: float, scale: float) -> tuple:
    """(w_low, w_high, foot): the least and the largest w = v^2 (within [0, W_CAP]) at
    which some u = (N, F) with A u = b0 + w b2 keeps every foot inside its cone (with
    mu = inf: every foot's N >= 0, the free directions boxed at 1e3 times ``scale``, a
    friction no split needs), and the index (among the support feet) of a foot whose
    constraint is active at w_high; (inf, -1, -1) where no w does.  Exact: the ends are
    vertices of the polyhedron in (z, w), and every vertex is tried."""
    u0, basis, independent = particular_and_null(a, b0)
    u2 = particular_and_null(a, b2)[0]  # the same A: the same basis
    free = basis.shape[1]
    unknowns = free + 1
    bounded = mu < np.inf
    per_foot = 2 if bounded else 1
    foot_rows = per_foot * count
    rows = foot_rows + (0 if bounded else 2 * free) + 2
    g = np.zeros((rows, unknowns))  # g (z, w) <= h
    h = np.zeros(rows)
    tolerance = np.full(rows, CONE_SLACK * scale)
    for foot in range(count):
        if not bounded:  # N >= 0
            for column in range(free):
                g[foot, column] = -basis[foot, column]
            g[foot, free], h[foot] = -u2[foot], u0[foot]
            continue
        for side in range(2):
            row = 2 * foot + side
            sign = 1.0 if side == 0 else -1.0
            for column in range(free):
                g[row, column] = sign * basis[count + foot, column] - mu * basis[foot, column]
            g[row, free] = sign * u2[count + foot] - mu * u2[foot]
            h[row] = -(sign * u0[count + foot] - mu * u0[foot])
    if not bounded:
        for column in range(free):
            for side in range(2):
                row = foot_rows + 2 * column + side
                g[row, column], h[row] = (1.0 if side == 0 else -1.0), 1e3 * scale
    g[rows - 2, free], h[rows - 2] = -1.0, 0.0  # w >= 0
    g[rows - 1, free], h[rows - 1] = 1.0, W_CAP  # w <= W_CAP
    tolerance[rows - 2] = tolerance[rows - 1] = 1e-12 * W_CAP
    low, high, foot_at_high = np.inf, -1.0, -1
    if not independent:
        return low, high, foot_at_high
    matrix = np.empty((unknowns, unknowns))
    rhs = np.empty(unknowns)
    chosen = np.empty(unknowns, dtype=np.int64)
    for mask in range(1 << rows):
        active = 0
        for row in range(rows):
            active += (mask >> row) & 1
        if active != unknowns:
            continue
        held = 0
        for row in range(rows):
            if (mask >> row) & 1:
                chosen[held] = row
                for column in range(unknowns):
                    matrix[held, column] = g[row, column]
                rhs[held] = h[row]
                held += 1
        if not solve_linear(matrix, rhs):
            continue
        feasible = True
        for row in range(rows):
            value = 0.0
            for column in range(unknowns):
                value += g[row, column] * rhs[column]
            if value > h[row] + tolerance[row]:
                feasible = False
                break
        if not feasible:
            continue
        w = rhs[free]
        low = min(low, w)
        if w > high:
            high = w
            foot_at_high = -1
            for index in range(unknowns):
                if chosen[index] < foot_rows:
                    foot_at_high = chosen[index] // per_foot
                    break
    return low, high, foot_at_high


@outlined_kernel
def speed_bounds(segment, fraction, laws0, laws1, robot: LegTerms, mu: float, segments: int, bounds) -> None:
    """bounds (3, n): (w_low, w_high, leg) of ``speed_interval`` at each point (leg -1
    where no cone is active, or no w is feasible)."""
    n = segment.shape[0]
    resultants_0 = np.empty((6, n))
    resultants_1 = np.empty((6, n))
    feet = np.empty((4, 3, n))
    support = np.empty((4, n), dtype=np.bool_)
    whole_robot_terms(segment, fraction, laws0, robot, segments, resultants_0, feet, support)
    whole_robot_terms(segment, fraction, laws1, robot, segments, resultants_1, feet, support)
    v1, v2 = REFERENCE_SPEEDS
    scale = robot.total_mass * math.hypot(robot.g, math.hypot(robot.a_C, robot.g_y))
    parts_0 = np.empty(6)
    parts_2 = np.empty(6)
    for i in range(n):
        for k in range(6):
            parts_2[k] = (resultants_1[k, i] - resultants_0[k, i]) / (v2 * v2 - v1 * v1)
            parts_0[k] = resultants_0[k, i] - v1 * v1 * parts_2[k]
        a, b0, b2, legs, count = equations(feet, support, i, parts_0, parts_2)
        low, high, foot = speed_interval(a, b0, b2, count, mu, scale)
        bounds[0, i], bounds[1, i] = low, high
        bounds[2, i] = legs[foot] if foot >= 0 else -1


@checked_helper
def friction_limit(samples, laws0, laws1, robot: LegTerms, mu: float) -> tuple:
    """(outcome, w, leg, segment, fraction of the segment): the largest v^2 at which some
    split keeps every support foot inside its cone at every instant (FRICTION_BINDS),
    FRICTION_AT_REST where some instant has no such split even at rest, or
    NO_FRICTION_LIMIT up to W_CAP."""
    segments = samples.segments
    per_segment = samples.limit_fraction.shape[0] // segments
    n = segments * per_segment
    bounds = np.empty((3, n))
    speed_bounds(samples.limit_phase, samples.limit_fraction, laws0, laws1, robot, mu, segments, bounds)
    for i in range(n):
        if bounds[0, i] > 1e-12 * W_CAP or bounds[1, i] < 0.0:  # not even at rest
            segment = i // per_segment
            return FRICTION_AT_REST, 0.0, bounds[2, i], segment, samples.limit_fraction[i]
    kinds = np.zeros(n)
    brackets = sampled_brackets(
        bounds[1], bounds[2], kinds, samples.limit_fraction, segments, REFINE_MARGIN * REFINE_MARGIN, W_CAP
    )
    if brackets.shape[0] == 0:
        return NO_FRICTION_LIMIT, W_CAP, -1.0, -1, math.nan
    refine_brackets(brackets, laws0, laws1, robot, mu, segments)
    row = brackets[least_bracket(brackets)]
    return FRICTION_BINDS, row[B_VALUE], row[B_LEG], int(row[B_SEGMENT]), row[B_AT]


@outlined_kernel
def refine_brackets(brackets, laws0, laws1, robot: LegTerms, mu: float, segments: int) -> None:
    """Shrink every bracket around its least w_high, all brackets in one evaluation per round."""
    n = brackets.shape[0] * REFINE_SAMPLES
    segment = np.empty(n, dtype=np.int64)
    fraction = np.empty(n)
    bounds = np.empty((3, n))
    kinds = np.zeros(n)
    for _ in range(REFINE_ROUNDS):
        bracket_points(brackets, segment, fraction)
        speed_bounds(segment, fraction, laws0, laws1, robot, mu, segments, bounds)
        narrow_brackets(brackets, bounds[1], bounds[2], kinds, fraction)
