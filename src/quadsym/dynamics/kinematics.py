"""Slider states and leg kinematics over a time grid (numba loops)."""

from __future__ import annotations

import numba
import numpy as np

from quadsym.dynamics._jit import kernel, outlined_kernel, parallel_kernel
from quadsym.dynamics.legs import leg_arrays
from quadsym.dynamics.sliders import phase_of, slider_state, store_slider_rows
from quadsym.generated import leg_dynamics as dyn
from quadsym.generated import leg_kinematics as kin
from quadsym.generated import leg_pose as pose
from quadsym.model.gait import Schedule
from quadsym.model.robot import Robot


@kernel
def _store(state, states, i, leg) -> bool:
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
def _slider_grid(t, laws, states, support, phase):
    for i in numba.prange(t.shape[0]):
        k, since = phase_of(t[i], laws)
        phase[i] = k % 4
        for leg in range(4):
            support[i, leg] = _store(slider_state(leg, k, since, laws), states, i, leg)


# Serial: called once per sweep case on about 1e3 points, where a parallel region
# costs more than it saves (and stalls on a busy machine).
@outlined_kernel
def _slider_points(k, since, laws, states, support):
    for i in range(k.shape[0]):
        for leg in range(4):
            support[i, leg] = _store(slider_state(leg, k[i], since[i], laws), states, i, leg)


@parallel_kernel
def _kinematics_grid(states, geometry, out):
    for i in numba.prange(states.shape[0]):
        for leg in range(4):
            kin.leg_kinematics(states[i, leg], geometry[leg], out[i, leg])


def slider_states_at(plan: Schedule, k: np.ndarray, since: np.ndarray):
    """(states (n, 4, 6), support (n, 4)) at points given as (phase index k, time since it started)."""
    n = k.shape[0]
    states = np.empty((n, 4, 6))
    support = np.empty((n, 4), dtype=np.bool_)
    _slider_points(
        np.ascontiguousarray(k, dtype=np.int64),
        np.ascontiguousarray(since, dtype=np.float64),
        plan.laws,
        states,
        support,
    )
    return states, support


def slider_states(plan: Schedule, t: np.ndarray):
    """(states (n, 4, 6), support (n, 4), phase 0..3 (n,)) for the time points t."""
    n = t.shape[0]
    states = np.empty((n, 4, 6))
    support = np.empty((n, 4), dtype=np.bool_)
    phase = np.empty(n, dtype=np.int64)
    _slider_grid(t, plan.laws, states, support, phase)
    return states, support, phase


def leg_kinematics_grid(robot: Robot, states: np.ndarray) -> dict:
    """Generated leg kinematics for slider states (n, 4, 6): name -> array (4, n)."""
    out = np.empty((states.shape[0], 4, kin.N_OUTPUTS))
    _kinematics_grid(states, leg_arrays(robot, kin.GEOMETRY), out)
    return {name: np.ascontiguousarray(out[:, :, index].T) for index, name in enumerate(kin.OUTPUTS)}


@parallel_kernel
def _slider_rows(t, laws, rows):
    for i in numba.prange(t.shape[0]):
        k, since = phase_of(t[i], laws)
        for leg in range(4):
            store_slider_rows(slider_state(leg, k, since, laws), rows, i, leg)


# Points per task of the pose loop: a block long enough to vectorize, short enough to share.
POSE_CHUNK = 4096


@parallel_kernel
def _pose_grid(rows, geometry, out):
    n = rows.shape[2]
    for chunk in numba.prange((n + POSE_CHUNK - 1) // POSE_CHUNK):
        start = chunk * POSE_CHUNK
        stop = min(start + POSE_CHUNK, n)
        for leg in range(4):
            pose.leg_pose_block(rows[leg, :, start:stop], geometry[leg], out[leg, :, start:stop])


def slider_rows(plan: Schedule, t: np.ndarray) -> np.ndarray:
    """The slider states (4, 6, n) at the times t: a leg's block of rows (layout
    leg_dynamics.STATE) as the leg kernels take it, written in place."""
    rows = np.empty((4, 6, t.shape[0]))
    _slider_rows(np.ascontiguousarray(t, dtype=np.float64), plan.laws, rows)
    return rows


def leg_pose_grid(robot: Robot, rows: np.ndarray) -> np.ndarray:
    """The generated leg pose (4, leg_pose.N_OUTPUTS, n) of slider states (4, 6, n)."""
    out = np.empty((4, pose.N_OUTPUTS, rows.shape[2]))
    _pose_grid(rows, leg_arrays(robot, pose.GEOMETRY), out)
    return out
