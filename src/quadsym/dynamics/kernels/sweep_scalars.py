"""The sweep scalars of each design case inside numba: peak thrusts and power, the
friction ratio, the settled normal force and the positive work, at the case's own speed."""

from __future__ import annotations

import math

import numpy as np

from quadsym.dynamics import forces
from quadsym.dynamics.jit import checked_kernel
from quadsym.dynamics.kernels import split_three
from quadsym.dynamics.kernels.cases import (
    SETTLE_FRACTION,
    case_laws,
    case_samples,
    case_terms,
    record_point_failure,
    segment_duration,
    segment_point,
    solve_checked,
)
from quadsym.dynamics.kernels.sliders import slider_state
from quadsym.dynamics.tables import (
    S_DISTANCE,
    S_MIN_N_SETTLED,
    S_PEAK_F_A,
    S_PEAK_F_D,
    S_PEAK_FRICTION_RATIO,
    S_PEAK_POWER,
    S_POSITIVE_WORK,
    S_UNBOUNDED,
)


@checked_kernel
def scalar_case(c, designs, split, all_samples, scalars, failure, four_feet) -> None:
    """The sweep scalars of case c at its own speed into scalars[c] (or why not into failure[c])."""
    samples = case_samples(all_samples, designs, c)
    segments = samples.segments
    terms = case_terms(designs, c)
    speed = designs.gait.v[c]
    laws = case_laws(designs, c, speed)
    T = laws.phase_T[0]
    segment = samples.scalar_phase
    n = segment.shape[0]
    if segments == 4:
        phase, since = segment, samples.scalar_fraction * T
    else:
        phase, since = np.empty(n, dtype=np.int64), np.empty(n)
        for i in range(n):
            phase[i], since[i] = segment_point(segment[i], samples.scalar_fraction[i], laws, segments)
    # x_D has travelled this long since touch-down at the start of a phase that is not
    # the leg's own (after 0, 1, 2 whole phases), and a leg stands this long
    lag = T - laws.swing_T[0]
    stance = 4.0 * designs.gait.duty[c]
    per_leg = np.zeros((5, 4, n))  # zeros: the solver leaves known zeros unwritten
    per_point = np.empty((2, n))
    support = np.empty((4, n), dtype=np.bool_)
    status = np.empty(n, dtype=np.int8)
    bad = solve_checked(phase, since, laws, terms, split, per_leg, per_point, support, status, four_feet)
    if bad >= 0:
        t = laws.phase_start[phase[bad]] + since[bad]
        record_point_failure(failure, c, status[bad], phase[bad], since[bad], t, laws, terms.geometry, support, bad)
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
            duration = T if segments == 4 else segment_duration(segment[i], laws, segments)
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
def scalar_cases(first, stop, designs, split, samples, scalars, failure, four_feet, bounded) -> None:
    """The sweep scalars of cases first..stop-1, on the calling thread (``bounded``, the
    limit's friction flag, is not read: the split carries mu)."""
    for c in range(first, stop):
        scalar_case(c, designs, split, samples, scalars, failure, four_feet)
