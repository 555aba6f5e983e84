"""The explorer's sweep: two fields over their ranges, a row of the grid at a time in a
background thread, so that the page shows its progress and the sliders stay live.

A row is one ``quadsym.sweep`` call on one thread (the other core answers the sliders);
the numbers are sweep's own."""

from __future__ import annotations

import threading
from dataclasses import dataclass

import numpy as np

from quadsym.explore import one_line
from quadsym.model.gait_fields import LAW_FIELDS, SWEEPABLE_FIELDS
from quadsym.model.robot import PER_LEG_FIELDS, RANGE_FIELDS, Robot
from quadsym.present.links import Design
from quadsym.studies.sweep import sweep

# The fields a sweep may run over: the scalar robot fields that shape the dynamics
# and the gait's numbers.
SWEEP_FIELDS = tuple(
    name for name in Robot.__dataclass_fields__ if name not in PER_LEG_FIELDS and name not in RANGE_FIELDS
) + tuple(name for name in SWEEPABLE_FIELDS if name not in LAW_FIELDS)
# What the heat map can show: SweepResult's scalars, with their units.
QUANTITIES = {
    "v_max": "m/s",
    "cost_of_transport": "",
    "energy_per_metre": "J/m",
    "peak_power": "W",
    "peak_F_D": "N",
    "peak_F_A": "N",
    "peak_friction_ratio": "",
    "min_N_settled": "N",
}
# Points per axis the page accepts (at most 10^4 cases, a few seconds).
MAX_POINTS = 100


@dataclass(frozen=True)
class SweepSpec:
    """Two fields, their values and the quantity shown."""

    x_name: str
    x_values: np.ndarray
    y_name: str
    y_values: np.ndarray
    quantity: str = "v_max"


def sweep_spec(x_name, x_range, y_name, y_range, quantity="v_max") -> SweepSpec:
    """A checked spec; ranges are (start, stop, points)."""
    for role, name in (("x", x_name), ("y", y_name)):
        if name not in SWEEP_FIELDS:
            raise ValueError(f"sweep {role} field must be one of {', '.join(SWEEP_FIELDS)}, got {name!r}")
    if x_name == y_name:
        raise ValueError(f"the sweep's two fields must differ, got {x_name} twice")
    if quantity not in QUANTITIES:
        raise ValueError(f"sweep quantity must be one of {', '.join(QUANTITIES)}, got {quantity!r}")
    axes = []
    for name, (start, stop, points) in ((x_name, x_range), (y_name, y_range)):
        if not (isinstance(points, (int, np.integer)) and 1 <= points <= MAX_POINTS):
            raise ValueError(f"points of {name} must be a whole number from 1 to {MAX_POINTS}, got {points!r}")
        if not (np.isfinite(start) and np.isfinite(stop)):
            raise ValueError(f"the range of {name} must be finite, got {start!r} to {stop!r}")
        axes.append(np.linspace(float(start), float(stop), int(points)))
    return SweepSpec(x_name, axes[0], y_name, axes[1], quantity)


class SweepJob:
    """A sweep running in a background thread.  ``values`` (rows y, columns x) fills in
    row by row, NaN where not yet done or invalid; ``errors`` holds each invalid case's
    reason; ``done`` counts finished rows.  ``cancel`` stops it after the current row."""

    def __init__(self, design: Design, spec: SweepSpec):
        self.design, self.spec = design, spec
        shape = (spec.y_values.size, spec.x_values.size)
        self.values = np.full(shape, np.nan)
        self.errors = np.full(shape, "", dtype=object)
        self.done = 0
        self.failure = ""
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="quadsym-sweep", daemon=True)

    @property
    def rows(self) -> int:
        return self.spec.y_values.size

    @property
    def finished(self) -> bool:
        return self.done == self.rows or bool(self.failure) or (self._stop.is_set() and not self._thread.is_alive())

    def start(self) -> SweepJob:
        self._thread.start()
        return self

    def cancel(self) -> None:
        self._stop.set()

    def join(self, timeout: float | None = None) -> None:
        self._thread.join(timeout)

    def _run(self) -> None:
        design, spec = self.design, self.spec
        for row, y in enumerate(spec.y_values):
            if self._stop.is_set():
                return
            try:
                result = sweep(
                    design.robot,
                    design.gait,
                    {spec.y_name: [float(y)], spec.x_name: spec.x_values},
                    threads=1,
                    **design.split,
                )
            except ValueError as exc:  # the whole sweep refused (e.g. an accelerating gait)
                self.failure = one_line(exc)
                return
            except Exception as exc:  # noqa: BLE001 - the page shows one line, never a traceback
                self.failure = f"internal error ({type(exc).__name__}: {one_line(exc)})"
                return
            self.values[row] = getattr(result, spec.quantity)[0]
            self.errors[row] = result.error[0]
            self.done = row + 1


__all__ = ["MAX_POINTS", "QUANTITIES", "SWEEP_FIELDS", "SweepJob", "SweepSpec", "sweep_spec"]
