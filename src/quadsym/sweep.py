"""Design sweeps: scalar results over a grid of robot and gait fields."""

from __future__ import annotations

import dataclasses
import sys
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from quadsym.generated.leg_dynamics import STATE_XD, STATE_ZD

from .energy import unit_rule
from .engine import DEFAULT_SPLIT, check_robot_and_gait, quiet_numpy, raise_on_status, resolve, solver_options
from .gait import SWING_PHASE, Gait, schedule
from .inputs import flag, real, short
from .kinematics import slider_states_at
from .limit import limit_speed
from .quantities import SWEEP_SCALARS
from .robot import PER_LEG_FIELDS, Robot
from .swing import swing_z_label
from .validation import check_reachable

ROBOT_FIELDS = tuple(f.name for f in dataclasses.fields(Robot) if f.name not in PER_LEG_FIELDS)
# Gait fields a sweep can grid over; the swing laws by name (categorical axes).
LAW_FIELDS = ("swing_x", "swing_z")
GAIT_FIELDS = ("v", "clearance", *LAW_FIELDS)
SCALARS = tuple(q.name for q in SWEEP_SCALARS)
MAX_CASES = 10_000_000
# A foot counts as settled this fraction of T after touch-down and before lift-off
# (min_N_settled): at both instants the unloaded transition makes N exactly zero.
SETTLE_FRACTION = 0.05


