"""Evaluating design cases: the batch kernels' tables for many designs at once, the
one unit of work of a sweep (here or on Dask workers) and of an optimiser's population."""

from __future__ import annotations

import numpy as np

from quadsym.dynamics import batch
from quadsym.dynamics import status as status_codes
from quadsym.dynamics import tables as columns
from quadsym.model.gait import Gait
from quadsym.model.inputs import real, short
from quadsym.model.robot import BAR_LENGTHS, Robot, scaled_bar_masses
from quadsym.studies.limit import limit_split


def speed_fraction(at) -> float | None:
    """``at=`` as a fraction of each design's own limit speed: None for "gait" (the
    gait's speed, or the sweep's v axis), 1.0 for "v_max", else a number in (0, 1]."""
    if isinstance(at, str):
        if at in ("gait", "v_max"):
            return None if at == "gait" else 1.0
        raise ValueError(f"at must be 'gait', 'v_max' or a fraction of v_max in (0, 1], got {short(at)}")
    fraction = real("at", at)
    if not 0.0 < fraction <= 1.0:
        raise ValueError(f"at must be 'gait', 'v_max' or a fraction of v_max in (0, 1], got {fraction:g}")
    return fraction


def at_text(fraction: float | None, speed: float | None = None) -> str:
    """Where the figures hold, in words: 'at the gait's speed', 'at v_max', 'at 0.9 v_max'."""
    if fraction is None:
        return "at the gait's speed" if speed is None else f"at the gait's speed v = {speed:.4g} m/s"
    where = "v_max" if fraction == 1.0 else f"{fraction:g} v_max"
    return f"at {where}" + ("" if speed is None else f" = {speed:.4g} m/s")


def _own_speeds(designs, limits: np.ndarray, fraction: float, scalar_failure: np.ndarray):
    """The designs at fraction * v_max each.  A design that cannot walk (v_max = 0) or
    has no limit (v_max infinite) has no such speed: its scalar failure says which, and
    it is evaluated at the gait's speed only to keep the arrays whole."""
    v_max = limits[:, columns.L_V]
    scalar_failure[v_max == 0.0, columns.F_STATUS] = status_codes.NO_WALKING_SPEED
    scalar_failure[np.isinf(v_max), columns.F_STATUS] = status_codes.NO_SPEED_LIMIT
    usable = np.isfinite(v_max) & (v_max > 0.0)
    speed = np.where(usable, fraction * np.where(usable, v_max, 0.0), designs.gait.v)
    return designs._replace(gait=designs.gait._replace(v=np.ascontiguousarray(speed))), usable


def _at_own_speed(designs, limits, limit_failure, split, fraction, threads) -> tuple:
    """(scalars (m, 1, 8), scalar_failure (m, 1, 6), speed (m, 1)) at fraction * v_max."""
    m = limits.shape[0]
    scalar_failure = np.zeros((m, columns.FAILURE_WIDTH))
    at_speed, usable = _own_speeds(designs, limits, fraction, scalar_failure)
    table, failure = batch.scalars(at_speed, split, threads)
    keep = usable & (limit_failure[:, columns.F_STATUS] == 0)
    scalar_failure[keep] = failure[keep]
    table[~keep] = np.nan
    return table[:, None], scalar_failure[:, None], np.where(usable, at_speed.gait.v, np.nan)[:, None]


def evaluate_chunk(robot: Robot, gait: Gait, split, cases: dict, speeds: np.ndarray, threads=None, at=None) -> dict:
    """The batch kernels' tables for m designs (``cases``: field -> m values) at every
    speed: limits (m, 5) and limit_failure (m, 6) per design; scalars (m, nv, 8),
    scalar_failure (m, nv, 6) and speed (m, nv) per design and speed.  With ``at``
    (a fraction of v_max, see speed_fraction) each design's one speed is that
    fraction of its own limit speed (``speeds`` is then not read).  The one unit of
    work of a sweep, local or on Dask workers."""
    m = len(next(iter(cases.values()))) if cases else 1
    designs = batch.designs(robot, gait, cases, m)
    limits, limit_failure = batch.limits(designs, limit_split(split.lateral, split.mu), threads)
    batch.stroke_failures(robot, designs, limit_failure)
    tables = {"limits": limits, "limit_failure": limit_failure, "step": designs.gait.step}
    tables["weight"] = designs.weight
    if at is not None:
        scalars, scalar_failure, speed = _at_own_speed(designs, limits, limit_failure, split, at, threads)
        return {**tables, "scalars": scalars, "scalar_failure": scalar_failure, "speed": speed}
    nv = speeds.size
    scalars = np.full((m, nv, columns.SCALAR_WIDTH), np.nan)
    scalar_failure = np.zeros((m, nv, columns.FAILURE_WIDTH))
    runs = np.flatnonzero(limit_failure[:, columns.F_STATUS] == 0)
    if runs.size:
        values = {name: np.repeat(np.asarray(column)[runs], nv) for name, column in cases.items()}
        values["v"] = np.tile(speeds, runs.size)
        table, failure = batch.scalars(batch.designs(robot, gait, values, runs.size * nv), split, threads)
        scalars[runs] = table.reshape(runs.size, nv, 8)
        scalar_failure[runs] = failure.reshape(runs.size, nv, 6)
    speed = np.broadcast_to(speeds, (m, nv)).copy()
    return {**tables, "scalars": scalars, "scalar_failure": scalar_failure, "speed": speed}


