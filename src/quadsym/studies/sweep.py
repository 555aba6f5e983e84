"""Design sweeps: scalar results over a grid of robot and gait fields."""

from __future__ import annotations

import dataclasses
import math
import sys
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from quadsym.dynamics import failures
from quadsym.dynamics import tables as columns
from quadsym.dynamics.engine import (
    check_bank,
    check_four_feet_split,
    check_robot_and_gait,
    public_entry,
)
from quadsym.dynamics.kernels import cases as cases_kernels
from quadsym.dynamics.split import Split, chosen_split
from quadsym.model.gait import LAW_FIELDS, SWEEPABLE_FIELDS, Gait
from quadsym.model.inputs import flag, real, short, thread_cap
from quadsym.model.quantities import SWEEP_SCALARS
from quadsym.model.robot import LEGS, PER_LEG_FIELDS, RANGE_FIELDS, Robot
from quadsym.model.swing import swing_z_label
from quadsym.studies import cluster
from quadsym.studies.cases import at_text, evaluate_chunk, named_scalars, speed_fraction, with_scaled_masses
from quadsym.studies.stepped_cases import (
    GROUND_FIELDS,
    SCALAR_NAMES,
    check_ground_fields,
    evaluate_stepped_cases,
    stairs_ground,
)

ROBOT_FIELDS = tuple(
    f.name for f in dataclasses.fields(Robot) if f.name not in PER_LEG_FIELDS and f.name not in RANGE_FIELDS
)
# Gait fields a sweep can grid over (the gait's field table); the swing laws by
# name (categorical axes).
GAIT_FIELDS = SWEEPABLE_FIELDS
SCALARS = tuple(q.name for q in SWEEP_SCALARS)
# The largest sweep one call runs (about 0.5 kB of tables a case), and the most values
# one axis takes: both refused before any case runs.
MAX_CASES = 10_000_000
MAX_AXIS_VALUES = 1_000_000
SETTLE_FRACTION = cases_kernels.SETTLE_FRACTION


@dataclass(frozen=True, repr=False)
class SweepResult:
    """Scalars per case; every array has the grid's shape (one axis per grid field).

    v_max [m/s], limit_leg and limit_t [s]: the exact limit speed and where it binds.
    At the gait's speed v: peak_F_D = max |F_D| [N], peak_F_A = max F_A [N],
    peak_power = max |P| of the eight motors [W], cost_of_transport = positive motor
    work / (total mass g distance) and energy_per_metre [J/m] (no regeneration,
    efficiency 1), min_N_settled = smallest normal force of the feet that have been
    down for at least SETTLE_FRACTION T and will stay down as long [N],
    peak_friction_ratio = max |F|/N over the support feet: the least friction
    coefficient the split needs, inf where a foot carries friction with zero load (at a
    touch-down, as Result.mu_required); friction_ratio_unbounded is True exactly there.
    valid is False where the case is impossible (error says why); its scalars are NaN.
    speed: the body speed [m/s] at which the figures other than v_max hold: the
    gait's (or the v axis') with ``at="gait"``, else the fraction ``at`` of each
    case's own v_max; ``at`` says which, in words.
    """

    axes: dict
    v_max: np.ndarray
    limit_leg: np.ndarray
    limit_t: np.ndarray
    peak_F_D: np.ndarray
    peak_F_A: np.ndarray
    peak_friction_ratio: np.ndarray
    friction_ratio_unbounded: np.ndarray
    peak_power: np.ndarray
    min_N_settled: np.ndarray
    cost_of_transport: np.ndarray
    energy_per_metre: np.ndarray
    valid: np.ndarray
    error: np.ndarray
    speed: np.ndarray
    at: str = "at the gait's speed"

    @property
    def shape(self) -> tuple:
        return self.valid.shape

    def __repr__(self) -> str:
        axes = ", ".join(f"{name} ({axis.size})" for name, axis in self.axes.items())
        speeds = self.v_max[self.valid]
        span = f", v_max {np.min(speeds):.4g}..{np.max(speeds):.4g} m/s" if speeds.size else ""
        return (
            f"SweepResult({self.valid.size} cases over {axes}: {int(self.valid.sum())} valid{span}; figures {self.at})"
        )

    def to_dataframe(self):
        """A pandas DataFrame, a row per case: the grid fields, every scalar, valid and error."""
        from quadsym.dynamics.api import require_pandas

        return require_pandas("SweepResult.to_dataframe").DataFrame(list(self.rows()))

    def rows(self):
        """One dict per case, grid fields first: for CSV output."""
        names = list(self.axes)
        for index in np.ndindex(*self.shape):
            row = {name: _axis_value(name, self.axes[name][i]) for name, i in zip(names, index)}
            for scalar in SCALARS:
                value = getattr(self, scalar)[index]
                row[scalar] = value.item() if hasattr(value, "item") else value
            row["valid"] = bool(self.valid[index])
            row["error"] = str(self.error[index])
            yield row


