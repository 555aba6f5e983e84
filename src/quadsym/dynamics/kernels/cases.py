"""One design case inside numba, for the limit search and the sweep scalars alike:
the cases' arrays (``Designs``), the fixed samples, a case's robot and slider laws,
segments of a phase, the checked solve of a set of points, and N = N0 + v^2 N2."""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from quadsym.dynamics import forces
from quadsym.dynamics.jit import checked_helper, checked_kernel, kernel
from quadsym.dynamics.kernels import loops
from quadsym.dynamics.kernels.reach import SAMPLES_PER_PHASE as REACH_SAMPLES_PER_PHASE  # as check_reachable samples
from quadsym.dynamics.kernels.reach import reach_status
from quadsym.dynamics.kernels.sliders import slider_state
from quadsym.dynamics.status import NO_LEG_PLANE, NOT_FINITE, NOT_FINITE_PARTS, OK, REACHABLE, UNREACHABLE
from quadsym.dynamics.tables import F_LEG, F_STATUS, F_SUPPORT, F_T, F_X, F_Z
from quadsym.generated import leg_weights as lw
from quadsym.model.gait import BOUNDARY_TOLERANCE, PAPER_DUTY, SliderLaws
from quadsym.model.gait_laws import (
    GaitCases,
    laws_at_speed,
    swing_conditions,
)
from quadsym.model.quadrature import unit_rule
from quadsym.model.swing import coefficients_from_conditions

# Reference speeds of N = N0 + v^2 N2; any two distinct speeds give the same N0, N2.
REFERENCE_SPEEDS = (0.5, 1.0)


# Samples per phase (both ends included), then rounds of refinement around the
# sampled minima, each shrinking a bracket 8-fold: the limiting instant to
# 2 / 64 / 8^5 ~ 1e-6 of a phase, the speed (quadratic there) far finer.
SAMPLES_PER_PHASE = 65


REFINE_SAMPLES = 17


REFINE_ROUNDS = 5


# Brackets whose sampled minimum is within this factor of the best candidate are refined.
REFINE_MARGIN = 1.02


# Limit speeds this close (relative) count as a tie.
TIE = 1e-9


# A normal force this small against the weight counts as an unloaded foot.
UNLOADED = 1e-10


# One-sided offsets (fractions of a phase) of the extrapolation at unloaded phase ends.
END_OFFSETS = (1e-4, 2e-4)


# A foot counts as settled this fraction of T after touch-down and before lift-off
# (min_N_settled): at both instants the unloaded transition makes N exactly zero.
SETTLE_FRACTION = 0.05


class Designs(NamedTuple):
    """n design cases as the kernels take them: arrays over the cases."""

    geometry: np.ndarray  # (n, 4, len(leg_dynamics.GEOMETRY))
    constants: np.ndarray  # (n, 4, len(leg_weights.CONSTANTS)), a_C = 0
    body_mass: np.ndarray  # (n,) [kg]
    total_mass: np.ndarray  # (n,) [kg]
    g: np.ndarray  # (n,) gravity along -z, the ground's normal [m/s^2]
    a_C: np.ndarray  # (n,) gravity's share along -x, a slope's, as a body acceleration [m/s^2]
    g_y: np.ndarray  # (n,) gravity along y, a bank's [m/s^2]
    weight: np.ndarray  # (n,) total mass times the whole of g (on a slope too) [N]
    gait: GaitCases  # the cases' gaits (model.gait_laws), what their slider laws need


class Samples(NamedTuple):
    """Fixed sample points of the kernels, by segment: the four phases, or with four
    feet down their eight parts (``segment_point``), each sampled from end to end."""

    segments: int  # 4, or 8 with four feet down
    limit_phase: np.ndarray  # (segments S,) int64: the segment
    limit_fraction: np.ndarray  # (4 S,) fraction of the phase, both ends included
    end_offsets: np.ndarray  # (2,)
    reach_fraction: np.ndarray  # (R + 1,) fractions of a phase, both ends included
    scalar_phase: np.ndarray  # ends and settle instants of every phase, then the quadrature nodes
    scalar_fraction: np.ndarray
    scalar_weight: np.ndarray  # quadrature weight per unit phase duration (0 at the ends)
    scalar_end: np.ndarray  # bool: an exact phase end


