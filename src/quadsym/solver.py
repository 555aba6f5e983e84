"""Per-time-point force resolution, inside numba (SPEC.md section 3).

At every time point:
1. each leg's slider state comes from the gait laws;
2. the generated ``leg_dynamics`` kernel gives the leg's inertia-plus-gravity
   resultant and moment about C and its Jourdain generalized forces;
3. the five whole-robot equations (sum F_x, F_z, M_x, M_y, M_z) in the six
   unknowns (N_i, F_i) of the support feet are solved in closed form: the
   normal forces from the support triangle, the friction up to one free
   direction, which is fixed by minimising the summed squared power of the
   horizontal motors on the double-support side;
4. the motor forces follow from Jourdain's principle for every leg.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from quadsym.generated import leg_dynamics as dyn

from ._jit import kernel, parallel_kernel
from .gait import DOUBLE_SUPPORT_FIRST, phase_of, slider_state

# Status codes per time point.
OK = 0
DEGENERATE_SUPPORT = 1  # support triangle collinear: normal forces not determined
CRITERION_SINGULAR = 2  # the criterion does not fix the friction split
UNREACHABLE = 3  # |AD| >= 2 L1 for some leg
NO_LEG_PLANE = 4  # rho = 0 for some leg: phi undefined
NOT_FINITE = 5  # a result is NaN or infinite


# Time points per block: the leg kernels run vectorized over a block.
BLOCK = 128


@kernel
def _resolve_point(
    j: int,
    i: int,
    phase: int,
    points: np.ndarray,
    terms: np.ndarray,
    leg_geometry: np.ndarray,
    body_mass: float,
    g: float,
    a_C: float,
    support: np.ndarray,
    normal: np.ndarray,
    friction: np.ndarray,
    thrust_x: np.ndarray,
    thrust_z: np.ndarray,
) -> int:
    """Forces at point j of the block (time index i); returns the status code.

    points: slider states (4, 6, BLOCK); terms: leg_dynamics outputs (4, N_OUTPUTS, BLOCK).
    """
    status = OK
    for leg in range(4):
        c = leg_geometry[leg]
        rho_squared = (points[leg, 0, j] - c[0]) ** 2 + (c[2] - c[1]) ** 2
        if rho_squared + (points[leg, 3, j] - c[3]) ** 2 >= 4.0 * c[4] * c[4]:
            status = UNREACHABLE
        elif rho_squared == 0.0:
            status = NO_LEG_PLANE

    # Resultants of body and legs (inertia plus gravity) and their moments about C.
    force_x = -body_mass * a_C
    force_z = -body_mass * g
    moment_x = 0.0
    moment_y = 0.0
    moment_z = 0.0
    for leg in range(4):
        force_x += terms[leg, dyn.FORCE_X, j]
        force_z += terms[leg, dyn.FORCE_Z, j]
        moment_x += terms[leg, dyn.MOMENT_X, j]
        moment_y += terms[leg, dyn.MOMENT_Y, j]
        moment_z += terms[leg, dyn.MOMENT_Z, j]

    # Support legs: the double-support pair a, b and the single leg on the other side.
    a = DOUBLE_SUPPORT_FIRST[phase]
    b = a + 2
    single = 1 - a if support[1 - a, i] else 3 - a
    xa, ya = terms[a, dyn.FOOT_X, j], terms[a, dyn.FOOT_Y, j]
    xb, yb = terms[b, dyn.FOOT_X, j], terms[b, dyn.FOOT_Y, j]
    xc, yc = terms[single, dyn.FOOT_X, j], terms[single, dyn.FOOT_Y, j]
    # All support feet stand on the ground plane, so sum z F = z_ground sum F and the
    # normal forces decouple from the friction:
    #   sum N = -R_z,  sum y N = -M_x,  sum x N = M_y - z_ground R_x.
    z_ground = (terms[a, dyn.FOOT_Z, j] + terms[b, dyn.FOOT_Z, j] + terms[single, dyn.FOOT_Z, j]) / 3.0
    total_n = -force_z
    moment_n_y = -moment_x
    moment_n_x = moment_y - z_ground * force_x
    # Cramer's rule on [[1, 1, 1], [ya, yb, yc], [xa, xb, xc]].
    det = (yb - ya) * (xc - xa) - (yc - ya) * (xb - xa)
    span = max(abs(xa - xc), abs(xb - xc), abs(ya - yc), abs(yb - yc))
    if not abs(det) > 1e-9 * span * span:
        if status == OK:
            status = DEGENERATE_SUPPORT
        det = 1.0
    n_a = (total_n * (yb * xc - yc * xb) - moment_n_y * (xc - xb) + moment_n_x * (yc - yb)) / det
    n_b = (total_n * (yc * xa - ya * xc) - moment_n_y * (xa - xc) + moment_n_x * (ya - yc)) / det
    n_c = total_n - n_a - n_b

    # Friction: sum F = -R_x and sum y F = M_z leave one free direction
    # (yb - yc, yc - ya, ya - yb); start from the least-norm solution.
    total_f = -force_x
    moment_f = moment_z
    sum_y = ya + yb + yc
    sum_yy = ya * ya + yb * yb + yc * yc
    gram = 3.0 * sum_yy - sum_y * sum_y
    if not gram > 0.0:
        gram = 1.0
    lam0 = (sum_yy * total_f - sum_y * moment_f) / gram
    lam1 = (3.0 * moment_f - sum_y * total_f) / gram
    f_a = lam0 + lam1 * ya
    f_b = lam0 + lam1 * yb
    f_c = lam0 + lam1 * yc
    null_a = yb - yc
    null_b = yc - ya
    null_c = ya - yb

    # Minimise (F_D,a xd_a)^2 + (F_D,b xd_b)^2 along the free direction.
    value_a = -terms[a, dyn.Q_X, j] - terms[a, dyn.FOOT_VX_PER_XD, j] * f_a - terms[a, dyn.FOOT_VZ_PER_XD, j] * n_a
    value_b = -terms[b, dyn.Q_X, j] - terms[b, dyn.FOOT_VX_PER_XD, j] * f_b - terms[b, dyn.FOOT_VZ_PER_XD, j] * n_b
    slope_a = -terms[a, dyn.FOOT_VX_PER_XD, j] * null_a
    slope_b = -terms[b, dyn.FOOT_VX_PER_XD, j] * null_b
    weight_a = points[a, 1, j] ** 2
    weight_b = points[b, 1, j] ** 2
    denominator = weight_a * slope_a * slope_a + weight_b * slope_b * slope_b
    if not denominator > 0.0:
        if status == OK:
            status = CRITERION_SINGULAR
        denominator = 1.0
    step = -(weight_a * value_a * slope_a + weight_b * value_b * slope_b) / denominator

    finite = True
    for leg in range(4):
        if leg == a:
            n_leg, f_leg = n_a, f_a + step * null_a
        elif leg == b:
            n_leg, f_leg = n_b, f_b + step * null_b
        elif leg == single:
            n_leg, f_leg = n_c, f_c + step * null_c
        else:
            n_leg, f_leg = 0.0, 0.0
        per_xd_f, per_xd_n = terms[leg, dyn.FOOT_VX_PER_XD, j], terms[leg, dyn.FOOT_VZ_PER_XD, j]
        per_zd_f, per_zd_n = terms[leg, dyn.FOOT_VX_PER_ZD, j], terms[leg, dyn.FOOT_VZ_PER_ZD, j]
        t_x = -terms[leg, dyn.Q_X, j] - f_leg * per_xd_f - n_leg * per_xd_n
        t_z = -terms[leg, dyn.Q_Z, j] - f_leg * per_zd_f - n_leg * per_zd_n
        normal[leg, i] = n_leg
        friction[leg, i] = f_leg
        thrust_x[leg, i] = t_x
        thrust_z[leg, i] = t_z
        finite = finite and math.isfinite(n_leg + f_leg + t_x + t_z)
    if not finite and status == OK:
        status = NOT_FINITE
    return status


@parallel_kernel
def phase_grid(t: np.ndarray, laws: tuple, phase: np.ndarray, since: np.ndarray) -> None:
    """Global phase index and time since the phase started, for every time point."""
    for i in numba.prange(t.shape[0]):
        phase[i], since[i] = phase_of(t[i], laws)


@kernel
def _resolve_range(
    start: int,
    stop: int,
    phase: np.ndarray,
    since: np.ndarray,
    laws: tuple,
    leg_geometry: np.ndarray,
    leg_weights: np.ndarray,
    body_mass: float,
    g: float,
    a_C: float,
    normal: np.ndarray,
    friction: np.ndarray,
    thrust_x: np.ndarray,
    thrust_z: np.ndarray,
    support: np.ndarray,
    status: np.ndarray,
) -> None:
    """Points start..stop-1 in blocks of BLOCK: slider states, then the four leg
    kernels vectorized over the block, then the per-point force solution."""
    points = np.empty((4, 6, BLOCK))
    terms = np.empty((4, dyn.N_OUTPUTS, BLOCK))
    for block_start in range(start, stop, BLOCK):
        size = min(BLOCK, stop - block_start)
        for j in range(BLOCK):
            i = block_start + min(j, size - 1)  # pad the last block with its last point
            for leg in range(4):
                support[leg, i] = slider_state(leg, phase[i], since[i], laws, points[leg, :, j])
        for leg in range(4):
            c = leg_geometry[leg]
            dyn.leg_dynamics_block(points[leg], c[0], c[1], c[2], c[3], c[4], leg_weights[leg], terms[leg])
        for j in range(size):
            i = block_start + j
            status[i] = _resolve_point(
                j, i, phase[i] % 4, points, terms, leg_geometry, body_mass, g, a_C, support, normal, friction,
                thrust_x, thrust_z,
            )  # fmt: skip


@parallel_kernel
def resolve_grid(
    phase: np.ndarray,
    since: np.ndarray,
    laws: tuple,
    leg_geometry: np.ndarray,
    leg_weights: np.ndarray,
    body_mass: float,
    g: float,
    a_C: float,
    normal: np.ndarray,
    friction: np.ndarray,
    thrust_x: np.ndarray,
    thrust_z: np.ndarray,
    support: np.ndarray,
    status: np.ndarray,
    chunks: int,
) -> None:
    """Solve every point, given as (phase index, time since the phase started);
    outputs are (4, n) arrays, a row per leg.  ``chunks`` contiguous pieces run
    in parallel."""
    n = phase.shape[0]
    chunks = max(1, min(n, chunks))
    for chunk in numba.prange(chunks):
        _resolve_range(
            chunk * n // chunks, (chunk + 1) * n // chunks, phase, since, laws, leg_geometry, leg_weights,
            body_mass, g, a_C, normal, friction, thrust_x, thrust_z, support, status,
        )  # fmt: skip
