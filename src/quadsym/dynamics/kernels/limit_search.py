"""The limit speed of each design case inside numba (docs/model.md, "Margins and limit
speed"): N = N0 + v^2 N2 sampled on every phase with both one-sided ends, refined around
the sampled minima, and the least candidate chosen."""

from __future__ import annotations

import math

import numpy as np

from quadsym.dynamics.jit import checked_helper, checked_kernel, kernel
from quadsym.dynamics.kernels.cases import (
    REFERENCE_SPEEDS,
    REFINE_MARGIN,
    REFINE_ROUNDS,
    REFINE_SAMPLES,
    TIE,
    UNLOADED,
    case_laws,
    case_samples,
    case_terms,
    normal_parts,
    record_failure,
    segment_point,
)
from quadsym.dynamics.kernels.friction_limit import FRICTION_AT_REST as FRICTION_AT_REST_OUTCOME
from quadsym.dynamics.kernels.friction_limit import NO_FRICTION_LIMIT, friction_limit
from quadsym.dynamics.kernels.reach import crosses_leg_plane, reach_sample
from quadsym.dynamics.kernels.sliders import slider_state
from quadsym.dynamics.status import NO_LEG_PLANE, REACHABLE
from quadsym.dynamics.tables import (
    BINDS,
    F_STATUS,
    FRICTION_AT_REST,
    FRICTION_BINDS,
    L_AT,
    L_KIND,
    L_LEG,
    L_PHASE,
    L_V,
    NEGATIVE_AT_REST,
    NO_LIMIT,
)


@kernel
def first_unreachable_in_gait(laws, geometry, fraction) -> tuple:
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
def critical_speed(n0: float, n2: float, tiny: float) -> float:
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
def set_limit(limits, c, speed, leg, segment, at, kind, laws, segments) -> None:
    """The limit into limits[c], its instant as (phase, fraction of the phase)."""
    limits[c, L_V] = speed
    limits[c, L_LEG] = leg
    limits[c, L_KIND] = kind
    if segments == 4:
        limits[c, L_PHASE] = segment
        limits[c, L_AT] = at
    else:
        phase, since = segment_point(int(segment), at, laws, segments)
        limits[c, L_PHASE] = phase
        limits[c, L_AT] = since / laws.phase_T[0]


@checked_kernel
def limit_case(c, designs, split, all_samples, limits, failure, four_feet, bounded) -> None:
    """The limit speed of case c into limits[c] (or why not into failure[c]): that of
    the normal forces, and with the split's mu the lower one of the friction cones.

    bounded: None for unbounded friction, else True.  A None argument prunes the
    friction cones' code from this function when it compiles (as ``four_feet`` does in
    ``cases.solve_checked``): the limit of the normal forces alone compiles as before."""
    normal_limit_case(c, designs, split, all_samples, limits, failure, four_feet)
    if bounded is None:
        return
    if failure[c, F_STATUS] != 0 or limits[c, L_V] == 0.0:
        return
    samples = case_samples(all_samples, designs, c)
    laws0 = case_laws(designs, c, REFERENCE_SPEEDS[0])
    laws1 = case_laws(designs, c, REFERENCE_SPEEDS[1])
    outcome, w, leg, segment, at = friction_limit(samples, laws0, laws1, case_terms(designs, c), split.mu)
    if outcome == NO_FRICTION_LIMIT:
        return
    speed = 0.0 if outcome == FRICTION_AT_REST_OUTCOME else math.sqrt(max(w, 0.0))
    if speed < limits[c, L_V] * (1.0 - TIE):  # a tie within rounding: the normal forces' reason
        kind = FRICTION_AT_REST if outcome == FRICTION_AT_REST_OUTCOME else FRICTION_BINDS
        set_limit(limits, c, speed, leg, segment, at, kind, laws0, samples.segments)


