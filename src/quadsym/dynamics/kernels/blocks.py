"""The force solution at a block of points (docs/model.md, "Dynamics" and "Friction
split"); the loops over blocks are in ``loops``.

At every time point:
1. each leg's slider state comes from the gait laws (``sliders.slider_state``, or
   vectorized over a block here);
2. the generated ``leg_dynamics`` kernel gives the leg's inertia-plus-gravity
   resultant and moment about C and its Jourdain generalized forces;
3. the whole-robot equations give the normal forces of the support feet and the
   friction up to the direction they leave free (``whole_robot``), which the
   criterion fixes (``split_three``: three feet down);
4. the motor forces follow from Jourdain's principle for every leg (``whole_robot``).

What the loops take and give (``LegTerms``, ``SplitTerms``, ``Forces``) is in ``forces``;
the rules the kernels follow are in ``NUMBA.md``.
"""

from __future__ import annotations

import numpy as np

from quadsym.dynamics.criteria import OBJECTIVE, RATIO
from quadsym.dynamics.forces import (
    BLOCK,
    FRICTION,
    LATERAL,
    NORMAL,
    NULL,
    P_CHECKSUM,
    P_FRICTION,
    P_MARGIN,
    P_NORMAL,
    P_THRUST_X,
    P_THRUST_Z,
    XD,
    ZD,
    LegTerms,
    SplitTerms,
    X,
    Z,
)
from quadsym.dynamics.jit import block_kernel, kernel, outlined_kernel
from quadsym.dynamics.kernels.cone_lateral import three_feet_pyramids
from quadsym.dynamics.kernels.reach import reach_status
from quadsym.dynamics.kernels.sliders import (
    landed,
    paper_series_state,
    quintic_state,
    slider_state,
    store_slider_rows,
    stroke_start,
    support_slider,
    swing_slider_height,
)
from quadsym.dynamics.kernels.split_three import (
    cone_step,
    criterion_terms,
    friction_ratio_step,
    lateral_split,
    least_norm_friction,
    store_least_norm_friction,
    support_step,
)
from quadsym.dynamics.kernels.whole_robot import (
    body_constants,
    edge_distance_of,
    leg_sum,
    normal_forces,
    robot_resultants,
    store_leg_forces,
    support_feet,
    support_normals,
    support_roles,
    support_thrusts,
    triangle_margin,
)
from quadsym.dynamics.status import DEGENERATE_SUPPORT, OK
from quadsym.generated import leg_dynamics as dyn
from quadsym.model.gait import SliderLaws
from quadsym.model.swing import PAPER_SERIES


@kernel
def point_outputs(terms, j: int, step: float, support, i: int, work, per_leg) -> float:
    """Forces of the four legs at time index i into ``per_leg`` from the work rows and
    the step s; returns the sum of the outputs."""
    total = 0.0
    for leg in range(4):
        f_value = work[FRICTION, leg] + step * work[NULL, leg]
        total += store_leg_forces(terms, j, i, leg, work[NORMAL, leg], f_value, work[LATERAL, leg], per_leg)
    return total


@outlined_kernel
def resolve_point(j, i, swing, points, terms, support, robot: LegTerms, split: SplitTerms, work, per_leg) -> tuple:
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
    resultants = robot_resultants(terms, j, body_constants(robot))
    a, b, single, _ = support_roles(swing)
    legs = (a, b, single)
    n_a, n_b, n_c, collinear = normal_forces(terms, j, legs, resultants, split.lateral)
    if collinear and status == OK:
        status = DEGENERATE_SUPPORT
    # work rows: NULL direction, FRICTION, NORMAL force, LATERAL friction (a column per leg)
    for row in range(4):
        for leg in range(4):
            work[row, leg] = 0.0
    work[NORMAL, a], work[NORMAL, b], work[NORMAL, single] = n_a, n_b, n_c
    # Friction: sum F = -R_x and sum y F = M_z leave one free direction; F = f + s null.
    store_least_norm_friction(terms, j, legs, -resultants[0], resultants[5], work)
    scale = robot.total_mass * robot.g
    if split.lateral:
        lateral_split(points, terms, j, legs, resultants, split, scale, work)
        if split.mu < np.inf:
            three_feet_pyramids(terms, j, legs, resultants, split, scale, work)
        step = 0.0
    elif OBJECTIVE[split.criterion] == RATIO:
        step = friction_ratio_step(work, support, i, scale)
    else:  # a quadratic criterion inside the friction cones (without mu the block loops take it)
        step = cone_step(points, terms, j, (a, b, single, swing), split, work, support, i, scale)
    margin = triangle_margin(terms, j, legs, robot.total_mass)
    total = point_outputs(terms, j, step, support, i, work, per_leg)
    # The sum of every output: NaN or infinite exactly when one of them is.  Tested
    # outside the kernels, where no fastmath flag can fold the test away.
    return status, margin, total + margin


