"""Per-time-point force resolution inside numba (docs/model.md, "Dynamics" and "Friction split").

At every time point:
1. each leg's slider state comes from the gait laws (``gait.slider_state``);
2. the generated ``leg_dynamics`` kernel gives the leg's inertia-plus-gravity
   resultant and moment about C and its Jourdain generalized forces;
3. the five whole-robot equations (sum F_x, F_z, M_x, M_y, M_z) in the six
   unknowns (N_i, F_i) of the support feet are solved in closed form: the
   normal forces from the support triangle, the friction up to one free
   direction, which the chosen criterion fixes;
4. the motor forces follow from Jourdain's principle for every leg.

The kernels take three bundles: ``LegTerms`` (the robot), ``Split`` (the
friction-split options) and ``Forces`` (the output arrays).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba
import numba.extending
import numpy as np

from quadsym.dynamics._jit import block_kernel, kernel, outlined_kernel, serial_kernel
from quadsym.dynamics.sliders import paper_series_state, quintic_state, slider_state, stroke_start, support_slider
from quadsym.dynamics.validation import REACHABLE, reach_status
from quadsym.generated import leg_dynamics as dyn
from quadsym.model.gait import DOUBLE_SUPPORT_FIRST, SWING_LEG, SWING_PHASE, SliderLaws
from quadsym.model.swing import PAPER_SERIES

# Status codes per time point (UNREACHABLE and NO_LEG_PLANE from the reachability test).
OK = REACHABLE
DEGENERATE_SUPPORT = 1  # support triangle collinear: normal forces not determined
NOT_FINITE = 5  # a result is NaN or infinite (set after the kernel, outside fastmath)


class Criterion(NamedTuple):
    id: int
    name: str
    minimises: str


# The friction-split criteria (docs/model.md, "Friction split"): the one table the
# command line, the report and the docs iterate over.  A quadratic criterion is its
# terms in ``criterion_terms`` and ``_support_step`` (and a branch in
# ``_lateral_split`` for lateral friction); friction-ratio has ``_friction_ratio_step``.
MOTOR_POWER, ALL_MOTOR_POWER, ACTUATOR_FORCE, FOOT_FORCE, FRICTION_RATIO = range(5)
CRITERION_TABLE = (
    Criterion(MOTOR_POWER, "motor-power", "(F_D,a x'_a)^2 + (F_D,b x'_b)^2 over the double-support pair (eq 24)"),
    Criterion(ALL_MOTOR_POWER, "all-motor-power", "sum over all legs of (F_D x')^2 + (F_A z')^2"),
    Criterion(ACTUATOR_FORCE, "actuator-force", "sum over all legs of F_D^2 + F_A^2"),
    Criterion(FOOT_FORCE, "foot-force", "sum over the support feet of w_N N^2 + w_T F^2"),
    Criterion(FRICTION_RATIO, "friction-ratio", "max over the feet whose friction is free of abs(F) / N"),
)
CRITERIA = {criterion.name: criterion.id for criterion in CRITERION_TABLE}
# Not a criterion: only the normal forces (the limit speed needs nothing else); the
# other outputs are left unset and the checksum covers the normal forces alone.
NORMAL_FORCES_ONLY = -1

# Rows of a slider state (the generated kernel's layout).
X, XD, Z, ZD = dyn.STATE_X, dyn.STATE_XD, dyn.STATE_Z, dyn.STATE_ZD
# Time points per block: the leg kernels run vectorized over a block.  64 keeps the
# block of leg terms (~39 KB) inside the 48 KB L1 cache: 175 against 182 ns/point at 128.
BLOCK = 64
# Rows of the per-point scratch array ``work`` (a column per leg).
NULL, FRICTION, NORMAL, LATERAL, CURVATURE, TARGET = range(6)


class LegTerms(NamedTuple):
    """The robot as the kernels see it."""

    geometry: np.ndarray  # (4, len(dyn.GEOMETRY)) per-leg hinge geometry
    weights: np.ndarray  # (4, leg_weights.N_OUTPUTS) robot-only weights of leg_dynamics
    body_mass: float  # [kg]
    total_mass: float  # body and legs [kg]
    g: float  # [m/s^2]
    a_C: float  # body acceleration [m/s^2]


class Split(NamedTuple):
    """How the friction the equations leave free is chosen."""

    criterion: int  # a Criterion id
    tangential_stiffness: float  # w_T / w_N of foot-force
    lateral: bool  # model F_y and sum F_y


# Rows of the per-leg outputs (a (5, 4, n) table) and of the per-point outputs ((2, n)).
P_NORMAL, P_FRICTION, P_LATERAL, P_THRUST_X, P_THRUST_Z = range(5)
P_MARGIN, P_CHECKSUM = range(2)


class Forces(NamedTuple):
    """Output arrays: (4, n) per leg or (n,) per point.  The solver writes the two
    tables behind them (``per_leg``, ``per_point``); the named fields are views.

    The tables start as zeros, and the solver leaves the forces it knows to be
    zero unwritten: a swing foot's N and F, and F_y without lateral friction.
    (Every output is a store to memory: fewer stores and untouched pages are
    most of what a solve costs beyond its arithmetic.)  The friction ratio and
    the smallest normal force follow from these (``friction_ratios``)."""

    normal: np.ndarray
    friction: np.ndarray
    friction_y: np.ndarray
    thrust_x: np.ndarray
    thrust_z: np.ndarray
    margin: np.ndarray
    checksum: np.ndarray  # sum of every output at a point: non-finite exactly when one is
    support: np.ndarray  # bool
    status: np.ndarray  # int8 status code
    per_leg: np.ndarray  # (5, 4, n), rows P_NORMAL ... P_THRUST_Z
    per_point: np.ndarray  # (2, n), rows P_MARGIN, P_CHECKSUM


def empty_forces(n: int) -> Forces:
    """Output tables for n points: zeros (pages the solver never touches cost nothing)."""
    per_leg = np.zeros((5, 4, n))
    per_point = np.empty((2, n))
    support = np.empty((4, n), dtype=np.bool_)
    status = np.empty(n, dtype=np.int8)
    return Forces(*per_leg, *per_point, support, status, per_leg, per_point)


@kernel
def jourdain_thrusts(terms: np.ndarray, leg: int, j: int, f: float, f_y: float, n: float) -> tuple:
    """(F_D, F_A) of a leg with ground force (F, F_y, N) at point j, by Jourdain's principle (eq 27)."""
    thrust_x = (
        -terms[leg, dyn.Q_X, j]
        - f * terms[leg, dyn.FOOT_VX_PER_XD, j]
        - f_y * terms[leg, dyn.FOOT_VY_PER_XD, j]
        - n * terms[leg, dyn.FOOT_VZ_PER_XD, j]
    )
    thrust_z = (
        -terms[leg, dyn.Q_Z, j]
        - f * terms[leg, dyn.FOOT_VX_PER_ZD, j]
        - f_y * terms[leg, dyn.FOOT_VY_PER_ZD, j]
        - n * terms[leg, dyn.FOOT_VZ_PER_ZD, j]
    )
    return thrust_x, thrust_z


