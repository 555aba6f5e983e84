"""Design cases over stepped ground, for sweeps and ``optimize``: every sweep scalar of
a case over its whole crossing, and the stairs' rise and tread as fields.

The batch kernels know flat ground only, so a stepped case runs through the public
studies, one case at a time: ``limit_speed`` over the crossing (the lower of flat
ground's and the crossing's), ``solve`` on the crossing's dense times for the peaks,
and ``energy`` over the whole periods that cover it.  A case whose ground has no rise
is flat ground's: it goes through the batch kernels, bit for bit as a flat sweep.
"""

from __future__ import annotations

import dataclasses
import math
import warnings

import numpy as np

from quadsym.dynamics import tables as columns
from quadsym.dynamics.kernels.cases import SETTLE_FRACTION
from quadsym.dynamics.split import Split
from quadsym.dynamics.validation import phase_points
from quadsym.model.gait import LAW_FIELDS, SWEEPABLE_FIELDS, Gait, schedule
from quadsym.model.ground import Ground
from quadsym.model.robot import Robot

# The stairs' fields a sweep grids over and optimize bounds: the rise of every step
# [m] (< 0 down) and the tread between edges [m].
GROUND_FIELDS = ("rise", "tread")
SCALAR_NAMES = (
    "v_max",
    "peak_F_D",
    "peak_F_A",
    "peak_power",
    "peak_friction_ratio",
    "min_N_settled",
    "cost_of_transport",
    "energy_per_metre",
)


def check_ground_fields(gait: Gait, names) -> None:
    """Refuse, before any case runs, stairs' fields the gait's ground cannot take: a
    ground that is not a uniform flight, a tread without a flight of two steps."""
    names = [name for name in names if name in GROUND_FIELDS]
    if not names:
        return
    steps = gait.ground.steps if gait.ground is not None else ()
    shape = gait.ground.stairs_shape if steps else None
    if steps and shape is None:
        raise ValueError(
            f"the stairs' {' and '.join(names)} need a uniform flight (equal rises, evenly spaced edges); "
            f"the gait's ground is {gait.ground.text}"
        )
    if "tread" in names and (shape is None or shape[2] == 1):
        raise ValueError("a tread needs stairs of at least two steps: give the gait a flight (Ground.stairs, --stairs)")


def stairs_ground(gait: Gait, rise: float | None = None, tread: float | None = None) -> Ground:
    """The gait's ground with the stairs' rise and tread replaced.  The ground must be
    a uniform flight (Ground.stairs, or one step); without ground, a rise makes one
    step at crossing.DEFAULT_STEP_AT (as limit_step places it)."""
    from quadsym.studies.crossing import DEFAULT_STEP_AT

    check_ground_fields(gait, [name for name, value in (("rise", rise), ("tread", tread)) if value is not None])
    ground = gait.ground
    if ground is None or not ground.steps:
        ramp, margin = (ground.ramp, ground.edge_margin) if ground is not None else (None, 0.02)
        return Ground(steps=((DEFAULT_STEP_AT, 0.0 if rise is None else rise),), ramp=ramp, edge_margin=margin)
    old_rise, old_tread, count, start = ground.stairs_shape
    rise = old_rise if rise is None else rise
    tread = old_tread if tread is None else tread
    if count == 1:
        return Ground(steps=((start, rise),), ramp=ground.ramp, edge_margin=ground.edge_margin)
    return Ground.stairs(rise, tread, count, start, ground.ramp, ground.edge_margin)


def stepped_design(robot: Robot, gait: Gait, values: dict, scale_masses: bool = False) -> tuple:
    """(robot, gait) of one case: robot fields, gait fields and the stairs' rise and tread."""
    robot_values = {k: float(v) for k, v in values.items() if k not in SWEEPABLE_FIELDS and k not in GROUND_FIELDS}
    gait_values = {k: (v if k in LAW_FIELDS else float(v)) for k, v in values.items() if k in SWEEPABLE_FIELDS}
    ground = {k: float(values[k]) for k in GROUND_FIELDS if k in values}
    if ground:
        gait_values["ground"] = stairs_ground(gait, **ground)
    return robot.replace(scale_masses=scale_masses, **robot_values), dataclasses.replace(gait, **gait_values)


def settled_normal(result, plan) -> float:
    """The least normal force [N] of the support feet that have been down at least
    SETTLE_FRACTION T and stay down as long (at both stance ends N is zero by design)."""
    _, since, cycle = phase_points(plan, np.ascontiguousarray(result.t))
    T, swing_T = float(plan.laws.phase_T[0]), float(plan.laws.swing_T[0])
    stance = 4.0 * T - swing_T
    settle = SETTLE_FRACTION * T
    least = math.inf
    for leg, swing_phase in enumerate(result.gait.swing_phases):
        elapsed = ((cycle.astype(np.int64) - swing_phase) % 4) * T + since - swing_T
        settled = result.support[leg] & (elapsed >= settle) & (stance - elapsed >= settle)
        if settled.any():
            least = min(least, float(np.min(result.N[leg][settled])))
    return least


