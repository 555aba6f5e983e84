"""The force solution's loops (docs/model.md, "Dynamics" and "Friction split").

At every time point:
1. each leg's slider state comes from the gait laws (``sliders.slider_state``, or
   vectorized over a block here);
2. the generated ``leg_dynamics`` kernel gives the leg's inertia-plus-gravity
   resultant and moment about C and its Jourdain generalized forces;
3. the whole-robot equations give the normal forces of the support feet and the
   friction up to the direction they leave free (``whole_robot``), which the
   criterion fixes (``split_three``: three feet down);
4. the motor forces follow from Jourdain's principle for every leg (``whole_robot``).

What the loops take and give (``LegTerms``, ``Split``, ``Forces``) is in ``forces``;
the rules the kernels follow are in ``NUMBA.md``.
"""

from __future__ import annotations

import numba
import numba.extending
import numpy as np

from quadsym.dynamics._jit import block_kernel, kernel, outlined_kernel, serial_kernel
from quadsym.dynamics.criteria import NORMAL_FORCES_ONLY, QUADRATIC
from quadsym.dynamics.forces import (
    BLOCK,
    DEGENERATE_SUPPORT,
    FRICTION,
    LATERAL,
    NORMAL,
    NULL,
    OK,
    P_CHECKSUM,
    P_FRICTION,
    P_LATERAL,
    P_MARGIN,
    P_NORMAL,
    P_THRUST_X,
    P_THRUST_Z,
    XD,
    ZD,
    LegTerms,
    Split,
    X,
    Z,
)
from quadsym.dynamics.sliders import (
    landed,
    paper_series_state,
    quintic_state,
    slider_state,
    store_slider_rows,
    stroke_start,
    support_slider,
    swing_slider_height,
)
from quadsym.dynamics.split_four import resolve_four_feet
from quadsym.dynamics.split_three import (
    _friction_ratio_step,
    _lateral_split,
    _least_norm_friction,
    _support_step,
    criterion_terms,
    least_norm_friction,
)
from quadsym.dynamics.validation import reach_status
from quadsym.dynamics.whole_robot import (
    _edge_distance_of,
    _leg_sum,
    _normal_forces,
    _resultants,
    _stability_margin,
    _support_feet,
    body_constants,
    jourdain_thrusts,
    support_normals,
    support_roles,
    support_thrusts,
)
from quadsym.generated import leg_dynamics as dyn
from quadsym.model.gait import SliderLaws
from quadsym.model.swing import PAPER_SERIES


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
def _resolve_point(j, i, swing, points, terms, support, robot: LegTerms, split: Split, work, per_leg) -> tuple:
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
    a, b, single, _ = support_roles(swing)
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
        thrust_xa, thrust_za = support_thrusts(terms, a, j, f_a, 0.0, n_a)
        thrust_xb, thrust_zb = support_thrusts(terms, b, j, f_b, 0.0, n_b)
        thrust_xc, thrust_zc = support_thrusts(terms, single, j, f_c, 0.0, n_c)
        thrust_xs, thrust_zs = support_thrusts(terms, swing, j, 0.0, 0.0, 0.0)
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
        if phase != laws.swing_phase[leg]:
            stroke = stroke_start(leg, phase, laws)
            for j in range(size):
                x, xd, xdd = support_slider(since[np.uint64(start + j)], speed, a, ratio, stroke)
                points[leg, X, j], points[leg, XD, j], points[leg, dyn.STATE_XDD, j] = x, xd, xdd
                points[leg, Z, j], points[leg, ZD, j], points[leg, dyn.STATE_ZDD, j] = z0, 0.0, 0.0
    _block_swing(start, size, row, since, laws, points[laws.swing_leg[phase]], scratch)


@block_kernel
def _block_swing(start, size, row, since, laws: SliderLaws, state, scratch) -> None:
    """The swing leg's slider states into ``state`` (6, BLOCK): swing_x_state and the
    height polynomial by Horner's rule, a coefficient at a time over the block."""
    T, table = laws.swing_T[row], laws.swing_coefficients
    if laws.swing_x_law == PAPER_SERIES:
        for j in range(size):
            x, xd, xdd = paper_series_state(table, row, since[np.uint64(start + j)], T)
            state[X, j], state[XD, j], state[dyn.STATE_XDD, j] = x, xd, xdd
    else:
        for j in range(size):
            x, xd, xdd = quintic_state(table, row, since[np.uint64(start + j)], T)
            state[X, j], state[XD, j], state[dyn.STATE_XDD, j] = x, xd, xdd
    # polynomial_state(c, since / T) a coefficient at a time over the block (the loop
    # over points innermost, so that it vectorizes): rows Z, ZD, ZDD hold the value
    # and the two derivatives as they build up
    value, first, second = state[Z], state[ZD], state[dyn.STATE_ZDD]
    for j in range(size):
        scratch[j] = since[np.uint64(start + j)] / T
        value[j], first[j], second[j] = 0.0, 0.0, 0.0
    coefficients = laws.swing_z_polynomial
    for c in range(coefficients.shape[0] - 1, -1, -1):
        coefficient = coefficients[c]
        for j in range(size):
            # sliders.horner_step written out: through the inlined helper LLVM fuses
            # the vector loop's multiply-adds differently (last-bit changes in the
            # forces); test_solve checks that the block and point paths agree
            u = scratch[j]
            second[j] = second[j] * u + 2.0 * first[j]
            first[j] = first[j] * u + value[j]
            value[j] = value[j] * u + coefficient
    depth, z0 = laws.swing_depth, laws.z0
    for j in range(size):
        value[j], first[j], second[j] = swing_slider_height(value[j], first[j], second[j], depth, z0, T)


