"""Many design cases per numba call: the limit speed and the sweep scalars.

``limit_speed`` and ``sweep`` both run here, so a case gets the same numbers,
bit for bit, whether it is asked for alone or among a million others.  Python
works per chunk of cases, never per case: ``designs`` turns robot and gait
field values into arrays over the cases, and the kernels derive the rest of
each case (leg weights, swing coefficients) themselves.

The limit speed (docs/model.md, "Margins and limit speed"): at constant speed
every normal force is N = N0 + v^2 N2 at a fixed gait fraction, N0 and N2 from
two solves at two speeds.  The limit is the infimum over support feet and
instants of sqrt(-N0 / N2): sampled on every phase with both one-sided ends,
then refined around the sampled minima; where N0 and N2 both vanish at a phase
end, the ratio's one-sided limit is taken by extrapolation.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import NamedTuple

import numba
import numpy as np

from quadsym.dynamics import forces, solver, split_three
from quadsym.dynamics._jit import checked_helper, checked_kernel, kernel, serial_pipeline_note_off
from quadsym.dynamics.engine import cause_text, collinear_message, in_threads, likely_causes, not_finite_message
from quadsym.dynamics.sliders import slider_state
from quadsym.dynamics.validation import (
    NO_LEG_PLANE,
    REACHABLE,
    UNREACHABLE,
    check_strokes,
    crosses_leg_plane,
    needed_strokes,
    no_leg_plane_message,
    reach_sample,
    reach_status,
    unreachable_message,
)
from quadsym.dynamics.validation import SAMPLES_PER_PHASE as REACH_SAMPLES_PER_PHASE  # as check_reachable samples
from quadsym.generated import leg_dynamics as dyn
from quadsym.generated import leg_weights as lw
from quadsym.model.gait import BOUNDARY_TOLERANCE, PAPER_DUTY, SliderLaws, gravity_parts
from quadsym.model.gait_fields import SWEEPABLE_FIELDS
from quadsym.model.gait_laws import (
    GAIT_INPUTS,
    GaitCases,
    field_arrays,
    gait_cases,
    laws_at_speed,
    swing_conditions,
)
from quadsym.model.quadrature import unit_rule
from quadsym.model.robot import MASS_FIELDS, PER_LEG_FIELDS, Robot, whole_mass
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

# How a limit binds (column KIND of the limit table).
NO_LIMIT, NEGATIVE_AT_REST, BINDS = range(3)
# Columns of the limit table: speed, leg, phase, fraction of the phase, kind.
L_V, L_LEG, L_PHASE, L_AT, L_KIND = range(5)
# Columns of the scalar table.
(
    S_PEAK_F_D,
    S_PEAK_F_A,
    S_PEAK_POWER,
    S_PEAK_FRICTION_RATIO,
    S_UNBOUNDED,
    S_MIN_N_SETTLED,
    S_POSITIVE_WORK,
    S_DISTANCE,
) = range(8)
# Columns of the failure table: status (solver and validation codes; OK = 0), the
# leg, the support feet as a bit mask, the time [s] and the slider positions there.
F_STATUS, F_LEG, F_SUPPORT, F_T, F_X, F_Z = range(6)
NOT_FINITE_PARTS = 6  # N0 or N2 not finite
# Scalars asked for at a fraction of v_max (studies.cases.speed_fraction) need one:
NO_WALKING_SPEED = 7  # v_max = 0
NO_SPEED_LIMIT = 8  # v_max infinite
# A gait that needs more slider travel than the robot's stated strokes:
STROKE_X = 9
STROKE_Z = 10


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
    feet down their eight parts (``_segment_point``), each sampled from end to end."""

    segments: int  # 4, or 8 with four feet down
    limit_phase: np.ndarray  # (segments S,) int64: the segment
    limit_fraction: np.ndarray  # (4 S,) fraction of the phase, both ends included
    end_offsets: np.ndarray  # (2,)
    reach_fraction: np.ndarray  # (R + 1,) fractions of a phase, both ends included
    scalar_phase: np.ndarray  # ends and settle instants of every phase, then the quadrature nodes
    scalar_fraction: np.ndarray
    scalar_weight: np.ndarray  # quadrature weight per unit phase duration (0 at the ends)
    scalar_end: np.ndarray  # bool: an exact phase end