@kernel
def _at_rest(points: np.ndarray, j: int, a: int, b: int, criterion: int) -> bool:
    """All slider rates of the power criterion vanish (the first instant of a start from rest)."""
    rates_squared = points[a, XD, j] ** 2 + points[b, XD, j] ** 2
    if criterion == ALL_MOTOR_POWER:
        for leg in range(4):
            rates_squared += points[leg, XD, j] ** 2 + points[leg, ZD, j] ** 2
    return rates_squared <= 1e-24


@kernel
def _power_weights(points: np.ndarray, j: int, leg: int, rest: bool, criterion: int) -> tuple:
    """Weights of F_D^2 and F_A^2 in the criterion: the squared slider rates for the
    power criteria, 1 for actuator-force and, at rest, their limit as the rates vanish together."""
    if criterion == ACTUATOR_FORCE or rest:
        return 1.0, 1.0
    return points[leg, XD, j] ** 2, points[leg, ZD, j] ** 2


@kernel
def _edge_distance_of(px, py, qx, qy, rx, ry, cx, cy) -> float:
    """Distance of (cx, cy) to the line PQ, positive on the side of R (scalars only)."""
    ex, ey = qx - px, qy - py
    side = ex * (cy - py) - ey * (cx - px)
    side = -side if ex * (ry - py) - ey * (rx - px) < 0.0 else side
    return side / math.sqrt(ex * ex + ey * ey)


@outlined_kernel
def _edge_distance(px: float, py: float, qx: float, qy: float, rx: float, ry: float, cx: float, cy: float) -> float:
    """_edge_distance_of out of line (the per-point path)."""
    return _edge_distance_of(px, py, qx, qy, rx, ry, cx, cy)


@kernel
def _leg_sum(terms, row: int, j: int, start: float) -> float:
    """start + terms[leg, row, j] over the four legs, in leg order (written out: an
    inner loop would keep LLVM from vectorizing the block loop around it)."""
    return ((start + terms[0, row, j]) + terms[1, row, j]) + terms[2, row, j] + terms[3, row, j]


@kernel
def body_constants(robot: LegTerms) -> tuple:
    """(body inertia force x, body weight z, total mass, the force scale below which a
    foot counts as unloaded): robot numbers the per-point code needs, taken out of
    ``robot`` once (reading an array-holding tuple inside a loop costs a reference count)."""
    return -robot.body_mass * robot.a_C, -robot.body_mass * robot.g, robot.total_mass, 1e-9 * robot.total_mass * robot.g


@kernel
def _resultants(terms: np.ndarray, j: int, body: tuple) -> tuple:
    """Resultant force and moment about C of body and legs (inertia plus gravity)."""
    return (
        _leg_sum(terms, dyn.FORCE_X, j, body[0]),
        _leg_sum(terms, dyn.FORCE_Y, j, 0.0),
        _leg_sum(terms, dyn.FORCE_Z, j, body[1]),
        _leg_sum(terms, dyn.MOMENT_X, j, 0.0),
        _leg_sum(terms, dyn.MOMENT_Y, j, 0.0),
        _leg_sum(terms, dyn.MOMENT_Z, j, 0.0),
    )


@kernel
def _larger(first: float, second: float) -> float:
    """max of two floats as a select (numba's max keeps LLVM from vectorizing a loop)."""
    return first if first > second else second


@kernel
def support_normals(feet: tuple, resultants: tuple, lateral: bool) -> tuple:
    """(N_a, N_b, N_c, collinear) of support feet at ``feet`` = (x_a, y_a, z_a, x_b, ...,
    z_c) from the resultants (force x, y, z, moment x, y, ...): sum F_z, sum M_x and sum M_y.

    All support feet stand on the ground plane, so sum z F = z_ground sum F and the
    normal forces decouple from the friction:
      sum N = -R_z,  sum y N = -M_x,  sum x N = M_y - z_ground R_x.
    """
    xa, ya, za, xb, yb, zb, xc, yc, zc = feet
    force_x, force_y, force_z, moment_x, moment_y = (
        resultants[0],
        resultants[1],
        resultants[2],
        resultants[3],
        resultants[4],
    )
    z_ground = (za + zb + zc) / 3.0
    total_n = -force_z
    # With lateral friction sum F_y = -R_y enters sum M_x through z F_y.
    moment_n_y = -moment_x - z_ground * force_y if lateral else -moment_x
    moment_n_x = moment_y - z_ground * force_x
    # Cramer's rule on [[1, 1, 1], [ya, yb, yc], [xa, xb, xc]].
    det = (yb - ya) * (xc - xa) - (yc - ya) * (xb - xa)
    span = _larger(_larger(abs(xa - xc), abs(xb - xc)), _larger(abs(ya - yc), abs(yb - yc)))
    collinear = not abs(det) > 1e-9 * span * span
    det = 1.0 if collinear else det
    n_a = (total_n * (yb * xc - yc * xb) - moment_n_y * (xc - xb) + moment_n_x * (yc - yb)) / det
    n_b = (total_n * (yc * xa - ya * xc) - moment_n_y * (xa - xc) + moment_n_x * (ya - yc)) / det
    return n_a, n_b, total_n - n_a - n_b, collinear


