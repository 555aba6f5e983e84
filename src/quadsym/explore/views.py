"""What the explorer shows for one design, computed from the API alone (no web framework):
the force curves over one period, the friction ratio each foot needs, the machine's
frames, the limit speed and slopes, the motor table and the cost of transport.
``design_views`` is the one call behind every knob.

Over stepped ground the curves and frames cover the crossing, in whole periods
(``present.animation.crossing_window``), and the limit speed and slopes, the motor
table and the cost of transport are left out (the crossing's take a fraction of a
second each, too slow for a slider; ``quadsym steps`` and ``quadsym motors`` give
them) with a line that says so."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from quadsym.dynamics.api import solve
from quadsym.dynamics.engine import solver_options
from quadsym.explore import one_line
from quadsym.model.gait import schedule
from quadsym.model.robot import LEGS
from quadsym.present.animation import Frames, crossing_window, frames_at
from quadsym.present.curves import PeriodCurves, crossing_curves, period_curves
from quadsym.present.links import Design
from quadsym.studies.energy import Energy, energy, motor_rows
from quadsym.studies.limit import LimitSpeed, limit_speed
from quadsym.studies.terrain import LimitSlope, limit_slopes

# The default grid: points per phase of the force curves, frames per period of the machine.
POINTS_PER_PHASE = 201
FRAMES_PER_PERIOD = 48
# A crossing longer than this many periods is shown over its first ones (a flight of
# stairs may take hundreds); the points per phase shrink so that the curves hold at
# most CROSSING_POINTS points a quantity.
CROSSING_PERIODS = 16
CROSSING_POINTS = 16 * POINTS_PER_PHASE
# What a stepped design leaves out, in one line.
STEPPED_UNAVAILABLE = (
    "over steps the explorer leaves out the limit speed, the limit slopes, the motor table and the cost of "
    "transport (quadsym steps and quadsym motors give the crossing's): the views show the forces over the crossing"
)


@dataclass(frozen=True)
class SwingBand:
    """One swing: the leg and its interval [start, end] in seconds."""

    leg: str
    start: float
    end: float


@dataclass(frozen=True)
class FrictionView:
    """The friction ratio |F|/N each support foot needs over the curves' grid: t (n,),
    ratio (4, n) (NaN for a swinging foot, inf for an unloaded one with friction),
    slipping (4, n) where no split fits the cones at mu (all False without mu)."""

    t: np.ndarray
    ratio: np.ndarray
    slipping: np.ndarray
    mu: float | None


@dataclass(frozen=True)
class DesignViews:
    """Everything the explorer draws for ``design``.

    limit and energy are None for an accelerating gait (both need a constant speed)
    and over stepped ground (left out there), ``unavailable`` then says
    why; slopes: the limit slopes (up, down) at the split's mu (None: unbounded), None
    for an accelerating, banked or stepped gait; notes: the warnings of
    a solve over the curves' grid, one line each (the GaitWarnings it gives go to
    Python's warnings as every solve's)."""

    design: Design
    curves: PeriodCurves
    frames: Frames
    swings: tuple
    limit: LimitSpeed | None
    energy: Energy | None
    motors: list
    notes: tuple
    friction: FrictionView | None = None
    slopes: tuple[LimitSlope, LimitSlope] | None = None
    unavailable: str = ""


def swing_bands(design: Design, curves: PeriodCurves | None = None) -> tuple:
    """The four swings of the first period (or start-up) in time order; with a
    crossing's ``curves``, every swing in them."""
    plan = schedule(design.robot, design.gait)
    if curves is not None and design.gait.stepped:
        swing_T = float(plan.swing_T[0])
        return tuple(
            SwingBand(LEGS[leg], float(t[0]), float(t[0]) + swing_T) for leg, t in zip(curves.swing_legs, curves.t)
        )
    return tuple(
        SwingBand(LEGS[plan.swing_legs[k]], float(plan.phase_start[k]), float(plan.phase_start[k] + plan.swing_T[k]))
        for k in range(4)
    )


def _go_on() -> None:
    """The default between stages of a build: never stop."""


def design_views(
    design: Design,
    points_per_phase: int = POINTS_PER_PHASE,
    frames_per_period: int = FRAMES_PER_PERIOD,
    go_on=_go_on,
) -> DesignViews:
    """The explorer's views of a design; a design the API refuses raises its ValueError.
    ``go_on()`` is called between the stages and may raise to stop the build there
    (the explorer stops the build of a page that has closed)."""
    robot, gait = design.robot, design.gait
    split = solver_options(**design.split)
    crossing = ""
    if gait.stepped:
        start, periods = crossing_window(robot, gait)
        if periods > CROSSING_PERIODS:
            crossing = f" (its first {CROSSING_PERIODS} of {periods} periods)"
            periods = CROSSING_PERIODS
        points = max(21, min(points_per_phase, CROSSING_POINTS // (4 * periods)))
        curves = crossing_curves(robot, gait, start, periods, points, split)
    else:
        curves = period_curves(robot, gait, points_per_phase, split)
    go_on()
    start, end = float(curves.t[0][0]), float(curves.t[-1][-1])
    count = frames_per_period * (len(curves.t) // 4)
    t = start + (end - start) * np.arange(count) / count if gait.stepped else np.linspace(0.0, end, count + 1)[:-1]
    machine = frames_at(robot, gait, t, design.split)
    go_on()
    # The warnings of a solve over the curves' grid, as a solve gives them (Result.notes).
    grid = np.concatenate(curves.t)
    solved = solve(robot, gait, grid, **design.split)
    friction = FrictionView(grid, solved.mu_required, solved.slipping, solved.mu)
    limit = result = slopes = None
    unavailable = ""
    if gait.stepped:
        unavailable = f"{STEPPED_UNAVAILABLE}, t = {start:.4g} to {end:.4g} s{crossing}"
    elif gait.periodic:
        go_on()
        if design.lateral and design.mu is not None:
            unavailable = "the limit speed with mu and lateral friction is not available (without mu it is)"
        else:
            limit = limit_speed(robot, gait, lateral=design.lateral, mu=design.mu)
        go_on()
        result = energy(robot, gait, 1.0, **design.split)
        if gait.bank == 0.0:
            go_on()
            up = limit_slopes(robot, gait, [design.mu], "up")[0]
            go_on()
            slopes = (up, limit_slopes(robot, gait, [design.mu], "down")[0])
    else:
        unavailable = "the limit speed and the motor figures need a constant speed (a = 0)"
    return DesignViews(
        design=design,
        curves=curves,
        frames=machine,
        swings=swing_bands(design, curves),
        limit=limit,
        energy=result,
        motors=motor_rows(result) if result is not None else [],
        notes=tuple(one_line(note) for note in solved.notes),
        friction=friction,
        slopes=slopes,
        unavailable=unavailable,
    )


__all__ = [
    "DesignViews",
    "FrictionView",
    "FRAMES_PER_PERIOD",
    "POINTS_PER_PHASE",
    "STEPPED_UNAVAILABLE",
    "SwingBand",
    "design_views",
    "swing_bands",
]