def _samples(segments: int = 4) -> Samples:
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
# tuple: each case takes its own (``_case_samples``).
SAMPLES = (_samples(4), _samples(8))
# --- cases from field values -----------------------------------------------------


# Where each sweepable gait field goes: the slider laws (model.gait_laws) or gravity.
GRAVITY_INPUTS = ("slope", "bank")
_unplaced = set(SWEEPABLE_FIELDS) - set(GAIT_INPUTS) - set(GRAVITY_INPUTS)
if _unplaced:  # a new sweepable field must reach the kernels, not be silently dropped
    raise ImportError(f"the batch kernels take no input for the sweepable gait fields {sorted(_unplaced)}")


def designs(robot: Robot, gait, values: Mapping | None = None, n: int = 1) -> Designs:
    """The kernels' arrays for n cases: ``robot`` and ``gait`` with the fields in
    ``values`` (name -> array of n values) replaced case by case.

    Every array is a fresh, writable, C-ordered one whatever n is: the kernels then
    compile once, and a case gets the same bits alone or among many.

    Scalar Robot fields and the gait's numbers take float arrays; swing_x takes law
    names and swing_z law names or coefficient tuples (object arrays).  The values
    must be valid for their fields (``sweep`` checks every axis value).
    """
    values = dict(values or {})
    names = ("m", *MASS_FIELDS, "L1", "L2", "l", "b", "h", "g", "z_D", *GRAVITY_INPUTS)
    fields = field_arrays(robot, gait, values, n, names)
    total_mass = whole_mass(fields["m"], [fields[name] for name in MASS_FIELDS])
    weight = total_mass * fields["g"]
    # gravity in the body frame; at constant speed the body does not accelerate
    fields["a_C"], fields["g"], fields["g_y"] = gravity_parts(fields["g"], fields["slope"], fields["bank"])

    def per_leg(names):
        table = np.empty((n, 4, len(names)))
        for column, name in enumerate(names):
            if name in PER_LEG_FIELDS:
                table[:, :, column] = np.asarray(getattr(robot, name), dtype=np.float64)
            else:
                table[:, :, column] = fields[name][:, None]
        return table

    return Designs(
        geometry=per_leg(dyn.GEOMETRY),
        constants=per_leg(lw.CONSTANTS),
        body_mass=fields["m"],
        total_mass=total_mass,
        g=fields["g"],
        a_C=fields["a_C"],
        g_y=fields["g_y"],
        weight=weight,
        gait=gait_cases(robot, gait, values, n),
    )


# --- one case inside numba ---------------------------------------------------------


@checked_kernel
def _case_terms(designs: Designs, c: int) -> forces.LegTerms:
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
_coefficients_from_conditions = checked_helper(coefficients_from_conditions)
_swing_conditions = checked_helper(swing_conditions)
_laws_at_speed = checked_helper(laws_at_speed)


@checked_kernel
def _case_laws(designs: Designs, c: int, speed: float) -> SliderLaws:
    """The slider laws of case c at constant speed ``speed`` (as ``schedule`` builds them)."""
    cases = designs.gait
    conditions = _swing_conditions(cases, c, speed)
    matrix = cases.conditions_to_coefficients[cases.swing_x_law[c]]
    return _laws_at_speed(cases, c, speed, _coefficients_from_conditions(matrix, conditions))


@kernel
def _case_samples(samples, designs: Designs, c: int):
    """The samples of case c: by phase, or by the phases' two parts with four feet down."""
    return samples[0] if designs.gait.duty[c] == PAPER_DUTY else samples[1]


@kernel
def _segment_point(segment: int, fraction: float, laws: SliderLaws, segments: int) -> tuple:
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
def _segment_duration(segment: int, laws: SliderLaws, segments: int) -> float:
    """Duration of a segment [s] (``_segment_point``)."""
    T = laws.phase_T[0]
    if segments == 4:
        return T
    return laws.swing_T[0] if segment % 2 == 0 else T - laws.swing_T[0]


@kernel
def _fail(failure, c, status, leg, support_mask, t, x, z) -> None:
    failure[c, F_STATUS] = status
    failure[c, F_LEG] = leg
    failure[c, F_SUPPORT] = support_mask
    failure[c, F_T] = t
    failure[c, F_X] = x
    failure[c, F_Z] = z


