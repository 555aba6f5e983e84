"""What the force solution takes and gives: the robot (``LegTerms``), the friction-split
options (``SplitTerms``), the output tables (``Forces``) and the row layouts the kernels
share (docs/model.md, "Dynamics" and "Friction split").  The criteria are in
``criteria``, the status codes in ``status``."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from quadsym.generated import leg_dynamics as dyn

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
    g: float  # gravity along -z, the ground's normal [m/s^2] (g on flat ground)
    a_C: float  # body acceleration plus gravity's share along -x (a slope's) [m/s^2]
    g_y: float  # gravity along y (a bank's) [m/s^2]


class GroundTerms(NamedTuple):
    """Stepped ground as the kernels see it (``quadsym.Ground``)."""

    edges: np.ndarray  # (m,) the edges' world X [m], increasing
    rises: np.ndarray  # (m,) their rises [m]
    ramp: float  # the body's blend length over an edge [m]


class SplitTerms(NamedTuple):
    """How the friction the equations leave free is chosen, as the kernels see it
    (the public value is ``quadsym.Split``)."""

    criterion: int  # a criteria.Criterion id, or criteria.NORMAL_FORCES_ONLY
    tangential_stiffness: float  # w_T / w_N of foot-force
    lateral: bool  # model F_y and sum F_y
    mu: float  # friction coefficient of the feet: the split stays inside |F| <= mu N; inf when unbounded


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