def make_samples(segments: int = 4) -> Samples:
    within = np.linspace(0.0, 1.0, SAMPLES_PER_PHASE)
    reach = np.linspace(0.0, 1.0, REACH_SAMPLES_PER_PHASE + 1)
    nodes, weights = unit_rule()
    ends = np.array([0.0, 1.0, SETTLE_FRACTION, 1.0 - SETTLE_FRACTION])
    return Samples(
        segments=segments,
        limit_phase=np.repeat(np.arange(segments), within.size),
        limit_fraction=np.tile(within, segments),
        end_offsets=np.array(END_OFFSETS),
        reach_fraction=reach,
        scalar_phase=np.concatenate(
            [np.repeat(np.arange(segments), ends.size), np.repeat(np.arange(segments), nodes.size)]
        ),
        scalar_fraction=np.concatenate([np.tile(ends, segments), np.tile(nodes, segments)]),
        scalar_weight=np.concatenate([np.zeros(segments * ends.size), np.tile(weights, segments)]),
        scalar_end=np.concatenate(
            [np.tile((ends == 0.0) | (ends == 1.0), segments), np.zeros(segments * nodes.size, bool)]
        ),
    )


# The samples of three-feet gaits (duty 3/4) and of gaits with four feet down, one
# tuple: each case takes its own (``case_samples``).
SAMPLES = (make_samples(4), make_samples(8))


@checked_kernel
def case_terms(designs: Designs, c: int) -> forces.LegTerms:
    """The robot of case c as the solver takes it (the leg weights computed here)."""
    weights = np.empty((4, lw.N_OUTPUTS))
    for leg in range(4):
        lw.leg_weights(designs.constants[c, leg], weights[leg])
    return forces.LegTerms(
        designs.geometry[c],
        weights,
        designs.body_mass[c],
        designs.total_mass[c],
        designs.g[c],
        designs.a_C[c],
        designs.g_y[c],
    )


# model.gait_laws' functions, compiled for the batch kernels: one implementation of the
# constant-speed gait for solve and sweep alike
compiled_coefficients = checked_helper(coefficients_from_conditions)


compiled_swing_conditions = checked_helper(swing_conditions)


compiled_laws_at_speed = checked_helper(laws_at_speed)


@checked_kernel
def case_laws(designs: Designs, c: int, speed: float) -> SliderLaws:
    """The slider laws of case c at constant speed ``speed`` (as ``schedule`` builds them)."""
    cases = designs.gait
    conditions = compiled_swing_conditions(cases, c, speed)
    matrix = cases.conditions_to_coefficients[cases.swing_x_law[c]]
    return compiled_laws_at_speed(cases, c, speed, compiled_coefficients(matrix, conditions))


@kernel
def case_samples(samples, designs: Designs, c: int):
    """The samples of case c: by phase, or by the phases' two parts with four feet down."""
    return samples[0] if designs.gait.duty[c] == PAPER_DUTY else samples[1]


@kernel
def segment_point(segment: int, fraction: float, laws: SliderLaws, segments: int) -> tuple:
    """(phase index, time since the phase started) of ``fraction`` of a segment.

    With three feet down a segment is a phase.  With four feet down phase k has two:
    segment 2k, the swing (three feet down; its end is the one-sided limit just
    before the touch-down), and 2k + 1, four feet down until the next lift-off.
    """
    T = laws.phase_T[0]
    if segments == 4:
        return segment, fraction * T
    swing_T = laws.swing_T[0]
    if segment % 2 == 0:
        return segment // 2, fraction * (swing_T - 2.0 * BOUNDARY_TOLERANCE * T)
    return segment // 2, swing_T + fraction * (T - swing_T)


@kernel
def segment_duration(segment: int, laws: SliderLaws, segments: int) -> float:
    """Duration of a segment [s] (``segment_point``)."""
    T = laws.phase_T[0]
    if segments == 4:
        return T
    return laws.swing_T[0] if segment % 2 == 0 else T - laws.swing_T[0]


@kernel
def record_failure(failure, c, status, leg, support_mask, t, x, z) -> None:
    failure[c, F_STATUS] = status
    failure[c, F_LEG] = leg
    failure[c, F_SUPPORT] = support_mask
    failure[c, F_T] = t
    failure[c, F_X] = x
    failure[c, F_Z] = z


@checked_kernel
def record_point_failure(failure, c, status, k, since, t, laws, geometry, support, i) -> None:
    """Record why point i (phase k, ``since`` into it, time t) could not be solved."""
    if status == UNREACHABLE or status == NO_LEG_PLANE:
        for leg in range(4):
            _, x, _, _, z, _, _ = slider_state(leg, k, since, laws)
            if reach_status(x, z, geometry, leg) != REACHABLE:
                record_failure(failure, c, reach_status(x, z, geometry, leg), leg, 0, t, x, z)
                return
    mask = 0
    for leg in range(4):
        if support[leg, i]:
            mask += 1 << leg
    record_failure(failure, c, status, -1, mask, t, math.nan, math.nan)