def _axis_value(name: str, value):
    if name in LAW_FIELDS:
        return value if isinstance(value, str) else swing_z_label(value)
    return float(value)


def parse_name(name) -> str:
    """A sweepable field name: a scalar Robot field, a gait field, a swing law, or the
    stairs' rise and tread."""
    if not isinstance(name, str):
        raise ValueError(f"sweep field names must be strings, got {short(name)}")
    if name in PER_LEG_FIELDS:
        raise ValueError(f"per-leg field {name} cannot be swept; sweep a scalar field or set it with --set")
    if name not in ROBOT_FIELDS and name not in GAIT_FIELDS and name not in GROUND_FIELDS:
        known = ", ".join(sorted(ROBOT_FIELDS + GAIT_FIELDS + GROUND_FIELDS))
        raise ValueError(f"unknown sweep field {short(name)}; known: {known}")
    return name


def parse_axis(name: str, values) -> np.ndarray:
    """Validate one grid axis: a known scalar field with a 1-D sequence of finite
    real values, or a swing-law field with at least one valid law."""
    name = parse_name(name)
    if name in LAW_FIELDS:
        return _law_axis(name, values)
    if isinstance(values, np.ndarray):
        if values.ndim != 1 or values.dtype.kind not in "iuf":
            raise ValueError(
                f"sweep values for {name} must be a 1-D sequence of real numbers, "
                f"got an array of shape {values.shape} and dtype {values.dtype}"
            )
        values = values.tolist()
    if isinstance(values, range):
        _check_axis_size(name, len(values))
        values = list(values)
    if not isinstance(values, (list, tuple)):
        raise ValueError(f"sweep values for {name} must be a 1-D sequence of real numbers, got {short(values)}")
    _check_axis_size(name, len(values))
    axis = np.array([real(f"sweep value {name}[{i}]", v) for i, v in enumerate(values)], dtype=np.float64)
    if axis.size == 0:
        raise ValueError(f"sweep axis {name} has zero points; give at least one value")
    return axis


def _check_axis_size(name: str, size: int) -> None:
    if size > MAX_AXIS_VALUES:
        raise ValueError(f"sweep axis {name} has {size:,} values; at most {MAX_AXIS_VALUES:,} per axis")


def check_case_count(sizes) -> None:
    """Refuse a grid of more than MAX_CASES cases (exact: no integer overflow)."""
    cases = math.prod(sizes)
    if cases > MAX_CASES:
        raise ValueError(f"the sweep grid has {cases:,} cases; at most {MAX_CASES:,} run in one call")


def _law_axis(name: str, values) -> np.ndarray:
    if not isinstance(values, (list, tuple)):
        raise ValueError(f"sweep values for {name} must be a list of swing laws, got {short(values)}")
    _check_axis_size(name, len(values))
    laws = list(values)
    if not laws:
        raise ValueError(f"sweep axis {name} has zero points; give at least one value")
    axis = np.empty(len(laws), dtype=object)
    for i, law in enumerate(laws):
        axis[i] = getattr(Gait(**{name: law}), name)  # validated; coefficient lists become tuples
    return axis


def progress_bar(total: int, enabled: bool, label: str = "sweep"):
    """A tqdm progress bar on stderr (a notebook widget under Jupyter), or a silent one."""
    from tqdm.auto import tqdm

    return tqdm(
        total=total,
        desc=label,
        unit="case",
        disable=not enabled or total <= 1,
        file=sys.stderr,
        leave=True,
        dynamic_ncols=True,
    )


