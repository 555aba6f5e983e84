"""The motion kernels over grids of time points: slider states, support flags, the
legs' kinematics and poses (the wrappers are in ``dynamics.kinematics``)."""

from __future__ import annotations

import numba

from quadsym.dynamics.jit import kernel, outlined_kernel, parallel_kernel
from quadsym.dynamics.kernels.sliders import phase_of, slider_state, store_slider_rows
from quadsym.generated import leg_dynamics as dyn
from quadsym.generated import leg_kinematics as kin
from quadsym.generated import leg_pose as pose

# Points per task of the pose loop: a block long enough to vectorize, short enough to share.
POSE_CHUNK = 4096


@kernel
def store_state(state, states, i, leg) -> bool:
    """A slider_state into states[i, leg] (layout leg_dynamics.STATE); its support flag."""
    supports, x, xd, xdd, z, zd, zdd = state
    states[i, leg, dyn.STATE_X] = x
    states[i, leg, dyn.STATE_XD] = xd
    states[i, leg, dyn.STATE_XDD] = xdd
    states[i, leg, dyn.STATE_Z] = z
    states[i, leg, dyn.STATE_ZD] = zd
    states[i, leg, dyn.STATE_ZDD] = zdd
    return supports


@parallel_kernel
def slider_grid(t, laws, states, support, phase):
    for i in numba.prange(t.shape[0]):
        k, since = phase_of(t[i], laws)
        phase[i] = k % 4
        for leg in range(4):
            support[i, leg] = store_state(slider_state(leg, k, since, laws), states, i, leg)


# Serial: called once per sweep case on about 1e3 points, where a parallel region
# costs more than it saves (and stalls on a busy machine).
@outlined_kernel
def slider_points(k, since, laws, states, support):
    for i in range(k.shape[0]):
        for leg in range(4):
            support[i, leg] = store_state(slider_state(leg, k[i], since[i], laws), states, i, leg)


@parallel_kernel
def kinematics_grid(states, geometry, out):
    for i in numba.prange(states.shape[0]):
        for leg in range(4):
            kin.leg_kinematics(states[i, leg], geometry[leg], out[i, leg])


@parallel_kernel
def slider_rows_grid(t, laws, rows):
    for i in numba.prange(t.shape[0]):
        k, since = phase_of(t[i], laws)
        for leg in range(4):
            store_slider_rows(slider_state(leg, k, since, laws), rows, i, leg)


@parallel_kernel
def pose_grid(rows, geometry, out):
    n = rows.shape[2]
    for chunk in numba.prange((n + POSE_CHUNK - 1) // POSE_CHUNK):
        start = chunk * POSE_CHUNK
        stop = min(start + POSE_CHUNK, n)
        for leg in range(4):
            pose.leg_pose_block(rows[leg, :, start:stop], geometry[leg], out[leg, :, start:stop])