@checked_kernel
def solve_checked(phase, since, laws, terms, split, per_leg, per_point, support, status, four_feet) -> int:
    """Solve the points; the index of the first that failed (status set, a
    non-finite checksum marked NOT_FINITE), or -1.

    four_feet: None where no case of the batch has four feet down, else True.  A None
    argument prunes the four-feet loop from this function when it compiles (numba
    drops a branch on ``is None`` of a None-typed argument), so that the batches of
    three-feet gaits, the paper's and most sweeps, never compile it; this function is
    compiled on its own, not inlined, for that.
    """
    # np.int64(0), not 0: a literal start would compile a second copy of the solver loop.
    if four_feet is None:
        loops.resolve_three(
            np.int64(0), phase.shape[0], phase, since, laws, terms, split, per_leg, per_point, support, status
        )
    else:
        loops.resolve_any(
            np.int64(0), phase.shape[0], phase, since, laws, terms, split, per_leg, per_point, support, status
        )
    for i in range(phase.shape[0]):
        if status[i] != OK:
            return i
        if not math.isfinite(per_point[forces.P_CHECKSUM, i]):
            status[i] = NOT_FINITE
            return i
    return -1


@checked_helper
def normal_parts(segment, fraction, laws0, laws1, terms, split, n0, n2, support, failure, c, sampling) -> bool:
    """N0 and N2 (4, n) at the points (segment, fraction of it), from solves at the two
    reference speeds; False, with the failure recorded, if a point cannot be solved.
    With four feet down the four rows are the support polygon's edges instead
    (``edge_parts``).  sampling: (segments, four_feet), as ``solve_checked`` takes them."""
    segments, four_feet = sampling
    n = segment.shape[0]
    per_leg = np.zeros((5, 4, n))  # zeros: the solver leaves known zeros unwritten
    per_point = np.empty((2, n))
    status = np.empty(n, dtype=np.int8)
    phase = np.empty(n, dtype=np.int64)
    since = np.empty(n)
    for reference in range(2):
        laws = laws0 if reference == 0 else laws1
        for i in range(n):
            phase[i], since[i] = segment_point(segment[i], fraction[i], laws, segments)
        bad = solve_checked(phase, since, laws, terms, split, per_leg, per_point, support, status, four_feet)
        if bad >= 0:
            t = laws.phase_start[phase[bad]] + since[bad]
            record_point_failure(failure, c, status[bad], phase[bad], since[bad], t, laws, terms.geometry, support, bad)
            return False
        if reference == 0:
            n0[:, :] = per_leg[forces.P_NORMAL]
    if segments == 8:
        edge_parts(n0, per_leg, support)
    v1, v2 = REFERENCE_SPEEDS
    total = 0.0
    for leg in range(4):
        for i in range(n):
            first = n0[leg, i]
            n2[leg, i] = (per_leg[forces.P_NORMAL, leg, i] - first) / (v2**2 - v1**2)
            n0[leg, i] = first - v1**2 * n2[leg, i]
            total += n0[leg, i] + n2[leg, i]
    if not math.isfinite(total):
        record_failure(failure, c, NOT_FINITE_PARTS, -1, 0, math.nan, math.nan, math.nan)
        return False
    return True


# The support polygon's edges with four feet down, one per row of N0, N2: (B1, B2) the
# front, (B2, B4) the left, (B3, B1) the right and (B4, B3) the rear edge.
EDGES = np.array([[0, 1], [1, 3], [2, 0], [3, 2]])


EDGE_NAMES = ("front (B1-B2)", "left (B2-B4)", "right (B3-B1)", "rear (B4-B3)")


@checked_helper
def edge_parts(n0, per_leg, support) -> None:
    """With four feet down, N0 and N2 of each edge's load instead of each foot's.

    The normal forces are N_p + t nu (N_p from the solves, nu their free mode, which
    the four-feet split leaves in the friction row with the normal forces alone).
    Some t keeps every N >= 0 exactly when, for every pair of feet with nu of
    opposite signs (the polygon's edges), N_i / |nu_i| + N_j / |nu_j| >= 0: that sum
    is the edge's row, linear in v^2 as N_p is.  n0 holds the first speed's N; the
    second's is in per_leg.  Rows of pairs with nu of one sign never bind.
    """
    for i in range(n0.shape[1]):
        if not (support[0, i] and support[1, i] and support[2, i] and support[3, i]):
            continue
        first = np.empty(4)
        second = np.empty(4)
        for edge in range(4):
            a, b = EDGES[edge, 0], EDGES[edge, 1]
            nu_a, nu_b = per_leg[forces.P_FRICTION, a, i], per_leg[forces.P_FRICTION, b, i]
            if nu_a * nu_b < 0.0:
                first[edge] = n0[a, i] / abs(nu_a) + n0[b, i] / abs(nu_b)
                second[edge] = per_leg[forces.P_NORMAL, a, i] / abs(nu_a) + per_leg[forces.P_NORMAL, b, i] / abs(nu_b)
            else:
                first[edge], second[edge] = 1e300, 1e300  # N2 = 0: never pulled off
        for edge in range(4):
            n0[edge, i] = first[edge]
            per_leg[forces.P_NORMAL, edge, i] = second[edge]