@outlined_kernel
def _point_sliders(start, first, size, phase, since, laws: SliderLaws, points, support) -> None:
    """Slider states point by point, j = first..BLOCK-1 of the block at ``start`` (size
    points; the columns beyond them repeat its last point, so that the block kernels
    see no garbage)."""
    for j in range(first, BLOCK):
        i = start + min(j, size - 1)
        k, time_in_phase = phase[i], since[i]
        for leg in range(4):
            support[leg, i] = store_slider_rows(slider_state(leg, k, time_in_phase, laws), points, j, leg)


@kernel
def _four_feet_gait(laws: SliderLaws) -> bool:
    """Whether the swings leave part of each phase with four feet down (duty > 3/4)."""
    return laws.swing_T[0] < laws.phase_T[0]


@kernel
def _all_swinging(start, size, phase, since, laws: SliderLaws) -> bool:
    """Whether the phase's swing leg is in the air at every point of the block (one phase)."""
    row = phase[start] % 4 if laws.periodic else phase[start]
    for i in range(start, start + size):
        if landed(row, since[i], laws):
            return False
    return True


@kernel
def _prepare_block(block_start, size, phase, since, laws: SliderLaws, robot: LegTerms, points, terms, scratch, support):
    """Slider states of the block's points (the columns beyond ``size`` repeat its last
    point), then the four leg kernels vectorized over the block."""
    uniform_sliders = _same_phase(phase, block_start, size)
    if uniform_sliders and _four_feet_gait(laws):
        uniform_sliders = _all_swinging(block_start, size, phase, since, laws)
    if uniform_sliders:
        _block_sliders(block_start, size, phase[block_start], since, laws, points, scratch)
        swing_leg = laws.swing_leg[phase[block_start] % 4]
        for leg in range(4):
            for i in range(block_start, block_start + size):
                support[leg, i] = leg != swing_leg
    _point_sliders(block_start, size if uniform_sliders else 0, size, phase, since, laws, points, support)
    for leg in range(4):
        dyn.leg_dynamics_block(points[leg], robot.geometry[leg], robot.weights[leg], terms[leg])


@kernel
def _forces_blocks(block_start, size, phase, swing_leg, points, terms, robot, split, per_leg, per_point, status):
    """The block's points by the support-phase solution, every output: at once if they
    share a support phase, else point by point.  swing_leg: the leg swinging in each phase."""
    geometry, body, criterion = robot.geometry, body_constants(robot), criterion_terms(split)
    count = size if _phase_uniform(phase, block_start, size) else 1
    for first in range(0, size, count):
        roles = support_roles(swing_leg[phase[block_start + first] % 4])
        _block_forces(
            block_start, first, count, roles, points, terms, geometry, body, criterion, per_leg, per_point, status
        )


@kernel
def _normals_blocks(block_start, size, phase, swing_leg, points, terms, robot, lateral, per_leg, per_point, status):
    """The block's points by the support-phase solution, the normal forces alone."""
    geometry, body = robot.geometry, body_constants(robot)
    count = size if _phase_uniform(phase, block_start, size) else 1
    for first in range(0, size, count):
        roles = support_roles(swing_leg[phase[block_start + first] % 4])
        _block_normals(
            block_start, first, count, roles, points, terms, geometry, body, lateral, per_leg, per_point, status
        )


# Three compiled loops, one per kind of split, so that a first solve compiles only
# the one it runs: ``resolve_points`` for a quadratic criterion without lateral
# friction (every solve by default), ``resolve_normals`` for the normal forces
# alone (the limit speed) and ``resolve_points_general`` for any split, lateral
# friction and friction-ratio point by point.  ``loop_kind`` says which.  A gait
# with four feet down part of the time takes a fourth, ``resolve_mixed``.
FORCES_LOOP, NORMALS_LOOP, GENERAL_LOOP = range(3)


@numba.extending.register_jitable
def loop_kind(split: Split) -> int:
    """FORCES_LOOP, NORMALS_LOOP or GENERAL_LOOP (plain Python when called from Python)."""
    if split.criterion == NORMAL_FORCES_ONLY:
        return NORMALS_LOOP
    return GENERAL_LOOP if split.lateral or not QUADRATIC[split.criterion] else FORCES_LOOP