@kernel
def _normal_forces(terms: np.ndarray, j: int, legs: tuple, resultants: tuple, lateral: bool) -> tuple:
    """support_normals of the support legs (a, b, single) at point j."""
    return support_normals(_support_feet(terms, j, legs), resultants, lateral)


@kernel
def _support_feet(terms: np.ndarray, j: int, legs: tuple) -> tuple:
    """(x, y, z) of the feet of support legs (a, b, single) at point j, one after the other."""
    a, b, single = legs[0], legs[1], legs[2]
    return (
        terms[a, dyn.FOOT_X, j], terms[a, dyn.FOOT_Y, j], terms[a, dyn.FOOT_Z, j],
        terms[b, dyn.FOOT_X, j], terms[b, dyn.FOOT_Y, j], terms[b, dyn.FOOT_Z, j],
        terms[single, dyn.FOOT_X, j], terms[single, dyn.FOOT_Y, j], terms[single, dyn.FOOT_Z, j],
    )  # fmt: skip


@kernel
def least_norm_friction(ya: float, yb: float, yc: float, total_f: float, moment_f: float) -> tuple:
    """Least-norm friction (F_a, F_b, F_c) of sum F = total_f and sum y F = moment_f;
    the free direction is (yb - yc, yc - ya, ya - yb)."""
    sum_y = ya + yb + yc
    sum_yy = ya * ya + yb * yb + yc * yc
    gram = 3.0 * sum_yy - sum_y * sum_y
    gram = gram if gram > 0.0 else 1.0
    lam0 = (sum_yy * total_f - sum_y * moment_f) / gram
    lam1 = (3.0 * moment_f - sum_y * total_f) / gram
    return lam0 + lam1 * ya, lam0 + lam1 * yb, lam0 + lam1 * yc


@kernel
def _least_norm_friction(terms: np.ndarray, j: int, legs: tuple, total_f: float, moment_f: float, work) -> None:
    """least_norm_friction of the support legs and the free direction: work rows FRICTION and NULL."""
    a, b, single = legs
    ya, yb, yc = terms[a, dyn.FOOT_Y, j], terms[b, dyn.FOOT_Y, j], terms[single, dyn.FOOT_Y, j]
    work[FRICTION, a], work[FRICTION, b], work[FRICTION, single] = least_norm_friction(ya, yb, yc, total_f, moment_f)
    work[NULL, a], work[NULL, b], work[NULL, single] = yb - yc, yc - ya, ya - yb


@kernel
def friction_ratio(tangential: float, normal: float, small: float) -> float:
    """The friction coefficient a support foot needs: |friction| / N; for an unloaded
    foot (N <= small) 0 without friction and inf with it."""
    unloaded = 0.0 if tangential <= small else np.inf
    return unloaded if normal <= small else tangential / normal


@outlined_kernel
def friction_ratios(normal, friction, friction_y, support, small: float, ratio, smallest_normal) -> None:
    """The friction coefficient each support foot needs (NaN for a swing foot) into
    ``ratio`` (4, n), and the smallest normal force of the support feet into
    ``smallest_normal`` (n,), from a solve's N, F, F_y and support flags."""
    for i in range(normal.shape[1]):
        smallest = np.inf
        for leg in range(4):
            f, fy, n = friction[leg, i], friction_y[leg, i], normal[leg, i]
            down = support[leg, i]
            ratio[leg, i] = friction_ratio(math.sqrt(f * f + fy * fy), n, small) if down else np.nan
            smallest = min(smallest, n) if down else smallest
        smallest_normal[i] = smallest


@outlined_kernel
def _lateral_split(points, terms, j, legs, resultants, split, scale, work) -> None:
    """Friction F and lateral friction F_y of the support feet with sum F_y = -R_y added.

    Unknowns F, F_y of three feet; equations sum F = -R_x, sum F_y = -R_y and
    sum (x F_y - y F) = -M_z.  The actuator criteria involve F only (the feet do
    not move sideways); foot-force takes the least-norm (F, F_y); friction-ratio
    shares F in proportion to N.  F_y then follows by least squares: where a
    criterion leaves forces undetermined, sum F_y^2 is the tie-break.
    Reads N from work row NORMAL, writes F and F_y to rows FRICTION and LATERAL.
    """
    a, b, single = legs
    force_x, force_y, _, _, _, moment_z = resultants
    criterion = split.criterion
    normal, f, fy, curvature, target = work[NORMAL], work[FRICTION], work[LATERAL], work[CURVATURE], work[TARGET]
    curvature[:] = 0.0
    target[:] = 0.0
    total_f = -force_x
    if criterion == FOOT_FORCE:
        _least_norm_lateral(terms, j, legs, total_f, -force_y, -moment_z, f, fy)
        return
    if criterion == FRICTION_RATIO:
        loaded = 0.0
        for leg in legs:
            if normal[leg] > 1e-9 * scale:
                loaded += normal[leg]
        for leg in legs:
            f[leg] = total_f * normal[leg] / loaded if normal[leg] > 1e-9 * scale and loaded > 0.0 else 0.0
    else:
        # sum over the criterion's terms of h_l (F_l - target_l)^2 with sum F = -R_x
        rest = _at_rest(points, j, a, b, criterion)
        for index in range(3):
            leg = legs[index]
            if criterion == MOTOR_POWER and leg == single:
                continue
            w_d, w_a = _power_weights(points, j, leg, rest, criterion)
            k_d, k_a = terms[leg, dyn.FOOT_VX_PER_XD, j], terms[leg, dyn.FOOT_VX_PER_ZD, j]
            alpha_d, alpha_a = jourdain_thrusts(terms, leg, j, 0.0, 0.0, normal[leg])
            h = w_d * k_d * k_d + w_a * k_a * k_a
            curvature[index] = h
            target[index] = (w_d * k_d * alpha_d + w_a * k_a * alpha_a) / h if h > 0.0 else 0.0
        _share_friction(legs, total_f, curvature, target, f)
    _lateral_least_squares(terms, j, legs, force_y, moment_z, f, fy)