@public_entry
def sweep(
    robot: Robot,
    gait: Gait,
    grid: dict,
    progress: bool = False,
    criterion: str = "motor-power",
    stiffness: tuple = (1.0, 1.0),
    lateral: bool = False,
    client=None,
    threads: int | None = None,
    *,
    at="gait",
    scale_masses: bool = False,
    mu: float | None = None,
    split: Split | None = None,
) -> SweepResult:
    """Scalar results over the Cartesian product of ``grid`` (field name -> values).

    Fields may be any scalar Robot field, the gait's v and clearance, or its
    swing laws swing_x and swing_z (by name, or z-law coefficients), and over stepped
    ground the stairs' ``rise`` and ``tread`` (the gait's ground must then be a uniform
    flight, Ground.stairs; without ground a rise axis makes one step, as limit_step
    places it).  A stepped case's figures cover its whole crossing, computed case by
    case through limit_speed, solve and energy (the batch kernels know flat ground
    only: some 0.1-1 s a case, not microseconds); ``criterion``
    ``stiffness`` and ``lateral`` as in ``solve`` (with ``lateral`` the limit
    speed is that of the six-equation model too).  A case that cannot be solved
    is marked ``valid = False`` with the reason in ``error``.

    ``at``: where the figures other than v_max hold: "gait" (the gait's speed, or
    the v axis), "v_max" (each case's own limit speed) or a fraction of it in
    (0, 1], e.g. 0.9; ``speed`` gives the speed of every case.  ``scale_masses``:
    the bar masses follow L1 and L2 case by case, each bar's mass per metre kept
    (as ``Robot.replace(scale_masses=True)``).

    ``client``: a ``dask.distributed.Client``; the cases then go to its workers
    in chunks, with the same results bit for bit.  ``threads``: at most this
    many threads here (default: numba's thread count, ``quadsym.set_threads``).
    ``split=quadsym.Split(...)`` gives criterion, stiffness and lateral as one value.
    """
    check_robot_and_gait(robot, gait)
    progress = flag("progress", progress)
    chosen = chosen_split(split, criterion, stiffness, lateral, mu)
    split = chosen.terms
    fraction = speed_fraction(at)
    scale_masses = flag("scale_masses", scale_masses)
    threads = thread_cap(threads)
    if not isinstance(grid, Mapping):
        raise ValueError(f"the sweep grid must be a mapping of field names to values, got {short(grid)}")
    if not grid:
        raise ValueError("the sweep grid is empty; give at least one field and its values")
    if not gait.periodic:
        raise ValueError(f"sweeps need a constant speed (Gait.a = 0), got a = {gait.a:g} m/s^2")
    if client is not None:
        cluster.check_client(client)
    # the grid's size before its values are read: a huge grid is refused at once
    check_case_count(len(values) for values in grid.values() if hasattr(values, "__len__"))
    axes = {parse_name(name): parse_axis(name, values) for name, values in grid.items()}
    if fraction is not None and "v" in axes:
        raise ValueError(f"a sweep at={at!r} takes each case's speed from its v_max: drop the v axis, or use at='gait'")
    check_case_count(axis.size for axis in axes.values())
    if scale_masses:
        with_scaled_masses(robot, {name: axis[:1] for name, axis in axes.items()})  # refuses a bar-mass axis
    if gait.stepped or any(name in GROUND_FIELDS for name in axes):
        return stepped_sweep(robot, gait, axes, chosen, fraction, scale_masses, client, progress)
    check_bank([gait.bank, *axes.get("bank", [])], split.lateral)
    check_four_feet_split([gait.duty, *axes.get("duty", [])], split)
    plan = CasePlan(robot, gait, axes, fraction, scale_masses)
    bar = progress_bar(plan.cases, progress)
    if client is None:
        chunks = (evaluate_chunk(robot, gait, split, cases, plan.speeds, threads, fraction) for cases in plan.chunks())
        tables = []
        for table in chunks:
            tables.append(table)
            bar.update(table["scalars"].shape[0] * table["scalars"].shape[1])
    else:
        tables = cluster.evaluate_on(client, robot, gait, split, plan, bar.update)
    bar.close()
    return plan.result(tables)


def stepped_sweep(robot, gait, axes, split, fraction, scale_masses, client, progress) -> SweepResult:
    """A sweep over stepped ground: every case over its crossing, one at a time."""
    check_ground_fields(gait, axes)
    if split.lateral:
        raise ValueError("a sweep over stepped ground does not take lateral friction (nor its limit): lateral=False")
    if client is not None:
        raise ValueError("a sweep over stepped ground runs here, case by case: drop client=")
    names = list(axes)
    shape = tuple(axes[name].size for name in names)
    index = np.unravel_index(np.arange(math.prod(shape)), shape)
    cases = {name: axes[name][index[j]] for j, name in enumerate(names)}
    bar = progress_bar(math.prod(shape), progress, "sweep (stepped ground)")
    try:
        found = evaluate_stepped_cases(robot, gait, split, cases, fraction, scale_masses, bar.update)
    finally:
        bar.close()
    valid = found["valid"]
    arranged = {
        name: np.where(valid, found[name], np.nan).reshape(shape) for name in ("limit_t", "speed", *SCALAR_NAMES)
    }
    return SweepResult(
        axes=axes,
        limit_leg=np.where(valid, found["limit_leg"], "").reshape(shape),
        friction_ratio_unbounded=(valid & found["friction_ratio_unbounded"]).reshape(shape),
        valid=valid.reshape(shape),
        error=found["error"].reshape(shape),
        at=at_text(fraction),
        **arranged,
    )


