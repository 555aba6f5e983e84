"""Refinement around sampled minima, for the limits that sample a period segment by
segment (``friction_limit``, ``slope_limit``): each segment's least sample within a
margin of the best is bracketed by its neighbours, and every round samples each
bracket anew and narrows it around its least value.

A bracket is one row: the segment, the bracket's ends and the least value found so
far, with its fraction of the segment, the leg and the kind of limit there.
"""

from __future__ import annotations

import numpy as np

from quadsym.dynamics.jit import outlined_kernel
from quadsym.dynamics.kernels.cases import REFINE_SAMPLES

B_SEGMENT, B_LOW, B_HIGH, B_VALUE, B_AT, B_LEG, B_KIND = range(7)
BRACKET_WIDTH = 7


@outlined_kernel
def sampled_brackets(values, legs, kinds, fraction, segments: int, within: float, cap: float):
    """The brackets (count, BRACKET_WIDTH) of the segments whose least sample is at most
    ``within`` times the least of all and below ``cap`` (values, legs, kinds and
    fraction: per sample, segment by segment)."""
    per_segment = fraction.shape[0] // segments
    best = np.inf
    for i in range(values.shape[0]):
        best = min(best, values[i])
    brackets = np.empty((segments, BRACKET_WIDTH))
    count = 0
    for segment in range(segments):
        first = segment * per_segment
        lowest = first
        for i in range(first, first + per_segment):
            if values[i] < values[lowest]:
                lowest = i
        if values[lowest] <= within * best and values[lowest] < cap:
            sample = lowest - first
            row = brackets[count]
            row[B_SEGMENT] = segment
            row[B_LOW] = fraction[first + max(sample - 1, 0)]
            row[B_HIGH] = fraction[first + min(sample + 1, per_segment - 1)]
            row[B_VALUE], row[B_AT] = values[lowest], fraction[lowest]
            row[B_LEG], row[B_KIND] = legs[lowest], kinds[lowest]
            count += 1
    return brackets[:count]


@outlined_kernel
def bracket_points(brackets, segment, fraction) -> None:
    """REFINE_SAMPLES points across each bracket, bracket by bracket, into (segment, fraction)."""
    for index in range(brackets.shape[0]):
        points = np.linspace(brackets[index, B_LOW], brackets[index, B_HIGH], REFINE_SAMPLES)
        for j in range(REFINE_SAMPLES):
            segment[index * REFINE_SAMPLES + j] = int(brackets[index, B_SEGMENT])
            fraction[index * REFINE_SAMPLES + j] = points[j]


@outlined_kernel
def narrow_brackets(brackets, values, legs, kinds, fraction) -> None:
    """Keep each bracket's least value among its new points (those >= 0; a negative
    value marks a point without one), and shrink the bracket 8-fold around it."""
    for index in range(brackets.shape[0]):
        first = index * REFINE_SAMPLES
        best_j = -1
        for j in range(REFINE_SAMPLES):
            i = first + j
            if values[i] >= 0.0 and (best_j < 0 or values[i] < values[first + best_j]):
                best_j = j
        if best_j >= 0 and values[first + best_j] <= brackets[index, B_VALUE]:
            i = first + best_j
            brackets[index, B_VALUE], brackets[index, B_AT] = values[i], fraction[i]
            brackets[index, B_LEG], brackets[index, B_KIND] = legs[i], kinds[i]
        step = (brackets[index, B_HIGH] - brackets[index, B_LOW]) / (REFINE_SAMPLES - 1)
        brackets[index, B_LOW] = max(brackets[index, B_AT] - step, 0.0)
        brackets[index, B_HIGH] = min(brackets[index, B_AT] + step, 1.0)


@outlined_kernel
def least_bracket(brackets) -> int:
    """The row of the least value (the first of equals)."""
    chosen = 0
    for index in range(brackets.shape[0]):
        if brackets[index, B_VALUE] < brackets[chosen, B_VALUE]:
            chosen = index
    return chosen