@checked_kernel
def normal_limit_case(c, designs, split, all_samples, limits, failure, four_feet) -> None:
    """The limit speed of the normal forces alone of case c into limits[c] (or why not into failure[c])."""
    samples = case_samples(all_samples, designs, c)
    segments = samples.segments
    terms = case_terms(designs, c)
    scale = designs.total_mass[c] * designs.g[c]
    tiny = UNLOADED * scale
    laws0 = case_laws(designs, c, REFERENCE_SPEEDS[0])
    laws1 = case_laws(designs, c, REFERENCE_SPEEDS[1])
    if unreachable_case(c, laws0, terms, samples, failure):
        return
    per_phase = samples.limit_fraction.shape[0] // segments
    n = segments * per_phase
    n0 = np.empty((4, n))
    n2 = np.empty((4, n))
    support = np.empty((4, n), dtype=np.bool_)
    if not normal_parts(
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
            speed[leg, i] = critical_speed(n0[leg, i], n2[leg, i], tiny) if support[leg, i] else math.inf
    # Statically infeasible anywhere: the limit is zero.
    for leg in range(4):
        for i in range(n):
            if speed[leg, i] == -1.0:
                phase = i // per_phase
                at = samples.limit_fraction[i]
                set_limit(limits, c, 0.0, leg, phase, at, NEGATIVE_AT_REST, laws0, segments)
                return
    context = (laws0, laws1, terms, split, tiny, segments, four_feet)
    candidates = np.empty((96, 4))  # (speed, leg, segment, fraction of the segment)
    count = end_candidates(speed, per_phase, samples, context, failure, c, candidates)
    if count >= 0:
        count = interior_candidates(speed, per_phase, samples, context, failure, c, candidates, count)
    if count >= 0:
        choose_limit(candidates, count, limits, c, laws0, segments)


@checked_helper
def unreachable_case(c, laws0, terms, samples, failure) -> bool:
    """Whether some leg cannot reach its sliders' positions somewhere in the gait (a
    dense sampling: the positions at a gait fraction do not depend on v); if so, why into failure[c]."""
    T0 = laws0.phase_T[0]
    point, leg, status = first_unreachable_in_gait(laws0, terms.geometry, samples.reach_fraction)
    if status == REACHABLE:
        return False
    if point < 0:
        record_failure(failure, c, status, leg, 0, math.nan, math.nan, math.nan)
    else:
        per_reach = samples.reach_fraction.shape[0]
        k, since = point // per_reach, samples.reach_fraction[point % per_reach] * T0
        _, x, _, _, z, _, _ = slider_state(leg, k, since, laws0)
        record_failure(failure, c, status, leg, 0, laws0.phase_start[k] + since, x, z)
    return True


@checked_helper
def end_candidates(speed, per_phase, samples, context, failure, c, candidates) -> int:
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
    if not normal_parts(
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
def interior_candidates(speed, per_phase, samples, context, failure, c, candidates, count) -> int:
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
    if not refine_brackets(brackets[:bracket_count], context, failure, c):
        return -1
    for index in range(bracket_count):
        candidates[count, 0], candidates[count, 1] = brackets[index, 4], brackets[index, 0]
        candidates[count, 2], candidates[count, 3] = brackets[index, 1], brackets[index, 5]
        count += 1
    return count


@checked_helper
def choose_limit(candidates, count, limits, c, laws, segments) -> None:
    """The least candidate into limits[c], or no limit at all."""
    if count == 0:
        set_limit(limits, c, math.inf, -1, -1, math.nan, NO_LIMIT, laws, 4)
        return
    # Ties within rounding (the paper's robot is symmetric) go to the lowest leg, then the earliest instant.
    best = math.inf
    for index in range(count):
        best = min(best, candidates[index, 0])
    chosen = -1
    for index in range(count):
        if candidates[index, 0] <= best + TIE * max(abs(best), 1e-300):
            if chosen < 0 or earlier_candidate(candidates[index], candidates[chosen]):
                chosen = index
    value = max(min(candidates[chosen, 0], best), 0.0)
    leg, segment, at = candidates[chosen, 1], candidates[chosen, 2], candidates[chosen, 3]
    set_limit(limits, c, value, leg, segment, at, BINDS, laws, segments)


@kernel
def earlier_candidate(first, second) -> bool:
    """(leg, phase, fraction) of candidate ``first`` before that of ``second``."""
    for column in (1, 2, 3):
        if first[column] != second[column]:
            return first[column] < second[column]
    return False


@checked_helper
def refine_brackets(brackets, context, failure, c) -> bool:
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
        if not normal_parts(
            phase, fraction, laws0, laws1, terms, split, n0, n2, support, failure, c, (segments, four_feet)
        ):
            return False
        for index in range(count):
            leg = int(brackets[index, 0])
            best_j = 0
            best_value = math.inf
            for j in range(REFINE_SAMPLES):
                i = index * REFINE_SAMPLES + j
                value = critical_speed(n0[leg, i], n2[leg, i], tiny)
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
def limit_cases(first, stop, designs, split, samples, limits, failure, four_feet, bounded) -> None:
    """The limit speed of cases first..stop-1, on the calling thread."""
    for c in range(first, stop):
        limit_case(c, designs, split, samples, limits, failure, four_feet, bounded)