@kernel
def phase_uniform(phase, start: int, size: int) -> bool:
    """Whether points start..start+size-1 are all in the same support phase."""
    first = phase[start] % 4
    for i in range(start + 1, start + size):
        if phase[i] % 4 != first:
            return False
    return True


@kernel
def leg_reach(points, geometry, j: int, leg: int) -> int:
    return reach_status(points[leg, X, j], points[leg, Z, j], geometry, leg)


@kernel
def reach_and_support(points, terms, j: int, roles: tuple, geometry, resultants: tuple, lateral: bool):
    """(status, N_a, N_b, N_c) at point j: the first leg's non-REACHABLE
    status, else DEGENERATE_SUPPORT if the support feet are collinear, else OK."""
    a, b, single, _ = roles
    status_0, status_1 = leg_reach(points, geometry, j, 0), leg_reach(points, geometry, j, 1)
    status_2, status_3 = leg_reach(points, geometry, j, 2), leg_reach(points, geometry, j, 3)
    n_a, n_b, n_c, collinear = support_normals(support_feet(terms, j, (a, b, single)), resultants, lateral)
    status = DEGENERATE_SUPPORT if collinear else OK
    status = status_3 if status_3 != OK else status
    status = status_2 if status_2 != OK else status
    status = status_1 if status_1 != OK else status
    status = status_0 if status_0 != OK else status
    return status, n_a, n_b, n_c


# The support-phase solution: non-lateral quadratic criteria (and the normal
# forces alone).  The block loops below (block_forces, block_normals) run over a
# block of points that share a support phase (the support roles then fixed, LLVM
# vectorizes over the block) and, one point at a time, over a block across a phase
# change: the same code and the same bits either way.  The loop bodies call only
# small helpers: numba copies an inlined helper's whole IR once per block of it,
# so a large helper inlined into a loop costs seconds of compilation.  Written for the
# vectorizer: no inner loops (the legs are written out), no ``** 2`` (a loop in
# numba), selects instead of branches, and an unsigned output index (a signed
# one carries a negative-index fix-up).  Lateral friction and friction-ratio
# take resolve_point.
# The block loops take the robot and the criterion already unpacked (by
# body_constants and criterion_terms): unpacked here, the criterion id would be
# folded back into a switch inside the loop.  They store the outputs themselves:
# stores made inside an inlined helper keep LLVM from vectorizing the loop.
@block_kernel
def block_normals(start, first, count, roles, points, terms, geometry, body, lateral, per_leg, per_point, status):
    """Points j = first..first+count-1 of the block (output index start + j), normal forces only."""
    a, b, single, swing = roles
    for j in range(first, first + count):
        i = np.uint64(start + j)
        resultants = robot_resultants(terms, j, body)
        status[i], n_a, n_b, n_c = reach_and_support(points, terms, j, roles, geometry, resultants, lateral)
        per_leg[P_NORMAL, a, i] = n_a
        per_leg[P_NORMAL, b, i] = n_b
        per_leg[P_NORMAL, single, i] = n_c
        per_point[P_MARGIN, i] = 0.0
        per_point[P_CHECKSUM, i] = n_a + n_b + n_c


