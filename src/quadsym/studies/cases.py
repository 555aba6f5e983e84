"""Evaluating design cases: the batch kernels' tables for many designs at once, the
one unit of work of a sweep (here or on Dask workers) and of an optimiser's population."""

from __future__ import annotations

import numpy as np

from quadsym.dynamics import batch
from quadsym.model.gait import Gait
from quadsym.model.robot import Robot
from quadsym.studies.limit import limit_split


def evaluate_chunk(robot: Robot, gait: Gait, split, cases: dict, speeds: np.ndarray, threads=None) -> dict:
    """The batch kernels' tables for m designs (``cases``: field -> m values) at every
    speed: limits (m, 5) and limit_failure (m, 6) per design; scalars (m, nv, 8) and
    scalar_failure (m, nv, 6) per design and speed.  The one unit of work of a
    sweep, local or on Dask workers."""
    m = len(next(iter(cases.values()))) if cases else 1
    nv = speeds.size
    designs = batch.designs(robot, gait, cases, m)
    limits, limit_failure = batch.limits(designs, limit_split(split.lateral), threads)
    scalars = np.full((m, nv, 8), np.nan)
    scalar_failure = np.zeros((m, nv, 6))
    runs = np.flatnonzero(limit_failure[:, batch.F_STATUS] == 0)
    if runs.size:
        values = {name: np.repeat(np.asarray(column)[runs], nv) for name, column in cases.items()}
        values["v"] = np.tile(speeds, runs.size)
        table, failure = batch.scalars(batch.designs(robot, gait, values, runs.size * nv), split, threads)
        scalars[runs] = table.reshape(runs.size, nv, 8)
        scalar_failure[runs] = failure.reshape(runs.size, nv, 6)
    return {
        "limits": limits,
        "limit_failure": limit_failure,
        "scalars": scalars,
        "scalar_failure": scalar_failure,
        "step": designs.step,
        "weight": designs.total_mass * designs.g,
    }


def named_scalars(v_max: np.ndarray, table: np.ndarray, weight: np.ndarray) -> dict:
    """The numeric sweep scalars by name, from the limit speeds, a scalar table
    (columns batch.S_*, last axis) and the weights [N]."""
    positive, distance = table[..., batch.S_POSITIVE_WORK], table[..., batch.S_DISTANCE]
    return {
        "v_max": v_max,
        "peak_F_D": table[..., batch.S_PEAK_F_D],
        "peak_F_A": table[..., batch.S_PEAK_F_A],
        "peak_power": table[..., batch.S_PEAK_POWER],
        "peak_friction_ratio": table[..., batch.S_PEAK_FRICTION_RATIO],
        "min_N_settled": table[..., batch.S_MIN_N_SETTLED],
        "cost_of_transport": positive / (weight * distance),
        "energy_per_metre": positive / distance,
    }


def evaluate_cases(robot: Robot, gait: Gait, split, cases: dict, threads=None) -> dict:
    """Every sweep scalar of n arbitrary cases (``cases``: field -> n values, v
    included if it varies): name -> (n,) array, with ``valid`` and the failure
    tables (``limit_failure``, ``scalar_failure``).  The values must be valid
    for their fields.  What an optimiser evaluates, a population at a time."""
    n = len(next(iter(cases.values())))
    designs = batch.designs(robot, gait, cases, n)
    limits, limit_failure = batch.limits(designs, limit_split(split.lateral), threads)
    table, scalar_failure = batch.scalars(designs, split, threads)
    valid = (limit_failure[:, batch.F_STATUS] == 0) & (scalar_failure[:, batch.F_STATUS] == 0)
    values = named_scalars(limits[:, batch.L_V], table, designs.total_mass * designs.g)
    values = {name: np.where(valid, column, np.nan) for name, column in values.items()}
    return {**values, "valid": valid, "limit_failure": limit_failure, "scalar_failure": scalar_failure}