@checked_kernel
def _fail_at_point(failure, c, status, k, since, t, laws, geometry, support, i) -> None:
    """Record why point i (phase k, ``since`` into it, time t) could not be solved."""
    if status == UNREACHABLE or status == NO_LEG_PLANE:
        for leg in range(4):
            _, x, _, _, z, _, _ = slider_state(leg, k, since, laws)
            if reach_status(x, z, geometry, leg) != REACHABLE:
                _fail(failure, c, reach_status(x, z, geometry, leg), leg, 0, t, x, z)
                return
    mask = 0
    for leg in range(4):
        if support[leg, i]:
            mask += 1 << leg
    _fail(failure, c, status, -1, mask, t, math.nan, math.nan)


@checked_kernel
def _solve_checked(phase, since, laws, terms, split, per_leg, per_point, support, status, four_feet) -> int:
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
        solver.resolve_three(
            np.int64(0), phase.shape[0], phase, since, laws, terms, split, per_leg, per_point, support, status
        )
    else:
        solver.resolve_any(
            np.int64(0), phase.shape[0], phase, since, laws, terms, split, per_leg, per_point, support, status
        )
    for i in range(phase.shape[0]):
        if status[i] != forces.OK:
            return i
        if not math.isfinite(per_point[forces.P_CHECKSUM, i]):
            status[i] = forces.NOT_FINITE
            return i
    return -1


@checked_helper
def _normal_parts(segment, fraction, laws0, laws1, terms, split, n0, n2, support, failure, c, sampling) -> bool:
    """N0 and N2 (4, n) at the points (segment, fraction of it), from solves at the two
    reference speeds; False, with the failure recorded, if a point cannot be solved.
    With four feet down the four rows are the support polygon's edges instead
    (``_edge_parts``).  sampling: (segments, four_feet), as ``_solve_checked`` takes them."""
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
            phase[i], since[i] = _segment_point(segment[i], fraction[i], laws, segments)
        bad = _solve_checked(phase, since, laws, terms, split, per_leg, per_point, support, status, four_feet)
        if bad >= 0:
            t = laws.phase_start[phase[bad]] + since[bad]
            _fail_at_point(failure, c, status[bad], phase[bad], since[bad], t, laws, terms.geometry, support, bad)
            return False
        if reference == 0:
            n0[:, :] = per_leg[forces.P_NORMAL]
    if segments == 8:
        _edge_parts(n0, per_leg, support)
    v1, v2 = REFERENCE_SPEEDS
    total = 0.0
    for leg in range(4):
        for i in range(n):
            first = n0[leg, i]
            n2[leg, i] = (per_leg[forces.P_NORMAL, leg, i] - first) / (v2**2 - v1**2)
            n0[leg, i] = first - v1**2 * n2[leg, i]
            total += n0[leg, i] + n2[leg, i]
    if not math.isfinite(total):
        _fail(failure, c, NOT_FINITE_PARTS, -1, 0, math.nan, math.nan, math.nan)
        return False
    return True


# The support polygon's edges with four feet down, one per row of N0, N2: (B1, B2) the
# front, (B2, B4) the left, (B3, B1) the right and (B4, B3) the rear edge.
EDGES = np.array([[0, 1], [1, 3], [2, 0], [3, 2]])
EDGE_NAMES = ("front (B1-B2)", "left (B2-B4)", "right (B3-B1)", "rear (B4-B3)")


@checked_helper
def _edge_parts(n0, per_leg, support) -> None:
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


@kernel
def _first_unreachable_in_gait(laws, geometry, fraction) -> tuple:
    """(point, leg, status) of the first sample (phase * fraction.size + sample) at
    which a leg cannot take its slider positions, or (-1, -1, REACHABLE); as
    validation.check_reachable, which samples every leg at every fraction.

    A support leg's x_D is linear in time and its z_A constant, so |AD|^2 (convex
    in x_D) and the sign of x_D - x_A take their extremes at the phase ends:
    support legs are tested there, the swing leg at every sample.
    """
    per_phase = fraction.shape[0]
    T = laws.phase_T[0]
    for leg in range(4):
        lowest = np.inf
        highest = -np.inf
        for phase in range(4):
            swinging = phase == laws.swing_phase[leg]
            for sample in range(per_phase):
                if not swinging and 0 < sample < per_phase - 1:
                    continue
                since = fraction[sample] * T
                status, lowest, highest = reach_sample(leg, phase, since, laws, geometry, lowest, highest)
                if status != REACHABLE:
                    return phase * per_phase + sample, leg, status
        if crosses_leg_plane(geometry, leg, lowest, highest):
            return -1, leg, NO_LEG_PLANE
    return -1, -1, REACHABLE


