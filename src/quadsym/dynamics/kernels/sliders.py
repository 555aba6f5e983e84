"""The slider laws evaluated inside numba (docs/model.md, "Gait"): x_D, z_A and their
rates and accelerations of every leg at any point, from ``Schedule.laws``.

``quadsym.model.gait`` and ``quadsym.model.swing`` define the gait and its laws
(durations, coefficients, checks); this module is their compiled evaluation, the
first step of every solve.
"""

from __future__ import annotations

import math

import numpy as np

from quadsym.dynamics.jit import kernel
from quadsym.generated import leg_dynamics as dyn
from quadsym.model.gait import BOUNDARY_TOLERANCE, SliderLaws
from quadsym.model.swing import PAPER_SERIES

# Taylor coefficients of sin and cos to degree 25 and 24: on [0, pi/2] the first
# omitted terms are below 1e-20, under a unit in the last place of the result.
# (Arrays, not tuples: numba indexes a global tuple through a switch, which stops
# the vectorizer; a global array is constant data.)
_SIN_TAYLOR = np.array([(-1.0) ** n / math.factorial(2 * n + 1) for n in range(13)])
_COS_TAYLOR = np.array([(-1.0) ** n / math.factorial(2 * n) for n in range(13)])


@kernel
def quarter_sin_cos(theta: float) -> tuple:
    """(sin theta, cos theta) for theta in [0, pi/2], as polynomials: unlike a call to
    libm they vectorize over a block of points (the swing spans a quarter period)."""
    square = theta * theta
    sine = _SIN_TAYLOR[12]
    cosine = _COS_TAYLOR[12]
    for n in range(11, -1, -1):
        sine = sine * square + _SIN_TAYLOR[n]
        cosine = cosine * square + _COS_TAYLOR[n]
    return sine * theta, cosine


@kernel
def paper_series_state(table: np.ndarray, row: int, since: float, T: float) -> tuple:
    """(x_D, rate, acceleration) of the paper's swing-x series (eq 14) with the
    coefficients in row ``row`` of ``table``, ``since`` into a swing of duration T."""
    w = math.pi / (2.0 * T)
    # Harmonics 2 and 3 from the first by the angle-sum formulas.
    s1, c1 = quarter_sin_cos(w * since)
    s2 = 2.0 * s1 * c1
    c2 = c1 * c1 - s1 * s1
    s3 = s2 * c1 + c2 * s1
    c3 = c2 * c1 - s2 * s1
    a1, a2, a3 = table[row, 0], table[row, 1], table[row, 2]
    a4, a5, a6 = table[row, 3], table[row, 4], table[row, 5]
    x = a1 * s1 + a2 * c1 + a3 * s2 + a4 * c2 + a5 * s3 + a6 * c3
    rate = w * (a1 * c1 - a2 * s1 + 2.0 * (a3 * c2 - a4 * s2) + 3.0 * (a5 * c3 - a6 * s3))
    acceleration = -w * w * (a1 * s1 + a2 * c1 + 4.0 * (a3 * s2 + a4 * c2) + 9.0 * (a5 * s3 + a6 * c3))
    return x, rate, acceleration


@kernel
def quintic_state(table: np.ndarray, row: int, since: float, T: float) -> tuple:
    """(x_D, rate, acceleration) of the quintic swing-x law in u = since / T, by Horner's rule."""
    u = since / T
    value = 0.0
    first = 0.0
    second = 0.0
    for j in range(5, -1, -1):
        second = second * u + 2.0 * first
        first = first * u + value
        value = value * u + table[row, j]
    return value, first / T, second / (T * T)


@kernel
def swing_x_state(law: int, table: np.ndarray, row: int, since: float, T: float) -> tuple:
    """(x_D, rate, acceleration) of the swing leg at time ``since`` into a swing of
    duration T, with the coefficients in row ``row`` of ``table``.

    The table and a row index, not a row view: a view made per call costs
    reference counting that dominates this function in the hot loops.
    """
    if law == PAPER_SERIES:
        return paper_series_state(table, row, since, T)
    return quintic_state(table, row, since, T)


@kernel
def horner_step(value: float, first: float, second: float, u: float, coefficient: float) -> tuple:
    """One step of Horner's rule for (p, p', p'') at u, taking in the next lower
    coefficient (the point and block paths both build the height law from it)."""
    second = second * u + 2.0 * first
    first = first * u + value
    value = value * u + coefficient
    return value, first, second


@kernel
def polynomial_state(coefficients: np.ndarray, u: float) -> tuple:
    """(p(u), p'(u), p''(u)) of p(u) = sum_j c_j u^j, by Horner's rule."""
    value = 0.0
    first = 0.0
    second = 0.0
    for j in range(coefficients.shape[0] - 1, -1, -1):
        value, first, second = horner_step(value, first, second, u, coefficients[j])
    return value, first, second


