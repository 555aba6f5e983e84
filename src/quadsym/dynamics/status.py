"""Why a point or a design case could not be solved: one vocabulary of status codes,
their names and what each means, for the solver's per-point status (``Forces.status``)
and the batch kernels' failure table (``tables.F_STATUS``).  The messages that name
the leg, the instant and the numbers are built where that context is known
(``engine.raise_on_status``, ``failures.failure_message``, which falls back to the
meaning here).  A new code is a row here and its message there."""

from __future__ import annotations

from typing import NamedTuple


class Status(NamedTuple):
    code: int
    name: str
    meaning: str


STATUS_TABLE = (
    Status(0, "ok", "solved"),
    Status(1, "degenerate-support", "the support feet are collinear: the normal forces are not determined"),
    Status(3, "unreachable", "a leg cannot reach its slider positions: |AD| >= 2 L1"),
    Status(4, "no-leg-plane", "a leg's plane is undefined (rho = 0): phi has no value"),
    Status(5, "not-finite", "a result is NaN or infinite (tested after the kernels, outside fastmath)"),
    Status(6, "not-finite-parts", "the limit speed's parts N0 or N2 are not finite"),
    Status(7, "no-walking-speed", "v_max = 0: the design has no speed of its own to give its figures at"),
    Status(8, "no-speed-limit", "v_max is infinite: there is no v_max to give the design's figures at"),
    Status(9, "stroke-x", "the gait needs more x-slider travel than the robot's x_stroke"),
    Status(10, "stroke-z", "the gait needs more z-slider travel than the robot's z_stroke"),
)
STATUS = {status.name: status for status in STATUS_TABLE}
MEANINGS = {status.code: status.meaning for status in STATUS_TABLE}

# The codes by name, as the kernels compare them (plain ints: numba constants).
OK = STATUS["ok"].code
REACHABLE = OK  # the reach test's word for it
DEGENERATE_SUPPORT = STATUS["degenerate-support"].code
UNREACHABLE = STATUS["unreachable"].code
NO_LEG_PLANE = STATUS["no-leg-plane"].code
NOT_FINITE = STATUS["not-finite"].code
NOT_FINITE_PARTS = STATUS["not-finite-parts"].code
NO_WALKING_SPEED = STATUS["no-walking-speed"].code
NO_SPEED_LIMIT = STATUS["no-speed-limit"].code
STROKE_X = STATUS["stroke-x"].code
STROKE_Z = STATUS["stroke-z"].code