@outlined_kernel
def _mixed_block(block_start, size, phase, laws: SliderLaws, points, terms, robot, split, arrays) -> None:
    """A block of a gait with four feet down part of the time, point by point: the
    four-feet split where every foot is down, else the three-feet code of the split's
    kind.  arrays: (per_leg, per_point, support, status, work)."""
    per_leg, per_point, support, status, work = arrays
    kind = loop_kind(split)
    geometry, body, criterion = robot.geometry, body_constants(robot), criterion_terms(split)
    for j in range(size):
        i = block_start + j
        if support[0, i] and support[1, i] and support[2, i] and support[3, i]:
            status[i] = resolve_four_feet(j, i, points, terms, robot, split, per_leg, per_point)
            continue
        swing = laws.swing_leg[phase[i] % 4]
        roles = support_roles(swing)
        if kind == FORCES_LOOP:
            _block_forces(
                block_start, j, 1, roles, points, terms, geometry, body, criterion, per_leg, per_point, status
            )
        elif kind == NORMALS_LOOP:
            _block_normals(
                block_start, j, 1, roles, points, terms, geometry, body, split.lateral, per_leg, per_point, status
            )
        else:
            status[i], margin, checksum = _resolve_point(
                j, i, swing, points, terms, support, robot, split, work, per_leg
            )
            per_point[P_MARGIN, i] = margin
            per_point[P_CHECKSUM, i] = checksum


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
        _forces_blocks(
            block_start, size, phase, laws.swing_leg, points, terms, robot, split, per_leg, per_point, status
        )


@serial_kernel
def resolve_normals(
    start, stop, phase, since, laws: SliderLaws, robot: LegTerms, split: Split, per_leg, per_point, support, status
) -> None:
    """resolve_points for a NORMALS_LOOP split: the normal forces alone."""
    points, terms, scratch = np.empty((4, len(dyn.STATE), BLOCK)), np.empty((4, dyn.N_OUTPUTS, BLOCK)), np.empty(BLOCK)
    for block_start in range(start, stop, BLOCK):
        size = min(BLOCK, stop - block_start)
        _prepare_block(block_start, size, phase, since, laws, robot, points, terms, scratch, support)
        _normals_blocks(
            block_start, size, phase, laws.swing_leg, points, terms, robot, split.lateral, per_leg, per_point, status
        )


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
            _forces_blocks(
                block_start, size, phase, laws.swing_leg, points, terms, robot, split, per_leg, per_point, status
            )
            continue
        if kind == NORMALS_LOOP:
            _normals_blocks(
                block_start,
                size,
                phase,
                laws.swing_leg,
                points,
                terms,
                robot,
                split.lateral,
                per_leg,
                per_point,
                status,
            )
            continue
        for j in range(size):
            i = block_start + j
            status[i], margin, checksum = _resolve_point(
                j, i, laws.swing_leg[phase[i] % 4], points, terms, support, robot, split, work, per_leg
            )
            per_point[P_MARGIN, i] = margin
            per_point[P_CHECKSUM, i] = checksum


@serial_kernel
def resolve_mixed(
    start, stop, phase, since, laws: SliderLaws, robot: LegTerms, split: Split, per_leg, per_point, support, status
) -> None:
    """resolve_points for a gait with four feet down part of the time (duty > 3/4), any
    split: point by point, the four-feet split where every foot is down.  A loop of its
    own, so that the paper's gait never compiles the four-feet code."""
    points, terms, scratch = np.empty((4, len(dyn.STATE), BLOCK)), np.empty((4, dyn.N_OUTPUTS, BLOCK)), np.empty(BLOCK)
    arrays = (per_leg, per_point, support, status, np.empty((6, 4)))
    for block_start in range(start, stop, BLOCK):
        size = min(BLOCK, stop - block_start)
        _prepare_block(block_start, size, phase, since, laws, robot, points, terms, scratch, support)
        _mixed_block(block_start, size, phase, laws, points, terms, robot, split, arrays)


@kernel
def resolve_three(
    start, stop, phase, since, laws: SliderLaws, robot: LegTerms, split: Split, per_leg, per_point, support, status
) -> None:
    """The loop the split needs for a gait with three feet down at every instant."""
    kind = loop_kind(split)
    if kind == FORCES_LOOP:
        resolve_points(start, stop, phase, since, laws, robot, split, per_leg, per_point, support, status)
    elif kind == NORMALS_LOOP:
        resolve_normals(start, stop, phase, since, laws, robot, split, per_leg, per_point, support, status)
    else:
        resolve_points_general(start, stop, phase, since, laws, robot, split, per_leg, per_point, support, status)


@kernel
def resolve_any(
    start, stop, phase, since, laws: SliderLaws, robot: LegTerms, split: Split, per_leg, per_point, support, status
) -> None:
    """The loop the gait and split need (for compiled callers; each of the four compiles with them)."""
    if _four_feet_gait(laws):
        resolve_mixed(start, stop, phase, since, laws, robot, split, per_leg, per_point, support, status)
    else:
        resolve_three(start, stop, phase, since, laws, robot, split, per_leg, per_point, support, status)