@kernel
def _least_norm_lateral(terms, j, legs, r0, r1, r2, f, fy) -> None:
    """Least-norm (F, F_y) of sum F = r0, sum F_y = r1, sum (x F_y - y F) = r2 (3x3 Gram matrix)."""
    sx = 0.0
    sy = 0.0
    sr = 0.0
    for leg in legs:
        x, y = terms[leg, dyn.FOOT_X, j], terms[leg, dyn.FOOT_Y, j]
        sx += x
        sy += y
        sr += x * x + y * y
    # G = [[3, 0, -sy], [0, 3, sx], [-sy, sx, sr]], G lam = (r0, r1, r2)
    det = 3.0 * sr - sx * sx - sy * sy
    l2 = (3.0 * r2 + sy * r0 - sx * r1) / det if det != 0.0 else 0.0
    l0 = (r0 + sy * l2) / 3.0
    l1 = (r1 - sx * l2) / 3.0
    for leg in legs:
        x, y = terms[leg, dyn.FOOT_X, j], terms[leg, dyn.FOOT_Y, j]
        f[leg] = l0 - y * l2
        fy[leg] = l1 + x * l2


@kernel
def _share_friction(legs, total_f, curvature, target, f) -> None:
    """Minimise sum h_l (F_l - target_l)^2 subject to sum F = total_f; feet outside
    the criterion (h = 0) take the rest equally (least squares)."""
    free = 0
    assigned = 0.0
    inverse_sum = 0.0
    for index in range(3):
        if curvature[index] > 0.0:
            assigned += target[index]
            inverse_sum += 1.0 / curvature[index]
        else:
            free += 1
    for index in range(3):
        leg = legs[index]
        if free > 0:
            f[leg] = target[index] if curvature[index] > 0.0 else (total_f - assigned) / free
        else:
            f[leg] = target[index] + (total_f - assigned) / (curvature[index] * inverse_sum)


@kernel
def _lateral_least_squares(terms, j, legs, force_y, moment_z, f, fy) -> None:
    """F_y from sum F_y = -R_y and sum x F_y = -M_z + sum y F, least squares."""
    sx = 0.0
    sxx = 0.0
    moment = -moment_z
    for leg in legs:
        x = terms[leg, dyn.FOOT_X, j]
        sx += x
        sxx += x * x
        moment += terms[leg, dyn.FOOT_Y, j] * f[leg]
    gram = 3.0 * sxx - sx * sx
    l0 = (sxx * -force_y - sx * moment) / gram
    l1 = (3.0 * moment + sx * force_y) / gram
    for leg in legs:
        fy[leg] = l0 + l1 * terms[leg, dyn.FOOT_X, j]


@outlined_kernel
def _friction_ratio_step(work: np.ndarray, support: np.ndarray, i: int, scale: float) -> float:
    """s minimising max |f_i + s null_i| / N_i over the feet whose friction is free.

    The maximum of a few |linear| / N_i is convex and piecewise linear in s: its
    minimum lies where one term vanishes or two meet, so checking those
    candidates is exact.  A free foot without load (N_i ~ 0, at a transition)
    can carry no friction: then s makes its friction zero.  ``work`` rows as in ``_resolve_point``;
    ``support[:, i]`` the support flags.
    """
    null, f, normal = work[0], work[1], work[2]
    largest = 0.0
    for leg in range(4):
        largest = max(largest, abs(null[leg]))
    if largest == 0.0:
        return 0.0
    for leg in range(4):
        if support[leg, i] and abs(null[leg]) > 1e-9 * largest and normal[leg] <= 1e-9 * scale:
            return -f[leg] / null[leg]
    best_step = 0.0
    best_value = np.inf
    for first in range(4):
        if not (support[first, i] and abs(null[first]) > 1e-9 * largest):
            continue
        for second in range(first, 4):
            if not (support[second, i] and abs(null[second]) > 1e-9 * largest):
                continue
            for sign in (1.0, -1.0):
                if first == second:
                    if sign < 0.0:
                        continue
                    candidate = -f[first] / null[first]
                else:
                    # (f1 + s n1)/N1 = sign (f2 + s n2)/N2
                    slope = null[first] / normal[first] - sign * null[second] / normal[second]
                    if slope == 0.0:
                        continue
                    candidate = (sign * f[second] / normal[second] - f[first] / normal[first]) / slope
                value = 0.0
                for leg in range(4):
                    if support[leg, i] and abs(null[leg]) > 1e-9 * largest:
                        value = max(value, abs(f[leg] + candidate * null[leg]) / normal[leg])
                if value < best_value:
                    best_value = value
                    best_step = candidate
    return best_step


@kernel
def _stability_margin(terms: np.ndarray, j: int, legs: tuple, total_mass: float) -> float:
    """Signed distance of the robot's centre of mass (ground projection) to the nearest
    edge of the support triangle; > 0 inside."""
    a, b, single = legs
    xa, ya = terms[a, dyn.FOOT_X, j], terms[a, dyn.FOOT_Y, j]
    xb, yb = terms[b, dyn.FOOT_X, j], terms[b, dyn.FOOT_Y, j]
    xc, yc = terms[single, dyn.FOOT_X, j], terms[single, dyn.FOOT_Y, j]
    centre_x = 0.0
    centre_y = 0.0
    for leg in range(4):
        centre_x += terms[leg, dyn.MASS_MOMENT_X, j]
        centre_y += terms[leg, dyn.MASS_MOMENT_Y, j]
    centre_x /= total_mass
    centre_y /= total_mass
    return min(
        _edge_distance(xa, ya, xb, yb, xc, yc, centre_x, centre_y),
        _edge_distance(xb, yb, xc, yc, xa, ya, centre_x, centre_y),
        _edge_distance(xc, yc, xa, ya, xb, yb, centre_x, centre_y),
    )


@kernel
def _point_outputs(terms, j: int, step: float, support, i: int, work, per_leg) -> float:
    """Forces of the four legs at time index i into ``per_leg`` from the work rows and
    the step s; returns the sum of the outputs."""
    total = 0.0
    for leg in range(4):
        n_value = work[NORMAL, leg]
        f_value = work[FRICTION, leg] + step * work[NULL, leg]
        fy_value = work[LATERAL, leg]
        thrust_x, thrust_z = jourdain_thrusts(terms, leg, j, f_value, fy_value, n_value)
        per_leg[P_NORMAL, leg, i] = n_value
        per_leg[P_FRICTION, leg, i] = f_value
        per_leg[P_LATERAL, leg, i] = fy_value
        per_leg[P_THRUST_X, leg, i] = thrust_x
        per_leg[P_THRUST_Z, leg, i] = thrust_z
        total += n_value + f_value + fy_value + thrust_x + thrust_z
    return total


