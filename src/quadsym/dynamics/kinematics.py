"""Slider states and leg kinematics over a time grid (numba loops)."""

from __future__ import annotations

import numpy as np

from quadsym.dynamics.kernels.grids import kinematics_grid, pose_grid, slider_grid, slider_points, slider_rows_grid
from quadsym.dynamics.legs import leg_arrays
from quadsym.generated import leg_kinematics as kin
from quadsym.generated import leg_pose as pose
from quadsym.model.gait import Schedule
from quadsym.model.robot import Robot


def slider_states_at(plan: Schedule, k: np.ndarray, since: np.ndarray):
    """(states (n, 4, 6), support (n, 4)) at points given as (phase index k, time since it started)."""
    n = k.shape[0]
    states = np.empty((n, 4, 6))
    support = np.empty((n, 4), dtype=np.bool_)
    slider_points(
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
    slider_grid(t, plan.laws, states, support, phase)
    return states, support, phase


def leg_kinematics_grid(robot: Robot, states: np.ndarray) -> dict:
    """Generated leg kinematics for slider states (n, 4, 6): name -> array (4, n)."""
    out = np.empty((states.shape[0], 4, kin.N_OUTPUTS))
    kinematics_grid(states, leg_arrays(robot, kin.GEOMETRY), out)
    return {name: np.ascontiguousarray(out[:, :, index].T) for index, name in enumerate(kin.OUTPUTS)}


def slider_rows(plan: Schedule, t: np.ndarray) -> np.ndarray:
    """The slider states (4, 6, n) at the times t: a leg's block of rows (layout
    leg_dynamics.STATE) as the leg kernels take it, written in place."""
    rows = np.empty((4, 6, t.shape[0]))
    slider_rows_grid(np.ascontiguousarray(t, dtype=np.float64), plan.laws, rows)
    return rows


def leg_pose_grid(robot: Robot, rows: np.ndarray) -> np.ndarray:
    """The generated leg pose (4, leg_pose.N_OUTPUTS, n) of slider states (4, 6, n)."""
    out = np.empty((4, pose.N_OUTPUTS, rows.shape[2]))
    pose_grid(rows, leg_arrays(robot, pose.GEOMETRY), out)
    return out