def with_scaled_masses(robot: Robot, cases: dict) -> dict:
    """The cases with the bar masses m1..m4 following L1 and L2 case by case (mass per
    metre kept, as Robot.replace(scale_masses=True)); unchanged if neither varies."""
    if "L1" not in cases and "L2" not in cases:
        return cases
    bars = [name for name in BAR_LENGTHS if name in cases]
    if bars:
        raise ValueError(f"scale_masses makes the bar masses follow L1 and L2: do not also vary {', '.join(bars)}")
    n = len(next(iter(cases.values())))
    L1 = np.asarray(cases["L1"], dtype=np.float64) if "L1" in cases else np.full(n, robot.L1)
    L2 = np.asarray(cases["L2"], dtype=np.float64) if "L2" in cases else np.full(n, robot.L2)
    return {**cases, **scaled_bar_masses(robot, L1, L2)}


def named_scalars(v_max: np.ndarray, table: np.ndarray, weight: np.ndarray) -> dict:
    """The numeric sweep scalars by name, from the limit speeds, a scalar table
    (columns columns.S_*, last axis) and the weights [N]."""
    positive, distance = table[..., columns.S_POSITIVE_WORK], table[..., columns.S_DISTANCE]
    return {
        "v_max": v_max,
        "peak_F_D": table[..., columns.S_PEAK_F_D],
        "peak_F_A": table[..., columns.S_PEAK_F_A],
        "peak_power": table[..., columns.S_PEAK_POWER],
        # A foot given friction without load needs an infinite ratio (as Result.mu_required):
        # the largest sampled ratio of the loaded feet would be a number set by the sample grid.
        "peak_friction_ratio": np.where(
            table[..., columns.S_UNBOUNDED] == 1.0, np.inf, table[..., columns.S_PEAK_FRICTION_RATIO]
        ),
        "min_N_settled": table[..., columns.S_MIN_N_SETTLED],
        "cost_of_transport": positive / (weight * distance),
        "energy_per_metre": positive / distance,
    }


def evaluate_cases(robot: Robot, gait: Gait, split, cases: dict, threads=None, at=None) -> dict:
    """Every sweep scalar of n arbitrary cases (``cases``: field -> n values, v
    included if it varies): name -> (n,) array, with ``valid``, ``speed`` (where the
    figures hold [m/s]) and the failure tables (``limit_failure``,
    ``scalar_failure``).  ``at``: a fraction of each case's own v_max (see
    speed_fraction), or None for the gait's speed.  The values must be valid for
    their fields.  What an optimiser evaluates, a population at a time."""
    n = len(next(iter(cases.values())))
    designs = batch.designs(robot, gait, cases, n)
    limits, limit_failure = batch.limits(designs, limit_split(split.lateral, split.mu), threads)
    batch.stroke_failures(robot, designs, limit_failure)
    if at is None:
        table, scalar_failure = batch.scalars(designs, split, threads)
        speed = designs.gait.v
    else:
        table, scalar_failure, speed = (
            a[:, 0] for a in _at_own_speed(designs, limits, limit_failure, split, at, threads)
        )
    valid = (limit_failure[:, columns.F_STATUS] == 0) & (scalar_failure[:, columns.F_STATUS] == 0)
    values = named_scalars(limits[:, columns.L_V], table, designs.weight)
    values = {name: np.where(valid, column, np.nan) for name, column in values.items()}
    extra = {"valid": valid, "speed": speed, "limit_failure": limit_failure, "scalar_failure": scalar_failure}
    return {**values, **extra}
