"""Per-time-point force resolution, inside numba (SPEC.md section 3).

At every time point:
1. each leg's slider state comes from the gait laws;
2. the generated ``leg_dynamics`` kernel gives the leg's inertia-plus-gravity
   resultant and moment about C and its Jourdain generalized forces;
3. the five whole-robot equations (sum F_x, F_z, M_x, M_y, M_z) in the six
   unknowns (N_i, F_i) of the support feet are reduced to echelon form; the
   one free unknown is fixed by minimising the summed squared power of the
   horizontal motors on the double-support side;
4. the motor forces follow from Jourdain's principle for every leg.
"""

from __future__ import annotations

import numba
import numpy as np

from quadsym.generated import leg_dynamics as dyn

from ._jit import kernel, parallel_kernel
from .gait import DOUBLE_SUPPORT_FIRST, SWING_PHASE, phase_of, slider_state

N_EQUATIONS = 5
N_UNKNOWNS = 6

# Status codes per time point.
OK = 0
DEGENERATE_SUPPORT = 1  # support triangle collinear: normal forces not determined
CRITERION_SINGULAR = 2  # the criterion does not fix the friction split
UNREACHABLE = 3  # |AD| >= 2 L1 for some leg
NO_LEG_PLANE = 4  # rho = 0 for some leg: phi undefined


@kernel
def _echelon(system: np.ndarray, pivot_columns: np.ndarray) -> int:
    """Reduced row echelon form of the augmented system in place; returns the rank."""
    rows = system.shape[0]
    columns = system.shape[1] - 1
    scale = 0.0
    for i in range(rows):
        for j in range(columns):
            scale = max(scale, abs(system[i, j]))
    tolerance = 1e-12 * scale
    rank = 0
    for column in range(columns):
        if rank == rows:
            break
        best = rank
        for i in range(rank + 1, rows):
            if abs(system[i, column]) > abs(system[best, column]):
                best = i
        if abs(system[best, column]) <= tolerance:
            continue
        if best != rank:
            for j in range(columns + 1):
                system[rank, j], system[best, j] = system[best, j], system[rank, j]
        inverse = 1.0 / system[rank, column]
        for j in range(columns + 1):
            system[rank, j] *= inverse
        for i in range(rows):
            if i != rank:
                factor = system[i, column]
                if factor != 0.0:
                    for j in range(columns + 1):
                        system[i, j] -= factor * system[rank, j]
        pivot_columns[rank] = column
        rank += 1
    return rank


