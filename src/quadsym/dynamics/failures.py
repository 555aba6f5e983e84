"""A row of the batch kernels' failure table in words: the messages of solve's own checks."""

from __future__ import annotations

import numpy as np

from quadsym.dynamics.engine import cause_text, collinear_message, likely_causes, not_finite_message
from quadsym.dynamics.status import (
    DEGENERATE_SUPPORT,
    MEANINGS,
    NO_LEG_PLANE,
    NO_SPEED_LIMIT,
    NO_WALKING_SPEED,
    NOT_FINITE,
    NOT_FINITE_PARTS,
    STROKE_X,
    STROKE_Z,
    UNREACHABLE,
)
from quadsym.dynamics.tables import F_LEG, F_STATUS, F_SUPPORT, F_T, F_X, F_Z
from quadsym.dynamics.validation import check_strokes, no_leg_plane_message, unreachable_message
from quadsym.model.robot import Robot


def failure_message(record: np.ndarray, robot: Robot, gait) -> str:
    """A row of a failure table in words (the messages of solve's own checks)."""
    status, leg, t = int(record[F_STATUS]), int(record[F_LEG]), float(record[F_T])
    if status == UNREACHABLE:
        return unreachable_message(robot, leg, t, float(record[F_X]), float(record[F_Z]))
    if status == NO_LEG_PLANE:
        return no_leg_plane_message(leg)
    if status == NOT_FINITE:
        return not_finite_message(t, robot, gait)
    if status == NOT_FINITE_PARTS:
        return "the normal forces are not finite: " + cause_text(likely_causes(robot, gait))
    if status in (STROKE_X, STROKE_Z):
        return stroke_failure_message(robot, gait, "x" if status == STROKE_X else "z")
    if status == NO_WALKING_SPEED:
        return "the design cannot walk (v_max = 0): there is no speed of its own to give its figures at"
    if status == NO_SPEED_LIMIT:
        return "the design has no limit speed (v_max infinite): there is no v_max to give its figures at"
    if status == DEGENERATE_SUPPORT:
        mask = int(record[F_SUPPORT])
        return collinear_message([j for j in range(4) if mask >> j & 1], t)
    return MEANINGS.get(status, f"unknown status code {status}")


def stroke_failure_message(robot: Robot, gait, slider: str) -> str:
    """check_strokes' message for a case a sweep refused."""
    try:
        check_strokes(robot, gait, None)
    except ValueError as exc:
        return str(exc)
    return f"the gait needs more {slider}-slider stroke than Robot.{slider}_stroke"