@block_kernel
def block_forces(start, first, count, roles, points, terms, geometry, body, criterion, per_leg, per_point, status):
    """Points j = first..first+count-1 of the block (output index start + j), every
    output of the non-lateral quadratic criteria."""
    a, b, single, swing = roles
    for j in range(first, first + count):
        i = np.uint64(start + j)
        resultants = robot_resultants(terms, j, body)
        status[i], n_a, n_b, n_c = reach_and_support(points, terms, j, roles, geometry, resultants, False)
        # Friction: sum F = -R_x and sum y F = M_z leave one free direction; F = f + s null.
        xa, ya = terms[a, dyn.FOOT_X, j], terms[a, dyn.FOOT_Y, j]
        xb, yb = terms[b, dyn.FOOT_X, j], terms[b, dyn.FOOT_Y, j]
        xc, yc = terms[single, dyn.FOOT_X, j], terms[single, dyn.FOOT_Y, j]
        least_norm = least_norm_friction(ya, yb, yc, -resultants[0], resultants[5])
        nulls = (yb - yc, yc - ya, ya - yb)
        step = support_step(points, terms, j, roles, criterion, (n_a, n_b, n_c), least_norm, nulls)
        f_a = least_norm[0] + step * nulls[0]
        f_b = least_norm[1] + step * nulls[1]
        f_c = least_norm[2] + step * nulls[2]
        thrust_xa, thrust_za = support_thrusts(terms, a, j, f_a, 0.0, n_a)
        thrust_xb, thrust_zb = support_thrusts(terms, b, j, f_b, 0.0, n_b)
        thrust_xc, thrust_zc = support_thrusts(terms, single, j, f_c, 0.0, n_c)
        thrust_xs, thrust_zs = support_thrusts(terms, swing, j, 0.0, 0.0, 0.0)
        total_mass = body[2]
        centre_x = leg_sum(terms, dyn.MASS_MOMENT_X, j, 0.0) / total_mass
        centre_y = leg_sum(terms, dyn.MASS_MOMENT_Y, j, 0.0) / total_mass
        margin = min(
            min(
                edge_distance_of(xa, ya, xb, yb, xc, yc, centre_x, centre_y),
                edge_distance_of(xb, yb, xc, yc, xa, ya, centre_x, centre_y),
            ),
            edge_distance_of(xc, yc, xa, ya, xb, yb, centre_x, centre_y),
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
def same_phase(phase, start: int, size: int) -> bool:
    """Whether points start..start+size-1 are all in the same phase (index k)."""
    for i in range(start + 1, start + size):
        if phase[i] != phase[start]:
            return False
    return True


@block_kernel
def block_sliders(start, size, k, since, laws: SliderLaws, points, scratch) -> None:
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
    block_swing(start, size, row, since, laws, points[laws.swing_leg[phase]], scratch)


@block_kernel
def block_swing(start, size, row, since, laws: SliderLaws, state, scratch) -> None:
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
def point_sliders(start, first, size, phase, since, laws: SliderLaws, points, support) -> None:
    """Slider states point by point, j = first..BLOCK-1 of the block at ``start`` (size
    points; the columns beyond them repeat its last point, so that the block kernels
    see no garbage)."""
    for j in range(first, BLOCK):
        i = start + min(j, size - 1)
        k, time_in_phase = phase[i], since[i]
        for leg in range(4):
            support[leg, i] = store_slider_rows(slider_state(leg, k, time_in_phase, laws), points, j, leg)


@kernel
def four_feet_gait(laws: SliderLaws) -> bool:
    """Whether the swings leave part of each phase with four feet down (duty > 3/4)."""
    return laws.swing_T[0] < laws.phase_T[0]


@kernel
def all_swinging(start, size, phase, since, laws: SliderLaws) -> bool:
    """Whether the phase's swing leg is in the air at every point of the block (one phase)."""
    row = phase[start] % 4 if laws.periodic else phase[start]
    for i in range(start, start + size):
        if landed(row, since[i], laws):
            return False
    return True


@kernel
def prepare_sliders(block_start, size, phase, since, laws: SliderLaws, points, scratch, support):
    """Slider states and support flags of the block's points (the columns beyond
    ``size`` repeat its last point): vectorized where they share a phase."""
    uniform_sliders = same_phase(phase, block_start, size)
    if uniform_sliders and four_feet_gait(laws):
        uniform_sliders = all_swinging(block_start, size, phase, since, laws)
    if uniform_sliders:
        block_sliders(block_start, size, phase[block_start], since, laws, points, scratch)
        swing_leg = laws.swing_leg[phase[block_start] % 4]
        for leg in range(4):
            for i in range(block_start, block_start + size):
                support[leg, i] = leg != swing_leg
    point_sliders(block_start, size if uniform_sliders else 0, size, phase, since, laws, points, support)


@kernel
def prepare_block(block_start, size, phase, since, laws: SliderLaws, robot: LegTerms, points, terms, scratch, support):
    """Slider states of the block's points (``prepare_sliders``), then the four leg
    kernels vectorized over the block."""
    prepare_sliders(block_start, size, phase, since, laws, points, scratch, support)
    for leg in range(4):
        dyn.leg_dynamics_block(points[leg], robot.geometry[leg], robot.weights[leg], terms[leg])


@kernel
def forces_blocks(block_start, size, phase, swing_leg, points, terms, robot, split, per_leg, per_point, status):
    """The block's points by the support-phase solution, every output: at once if they
    share a support phase, else point by point.  swing_leg: the leg swinging in each phase."""
    geometry, body, criterion = robot.geometry, body_constants(robot), criterion_terms(split)
    count = size if phase_uniform(phase, block_start, size) else 1
    for first in range(0, size, count):
        roles = support_roles(swing_leg[phase[block_start + first] % 4])
        block_forces(
            block_start, first, count, roles, points, terms, geometry, body, criterion, per_leg, per_point, status
        )


@kernel
def normals_blocks(block_start, size, phase, swing_leg, points, terms, robot, lateral, per_leg, per_point, status):
    """The block's points by the support-phase solution, the normal forces alone."""
    geometry, body = robot.geometry, body_constants(robot)
    count = size if phase_uniform(phase, block_start, size) else 1
    for first in range(0, size, count):
        roles = support_roles(swing_leg[phase[block_start + first] % 4])
        block_normals(
            block_start, first, count, roles, points, terms, geometry, body, lateral, per_leg, per_point, status
        )
