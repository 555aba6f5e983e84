"""The crawl gait's numbers, written once for one gait and for many (docs/model.md, "Gait").

``gait_cases`` turns robot and gait field values into arrays over n cases: what
the slider laws need that does not depend on the speed.  ``swing_conditions`` and
``laws_at_speed`` then give the slider laws of case c at a constant speed.  The
solve's ``schedule`` runs these functions as Python on one case; the batch kernels
of sweeps and limit speeds compile the very same functions with numba, so that the
two build the gait alike, and a new gait field is handled in one place.

Plain Python and numpy; nothing here compiles.  ``swing_conditions`` and
``laws_at_speed`` are numba-compilable as written (they call no other Python function).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import NamedTuple

import numpy as np

from quadsym.model.gait_fields import GAIT_FIELDS
from quadsym.model.robot import Robot, pantograph_ratio, support_slider_height
from quadsym.model.swing import CONDITIONS_TO_COEFFICIENTS, PAPER_SERIES, QUINTIC, SWING_X_LAWS, swing_z_coefficients

# The paper's duty factor: each foot is down for 3/4 of the period, three always down.
PAPER_DUTY = 0.75
# Front legs stroke over [b, b + l], rear legs over [-(b + l), -b].
IS_FRONT = np.array([True, True, False, False])
# The conditions-to-coefficients matrices of the swing-x laws, indexed by law id.
LAW_MATRICES = np.ascontiguousarray(
    np.stack([CONDITIONS_TO_COEFFICIENTS[PAPER_SERIES], CONDITIONS_TO_COEFFICIENTS[QUINTIC]])
)
# The robot and gait fields that ``gait_cases`` reads (a sweep may vary each of them).
ROBOT_INPUTS = ("L1", "L2", "l", "b", "h", "z_D")
NUMBER_INPUTS = ("v", "clearance", "duty")
GAIT_INPUTS = (*NUMBER_INPUTS, "swing_x", "swing_z")


class SliderLaws(NamedTuple):
    """What the numba kernels need to evaluate every slider at any point (Schedule.laws)."""

    periodic: bool
    phase_start: np.ndarray
    phase_T: np.ndarray
    phase_speed: np.ndarray
    swing_x_law: int
    swing_coefficients: np.ndarray
    swing_z_polynomial: np.ndarray
    swing_depth: float
    l: float
    z0: float
    rear_end: np.ndarray
    a: float
    ratio: float
    swing_T: np.ndarray
    swing_leg: np.ndarray
    swing_phase: np.ndarray
    stroke_divisor: float
    touch_down_lag: float


class GaitCases(NamedTuple):
    """n gaits as arrays over the cases: everything of their slider laws but the speed."""

    ratio: np.ndarray  # (n,) pantograph ratio k
    stroke: np.ndarray  # (n,) support stroke l [m]
    z0: np.ndarray  # (n,) z_A of a support leg [m]
    rear_end: np.ndarray  # (n, 4) x_D at the rear end of each leg's stroke [m]
    step: np.ndarray  # (n,) body displacement per phase, k l / (4 duty) [m]
    v: np.ndarray  # (n,) the gait's speed [m/s]
    swing_x_law: np.ndarray  # (n,) int64, swing.PAPER_SERIES or swing.QUINTIC
    swing_z_polynomial: np.ndarray  # (n, terms) f(u) coefficients, zero-padded
    swing_depth: np.ndarray  # (n,) z_A drop at the peak foot height, H / (k - 1) [m]
    conditions_to_coefficients: np.ndarray  # (2, 6, 6) by swing-x law id
    duty: np.ndarray  # (n,) fraction of the period a foot is down
    swing_share: np.ndarray  # (n,) a swing's duration over a phase's, 4 (1 - duty)
    stroke_divisor: np.ndarray  # (n,) 4 duty: x_D runs back l / divisor per whole phase
    touch_down_lag: np.ndarray  # (n,) x_D's travel while four feet are down after a touch-down [m]
    swing_leg: np.ndarray  # (n, 4) int64, the leg swinging in each phase
    swing_phase: np.ndarray  # (n, 4) int64, the phase in which each leg swings


def field_arrays(robot: Robot, gait, values: Mapping, n: int, names) -> dict:
    """name -> (n,) float array for each of ``names``: from ``values`` where given (a
    writable copy, one kernel type whatever n is), else the gait's value where the
    gait-field table has the name, else the robot's."""

    def column(name):
        if name in values:
            return np.array(values[name], dtype=np.float64)
        source = gait if name in GAIT_FIELDS else robot
        return np.full(n, float(getattr(source, name)))

    return {name: column(name) for name in names}


