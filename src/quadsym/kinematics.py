"""Slider states and leg kinematics over a time grid (numba loops)."""

from __future__ import annotations

import numba
import numpy as np

from quadsym.generated import leg_kinematics as kin

from ._jit import parallel_kernel
from .gait import Schedule, phase_of, slider_state
from .robot import Robot

SLIDER_NAMES = ("x", "xd", "xdd", "z", "zd", "zdd")


@parallel_kernel
def _slider_grid(t, laws, states, support, phase):
    for i in numba.prange(t.shape[0]):
        k, since = phase_of(t[i], laws)
        phase[i] = k % 4
        for leg in range(4):
            support[i, leg] = slider_state(leg, k, since, laws, states[i, leg])


@parallel_kernel
def _slider_points(k, since, laws, states, support):
    for i in numba.prange(k.shape[0]):
        for leg in range(4):
            support[i, leg] = slider_state(leg, k[i], since[i], laws, states[i, leg])


@parallel_kernel
def _kinematics_grid(states, geometry, out):
    for i in numba.prange(states.shape[0]):
        for leg in range(4):
            s = states[i, leg]
            c = geometry[leg]
            kin.leg_kinematics(
                s[0], s[1], s[2], s[3], s[4], s[5], c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7], out[i, leg]
            )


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


def geometry_constants(robot: Robot) -> np.ndarray:
    """Per-leg geometry arguments of the generated kinematics kernel, shape (4, 8)."""
    return np.array(
        [
            [robot.x_A[i], robot.y_A[i], robot.y_D[i], robot.z_D, robot.d9[i], robot.d10[i], robot.L1, robot.L2]
            for i in range(4)
        ]
    )


def leg_kinematics_grid(robot: Robot, states: np.ndarray) -> dict:
    """Generated leg kinematics for slider states (n, 4, 6): name -> array (4, n)."""
    out = np.empty((states.shape[0], 4, kin.N_OUTPUTS))
    _kinematics_grid(states, geometry_constants(robot), out)
    return {name: np.ascontiguousarray(out[:, :, index].T) for index, name in enumerate(kin.OUTPUTS)}