@kernel
def swing_slider_height(
    height: float, height_rate: float, height_acceleration: float, depth: float, z0: float, T: float
) -> tuple:
    """(z_A, rate, acceleration) of the swing leg from the height law f(u) and its
    u-derivatives, u = since / T: raising the foot by H f(u) lowers A by
    depth f(u), depth = H / (k - 1)."""
    return z0 - depth * height, -depth * height_rate / T, -depth * height_acceleration / (T * T)


@kernel
def phase_of(t: float, laws: SliderLaws) -> tuple:
    """(global phase index k, time since phase k started) for a time t.

    A time within BOUNDARY_TOLERANCE * T after or before a boundary belongs to
    the phase that starts there.
    """
    phase_start, phase_T = laws.phase_start, laws.phase_T
    if laws.periodic:
        T = phase_T[0]
        k = math.floor(t / T + BOUNDARY_TOLERANCE)
        since = t - k * T
        return int(k), max(since, 0.0)
    k = np.searchsorted(phase_start, t, side="right") - 1
    k = min(max(k, 0), phase_T.shape[0] - 1)
    if k + 1 < phase_T.shape[0] and phase_start[k + 1] - t <= BOUNDARY_TOLERANCE * phase_T[k + 1]:
        k += 1
    return int(k), max(t - phase_start[k], 0.0)


@kernel
def stroke_start(leg: int, phase: int, laws: SliderLaws) -> float:
    """x_D of support leg ``leg`` at the start of support phase ``phase`` (0..3): the
    leg has done 0, 1 or 2 full support phases since the end of its own phase, and
    stood through that phase's four-feet part before (touch_down_lag, zero at the
    paper's duty factor, where stroke_divisor is 3)."""
    done = (phase - laws.swing_phase[leg] - 1) % 4
    return laws.rear_end[leg] + laws.l - laws.touch_down_lag - done * laws.l / laws.stroke_divisor


@kernel
def landed(row: int, since: float, laws: SliderLaws) -> bool:
    """Whether the phase's swing leg is down again ``since`` into the phase (row
    ``row``): never at the paper's duty factor, where the swing fills the phase; from
    its touch-down on (within BOUNDARY_TOLERANCE of the phase) with four feet down."""
    return swing_ended(since, laws.swing_T[row], laws.phase_T[row])


@kernel
def swing_ended(since: float, swing_T: float, phase_T: float) -> bool:
    """landed, from the phase's swing and phase durations (scalars: a helper called per
    point and leg that takes the laws' bundle pays a reference count per array in it)."""
    return swing_T < phase_T and since >= swing_T - BOUNDARY_TOLERANCE * phase_T


@kernel
def support_slider(since: float, speed: float, a: float, ratio: float, start: float) -> tuple:
    """(x_D, rate, acceleration) of a support leg ``since`` into a phase that started at
    body speed ``speed`` with x_D = start: the foot stays put while the body moves on."""
    inverse_ratio = 1.0 / ratio  # one division, hoisted out of a block of points
    travelled = (speed * since + 0.5 * a * since * since) * inverse_ratio
    return start - travelled, -(speed + a * since) * inverse_ratio, -a * inverse_ratio


@kernel
def store_slider_rows(state: tuple, rows: np.ndarray, i: int, leg: int) -> bool:
    """A slider_state into rows[leg, :, i] (layout leg_dynamics.STATE, the leg kernels'
    block of rows); its support flag."""
    supports, x, xd, xdd, z, zd, zdd = state
    rows[leg, dyn.STATE_X, i] = x
    rows[leg, dyn.STATE_XD, i] = xd
    rows[leg, dyn.STATE_XDD, i] = xdd
    rows[leg, dyn.STATE_Z, i] = z
    rows[leg, dyn.STATE_ZD, i] = zd
    rows[leg, dyn.STATE_ZDD, i] = zdd
    return supports


@kernel
def slider_state(leg: int, k: int, since: float, laws: SliderLaws) -> tuple:
    """(supports, x, xd, xdd, z, zd, zdd) of one leg in phase k, ``since`` after the phase started.

    Returned, not written into an array: a view made per call to write into costs
    more than the whole evaluation.
    """
    phase = k % 4
    row = phase if laws.periodic else k
    T = laws.swing_T[row]
    if phase != laws.swing_phase[leg]:
        x, rate, acceleration = support_slider(
            since, laws.phase_speed[row], laws.a, laws.ratio, stroke_start(leg, phase, laws)
        )
        return True, x, rate, acceleration, laws.z0, 0.0, 0.0
    if landed(row, since, laws):  # down at the front end of its stroke since T
        x, rate, acceleration = support_slider(
            max(since - T, 0.0), laws.phase_speed[row], laws.a, laws.ratio, laws.rear_end[leg] + laws.l
        )
        return True, x, rate, acceleration, laws.z0, 0.0, 0.0
    x, rate, acceleration = swing_x_state(laws.swing_x_law, laws.swing_coefficients, row, since, T)
    height, height_rate, height_acceleration = polynomial_state(laws.swing_z_polynomial, since / T)
    z, z_rate, z_acceleration = swing_slider_height(
        height, height_rate, height_acceleration, laws.swing_depth, laws.z0, T
    )
    return False, x, rate, acceleration, z, z_rate, z_acceleration