@kernel
def _critical_speed(n0: float, n2: float, tiny: float) -> float:
    """sqrt(N0 / -N2) where the foot can be pulled off (N2 < 0), inf where never;
    -1 where N0 < 0 (the foot pulls even at rest); NaN where N0 and N2 both vanish
    (an unloaded foot at a phase end: see the one-sided limits)."""
    if abs(n0) <= tiny:
        n0 = 0.0  # an unloaded foot at rest: exactly zero
    if n0 < -tiny:
        return -1.0
    if n0 == 0.0 and abs(n2) <= tiny:
        return math.nan
    if n2 < 0.0:
        return math.sqrt(max(n0, 0.0) / -n2)
    return math.inf


@kernel
def _set_limit(limits, c, speed, leg, segment, at, kind, laws, segments) -> None:
    """The limit into limits[c], its instant as (phase, fraction of the phase)."""
    limits[c, L_V] = speed
    limits[c, L_LEG] = leg
    limits[c, L_KIND] = kind
    if segments == 4:
        limits[c, L_PHASE] = segment
        limits[c, L_AT] = at
    else:
        phase, since = _segment_point(int(segment), at, laws, segments)
        limits[c, L_PHASE] = phase
        limits[c, L_AT] = since / laws.phase_T[0]


@checked_kernel
def _limit_case(c, designs, split, all_samples, limits, failure, four_feet) -> None:
    """The limit speed of case c into limits[c] (or why not into failure[c])."""
    samples = _case_samples(all_samples, designs, c)
    segments = samples.segments
    terms = _case_terms(designs, c)
    scale = designs.total_mass[c] * designs.g[c]
    tiny = UNLOADED * scale
    laws0 = _case_laws(designs, c, REFERENCE_SPEEDS[0])
    laws1 = _case_laws(designs, c, REFERENCE_SPEEDS[1])
    if _unreachable(c, laws0, terms, samples, failure):
        return
    per_phase = samples.limit_fraction.shape[0] // segments
    n = segments * per_phase
    n0 = np.empty((4, n))
    n2 = np.empty((4, n))
    support = np.empty((4, n), dtype=np.bool_)
    if not _normal_parts(
        samples.limit_phase,
        samples.limit_fraction,
        laws0,
        laws1,
        terms,
        split,
        n0,
        n2,
        support,
        failure,
        c,
        (segments, four_feet),
    ):
        return
    speed = np.empty((4, n))
    for leg in range(4):
        for i in range(n):
            speed[leg, i] = _critical_speed(n0[leg, i], n2[leg, i], tiny) if support[leg, i] else math.inf
    # Statically infeasible anywhere: the limit is zero.
    for leg in range(4):
        for i in range(n):
            if speed[leg, i] == -1.0:
                phase = i // per_phase
                at = samples.limit_fraction[i]
                _set_limit(limits, c, 0.0, leg, phase, at, NEGATIVE_AT_REST, laws0, segments)
                return
    context = (laws0, laws1, terms, split, tiny, segments, four_feet)
    candidates = np.empty((96, 4))  # (speed, leg, segment, fraction of the segment)
    count = _end_candidates(speed, per_phase, samples, context, failure, c, candidates)
    if count >= 0:
        count = _interior_candidates(speed, per_phase, samples, context, failure, c, candidates, count)
    if count >= 0:
        _choose_limit(candidates, count, limits, c, laws0, segments)


@checked_helper
def _unreachable(c, laws0, terms, samples, failure) -> bool:
    """Whether some leg cannot reach its sliders' positions somewhere in the gait (a
    dense sampling: the positions at a gait fraction do not depend on v); if so, why into failure[c]."""
    T0 = laws0.phase_T[0]
    point, leg, status = _first_unreachable_in_gait(laws0, terms.geometry, samples.reach_fraction)
    if status == REACHABLE:
        return False
    if point < 0:
        _fail(failure, c, status, leg, 0, math.nan, math.nan, math.nan)
    else:
        per_reach = samples.reach_fraction.shape[0]
        k, since = point // per_reach, samples.reach_fraction[point % per_reach] * T0
        _, x, _, _, z, _, _ = slider_state(leg, k, since, laws0)
        _fail(failure, c, status, leg, 0, laws0.phase_start[k] + since, x, z)
    return True


