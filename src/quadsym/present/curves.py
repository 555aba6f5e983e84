"""Force curves over one period, phase by phase, with both one-sided ends of each phase
(and over a stepped gait's crossing, ``crossing_curves``)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from quadsym.dynamics.engine import DEFAULT_SPLIT, raise_on_status, resolve
from quadsym.dynamics.validation import check_reachable
from quadsym.model.gait import SWING_LEG, Gait, schedule
from quadsym.model.quantities import FORCE_NAMES
from quadsym.model.robot import Robot

QUANTITIES = FORCE_NAMES
# Quantities that vanish on a swinging leg (no ground contact): drawn only during support.
CONTACT_QUANTITIES = ("N", "F")
# A change at a phase boundary larger than this share of the quantity's largest size is a jump.
JUMP_SHARE = 1e-3


@dataclass(frozen=True)
class PeriodCurves:
    """Per phase k, arrays of shape (4, points) over [t_k, t_k+1], both ends included
    (the end value is the limit from inside the phase, so jumps show as gaps): four
    phases, or over a stepped crossing (``crossing_curves``) as many as it takes."""

    T: float
    t: list  # per phase, (points,)
    values: dict  # quantity -> list per phase of (4, points)
    support: list  # per phase, (4, points)
    periodic: bool = True  # phase 4 is phase 0 again (constant speed)
    swing_legs: tuple = SWING_LEG  # the leg swinging in each phase

    @property
    def tau(self) -> float:
        return 4.0 * self.T

    def drawn(self, quantity: str, k: int) -> np.ndarray:
        """Phase k's values as drawn (4, points): NaN where a foot is not down, for the ground forces."""
        values = self.values[quantity][k]
        return np.where(self.support[k], values, np.nan) if quantity in CONTACT_QUANTITIES else values

    def joined(self, quantity: str) -> tuple[np.ndarray, np.ndarray]:
        """(t, drawn values (4, n)) with a NaN column between phases: lines break at the jumps."""
        times, columns = [], []
        for k in range(len(self.t)):
            times += [self.t[k], [np.nan]]
            columns += [self.drawn(quantity, k), np.full((4, 1), np.nan)]
        return np.concatenate(times[:-1]), np.concatenate(columns[:-1], axis=1)

    def jumps(self, quantity: str) -> list:
        """(leg, phase before, value before, value after) at each phase boundary where a
        leg's drawn value jumps (a foot not down counting as 0 and given as NaN), leg by
        leg; an accelerating gait does not wrap around."""
        scale = max(1e-9, float(np.nanmax(np.abs(np.concatenate(self.values[quantity], axis=1)))))
        found, phases = [], len(self.t)
        for leg in range(4):
            for k in range(1, phases + 1 if self.periodic else phases):
                before, after = self._end(quantity, k - 1, leg, -1), self._end(quantity, k % phases, leg, 0)
                if abs(np.nan_to_num(after) - np.nan_to_num(before)) > JUMP_SHARE * scale:
                    found.append((leg, k - 1, before, after))
        return found

    def _end(self, quantity: str, k: int, leg: int, i: int) -> float:
        down = quantity not in CONTACT_QUANTITIES or self.support[k][leg, i]
        return float(self.values[quantity][k][leg, i]) if down else np.nan

    def jump(self, quantity: str, boundary: int) -> np.ndarray:
        """Per leg, value after minus value before the boundary t_k (k = 0..3, t_0 = t_4)."""
        after = self.values[quantity][boundary][:, 0]
        before = self.values[quantity][(boundary - 1) % len(self.t)][:, -1]
        return after - before


def period_curves(robot: Robot, gait: Gait, points_per_phase: int = 1001, split=DEFAULT_SPLIT) -> PeriodCurves:
    """The first four phases (one period at constant speed; a start-up when accelerating),
    with the friction split ``split`` (engine.solver_options)."""
    plan = schedule(robot, gait)
    check_reachable(robot, plan)
    within = np.linspace(0.0, 1.0, points_per_phase)
    phase = np.repeat(np.arange(4), within.size)
    durations = plan.phase_T[phase]
    starts = plan.phase_start[phase]
    since = np.tile(within, 4) * durations
    forces = resolve(robot, plan, phase, since, split)
    raise_on_status(forces, starts + since, robot, plan, gait)
    outputs = (forces.normal, forces.friction, forces.thrust_x, forces.thrust_z)
    by_phase = lambda a: [a[..., k * within.size : (k + 1) * within.size] for k in range(4)]  # noqa: E731
    return PeriodCurves(
        T=plan.T,
        t=by_phase(starts + since),
        values={q: by_phase(values) for q, values in zip(QUANTITIES, outputs)},
        support=by_phase(forces.support),
        periodic=plan.periodic,
        swing_legs=plan.swing_legs,
    )


def crossing_curves(
    robot: Robot, gait: Gait, start: float, periods: int, points_per_phase: int = 1001, split=DEFAULT_SPLIT
) -> PeriodCurves:
    """A stepped gait's curves over ``periods`` whole periods from ``start`` [s] (a
    period start: ``present.animation.crossing_window``), phase by phase as
    ``period_curves``; not periodic (the last phase does not wrap to the first)."""
    from quadsym.dynamics.stepped import check_reachable_stepped

    plan = schedule(robot, gait)
    T, phases = plan.T, 4 * int(periods)
    first = int(round(start / T))
    within = np.linspace(0.0, 1.0, points_per_phase)
    phase = np.repeat(first + np.arange(phases), within.size)
    since = np.tile(within, phases) * T
    times = phase * T + since
    check_reachable_stepped(robot, plan, times)
    forces = resolve(robot, plan, phase, since, split)
    raise_on_status(forces, times, robot, plan, gait)
    outputs = (forces.normal, forces.friction, forces.thrust_x, forces.thrust_z)
    by_phase = lambda a: [a[..., k * within.size : (k + 1) * within.size] for k in range(phases)]  # noqa: E731
    return PeriodCurves(
        T=T,
        t=by_phase(times),
        values={q: by_phase(values) for q, values in zip(QUANTITIES, outputs)},
        support=by_phase(forces.support),
        periodic=False,
        swing_legs=tuple(plan.swing_legs[(first + k) % 4] for k in range(phases)),
    )