@outlined_kernel
def _resolve_point(j, i, phase, points, terms, support, robot: LegTerms, split: Split, work, per_leg) -> tuple:
    """Forces at point j of the block (time index i) into ``per_leg``;
    returns (status, stability margin, checksum).

    points: slider states (4, 6, BLOCK); terms: leg_dynamics outputs (4, N_OUTPUTS, BLOCK).
    Per-point helpers take plain arrays: writing through arrays held in a tuple
    argument is slow in numba.
    """
    status = OK
    for leg in range(4):
        leg_status = reach_status(points[leg, X, j], points[leg, Z, j], robot.geometry, leg)
        if status == OK:
            status = leg_status
    resultants = _resultants(terms, j, body_constants(robot))
    a, b, single, _ = support_roles(phase)
    legs = (a, b, single)
    n_a, n_b, n_c, collinear = _normal_forces(terms, j, legs, resultants, split.lateral)
    if collinear and status == OK:
        status = DEGENERATE_SUPPORT
    # work rows: NULL direction, FRICTION, NORMAL force, LATERAL friction (a column per leg)
    for row in range(4):
        for leg in range(4):
            work[row, leg] = 0.0
    work[NORMAL, a], work[NORMAL, b], work[NORMAL, single] = n_a, n_b, n_c
    # Friction: sum F = -R_x and sum y F = M_z leave one free direction; F = f + s null.
    _least_norm_friction(terms, j, legs, -resultants[0], resultants[5], work)
    scale = robot.total_mass * robot.g
    if split.lateral:
        _lateral_split(points, terms, j, legs, resultants, split, scale, work)
        step = 0.0
    else:
        step = _friction_ratio_step(work, support, i, scale)
    margin = _stability_margin(terms, j, legs, robot.total_mass)
    total = _point_outputs(terms, j, step, support, i, work, per_leg)
    # The sum of every output: NaN or infinite exactly when one of them is.  Tested
    # outside the kernels, where no fastmath flag can fold the test away.
    return status, margin, total + margin


# The support-phase solution: non-lateral quadratic criteria (and the normal
# forces alone).  The block loops below (_block_forces, _block_normals) run over a
# block of points that share a support phase (the support roles then fixed, LLVM
# vectorizes over the block) and, one point at a time, over a block across a phase
# change: the same code and the same bits either way.  The loop bodies call only
# small helpers: numba copies an inlined helper's whole IR once per block of it,
# so a large helper inlined into a loop costs seconds of compilation.  Written for the
# vectorizer: no inner loops (the legs are written out), no ``** 2`` (a loop in
# numba), selects instead of branches, and an unsigned output index (a signed
# one carries a negative-index fix-up).  Lateral friction and friction-ratio
# take _resolve_point.
@kernel
def support_roles(phase: int) -> tuple:
    """(a, b, single, swing) in support phase 0..3: the double-support pair a, b
    (b = a + 2), the third support leg and the swing leg."""
    a = DOUBLE_SUPPORT_FIRST[phase]
    swing = SWING_LEG[phase]
    return a, a + 2, 3 - a if swing == 1 - a else 1 - a, swing


@kernel
def _phase_uniform(phase, start: int, size: int) -> bool:
    """Whether points start..start+size-1 are all in the same support phase."""
    first = phase[start] % 4
    for i in range(start + 1, start + size):
        if phase[i] % 4 != first:
            return False
    return True


@kernel
def _leg_reach(points, geometry, j: int, leg: int) -> int:
    return reach_status(points[leg, X, j], points[leg, Z, j], geometry, leg)


@kernel
def _reach_and_support(points, terms, j: int, roles: tuple, geometry, resultants: tuple, lateral: bool):
    """(status, N_a, N_b, N_c) at point j: the first leg's non-REACHABLE
    status, else DEGENERATE_SUPPORT if the support feet are collinear, else OK."""
    a, b, single, _ = roles
    status_0, status_1 = _leg_reach(points, geometry, j, 0), _leg_reach(points, geometry, j, 1)
    status_2, status_3 = _leg_reach(points, geometry, j, 2), _leg_reach(points, geometry, j, 3)
    n_a, n_b, n_c, collinear = support_normals(_support_feet(terms, j, (a, b, single)), resultants, lateral)
    status = DEGENERATE_SUPPORT if collinear else OK
    status = status_3 if status_3 != OK else status
    status = status_2 if status_2 != OK else status
    status = status_1 if status_1 != OK else status
    status = status_0 if status_0 != OK else status
    return status, n_a, n_b, n_c


@kernel
def support_thrusts(terms, leg, j, f, n) -> tuple:
    """(F_D, F_A) of a leg with ground force (F, 0, N) by Jourdain's principle (eq 27)."""
    thrust_x = -terms[leg, dyn.Q_X, j] - f * terms[leg, dyn.FOOT_VX_PER_XD, j] - n * terms[leg, dyn.FOOT_VZ_PER_XD, j]
    thrust_z = -terms[leg, dyn.Q_Z, j] - f * terms[leg, dyn.FOOT_VX_PER_ZD, j] - n * terms[leg, dyn.FOOT_VZ_PER_ZD, j]
    return thrust_x, thrust_z


@kernel
def _role_sums(points, terms, j, leg, least_norm, null, normal, unit_weights, both) -> tuple:
    """A support leg's terms of the numerator and denominator of the criterion step s:
    with F = least_norm + s null, F_D = alpha_d + s beta_d and F_A = alpha_a + s beta_a,
    the criterion sum w_d F_D^2 + w_a F_A^2 is least at s = -numerator / denominator."""
    alpha_d, alpha_a = support_thrusts(terms, leg, j, least_norm, normal)
    beta_d = -terms[leg, dyn.FOOT_VX_PER_XD, j] * null
    beta_a = -terms[leg, dyn.FOOT_VX_PER_ZD, j] * null
    # the power criteria weigh by the squared slider rates; actuator-force, and the
    # limit at rest, by 1
    rate_x, rate_z = points[leg, XD, j], points[leg, ZD, j]  # loaded outside the selects
    w_d = 1.0 if unit_weights else rate_x * rate_x
    w_a = 1.0 if unit_weights else rate_z * rate_z
    w_a = w_a if both else 0.0
    return w_d * alpha_d * beta_d + w_a * alpha_a * beta_a, w_d * beta_d * beta_d + w_a * beta_a * beta_a