@checked_helper
def _end_candidates(speed, per_phase, samples, context, failure, c, candidates) -> int:
    """Candidates at the unloaded phase ends (one-sided limits, all in one evaluation)
    into ``candidates``; their count, or -1 if an evaluation failed."""
    laws0, laws1, terms, split, tiny, segments, four_feet = context
    count = 0
    ends = np.empty((8 * segments, 3), dtype=np.int64)  # leg, segment, sample
    end_count = 0
    for leg in range(4):
        for phase in range(segments):
            for sample in (0, per_phase - 1):
                if math.isnan(speed[leg, phase * per_phase + sample]):
                    ends[end_count, 0], ends[end_count, 1], ends[end_count, 2] = leg, phase, sample
                    end_count += 1
    if end_count == 0:
        return 0
    offsets = samples.end_offsets
    end_phase = np.empty(2 * end_count, dtype=np.int64)
    end_fraction = np.empty(2 * end_count)
    for index in range(end_count):
        phase, sample = ends[index, 1], ends[index, 2]
        sign = 1.0 if sample == 0 else -1.0
        at = samples.limit_fraction[phase * per_phase + sample]
        for j in range(2):
            end_phase[2 * index + j] = phase
            end_fraction[2 * index + j] = at + sign * offsets[j]
    e0 = np.empty((4, 2 * end_count))
    e2 = np.empty((4, 2 * end_count))
    end_support = np.empty((4, 2 * end_count), dtype=np.bool_)
    if not _normal_parts(
        end_phase, end_fraction, laws0, laws1, terms, split, e0, e2, end_support, failure, c, (segments, four_feet)
    ):
        return -1
    end_tiny = tiny * offsets[0]
    for index in range(end_count):
        leg, phase, sample = ends[index, 0], ends[index, 1], ends[index, 2]
        at = samples.limit_fraction[phase * per_phase + sample]
        a, b = 2 * index, 2 * index + 1
        # N0 and N2 vanish at the end: N = slope * offset + O(offset^2).
        slope0 = 2.0 * e0[leg, a] - 0.5 * e0[leg, b]
        slope2 = 2.0 * e2[leg, a] - 0.5 * e2[leg, b]
        value = -1.0
        if slope0 < -end_tiny:
            value = 0.0  # loads negatively even at rest
        elif slope2 < -end_tiny:
            value = math.sqrt(max(slope0, 0.0) / -slope2)
        if value >= 0.0:
            candidates[count, 0], candidates[count, 1] = value, leg
            candidates[count, 2], candidates[count, 3] = phase, at
            count += 1
    return count


@checked_helper
def _interior_candidates(speed, per_phase, samples, context, failure, c, candidates, count) -> int:
    """Refine the brackets of the sampled minima that may hold the infimum; the refined
    minima join ``candidates`` after the first ``count``.  The new count, or -1 on failure."""
    laws0, laws1, terms, split, tiny, segments, four_feet = context
    n = segments * per_phase
    best_sampled = math.inf
    for leg in range(4):
        for i in range(n):
            if not math.isnan(speed[leg, i]):
                best_sampled = min(best_sampled, speed[leg, i])
    for index in range(count):
        best_sampled = min(best_sampled, candidates[index, 0])
    if not math.isfinite(best_sampled):
        return count
    brackets = np.empty((4 * segments, 6))  # leg, segment, low, high, best speed, its fraction
    bracket_count = 0
    for leg in range(4):
        for phase in range(segments):
            lowest = 0
            for sample in range(per_phase):
                value = speed[leg, phase * per_phase + sample]
                if math.isnan(value):
                    value = math.inf
                first = speed[leg, phase * per_phase + lowest]
                if math.isnan(first):
                    first = math.inf
                if value < first:
                    lowest = sample
            value = speed[leg, phase * per_phase + lowest]
            if not math.isnan(value) and value <= REFINE_MARGIN * best_sampled:
                row = brackets[bracket_count]
                row[0], row[1] = leg, phase
                row[2] = samples.limit_fraction[phase * per_phase + max(lowest - 1, 0)]
                row[3] = samples.limit_fraction[phase * per_phase + min(lowest + 1, per_phase - 1)]
                row[4], row[5] = value, samples.limit_fraction[phase * per_phase + lowest]
                bracket_count += 1
    if bracket_count == 0:
        return count
    if not _refine(brackets[:bracket_count], context, failure, c):
        return -1
    for index in range(bracket_count):
        candidates[count, 0], candidates[count, 1] = brackets[index, 4], brackets[index, 0]
        candidates[count, 2], candidates[count, 3] = brackets[index, 1], brackets[index, 5]
        count += 1
    return count