# Designs per chunk of a local sweep: its progress step.
DESIGNS_PER_CHUNK = 256


class CasePlan:
    """A sweep grid as designs (every field but v) times speeds: the limit speed is
    computed once per design, the scalars per design and speed."""

    def __init__(self, robot: Robot, gait: Gait, axes: dict, fraction: float | None = None, scale_masses=False):
        self.robot, self.gait, self.axes, self.fraction = robot, gait, axes, fraction
        self.scale_masses = scale_masses
        self.names = list(axes)
        self.speed_axis = self.names.index("v") if "v" in axes else None
        self.speeds = axes["v"] if "v" in axes else np.array([gait.v])
        self.design_names = [name for name in self.names if name != "v"]
        self.design_shape = tuple(axes[name].size for name in self.design_names)
        self.designs = int(np.prod(self.design_shape))
        self.cases = self.designs * self.speeds.size
        # Every axis value is checked once: a case is impossible if one of its values is.
        self.value_errors = {
            name: [_value_error(robot, gait, name, value, scale_masses) for value in axes[name]] for name in axes
        }
        index = np.unravel_index(np.arange(self.designs), self.design_shape) if self.design_names else ()
        self.design_index = dict(zip(self.design_names, index))
        errors = np.zeros(self.designs, dtype=bool)
        for name in self.design_names:
            bad = np.array([bool(e) for e in self.value_errors[name]])
            errors |= bad[self.design_index[name]]
        self.runnable = np.flatnonzero(~errors)
        self.speed_ok = np.array([not e for e in self.value_errors.get("v", [""] * self.speeds.size)])

    def chunks(self, size: int | None = None):
        """Case arrays (field -> values) of the runnable designs, ``size`` designs at a time."""
        size = size or DESIGNS_PER_CHUNK
        for start in range(0, self.runnable.size, size):
            designs = self.runnable[start : start + size]
            cases = {name: self.axes[name][self.design_index[name][designs]] for name in self.design_names}
            yield with_scaled_masses(self.robot, cases) if self.scale_masses else cases

    def result(self, tables: list) -> SweepResult:
        m, nv = self.designs, self.speeds.size
        limits = np.full((m, 5), np.nan)
        limit_failure = np.zeros((m, columns.FAILURE_WIDTH))
        scalars = np.full((m, nv, columns.SCALAR_WIDTH), np.nan)
        scalar_failure = np.zeros((m, nv, columns.FAILURE_WIDTH))
        step, weight = np.full(m, np.nan), np.full(m, np.nan)
        speed = np.full((m, nv), np.nan)
        if tables:
            rows = self.runnable
            step[rows] = np.concatenate([t["step"] for t in tables])
            weight[rows] = np.concatenate([t["weight"] for t in tables])
            limits[rows] = np.concatenate([t["limits"] for t in tables])
            limit_failure[rows] = np.concatenate([t["limit_failure"] for t in tables])
            scalars[rows] = np.concatenate([t["scalars"] for t in tables])
            scalar_failure[rows] = np.concatenate([t["scalar_failure"] for t in tables])
            speed[rows] = np.concatenate([t["speed"] for t in tables])
        error = np.full((m, nv), "", dtype=object)
        failed = (limit_failure[:, None, columns.F_STATUS] != 0) | (scalar_failure[..., columns.F_STATUS] != 0)
        failed |= ~self.speed_ok[None, :]
        failed[np.setdiff1d(np.arange(m), self.runnable)] = True
        for design, s in zip(*np.nonzero(failed)):
            error[design, s] = self._error(design, s, limit_failure[design], scalar_failure[design, s])
        valid = error == ""
        kind = limits[:, columns.L_KIND]
        v_max = np.where(valid, limits[:, columns.L_V, None], np.nan)
        legs = np.array(["", *LEGS], dtype=object)
        leg_index = np.where(np.isnan(limits[:, columns.L_LEG]), -1, limits[:, columns.L_LEG]).astype(int)
        limit_leg = np.where(valid & (kind[:, None] != columns.NO_LIMIT), legs[leg_index + 1][:, None], "")
        # The limiting instant in seconds at the limit speed (at the case's speed when it is 0).
        at_speed = np.where(limits[:, columns.L_V, None] > 0, limits[:, columns.L_V, None], self.speeds[None, :])
        limit_t = (limits[:, columns.L_PHASE, None] + limits[:, columns.L_AT, None]) * (step[:, None] / at_speed)
        limit_t = np.where(valid & (kind[:, None] != columns.NO_LIMIT), limit_t, np.nan)
        out = {**named_scalars(v_max, scalars, weight[:, None]), "limit_t": limit_t}
        out = {name: np.where(valid, values, np.nan) for name, values in out.items()}
        unbounded = valid & (scalars[..., columns.S_UNBOUNDED] == 1.0)
        arranged = {
            name: self._arrange(values)
            for name, values in {**out, "limit_leg": limit_leg, "friction_ratio_unbounded": unbounded}.items()
        }
        arranged["speed"] = self._arrange(np.where(valid, speed, np.nan))
        at = at_text(self.fraction)
        return SweepResult(axes=self.axes, valid=self._arrange(valid), error=self._arrange(error), at=at, **arranged)

    def _arrange(self, values: np.ndarray) -> np.ndarray:
        """(designs, speeds) -> the grid's shape, axes in the grid's order."""
        values = values.reshape(self.design_shape + (self.speeds.size,))
        if self.speed_axis is None:
            return values[..., 0]
        return np.moveaxis(values, -1, self.speed_axis)

    def _case(self, design: int, s: int):
        values = {name: self.axes[name][self.design_index[name][design]] for name in self.design_names}
        values["v"] = self.speeds[s] if self.fraction is None else self.gait.v
        robot = self.robot.replace(
            scale_masses=self.scale_masses, **{k: float(v) for k, v in values.items() if k in ROBOT_FIELDS}
        )
        gait = dataclasses.replace(
            self.gait, **{k: (v if k in LAW_FIELDS else float(v)) for k, v in values.items() if k in GAIT_FIELDS}
        )
        return robot, gait

    def _error(self, design: int, s: int, limit_failure, scalar_failure) -> str:
        for name in self.design_names:
            message = self.value_errors[name][self.design_index[name][design]]
            if message:
                return message
        if "v" in self.value_errors and self.value_errors["v"][s]:
            return self.value_errors["v"][s]
        for record in (limit_failure, scalar_failure):
            if record[columns.F_STATUS] != 0:
                robot, gait = self._case(design, s)
                return failures.failure_message(record, robot, gait)
        return ""