def gait_cases(robot: Robot, gait, values: Mapping | None = None, n: int = 1) -> GaitCases:
    """The gaits of n cases: ``robot`` and ``gait`` with the fields in ``values``
    (name -> n values; swing_x by name, swing_z by name or coefficients) replaced case
    by case.  The values must be valid for their fields (``sweep`` checks every axis)."""
    values = dict(values or {})
    fields = field_arrays(robot, gait, values, n, (*ROBOT_INPUTS, *NUMBER_INPUTS))
    k = pantograph_ratio(fields["L1"], fields["L2"])
    b, stroke, duty = fields["b"], fields["l"], fields["duty"]
    rear_end = np.where(IS_FRONT[None, :], b[:, None], -(b + stroke)[:, None])
    law_ids = np.full(n, SWING_X_LAWS[gait.swing_x], dtype=np.int64)
    if "swing_x" in values:
        law_ids = np.array([SWING_X_LAWS[law] for law in values["swing_x"]], dtype=np.int64)
    return GaitCases(
        ratio=k,
        stroke=stroke,
        z0=support_slider_height(k, fields["z_D"], fields["h"]),
        rear_end=np.ascontiguousarray(rear_end),
        step=k * stroke / (4.0 * duty),
        v=fields["v"],
        swing_x_law=law_ids,
        swing_z_polynomial=height_polynomials(gait, values.get("swing_z"), n),
        swing_depth=fields["clearance"] / (k - 1.0),
        conditions_to_coefficients=LAW_MATRICES,
        duty=duty,
        swing_share=4.0 * (1.0 - duty),
        stroke_divisor=4.0 * duty,
        touch_down_lag=stroke * (duty - PAPER_DUTY) / duty,
        swing_leg=np.tile(np.array(gait.swing_legs, dtype=np.int64), (n, 1)),
        swing_phase=np.tile(np.array(gait.swing_phases, dtype=np.int64), (n, 1)),
    )


def height_polynomials(gait, laws, n: int) -> np.ndarray:
    """(n, terms) coefficients of the foot-height laws, zero-padded: the gait's, or one
    per case from ``laws`` (names or coefficient tuples)."""
    if laws is None:
        rows = [gait.swing_z_polynomial]
    else:
        unique = {}
        rows = [unique.setdefault(law, swing_z_coefficients(law)) for law in laws]
    terms = max(len(row) for row in rows)
    polynomial = np.zeros((len(rows), terms))
    for index, row in enumerate(rows):
        polynomial[index, : len(row)] = row
    return np.array(np.broadcast_to(polynomial, (n, terms)), order="C")  # writable


def swing_conditions(cases: GaitCases, c: int, speed: float) -> np.ndarray:
    """The swing legs' boundary conditions (4, 6) at constant speed ``speed``, in the
    swing-x law's own variable, where the conditions-to-coefficients map is fixed.

    The swing leg of each phase goes from the rear end to the front end of its stroke
    with the support legs' rate and acceleration at both ends (eq 13), over the swing's
    duration (the whole phase at the paper's duty factor)."""
    T = cases.step[c] / speed
    swing_T = T * cases.swing_share[c]
    unit = 2.0 * swing_T / math.pi if cases.swing_x_law[c] == PAPER_SERIES else swing_T
    rate = -speed / cases.ratio[c] * unit
    acceleration = -0.0 / cases.ratio[c] * unit**2
    conditions = np.empty((4, 6))
    for phase in range(4):
        start = cases.rear_end[c, cases.swing_leg[c, phase]]
        conditions[phase, 0], conditions[phase, 1], conditions[phase, 2] = start, rate, acceleration
        conditions[phase, 3], conditions[phase, 4] = start + cases.stroke[c], rate
        conditions[phase, 5] = acceleration
    return conditions


def laws_at_speed(cases: GaitCases, c: int, speed: float, coefficients: np.ndarray) -> SliderLaws:
    """The slider laws of case c at constant speed ``speed``, given the swing
    coefficients (4, 6) of its ``swing_conditions``: one period of four equal phases."""
    T = cases.step[c] / speed
    phase_start = np.empty(5)
    phase_start[0] = 0.0
    for phase in range(4):
        phase_start[phase + 1] = phase_start[phase] + T  # as a cumulative sum
    return SliderLaws(
        True,
        phase_start,
        np.full(4, T),
        np.full(4, speed),
        cases.swing_x_law[c],
        coefficients,
        cases.swing_z_polynomial[c],
        cases.swing_depth[c],
        cases.stroke[c],
        cases.z0[c],
        cases.rear_end[c],
        0.0,
        cases.ratio[c],
        np.full(4, T * cases.swing_share[c]),
        cases.swing_leg[c],
        cases.swing_phase[c],
        cases.stroke_divisor[c],
        cases.touch_down_lag[c],
    )


def stride(robot: Robot, gait) -> float:
    """The body's travel per gait period [m]: four phases of k l / (4 duty), so k l / duty
    (4 k l / 3 at the paper's duty factor)."""
    return 4.0 * phase_step(robot, gait.duty)


def stride_change(robot: Robot, gait) -> tuple | None:
    """(stride, the paper's stride) [m] where the robot's geometry or the duty factor
    changed the body's travel per period from the paper's 4 k l / 3; None where not."""
    own, paper = stride(robot, gait), 4.0 * phase_step(Robot.paper(), PAPER_DUTY)
    return None if own == paper else (own, paper)


def phase_step(robot: Robot, duty: float = PAPER_DUTY) -> float:
    """Body displacement per phase, a quarter period: k l / (4 duty) [m], k l / 3 at
    the paper's duty factor (eq 12)."""
    return robot.k * robot.l / (4.0 * duty)