@checked_helper
def _choose_limit(candidates, count, limits, c, laws, segments) -> None:
    """The least candidate into limits[c], or no limit at all."""
    if count == 0:
        _set_limit(limits, c, math.inf, -1, -1, math.nan, NO_LIMIT, laws, 4)
        return
    # Ties within rounding (the paper's robot is symmetric) go to the lowest leg, then the earliest instant.
    best = math.inf
    for index in range(count):
        best = min(best, candidates[index, 0])
    chosen = -1
    for index in range(count):
        if candidates[index, 0] <= best + TIE * max(abs(best), 1e-300):
            if chosen < 0 or _earlier(candidates[index], candidates[chosen]):
                chosen = index
    value = max(min(candidates[chosen, 0], best), 0.0)
    leg, segment, at = candidates[chosen, 1], candidates[chosen, 2], candidates[chosen, 3]
    _set_limit(limits, c, value, leg, segment, at, BINDS, laws, segments)


@kernel
def _earlier(first, second) -> bool:
    """(leg, phase, fraction) of candidate ``first`` before that of ``second``."""
    for column in (1, 2, 3):
        if first[column] != second[column]:
            return first[column] < second[column]
    return False


@checked_helper
def _refine(brackets, context, failure, c) -> bool:
    """Shrink every bracket around its minimum, all brackets in one evaluation per round."""
    laws0, laws1, terms, split, tiny, segments, four_feet = context
    count = brackets.shape[0]
    n = count * REFINE_SAMPLES
    phase = np.empty(n, dtype=np.int64)
    fraction = np.empty(n)
    n0 = np.empty((4, n))
    n2 = np.empty((4, n))
    support = np.empty((4, n), dtype=np.bool_)
    for _ in range(REFINE_ROUNDS):
        for index in range(count):
            low, high = brackets[index, 2], brackets[index, 3]
            points = np.linspace(low, high, REFINE_SAMPLES)
            for j in range(REFINE_SAMPLES):
                phase[index * REFINE_SAMPLES + j] = int(brackets[index, 1])
                fraction[index * REFINE_SAMPLES + j] = points[j]
        if not _normal_parts(
            phase, fraction, laws0, laws1, terms, split, n0, n2, support, failure, c, (segments, four_feet)
        ):
            return False
        for index in range(count):
            leg = int(brackets[index, 0])
            best_j = 0
            best_value = math.inf
            for j in range(REFINE_SAMPLES):
                i = index * REFINE_SAMPLES + j
                value = _critical_speed(n0[leg, i], n2[leg, i], tiny)
                if math.isnan(value):
                    value = math.inf
                if value < best_value:
                    best_value, best_j = value, j
            if best_value <= brackets[index, 4]:
                brackets[index, 4] = best_value
                brackets[index, 5] = fraction[index * REFINE_SAMPLES + best_j]
            step = (brackets[index, 3] - brackets[index, 2]) / (REFINE_SAMPLES - 1)
            brackets[index, 2] = max(brackets[index, 5] - step, 0.0)
            brackets[index, 3] = min(brackets[index, 5] + step, 1.0)
    return True