@kernel
def criterion_terms(split: Split) -> tuple:
    """The criterion as the per-point code reads it: (F_A terms and the third support
    leg count, every slider rate counts, unit weights, foot-force, w_T / w_N).  Taken
    out of ``split`` once per block: compared inside the loop, the criterion id
    becomes a switch, which LLVM cannot vectorize."""
    criterion = split.criterion
    return (
        criterion != MOTOR_POWER,
        criterion == ALL_MOTOR_POWER,
        criterion == ACTUATOR_FORCE,
        criterion == FOOT_FORCE,
        split.tangential_stiffness,
    )


@kernel
def _support_step(points, terms, j, roles, criterion: tuple, normals, least_norm, nulls) -> float:
    """s of F = least_norm + s null minimising the criterion, exactly (its minimum along s)."""
    a, b, single, _ = roles
    both, all_rates, actuator_force, foot_force, stiffness = criterion
    rate_a, rate_b = points[a, XD, j], points[b, XD, j]
    rates_squared = rate_a * rate_a + rate_b * rate_b
    x0, x1, x2, x3 = points[0, XD, j], points[1, XD, j], points[2, XD, j], points[3, XD, j]
    z0, z1, z2, z3 = points[0, ZD, j], points[1, ZD, j], points[2, ZD, j], points[3, ZD, j]
    every_rate = (x0 * x0 + z0 * z0) + (x1 * x1 + z1 * z1)
    every_rate += (x2 * x2 + z2 * z2) + (x3 * x3 + z3 * z3)
    rates_squared = rates_squared + every_rate if all_rates else rates_squared
    unit_weights = actuator_force or rates_squared <= 1e-24  # at rest: the rates vanish together
    sum_a = _role_sums(points, terms, j, a, least_norm[0], nulls[0], normals[0], unit_weights, both)
    sum_b = _role_sums(points, terms, j, b, least_norm[1], nulls[1], normals[1], unit_weights, both)
    sum_c = _role_sums(points, terms, j, single, least_norm[2], nulls[2], normals[2], unit_weights, both)
    numerator = sum_a[0] + sum_b[0] + (sum_c[0] if both else 0.0)
    denominator = sum_a[1] + sum_b[1] + (sum_c[1] if both else 0.0)
    if foot_force:  # w_N N^2 + w_T F^2 with N fixed
        numerator = stiffness * (least_norm[0] * nulls[0] + least_norm[1] * nulls[1] + least_norm[2] * nulls[2])
        denominator = stiffness * (nulls[0] * nulls[0] + nulls[1] * nulls[1] + nulls[2] * nulls[2])
    # Should a criterion leave s free, keep the least-norm friction (s = 0).
    return -numerator / denominator if denominator > 1e-30 * (1.0 + abs(numerator)) else 0.0


# The block loops take the robot and the criterion already unpacked (by
# body_constants and criterion_terms): unpacked here, the criterion id would be
# folded back into a switch inside the loop.  They store the outputs themselves:
# stores made inside an inlined helper keep LLVM from vectorizing the loop.
@block_kernel
def _block_normals(start, first, count, roles, points, terms, geometry, body, lateral, per_leg, per_point, status):
    """Points j = first..first+count-1 of the block (output index start + j), normal forces only."""
    a, b, single, swing = roles
    for j in range(first, first + count):
        i = np.uint64(start + j)
        resultants = _resultants(terms, j, body)
        status[i], n_a, n_b, n_c = _reach_and_support(points, terms, j, roles, geometry, resultants, lateral)
        per_leg[P_NORMAL, a, i] = n_a
        per_leg[P_NORMAL, b, i] = n_b
        per_leg[P_NORMAL, single, i] = n_c
        per_point[P_MARGIN, i] = 0.0
        per_point[P_CHECKSUM, i] = n_a + n_b + n_c