def _value_error(robot: Robot, gait: Gait, name: str, value, scale_masses: bool = False) -> str:
    """Why one axis value makes an impossible robot or gait, or ''."""
    try:
        if name in ROBOT_FIELDS:
            robot.replace(scale_masses=scale_masses, **{name: float(value)})
        elif name in GROUND_FIELDS:
            stairs_ground(gait, **{name: float(value)})
        else:
            dataclasses.replace(gait, **{name: value if name in LAW_FIELDS else float(value)})
    except ValueError as exc:
        return str(exc)
    return ""


def linspace_axis(spec: str, most: int = MAX_AXIS_VALUES) -> np.ndarray:
    """'start:stop:count' (inclusive) or 'a,b,c' -> values, at most ``most`` of them.  A
    range's values are rounded to 12 significant digits, so that 0.75:0.9:16 runs and
    writes 0.81, not 0.8099999999999999: the value written is the value the case ran at."""
    if ":" in spec:
        parts = spec.split(":")
        if len(parts) != 3:
            raise ValueError(f"grid range {spec!r} must be start:stop:count")
        try:
            start, stop, count = float(parts[0]), float(parts[1]), int(parts[2])
        except ValueError:
            raise ValueError(f"grid range {spec!r} must be start:stop:count with a whole count") from None
        if count < 1:
            raise ValueError(f"grid range {spec!r} has {count} points; give at least one")
        if count > most:
            raise ValueError(f"grid range {short(spec)} has {count:,} points; at most {most:,}")
        if not (math.isfinite(start) and math.isfinite(stop)):
            raise ValueError(f"grid range {short(spec)} must start and stop at finite numbers")
        return np.array([float(f"{value:.12g}") for value in np.linspace(start, stop, count)])
    items = [v for v in spec.split(",") if v.strip()]
    if len(items) > most:
        raise ValueError(f"grid values {short(spec)} hold {len(items):,} numbers; at most {most:,}")
    try:
        return np.array([float(v) for v in items])
    except ValueError:
        raise ValueError(f"grid values {short(spec)} must be numbers separated by commas") from None


__all__ = ["MAX_AXIS_VALUES", "MAX_CASES", "SweepResult", "sweep", "linspace_axis", "progress_bar"]