@checked_kernel
def _scalar_case(c, designs, split, all_samples, scalars, failure, four_feet) -> None:
    """The sweep scalars of case c at its own speed into scalars[c] (or why not into failure[c])."""
    samples = _case_samples(all_samples, designs, c)
    segments = samples.segments
    terms = _case_terms(designs, c)
    speed = designs.gait.v[c]
    laws = _case_laws(designs, c, speed)
    T = laws.phase_T[0]
    segment = samples.scalar_phase
    n = segment.shape[0]
    if segments == 4:
        phase, since = segment, samples.scalar_fraction * T
    else:
        phase, since = np.empty(n, dtype=np.int64), np.empty(n)
        for i in range(n):
            phase[i], since[i] = _segment_point(segment[i], samples.scalar_fraction[i], laws, segments)
    # x_D has travelled this long since touch-down at the start of a phase that is not
    # the leg's own (after 0, 1, 2 whole phases), and a leg stands this long
    lag = T - laws.swing_T[0]
    stance = 4.0 * designs.gait.duty[c]
    per_leg = np.zeros((5, 4, n))  # zeros: the solver leaves known zeros unwritten
    per_point = np.empty((2, n))
    support = np.empty((4, n), dtype=np.bool_)
    status = np.empty(n, dtype=np.int8)
    bad = _solve_checked(phase, since, laws, terms, split, per_leg, per_point, support, status, four_feet)
    if bad >= 0:
        t = laws.phase_start[phase[bad]] + since[bad]
        _fail_at_point(failure, c, status[bad], phase[bad], since[bad], t, laws, terms.geometry, support, bad)
        return
    weight = designs.total_mass[c] * designs.g[c]
    peak_f_d = 0.0
    peak_f_a = -math.inf
    peak_power = 0.0
    peak_ratio = 0.0
    unbounded = False
    settled_normal = math.inf
    positive = 0.0
    tolerance = 1e-9 * T  # the settle instants themselves count
    for i in range(n):
        p = phase[i]
        for leg in range(4):
            normal = per_leg[forces.P_NORMAL, leg, i]
            thrust_x = per_leg[forces.P_THRUST_X, leg, i]
            thrust_z = per_leg[forces.P_THRUST_Z, leg, i]
            peak_f_d = max(peak_f_d, abs(thrust_x))
            peak_f_a = max(peak_f_a, thrust_z)
            _, _, rate_x, _, _, rate_z, _ = slider_state(leg, p, since[i], laws)
            power_x, power_z = thrust_x * rate_x, thrust_z * rate_z
            peak_power = max(peak_power, abs(power_x), abs(power_z))
            duration = T if segments == 4 else _segment_duration(segment[i], laws, segments)
            positive += (max(power_x, 0.0) + max(power_z, 0.0)) * samples.scalar_weight[i] * duration
            if not support[leg, i]:
                continue
            loaded = normal > 1e-9 * weight
            friction_x, friction_y = per_leg[forces.P_FRICTION, leg, i], per_leg[forces.P_LATERAL, leg, i]
            tangential = math.sqrt(friction_x * friction_x + friction_y * friction_y)
            if loaded:
                peak_ratio = max(peak_ratio, split_three.friction_ratio(tangential, normal, 1e-9 * weight))
            friction = math.hypot(friction_x, friction_y)
            if samples.scalar_end[i] and not loaded and friction > 1e-6 * weight:
                unbounded = True
            # Settled: down for SETTLE_FRACTION T since touch-down and for as long before lift-off.
            if p % 4 == laws.swing_phase[leg]:  # landed in its own phase
                down_for = since[i] - laws.swing_T[0]
            else:
                down_for = ((p - laws.swing_phase[leg] - 1) % 4) * T + since[i] + lag
            if SETTLE_FRACTION * T - tolerance <= down_for <= (stance - SETTLE_FRACTION) * T + tolerance:
                settled_normal = min(settled_normal, normal)
    scalars[c, S_PEAK_F_D] = peak_f_d
    scalars[c, S_PEAK_F_A] = peak_f_a
    scalars[c, S_PEAK_POWER] = peak_power
    scalars[c, S_PEAK_FRICTION_RATIO] = peak_ratio
    scalars[c, S_UNBOUNDED] = 1.0 if unbounded else 0.0
    scalars[c, S_MIN_N_SETTLED] = settled_normal
    scalars[c, S_POSITIVE_WORK] = positive
    scalars[c, S_DISTANCE] = speed * laws.phase_start[4]


@checked_kernel
def _limit_cases(first, stop, designs, split, samples, limits, failure, four_feet) -> None:
    """The limit speed of cases first..stop-1, on the calling thread."""
    for c in range(first, stop):
        _limit_case(c, designs, split, samples, limits, failure, four_feet)