@dataclass(frozen=True, repr=False)
class SweepResult:
    """Scalars per case; every array has the grid's shape (one axis per grid field).

    v_max [m/s], limit_leg and limit_t [s]: the exact limit speed and where it binds.
    At the gait's speed v: peak_F_D = max |F_D| [N], peak_F_A = max F_A [N],
    peak_power = max |P| of the eight motors [W], cost_of_transport = positive motor
    work / (total mass g distance) and energy_per_metre [J/m] (no regeneration,
    efficiency 1), min_N_settled = smallest normal force of the feet that have been
    down for at least SETTLE_FRACTION T and will stay down as long [N],
    peak_friction_ratio = max |F|/N over support samples with N > 0.  friction_ratio_unbounded is True where a foot
    carries friction with zero load at a phase boundary (the ratio then diverges
    there; peak_friction_ratio reports the largest value on the sample grid).
    valid is False where the case is impossible (error says why); its scalars are NaN.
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

    @property
    def shape(self) -> tuple:
        return self.valid.shape

    def __repr__(self) -> str:
        axes = ", ".join(f"{name} ({axis.size})" for name, axis in self.axes.items())
        speeds = self.v_max[self.valid]
        span = f", v_max {np.min(speeds):.4g}..{np.max(speeds):.4g} m/s" if speeds.size else ""
        return f"SweepResult({self.valid.size} cases over {axes}: {int(self.valid.sum())} valid{span})"

    def to_dataframe(self):
        """A pandas DataFrame, a row per case: the grid fields, every scalar, valid and error."""
        from .api import require_pandas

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
    """A sweepable field name: a scalar Robot field, v, clearance or a swing law."""
    if not isinstance(name, str):
        raise ValueError(f"sweep field names must be strings, got {short(name)}")
    if name in PER_LEG_FIELDS:
        raise ValueError(f"per-leg field {name} cannot be swept; sweep a scalar field or set it with --set")
    if name not in ROBOT_FIELDS and name not in GAIT_FIELDS:
        known = ", ".join(sorted(ROBOT_FIELDS + GAIT_FIELDS))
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
        values = list(values)
    if not isinstance(values, (list, tuple)):
        raise ValueError(f"sweep values for {name} must be a 1-D sequence of real numbers, got {short(values)}")
    axis = np.array([real(f"sweep value {name}[{i}]", v) for i, v in enumerate(values)], dtype=np.float64)
    if axis.size == 0:
        raise ValueError(f"sweep axis {name} has zero points; give at least one value")
    return axis


def _law_axis(name: str, values) -> np.ndarray:
    if not isinstance(values, (list, tuple)):
        raise ValueError(f"sweep values for {name} must be a list of swing laws, got {short(values)}")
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


@quiet_numpy
def sweep(
    robot: Robot,
    gait: Gait,
    grid: dict,
    progress: bool = False,
    criterion: str = "motor-power",
    stiffness: tuple = (1.0, 1.0),
    lateral: bool = False,
) -> SweepResult:
    """Scalar results over the Cartesian product of ``grid`` (field name -> values).

    Fields may be any scalar Robot field, the gait's v and clearance, or its
    swing laws swing_x and swing_z (by name, or z-law coefficients); ``criterion``
    ``stiffness`` and ``lateral`` as in ``solve`` (with ``lateral`` the limit
    speed is that of the six-equation model too).  A case that cannot be solved
    is marked ``valid = False`` with the reason in ``error``.
    """
    check_robot_and_gait(robot, gait)
    progress = flag("progress", progress)
    split = solver_options(criterion, stiffness, lateral)
    if not isinstance(grid, Mapping):
        raise ValueError(f"the sweep grid must be a mapping of field names to values, got {short(grid)}")
    if not grid:
        raise ValueError("the sweep grid is empty; give at least one field and its values")
    if not gait.periodic:
        raise ValueError(f"sweeps need a constant speed (Gait.a = 0), got a = {gait.a:g} m/s^2")
    axes = {parse_name(name): parse_axis(name, values) for name, values in grid.items()}
    shape = tuple(axis.size for axis in axes.values())
    if int(np.prod(shape)) > MAX_CASES:
        raise ValueError(f"the sweep grid has {int(np.prod(shape)):,} cases; at most {MAX_CASES:,} run in one call")
    numeric = [name for name in SCALARS if name not in ("limit_leg", "friction_ratio_unbounded")]
    out = {name: np.full(shape, np.nan) for name in numeric}
    limit_leg = np.full(shape, "", dtype=object)
    unbounded = np.zeros(shape, dtype=bool)
    valid = np.zeros(shape, dtype=bool)
    error = np.full(shape, "", dtype=object)
    limits = {}  # the limit speed does not depend on v
    bar = progress_bar(int(np.prod(shape)), progress)
    for index in np.ndindex(*shape):
        values = {
            name: axis[i] if name in LAW_FIELDS else float(axis[i]) for (name, axis), i in zip(axes.items(), index)
        }
        try:
            case_robot = robot.replace(**{k: v for k, v in values.items() if k in ROBOT_FIELDS})
            case_gait = dataclasses.replace(gait, **{k: v for k, v in values.items() if k in GAIT_FIELDS})
            key = (case_robot, case_gait.clearance, case_gait.swing_z, case_gait.swing_x)
            if key not in limits:
                limits[key] = limit_speed(case_robot, case_gait, lateral=split.lateral)
            scalars = case_scalars(case_robot, case_gait, checked=True, split=split)
        except ValueError as exc:
            error[index] = str(exc)
        else:
            limit = limits[key]
            out["v_max"][index] = limit.v
            out["limit_t"][index] = limit.t
            limit_leg[index] = limit.leg
            for name in numeric:
                if name in scalars:
                    out[name][index] = scalars[name]
            unbounded[index] = scalars["friction_ratio_unbounded"]
            valid[index] = True
        bar.update(1)
    bar.close()
    return SweepResult(
        axes=axes, limit_leg=limit_leg, friction_ratio_unbounded=unbounded, valid=valid, error=error, **out
    )


def case_scalars(robot: Robot, gait: Gait, checked: bool = False, split=DEFAULT_SPLIT) -> dict:
    """Peak thrusts and power, friction ratio, settled normal force and motor energy
    over one period at gait.v.

    Samples every phase at its two exact ends (one-sided) and at the nodes of the
    composite Gauss-Legendre rule that integrates the motor work.  ``checked``:
    reachability was already checked for this robot, swing law and clearance
    (slider positions at a gait fraction do not depend on v).
    """
    plan = schedule(robot, gait)
    if not checked:
        check_reachable(robot, plan)
    nodes, unit_weights = unit_rule()
    weights = np.tile(unit_weights * plan.T, 4)
    # First the exact ends and the settle instants of every phase, then the quadrature nodes.
    within = np.array([0.0, 1.0, SETTLE_FRACTION, 1.0 - SETTLE_FRACTION])
    first = within.size * 4
    phase = np.concatenate([np.repeat(np.arange(4), within.size), np.repeat(np.arange(4), nodes.size)])
    since = np.concatenate([np.tile(within, 4), np.tile(nodes, 4)]) * plan.T
    forces = resolve(robot, plan, phase, since, split)
    raise_on_status(forces, plan.phase_start[phase] + since, robot, plan, gait)
    support, mu, normal = forces.support, forces.mu, forces.normal
    weight = robot.total_mass * robot.g
    loaded = support & (normal > 1e-9 * weight)
    friction = np.hypot(forces.friction, forces.friction_y)  # the tangential force
    ends = np.zeros_like(support)
    ends[:, :first] = np.tile((within == 0.0) | (within == 1.0), 4)
    unloaded_with_friction = support & ends & ~loaded & (np.abs(friction) > 1e-6 * weight)
    # Settled feet: down for SETTLE_FRACTION T since touch-down and for as long before lift-off.
    down_for = ((phase[None, :] - np.array(SWING_PHASE)[:, None] - 1) % 4) * plan.T + since[None, :]
    tolerance = 1e-9 * plan.T  # the settle instants themselves count
    settled = (
        support
        & (down_for >= SETTLE_FRACTION * plan.T - tolerance)
        & (down_for <= (3.0 - SETTLE_FRACTION) * plan.T + tolerance)
    )
    states, _ = slider_states_at(plan, phase, since)
    power = np.stack([forces.thrust_x * states[:, :, STATE_XD].T, forces.thrust_z * states[:, :, STATE_ZD].T])
    positive = float(np.sum(np.maximum(power[:, :, first:], 0.0) * weights))
    distance = gait.v * plan.tau
    return {
        "peak_F_D": float(np.max(np.abs(forces.thrust_x))),
        "peak_F_A": float(np.max(forces.thrust_z)),
        "peak_power": float(np.max(np.abs(power))),
        "peak_friction_ratio": float(np.max(mu[loaded], initial=0.0)),
        "friction_ratio_unbounded": bool(np.any(unloaded_with_friction)),
        "min_N_settled": float(np.min(normal[settled])),
        "cost_of_transport": positive / (weight * distance),
        "energy_per_metre": positive / distance,
    }


def linspace_axis(spec: str) -> np.ndarray:
    """'start:stop:count' (inclusive) or 'a,b,c' -> values."""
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
        return np.linspace(start, stop, count)
    try:
        return np.array([float(v) for v in spec.split(",") if v.strip()])
    except ValueError:
        raise ValueError(f"grid values {spec!r} must be numbers separated by commas") from None


__all__ = ["SweepResult", "sweep", "case_scalars", "linspace_axis", "progress_bar"]