@block_kernel
def _block_forces(start, first, count, roles, points, terms, geometry, body, criterion, per_leg, per_point, status):
    """Points j = first..first+count-1 of the block (output index start + j), every
    output of the non-lateral quadratic criteria."""
    a, b, single, swing = roles
    for j in range(first, first + count):
        i = np.uint64(start + j)
        resultants = _resultants(terms, j, body)
        status[i], n_a, n_b, n_c = _reach_and_support(points, terms, j, roles, geometry, resultants, False)
        # Friction: sum F = -R_x and sum y F = M_z leave one free direction; F = f + s null.
        xa, ya = terms[a, dyn.FOOT_X, j], terms[a, dyn.FOOT_Y, j]
        xb, yb = terms[b, dyn.FOOT_X, j], terms[b, dyn.FOOT_Y, j]
        xc, yc = terms[single, dyn.FOOT_X, j], terms[single, dyn.FOOT_Y, j]
        least_norm = least_norm_friction(ya, yb, yc, -resultants[0], resultants[5])
        nulls = (yb - yc, yc - ya, ya - yb)
        step = _support_step(points, terms, j, roles, criterion, (n_a, n_b, n_c), least_norm, nulls)
        f_a = least_norm[0] + step * nulls[0]
        f_b = least_norm[1] + step * nulls[1]
        f_c = least_norm[2] + step * nulls[2]
        thrust_xa, thrust_za = support_thrusts(terms, a, j, f_a, n_a)
        thrust_xb, thrust_zb = support_thrusts(terms, b, j, f_b, n_b)
        thrust_xc, thrust_zc = support_thrusts(terms, single, j, f_c, n_c)
        thrust_xs, thrust_zs = support_thrusts(terms, swing, j, 0.0, 0.0)
        total_mass = body[2]
        centre_x = _leg_sum(terms, dyn.MASS_MOMENT_X, j, 0.0) / total_mass
        centre_y = _leg_sum(terms, dyn.MASS_MOMENT_Y, j, 0.0) / total_mass
        margin = min(
            min(
                _edge_distance_of(xa, ya, xb, yb, xc, yc, centre_x, centre_y),
                _edge_distance_of(xb, yb, xc, yc, xa, ya, centre_x, centre_y),
            ),
            _edge_distance_of(xc, yc, xa, ya, xb, yb, centre_x, centre_y),
        )
        per_leg[P_NORMAL, a, i] = n_a
        per_leg[P_NORMAL, b, i] = n_b
        per_leg[P_NORMAL, single, i] = n_c
        per_leg[P_FRICTION, a, i] = f_a
        per_leg[P_FRICTION, b, i] = f_b
        per_leg[P_FRICTION, single, i] = f_c
        per_leg[P_THRUST_X, a, i] = thrust_xa
        per_leg[P_THRUST_X, b, i] = thrust_xb
        per_leg[P_THRUST_X, single, i] = thrust_xc
        per_leg[P_THRUST_X, swing, i] = thrust_xs
        per_leg[P_THRUST_Z, a, i] = thrust_za
        per_leg[P_THRUST_Z, b, i] = thrust_zb
        per_leg[P_THRUST_Z, single, i] = thrust_zc
        per_leg[P_THRUST_Z, swing, i] = thrust_zs
        per_point[P_MARGIN, i] = margin
        # The sum of every output: NaN or infinite exactly when one of them is.  Tested
        # outside the kernels, where no fastmath flag can fold the test away.
        total = (
            (n_a + f_a + thrust_xa + thrust_za)
            + (n_b + f_b + thrust_xb + thrust_zb)
            + (n_c + f_c + thrust_xc + thrust_zc)
            + (thrust_xs + thrust_zs)
        )
        per_point[P_CHECKSUM, i] = total + margin


@kernel
def _same_phase(phase, start: int, size: int) -> bool:
    """Whether points start..start+size-1 are all in the same phase (index k)."""
    for i in range(start + 1, start + size):
        if phase[i] != phase[start]:
            return False
    return True


@block_kernel
def _block_sliders(start, size, k, since, laws: SliderLaws, points, scratch) -> None:
    """Slider states of points start..start+size-1, all in phase k, into points[:, :, :size]
    (slider_state's formulas, vectorized over the block).  scratch: (BLOCK,)."""
    phase = k % 4
    row = phase if laws.periodic else k
    speed, a, ratio, z0 = laws.phase_speed[row], laws.a, laws.ratio, laws.z0
    for leg in range(4):
        if phase != SWING_PHASE[leg]:
            stroke = stroke_start(leg, phase, laws)
            for j in range(size):
                x, xd, xdd = support_slider(since[np.uint64(start + j)], speed, a, ratio, stroke)
                points[leg, X, j], points[leg, XD, j], points[leg, dyn.STATE_XDD, j] = x, xd, xdd
                points[leg, Z, j], points[leg, ZD, j], points[leg, dyn.STATE_ZDD, j] = z0, 0.0, 0.0
    _block_swing(start, size, row, since, laws, points[SWING_LEG[phase]], scratch)


@block_kernel
def _block_swing(start, size, row, since, laws: SliderLaws, state, scratch) -> None:
    """The swing leg's slider states into ``state`` (6, BLOCK): swing_x_state and the
    height polynomial by Horner's rule, a coefficient at a time over the block."""
    T, table = laws.phase_T[row], laws.swing_coefficients
    if laws.swing_x_law == PAPER_SERIES:
        for j in range(size):
            x, xd, xdd = paper_series_state(table, row, since[np.uint64(start + j)], T)
            state[X, j], state[XD, j], state[dyn.STATE_XDD, j] = x, xd, xdd
    else:
        for j in range(size):
            x, xd, xdd = quintic_state(table, row, since[np.uint64(start + j)], T)
            state[X, j], state[XD, j], state[dyn.STATE_XDD, j] = x, xd, xdd
    # polynomial_state(c, since / T), in the same operations: rows Z, ZD, ZDD hold
    # the value and the two derivatives as they build up
    value, first, second = state[Z], state[ZD], state[dyn.STATE_ZDD]
    for j in range(size):
        scratch[j] = since[np.uint64(start + j)] / T
        value[j], first[j], second[j] = 0.0, 0.0, 0.0
    coefficients = laws.swing_z_polynomial
    for c in range(coefficients.shape[0] - 1, -1, -1):
        coefficient = coefficients[c]
        for j in range(size):
            u = scratch[j]
            second[j] = second[j] * u + 2.0 * first[j]
            first[j] = first[j] * u + value[j]
            value[j] = value[j] * u + coefficient
    depth, z0 = laws.swing_depth, laws.z0
    for j in range(size):
        value[j], first[j], second[j] = z0 - depth * value[j], -depth * first[j] / T, -depth * second[j] / (T * T)


@outlined_kernel
def _point_sliders(start, first, size, phase, since, laws: SliderLaws, points, support) -> None:
    """Slider states point by point, j = first..BLOCK-1 of the block at ``start`` (size
    points; the columns beyond them repeat its last point, so that the block kernels
    see no garbage)."""
    for j in range(first, BLOCK):
        i = start + min(j, size - 1)
        k, time_in_phase = phase[i], since[i]
        for leg in range(4):
            supports, x, xd, xdd, z, zd, zdd = slider_state(leg, k, time_in_phase, laws)
            support[leg, i] = supports
            points[leg, dyn.STATE_X, j] = x
            points[leg, dyn.STATE_XD, j] = xd
            points[leg, dyn.STATE_XDD, j] = xdd
            points[leg, dyn.STATE_Z, j] = z
            points[leg, dyn.STATE_ZD, j] = zd
            points[leg, dyn.STATE_ZDD, j] = zdd