def crossing_scalars(robot: Robot, gait: Gait, split: Split, fraction: float | None) -> dict:
    """Every sweep scalar of one stepped case over its crossing, the limit's leg and
    instant, and the speed the figures hold at; raises ValueError where the case is
    impossible at that speed: a pose out of reach, a slider beyond its stroke, a swing
    foot that would hit a riser (what limit_step counts), no walking speed."""
    from quadsym.dynamics.api import GaitWarning, solve
    from quadsym.studies.crossing import crossing_times, geometry_failure
    from quadsym.studies.energy import energy
    from quadsym.studies.limit import limit_speed

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GaitWarning)
        limit = limit_speed(robot, gait, split=split)
        speed = gait.v
        if fraction is not None:
            if limit.v == 0.0:
                raise ValueError(f"the design cannot walk at any speed: {limit.reason}")
            if math.isinf(limit.v):
                raise ValueError("the design has no limit speed, so no fraction of it")
            speed = fraction * limit.v
        at_speed = dataclasses.replace(gait, v=speed)
        times = crossing_times(robot, at_speed)
        failure = geometry_failure(robot, at_speed, times)
        if failure is not None:  # a pose no force makes possible: a riser hit, a stroke, the reach
            raise ValueError(failure[3])
        result = solve(robot, at_speed, times, split=split)
        work = energy(robot, at_speed, split=split)
    ratios = np.where(result.support, result.mu_required, 0.0)
    return {
        "v_max": limit.v,
        "limit_leg": limit.leg,
        "limit_t": limit.t,
        "peak_F_D": float(np.max(np.abs(result.F_D))),
        "peak_F_A": float(np.max(result.F_A)),
        "peak_power": float(max(np.max(np.abs(result.P_D)), np.max(np.abs(result.P_A)))),
        "peak_friction_ratio": float(np.max(ratios)),
        "friction_ratio_unbounded": bool(np.isinf(ratios).any()),
        "min_N_settled": settled_normal(result, schedule(robot, at_speed)),
        "cost_of_transport": work.cost_of_transport,  # efficiency 1, as the flat sweep's
        "energy_per_metre": work.energy_per_metre,
        "speed": speed,
    }


def flat_scalars(robot: Robot, gait: Gait, split: Split, fraction: float | None) -> dict:
    """One flat case (a ground without rise) through the batch kernels, as a flat sweep
    computes it, as crossing_scalars' dict."""
    from quadsym.dynamics import failures
    from quadsym.studies.cases import evaluate_cases
    from quadsym.studies.limit import limit_speed

    flat = dataclasses.replace(gait, ground=None)
    values = evaluate_cases(robot, flat, split.terms, {"v": np.array([flat.v])}, threads=1, at=fraction)
    for table in ("limit_failure", "scalar_failure"):
        record = values[table][0]
        if record[columns.F_STATUS] != 0:
            raise ValueError(failures.failure_message(record, robot, flat))
    limit = limit_speed(robot, flat, mu=split.mu)
    out = {name: float(values[name][0]) for name in SCALAR_NAMES}
    out["limit_leg"], out["limit_t"] = limit.leg, limit.t
    out["friction_ratio_unbounded"] = bool(np.isinf(values["peak_friction_ratio"][0]))
    out["speed"] = float(values["speed"][0])
    return out


def evaluate_stepped_cases(
    robot: Robot, gait: Gait, split: Split, cases: dict, at=None, scale_masses: bool = False, update=None
) -> dict:
    """Every sweep scalar of n stepped cases (``cases``: field -> n values, robot and
    gait fields and the stairs' rise and tread): name -> (n,) array, with ``valid``,
    ``error`` (why a case is impossible, '' else), ``speed``, ``limit_leg`` and
    ``limit_t``.  ``at``: a fraction of each case's own v_max, or None for the gait's
    speed.  ``update(k)``: called after each case, for progress."""
    n = len(next(iter(cases.values()))) if cases else 1
    out = {name: np.full(n, np.nan) for name in (*SCALAR_NAMES, "limit_t", "speed")}
    out["limit_leg"] = np.full(n, "", dtype=object)
    out["friction_ratio_unbounded"] = np.zeros(n, dtype=bool)
    out["error"] = np.full(n, "", dtype=object)
    for i in range(n):
        try:
            case_robot, case_gait = stepped_design(
                robot, gait, {name: values[i] for name, values in cases.items()}, scale_masses
            )
            evaluate = crossing_scalars if case_gait.stepped else flat_scalars
            found = evaluate(case_robot, case_gait, split, at)
        except ValueError as exc:
            out["error"][i] = str(exc)
        else:
            for name, value in found.items():
                out[name][i] = value
        if update is not None:
            update(1)
    out["valid"] = out["error"] == ""
    return out


__all__ = ["GROUND_FIELDS", "check_ground_fields", "evaluate_stepped_cases", "stairs_ground", "stepped_design"]
