"""The robot as the generated kernels take it: per-leg input arrays, filled by the
names the derivation exports (``leg_weights.CONSTANTS``, ``leg_dynamics.GEOMETRY``,
``leg_kinematics.GEOMETRY``, ``leg_lift.CONSTANTS``), so no layout is typed twice."""

from __future__ import annotations

import functools

import numpy as np

from quadsym.generated import leg_dynamics as dyn
from quadsym.generated import leg_lift as lift
from quadsym.generated import leg_weights as lw
from quadsym.model.robot import PER_LEG_FIELDS, Robot


def leg_arrays(robot: Robot, names, a_C: float = 0.0, gravity: tuple | None = None) -> np.ndarray:
    """A kernel's per-leg input array, shape (4, len(names)), filled by name from the
    robot: per-leg fields leg by leg, scalar fields as they are, a_C as given, and
    gravity (g along -z, g_y) as given or the robot's g on flat ground."""
    given = {"a_C": a_C, "g": robot.g, "g_y": 0.0}
    if gravity is not None:
        given["g"], given["g_y"] = gravity
    rows = []
    for leg in range(4):
        row = []
        for name in names:
            if name in given:
                row.append(given[name])
            elif name in PER_LEG_FIELDS:
                row.append(getattr(robot, name)[leg])
            else:
                row.append(getattr(robot, name))
        rows.append(row)
    return np.array(rows, dtype=np.float64)


@functools.lru_cache(maxsize=256)
def leg_weights(robot: Robot, a_C: float = 0.0, gravity: tuple | None = None) -> np.ndarray:
    """Robot-only weights of the dynamics kernel per leg, shape (4, leg_weights.N_OUTPUTS).

    Cached per robot (sweeps ask again and again); the array is read-only.
    """
    constants = leg_arrays(robot, lw.CONSTANTS, a_C, gravity)
    weights = np.empty((4, lw.N_OUTPUTS))
    for leg in range(4):
        lw.leg_weights(constants[leg], weights[leg])
    weights.flags.writeable = False
    return weights


@functools.lru_cache(maxsize=256)
def leg_geometry(robot: Robot) -> np.ndarray:
    """Per-leg hinge geometry of the dynamics kernel (layout leg_dynamics.GEOMETRY), read-only."""
    geometry = leg_arrays(robot, dyn.GEOMETRY)
    geometry.flags.writeable = False
    return geometry


@functools.lru_cache(maxsize=256)
def leg_lift_constants(robot: Robot) -> np.ndarray:
    """Per-leg geometry and masses of the lift kernel (layout leg_lift.CONSTANTS), read-only."""
    constants = leg_arrays(robot, lift.CONSTANTS)
    constants.flags.writeable = False
    return constants
