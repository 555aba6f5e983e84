"""The solver's loops over time points and the one dispatcher that chooses among
them (``loop_kind``): a loop per kind of split, so that a first solve compiles only
the one it runs, and one for gaits with four feet down."""

from __future__ import annotations

import math

import numba
import numba.extending
import numpy as np

from quadsym.dynamics.criteria import NORMAL_FORCES_ONLY, QUADRATIC
from quadsym.dynamics.forces import (
    BLOCK,
    P_CHECKSUM,
    P_MARGIN,
    LegTerms,
    SplitTerms,
)
from quadsym.dynamics.jit import kernel, outlined_kernel, serial_kernel
from quadsym.dynamics.kernels.blocks import (
    block_forces,
    block_normals,
    forces_blocks,
    four_feet_gait,
    normals_blocks,
    prepare_block,
    resolve_point,
    support_roles,
)
from quadsym.dynamics.kernels.split_four import resolve_four_feet
from quadsym.dynamics.kernels.split_four_ratio import SCRATCH_ROWS
from quadsym.dynamics.kernels.split_three import (
    criterion_terms,
)
from quadsym.dynamics.kernels.whole_robot import body_constants
from quadsym.generated import leg_dynamics as dyn
from quadsym.model.gait import SliderLaws

# Four compiled loops, so that a first solve compiles only the one it runs:
# ``resolve_points`` for a quadratic criterion without lateral friction (every solve
# by default), ``resolve_normals`` for the normal forces alone (the limit speed),
# ``resolve_points_general`` for any split, lateral friction, friction-ratio and the
# splits inside the friction cones point by point, and ``resolve_mixed`` for a gait
# with four feet down part of the time.
# ``loop_kind`` is the one dispatcher: Python picks the loop by it (``LOOPS``), the
# compiled callers branch on it (``resolve_any``).
FORCES_LOOP, NORMALS_LOOP, GENERAL_LOOP, MIXED_LOOP = range(4)


@numba.extending.register_jitable
def loop_kind(split: SplitTerms, four_feet: bool) -> int:
    """The loop a split and a gait need: MIXED_LOOP for a gait with four feet down part
    of the time, else FORCES_LOOP, NORMALS_LOOP or GENERAL_LOOP by the split's kind
    (plain Python when called from Python)."""
    if four_feet:
        return MIXED_LOOP
    if split.criterion == NORMAL_FORCES_ONLY:
        return NORMALS_LOOP
    bounded = split.mu < math.inf  # inside the friction cones: point by point (kernels.split_three.cone_step)
    return GENERAL_LOOP if split.lateral or not QUADRATIC[split.criterion] or bounded else FORCES_LOOP


@outlined_kernel
def mixed_block(block_start, size, phase, laws: SliderLaws, points, terms, robot, split, arrays) -> None:
    """A block of a gait with four feet down part of the time, point by point: the
    four-feet split where every foot is down, else the three-feet code of the split's
    kind.  arrays: (per_leg, per_point, support, status, work, and the four-feet
    friction-ratio's scratch table)."""
    per_leg, per_point, support, status, work, scratch = arrays
    kind = loop_kind(split, False)
    geometry, body, criterion = robot.geometry, body_constants(robot), criterion_terms(split)
    for j in range(size):
        i = block_start + j
        if support[0, i] and support[1, i] and support[2, i] and support[3, i]:
            status[i] = resolve_four_feet(j, i, points, terms, robot, split, per_leg, per_point, scratch)
            continue
        swing = laws.swing_leg[phase[i] % 4]
        roles = support_roles(swing)
        if kind == FORCES_LOOP:
            block_forces(block_start, j, 1, roles, points, terms, geometry, body, criterion, per_leg, per_point, status)
        elif kind == NORMALS_LOOP:
            block_normals(
                block_start, j, 1, roles, points, terms, geometry, body, split.lateral, per_leg, per_point, status
            )
        else:
            status[i], margin, checksum = resolve_point(
                j, i, swing, points, terms, support, robot, split, work, per_leg
            )
            per_point[P_MARGIN, i] = margin
            per_point[P_CHECKSUM, i] = checksum