@kernel
def _prepare_block(block_start, size, phase, since, laws: SliderLaws, robot: LegTerms, points, terms, scratch, support):
    """Slider states of the block's points (the columns beyond ``size`` repeat its last
    point), then the four leg kernels vectorized over the block."""
    uniform_sliders = _same_phase(phase, block_start, size)
    if uniform_sliders:
        _block_sliders(block_start, size, phase[block_start], since, laws, points, scratch)
        swing_leg = SWING_LEG[phase[block_start] % 4]
        for leg in range(4):
            for i in range(block_start, block_start + size):
                support[leg, i] = leg != swing_leg
    _point_sliders(block_start, size if uniform_sliders else 0, size, phase, since, laws, points, support)
    for leg in range(4):
        dyn.leg_dynamics_block(points[leg], robot.geometry[leg], robot.weights[leg], terms[leg])


@kernel
def _forces_blocks(block_start, size, phase, points, terms, robot, split, per_leg, per_point, status):
    """The block's points by the support-phase solution, every output: at once if they
    share a support phase, else point by point."""
    geometry, body, criterion = robot.geometry, body_constants(robot), criterion_terms(split)
    count = size if _phase_uniform(phase, block_start, size) else 1
    for first in range(0, size, count):
        roles = support_roles(phase[block_start + first] % 4)
        _block_forces(
            block_start, first, count, roles, points, terms, geometry, body, criterion, per_leg, per_point, status
        )


@kernel
def _normals_blocks(block_start, size, phase, points, terms, robot, lateral, per_leg, per_point, status):
    """The block's points by the support-phase solution, the normal forces alone."""
    geometry, body = robot.geometry, body_constants(robot)
    count = size if _phase_uniform(phase, block_start, size) else 1
    for first in range(0, size, count):
        roles = support_roles(phase[block_start + first] % 4)
        _block_normals(
            block_start, first, count, roles, points, terms, geometry, body, lateral, per_leg, per_point, status
        )


# Three compiled loops, one per kind of split, so that a first solve compiles only
# the one it runs: ``resolve_points`` for a quadratic criterion without lateral
# friction (every solve by default), ``resolve_normals`` for the normal forces
# alone (the limit speed) and ``resolve_points_general`` for any split, lateral
# friction and friction-ratio point by point.  ``loop_kind`` says which.
FORCES_LOOP, NORMALS_LOOP, GENERAL_LOOP = range(3)


@numba.extending.register_jitable
def loop_kind(split: Split) -> int:
    """FORCES_LOOP, NORMALS_LOOP or GENERAL_LOOP (plain Python when called from Python)."""
    if split.criterion == NORMAL_FORCES_ONLY:
        return NORMALS_LOOP
    return GENERAL_LOOP if split.lateral or split.criterion == FRICTION_RATIO else FORCES_LOOP


@serial_kernel
def resolve_points(
    start, stop, phase, since, laws: SliderLaws, robot: LegTerms, split: Split, per_leg, per_point, support, status
) -> None:
    """Points start..stop-1 on the calling thread, into the output tables of a
    ``Forces`` (``empty_forces``), for a FORCES_LOOP split: in blocks of BLOCK,
    slider states, the leg kernels, then the support-phase solution.

    The outputs come as plain arrays (the tables behind ``Forces``): inside a
    parallel region numba loses writes made through arrays held in a tuple.
    """
    points, terms, scratch = np.empty((4, len(dyn.STATE), BLOCK)), np.empty((4, dyn.N_OUTPUTS, BLOCK)), np.empty(BLOCK)
    for block_start in range(start, stop, BLOCK):
        size = min(BLOCK, stop - block_start)
        _prepare_block(block_start, size, phase, since, laws, robot, points, terms, scratch, support)
        _forces_blocks(block_start, size, phase, points, terms, robot, split, per_leg, per_point, status)


@serial_kernel
def resolve_normals(
    start, stop, phase, since, laws: SliderLaws, robot: LegTerms, split: Split, per_leg, per_point, support, status
) -> None:
    """resolve_points for a NORMALS_LOOP split: the normal forces alone."""
    points, terms, scratch = np.empty((4, len(dyn.STATE), BLOCK)), np.empty((4, dyn.N_OUTPUTS, BLOCK)), np.empty(BLOCK)
    for block_start in range(start, stop, BLOCK):
        size = min(BLOCK, stop - block_start)
        _prepare_block(block_start, size, phase, since, laws, robot, points, terms, scratch, support)
        _normals_blocks(block_start, size, phase, points, terms, robot, split.lateral, per_leg, per_point, status)


@serial_kernel
def resolve_points_general(
    start, stop, phase, since, laws: SliderLaws, robot: LegTerms, split: Split, per_leg, per_point, support, status
) -> None:
    """resolve_points for any split: lateral friction and friction-ratio point by point."""
    points, terms, scratch = np.empty((4, len(dyn.STATE), BLOCK)), np.empty((4, dyn.N_OUTPUTS, BLOCK)), np.empty(BLOCK)
    work = np.empty((6, 4))
    kind = loop_kind(split)
    for block_start in range(start, stop, BLOCK):
        size = min(BLOCK, stop - block_start)
        _prepare_block(block_start, size, phase, since, laws, robot, points, terms, scratch, support)
        if kind == FORCES_LOOP:
            _forces_blocks(block_start, size, phase, points, terms, robot, split, per_leg, per_point, status)
            continue
        if kind == NORMALS_LOOP:
            _normals_blocks(block_start, size, phase, points, terms, robot, split.lateral, per_leg, per_point, status)
            continue
        for j in range(size):
            i = block_start + j
            status[i], margin, checksum = _resolve_point(
                j, i, phase[i] % 4, points, terms, support, robot, split, work, per_leg
            )
            per_point[P_MARGIN, i] = margin
            per_point[P_CHECKSUM, i] = checksum


@kernel
def resolve_any(
    start, stop, phase, since, laws: SliderLaws, robot: LegTerms, split: Split, per_leg, per_point, support, status
) -> None:
    """The loop the split needs (for compiled callers; each of the three compiles with them)."""
    kind = loop_kind(split)
    if kind == FORCES_LOOP:
        resolve_points(start, stop, phase, since, laws, robot, split, per_leg, per_point, support, status)
    elif kind == NORMALS_LOOP:
        resolve_normals(start, stop, phase, since, laws, robot, split, per_leg, per_point, support, status)
    else:
        resolve_points_general(start, stop, phase, since, laws, robot, split, per_leg, per_point, support, status)