@kernel
def _resolve_point(
    t: float,
    T: float,
    l: float,
    support_rate: float,
    z0: float,
    swing_lambda: float,
    septic: bool,
    coefficients: np.ndarray,
    rear_end: np.ndarray,
    leg_constants: np.ndarray,
    body_mass: float,
    g: float,
    a_C: float,
    state: np.ndarray,
    terms: np.ndarray,
    system: np.ndarray,
    pivots: np.ndarray,
    particular: np.ndarray,
    null: np.ndarray,
    rate: np.ndarray,
    support_legs: np.ndarray,
    is_pivot: np.ndarray,
    support: np.ndarray,
    normal: np.ndarray,
    friction: np.ndarray,
    thrust_x: np.ndarray,
    thrust_z: np.ndarray,
) -> int:
    """Solve one time point; write per-leg results, return (phase, status) packed."""
    phase, since = phase_of(t, T)
    geometry_status = OK
    for leg in range(4):
        support[leg] = slider_state(
            leg, phase, since, T, l, support_rate, z0, swing_lambda, septic, coefficients, rear_end, SWING_PHASE, state
        )
        rate[leg] = state[1]
        c = leg_constants[leg]
        rho_squared = (state[0] - c[0]) ** 2 + (c[2] - c[1]) ** 2
        if rho_squared + (state[3] - c[3]) ** 2 >= 4.0 * c[6] * c[6]:
            geometry_status = UNREACHABLE
        elif rho_squared == 0.0:
            geometry_status = NO_LEG_PLANE
        dyn.leg_dynamics(
            state[0], state[1], state[2], state[3], state[4], state[5],
            c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7], c[8], c[9],
            c[10], c[11], c[12], c[13], c[14], c[15], c[16], c[17], c[18], c[19],
            terms[leg],
        )  # fmt: skip

    # Right-hand sides: minus the sum of body and leg resultants / moments about C.
    force_x = -body_mass * a_C
    force_z = -body_mass * g
    moment_x = 0.0
    moment_y = 0.0
    moment_z = 0.0
    for leg in range(4):
        force_x += terms[leg, dyn.FORCE_X]
        force_z += terms[leg, dyn.FORCE_Z]
        moment_x += terms[leg, dyn.MOMENT_X]
        moment_y += terms[leg, dyn.MOMENT_Y]
        moment_z += terms[leg, dyn.MOMENT_Z]
    system[:, :] = 0.0
    column = 0
    for leg in range(4):
        if not support[leg]:
            continue
        support_legs[column // 2] = leg
        foot_x = terms[leg, dyn.FOOT_X]
        foot_y = terms[leg, dyn.FOOT_Y]
        foot_z = terms[leg, dyn.FOOT_Z]
        n_col = column
        f_col = column + 1
        system[0, f_col] = 1.0  # sum F_x
        system[1, n_col] = 1.0  # sum F_z
        system[2, n_col] = foot_y  # sum M_x: y N
        system[3, n_col] = -foot_x  # sum M_y: z F - x N
        system[3, f_col] = foot_z
        system[4, f_col] = -foot_y  # sum M_z: -y F
        column += 2
    system[0, N_UNKNOWNS] = -force_x
    system[1, N_UNKNOWNS] = -force_z
    system[2, N_UNKNOWNS] = -moment_x
    system[3, N_UNKNOWNS] = -moment_y
    system[4, N_UNKNOWNS] = -moment_z

    status = geometry_status
    rank = _echelon(system, pivots)
    if rank != N_EQUATIONS and status == OK:
        status = DEGENERATE_SUPPORT
    particular[:] = 0.0
    null[:] = 0.0
    free = 0
    is_pivot[:] = False
    for i in range(rank):
        is_pivot[pivots[i]] = True
    for j in range(N_UNKNOWNS):
        if not is_pivot[j]:
            free = j
            break
    null[free] = 1.0
    for i in range(rank):
        particular[pivots[i]] = system[i, N_UNKNOWNS]
        null[pivots[i]] = -system[i, free]

    # Minimise sum over the double-support pair of (F_D * xd)^2 along the null line.
    numerator = 0.0
    denominator = 0.0
    for side in range(2):
        leg = DOUBLE_SUPPORT_FIRST[phase] + 2 * side
        slot = 0
        for k in range(3):
            if support_legs[k] == leg:
                slot = k
        weight = rate[leg] * rate[leg]
        per_f = terms[leg, dyn.FOOT_VX_PER_XD]
        per_n = terms[leg, dyn.FOOT_VZ_PER_XD]
        value = -terms[leg, dyn.Q_X] - per_f * particular[2 * slot + 1] - per_n * particular[2 * slot]
        slope = -per_f * null[2 * slot + 1] - per_n * null[2 * slot]
        numerator += weight * value * slope
        denominator += weight * slope * slope
    if not denominator > 0.0 and status == OK:
        status = CRITERION_SINGULAR
        step = 0.0
    else:
        step = -numerator / denominator

    for leg in range(4):
        normal[leg] = 0.0
        friction[leg] = 0.0
    for k in range(3):
        leg = support_legs[k]
        normal[leg] = particular[2 * k] + step * null[2 * k]
        friction[leg] = particular[2 * k + 1] + step * null[2 * k + 1]
    for leg in range(4):
        thrust_x[leg] = (
            -terms[leg, dyn.Q_X]
            - friction[leg] * terms[leg, dyn.FOOT_VX_PER_XD]
            - normal[leg] * terms[leg, dyn.FOOT_VZ_PER_XD]
        )
        thrust_z[leg] = (
            -terms[leg, dyn.Q_Z]
            - friction[leg] * terms[leg, dyn.FOOT_VX_PER_ZD]
            - normal[leg] * terms[leg, dyn.FOOT_VZ_PER_ZD]
        )
    return phase * 16 + status


@parallel_kernel
def resolve_grid(
    t: np.ndarray,
    T: float,
    l: float,
    support_rate: float,
    z0: float,
    swing_lambda: float,
    septic: bool,
    coefficients: np.ndarray,
    rear_end: np.ndarray,
    leg_constants: np.ndarray,
    body_mass: float,
    g: float,
    a_C: float,
    normal: np.ndarray,
    friction: np.ndarray,
    thrust_x: np.ndarray,
    thrust_z: np.ndarray,
    support: np.ndarray,
    phase: np.ndarray,
    status: np.ndarray,
    chunks: int,
) -> None:
    """Solve every time point; outputs are (n, 4) arrays, rows per time point.

    The grid is cut into ``chunks`` contiguous pieces run in parallel.
    """
    n = t.shape[0]
    chunks = max(1, min(n, chunks))
    for chunk in numba.prange(chunks):
        # Workspaces allocated once per chunk, not per time point.
        state = np.empty(6)
        terms = np.empty((4, dyn.N_OUTPUTS))
        system = np.empty((N_EQUATIONS, N_UNKNOWNS + 1))
        pivots = np.empty(N_EQUATIONS, dtype=np.int64)
        particular = np.empty(N_UNKNOWNS)
        null = np.empty(N_UNKNOWNS)
        rate = np.empty(4)
        support_legs = np.empty(3, dtype=np.int64)
        is_pivot = np.empty(N_UNKNOWNS, dtype=np.bool_)
        start = chunk * n // chunks
        stop = (chunk + 1) * n // chunks
        for i in range(start, stop):
            packed = _resolve_point(
                t[i], T, l, support_rate, z0, swing_lambda, septic, coefficients, rear_end, leg_constants,
                body_mass, g, a_C, state, terms, system, pivots, particular, null, rate, support_legs, is_pivot,
                support[i], normal[i], friction[i], thrust_x[i], thrust_z[i],
            )  # fmt: skip
            phase[i] = packed // 16
            status[i] = packed % 16