@serial_kernel
def resolve_points(
    start, stop, phase, since, laws: SliderLaws, robot: LegTerms, split: SplitTerms, per_leg, per_point, support, status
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
        prepare_block(block_start, size, phase, since, laws, robot, points, terms, scratch, support)
        forces_blocks(block_start, size, phase, laws.swing_leg, points, terms, robot, split, per_leg, per_point, status)


@serial_kernel
def resolve_normals(
    start, stop, phase, since, laws: SliderLaws, robot: LegTerms, split: SplitTerms, per_leg, per_point, support, status
) -> None:
    """resolve_points for a NORMALS_LOOP split: the normal forces alone."""
    points, terms, scratch = np.empty((4, len(dyn.STATE), BLOCK)), np.empty((4, dyn.N_OUTPUTS, BLOCK)), np.empty(BLOCK)
    for block_start in range(start, stop, BLOCK):
        size = min(BLOCK, stop - block_start)
        prepare_block(block_start, size, phase, since, laws, robot, points, terms, scratch, support)
        normals_blocks(
            block_start, size, phase, laws.swing_leg, points, terms, robot, split.lateral, per_leg, per_point, status
        )


@serial_kernel
def resolve_points_general(
    start, stop, phase, since, laws: SliderLaws, robot: LegTerms, split: SplitTerms, per_leg, per_point, support, status
) -> None:
    """resolve_points for any split: lateral friction and friction-ratio point by point."""
    points, terms, scratch = np.empty((4, len(dyn.STATE), BLOCK)), np.empty((4, dyn.N_OUTPUTS, BLOCK)), np.empty(BLOCK)
    work = np.empty((6, 4))
    kind = loop_kind(split, False)
    for block_start in range(start, stop, BLOCK):
        size = min(BLOCK, stop - block_start)
        prepare_block(block_start, size, phase, since, laws, robot, points, terms, scratch, support)
        if kind == FORCES_LOOP:
            forces_blocks(
                block_start, size, phase, laws.swing_leg, points, terms, robot, split, per_leg, per_point, status
            )
            continue
        if kind == NORMALS_LOOP:
            normals_blocks(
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
            status[i], margin, checksum = resolve_point(
                j, i, laws.swing_leg[phase[i] % 4], points, terms, support, robot, split, work, per_leg
            )
            per_point[P_MARGIN, i] = margin
            per_point[P_CHECKSUM, i] = checksum


@serial_kernel
def resolve_mixed(
    start, stop, phase, since, laws: SliderLaws, robot: LegTerms, split: SplitTerms, per_leg, per_point, support, status
) -> None:
    """resolve_points for a gait with four feet down part of the time (duty > 3/4), any
    split: point by point, the four-feet split where every foot is down.  A loop of its
    own, so that the paper's gait never compiles the four-feet code."""
    points, terms, scratch = np.empty((4, len(dyn.STATE), BLOCK)), np.empty((4, dyn.N_OUTPUTS, BLOCK)), np.empty(BLOCK)
    arrays = (per_leg, per_point, support, status, np.empty((6, 4)), np.empty((SCRATCH_ROWS, 8)))
    for block_start in range(start, stop, BLOCK):
        size = min(BLOCK, stop - block_start)
        prepare_block(block_start, size, phase, since, laws, robot, points, terms, scratch, support)
        mixed_block(block_start, size, phase, laws, points, terms, robot, split, arrays)


@kernel
def resolve_three(
    start, stop, phase, since, laws: SliderLaws, robot: LegTerms, split: SplitTerms, per_leg, per_point, support, status
) -> None:
    """The loop the split needs for a gait with three feet down at every instant."""
    kind = loop_kind(split, False)
    if kind == FORCES_LOOP:
        resolve_points(start, stop, phase, since, laws, robot, split, per_leg, per_point, support, status)
    elif kind == NORMALS_LOOP:
        resolve_normals(start, stop, phase, since, laws, robot, split, per_leg, per_point, support, status)
    else:
        resolve_points_general(start, stop, phase, since, laws, robot, split, per_leg, per_point, support, status)


@kernel
def resolve_any(
    start, stop, phase, since, laws: SliderLaws, robot: LegTerms, split: SplitTerms, per_leg, per_point, support, status
) -> None:
    """The loop the gait and split need (for compiled callers; each of the four compiles with them)."""
    if loop_kind(split, four_feet_gait(laws)) == MIXED_LOOP:
        resolve_mixed(start, stop, phase, since, laws, robot, split, per_leg, per_point, support, status)
    else:
        resolve_three(start, stop, phase, since, laws, robot, split, per_leg, per_point, support, status)


# The loops by kind, for Python callers (engine.resolve): index with loop_kind.
LOOPS = (resolve_points, resolve_normals, resolve_points_general, resolve_mixed)