@checked_kernel
def _scalar_cases(first, stop, designs, split, samples, scalars, failure, four_feet) -> None:
    """The sweep scalars of cases first..stop-1, on the calling thread."""
    for c in range(first, stop):
        _scalar_case(c, designs, split, samples, scalars, failure, four_feet)


# Cases per parallel task: threads take tasks as they free up, so a thread that
# the machine deschedules holds back only its current task.
CASES_PER_TASK = 4


def _run(cases_kernel, cases: Designs, split, columns: int, threads: int | None):
    """Every case by ``cases_kernel``, on several threads in tasks of CASES_PER_TASK cases."""
    n = cases.gait.v.shape[0]
    table = np.full((n, columns), np.nan)
    failure = np.zeros((n, 6))
    four_feet = True if np.any(cases.gait.duty != PAPER_DUTY) else None  # None: the kernels compile without four feet
    available = numba.get_num_threads()
    used = available if threads is None else min(threads, available)
    used = max(1, min(used, n // (2 * CASES_PER_TASK)))
    with serial_pipeline_note_off():
        if used == 1:
            cases_kernel(0, n, cases, split, SAMPLES, table, failure, four_feet)
        else:

            def run_task(task: int) -> None:
                first = task * CASES_PER_TASK
                cases_kernel(first, min(first + CASES_PER_TASK, n), cases, split, SAMPLES, table, failure, four_feet)

            in_threads(run_task, -(-n // CASES_PER_TASK), used)
    return table, failure


def limits(cases: Designs, split: forces.Split, threads: int | None = None):
    """(limit table (n, 5), failure table (n, 6)) of every case: columns L_* and F_*."""
    return _run(_limit_cases, cases, split, 5, threads)


def scalars(cases: Designs, split: forces.Split, threads: int | None = None):
    """(scalar table (n, 8), failure table (n, 6)) of every case at its own speed: columns S_* and F_*."""
    return _run(_scalar_cases, cases, split, 8, threads)


def failure_message(record: np.ndarray, robot: Robot, gait) -> str:
    """A row of a failure table in words (the messages of solve's own checks)."""
    status, leg, t = int(record[F_STATUS]), int(record[F_LEG]), float(record[F_T])
    if status == UNREACHABLE:
        return unreachable_message(robot, leg, t, float(record[F_X]), float(record[F_Z]))
    if status == NO_LEG_PLANE:
        return no_leg_plane_message(leg)
    if status == forces.NOT_FINITE:
        return not_finite_message(t, robot, gait)
    if status == NOT_FINITE_PARTS:
        return "the normal forces are not finite: " + cause_text(likely_causes(robot, gait))
    if status in (STROKE_X, STROKE_Z):
        return stroke_failure_message(robot, gait, "x" if status == STROKE_X else "z")
    if status == NO_WALKING_SPEED:
        return "the design cannot walk (v_max = 0): it has no speed at a fraction of v_max"
    if status == NO_SPEED_LIMIT:
        return "the design has no limit speed (v_max infinite): it has no speed at a fraction of v_max"
    mask = int(record[F_SUPPORT])
    return collinear_message([j for j in range(4) if mask >> j & 1], t)


def stroke_failure_message(robot: Robot, gait, slider: str) -> str:
    """check_strokes' message for a case a sweep refused."""
    try:
        check_strokes(robot, gait, None)
    except ValueError as exc:
        return str(exc)
    return f"the gait needs more {slider}-slider stroke than Robot.{slider}_stroke"


def stroke_failures(robot: Robot, designs: Designs, failure: np.ndarray) -> None:
    """Mark, in a failure table, the cases whose gait needs more slider travel than the
    robot's strokes (nothing to do when it states none)."""
    if robot.x_stroke == math.inf and robot.z_stroke == math.inf:
        return
    cases = designs.gait
    fields = {"b": cases.rear_end[:, 0], "l": cases.stroke, "k": cases.ratio}
    x_needed, _ = needed_strokes(fields, 0.0, cases.swing_x_law)
    free = failure[:, F_STATUS] == 0
    failure[free & (cases.swing_depth > robot.z_stroke), F_STATUS] = STROKE_Z
    failure[free & (x_needed > robot.x_stroke), F_STATUS] = STROKE_X
