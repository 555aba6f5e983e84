"""Many design cases per numba call: the limit speed and the sweep scalars, from Python.

``limit_speed`` and ``sweep`` both run here, so a case gets the same numbers,
bit for bit, whether it is asked for alone or among a million others.  Python
works per chunk of cases, never per case: ``designs`` turns robot and gait
field values into arrays over the cases, and the kernels (``kernels.cases``,
``kernels.limit_search``, ``kernels.sweep_scalars``) derive the rest of each case
(leg weights, swing coefficients) themselves.  Their tables' columns are named in
``tables``; a failed case's status in ``status``, in words by ``failures``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numba
import numpy as np

from quadsym.dynamics import forces
from quadsym.dynamics.engine import in_threads
from quadsym.dynamics.jit import serial_pipeline_note_off
from quadsym.dynamics.kernels.cases import SAMPLES, Designs
from quadsym.dynamics.kernels.limit_search import limit_cases
from quadsym.dynamics.kernels.sweep_scalars import scalar_cases
from quadsym.dynamics.status import STROKE_X, STROKE_Z
from quadsym.dynamics.tables import F_STATUS, FAILURE_WIDTH, LIMIT_WIDTH, SCALAR_WIDTH
from quadsym.dynamics.validation import needed_strokes
from quadsym.generated import leg_dynamics as dyn
from quadsym.generated import leg_weights as lw
from quadsym.model.gait import PAPER_DUTY, gravity_parts
from quadsym.model.gait_fields import SWEEPABLE_FIELDS
from quadsym.model.gait_laws import GAIT_INPUTS, field_arrays, gait_cases
from quadsym.model.robot import MASS_FIELDS, PER_LEG_FIELDS, Robot, whole_mass

# Where each sweepable gait field goes: the slider laws (model.gait_laws) or gravity.
GRAVITY_INPUTS = ("slope", "bank")
_unplaced = set(SWEEPABLE_FIELDS) - set(GAIT_INPUTS) - set(GRAVITY_INPUTS)
if _unplaced:  # a new sweepable field must reach the kernels, not be silently dropped
    raise ImportError(f"the batch kernels take no input for the sweepable gait fields {sorted(_unplaced)}")


def designs(robot: Robot, gait, values: Mapping | None = None, n: int = 1) -> Designs:
    """The kernels' arrays for n cases: ``robot`` and ``gait`` with the fields in
    ``values`` (name -> array of n values) replaced case by case.

    Every array is a fresh, writable, C-ordered one whatever n is: the kernels then
    compile once, and a case gets the same bits alone or among many.

    Scalar Robot fields and the gait's numbers take float arrays; swing_x takes law
    names and swing_z law names or coefficient tuples (object arrays).  The values
    must be valid for their fields (``sweep`` checks every axis value).
    """
    values = dict(values or {})
    names = ("m", *MASS_FIELDS, "L1", "L2", "l", "b", "h", "g", "z_D", *GRAVITY_INPUTS)
    fields = field_arrays(robot, gait, values, n, names)
    total_mass = whole_mass(fields["m"], [fields[name] for name in MASS_FIELDS])
    weight = total_mass * fields["g"]
    # gravity in the body frame; at constant speed the body does not accelerate
    fields["a_C"], fields["g"], fields["g_y"] = gravity_parts(fields["g"], fields["slope"], fields["bank"])

    def per_leg(names):
        table = np.empty((n, 4, len(names)))
        for column, name in enumerate(names):
            if name in PER_LEG_FIELDS:
                table[:, :, column] = np.asarray(getattr(robot, name), dtype=np.float64)
            else:
                table[:, :, column] = fields[name][:, None]
        return table

    return Designs(
        geometry=per_leg(dyn.GEOMETRY),
        constants=per_leg(lw.CONSTANTS),
        body_mass=fields["m"],
        total_mass=total_mass,
        g=fields["g"],
        a_C=fields["a_C"],
        g_y=fields["g_y"],
        weight=weight,
        gait=gait_cases(robot, gait, values, n),
    )


# --- one case inside numba ---------------------------------------------------------


# Cases per parallel task: threads take tasks as they free up, so a thread that
# the machine deschedules holds back only its current task.
CASES_PER_TASK = 4


def run_cases(cases_kernel, cases: Designs, split, columns: int, threads: int | None, reads_cones: bool = True):
    """Every case by ``cases_kernel``, on several threads in tasks of CASES_PER_TASK cases.
    ``reads_cones``: the kernel reads the friction-cone flag (else it is passed as None,
    so that one compiled kernel serves with and without mu)."""
    n = cases.gait.v.shape[0]
    table = np.full((n, columns), np.nan)
    failure = np.zeros((n, FAILURE_WIDTH))
    four_feet = True if np.any(cases.gait.duty != PAPER_DUTY) else None  # None: the kernels compile without four feet
    bounded = True if reads_cones and split.mu < math.inf else None  # None: compiled without the cones
    available = numba.get_num_threads()
    used = available if threads is None else min(threads, available)
    used = max(1, min(used, n // (2 * CASES_PER_TASK)))
    with serial_pipeline_note_off():
        if used == 1:
            cases_kernel(0, n, cases, split, SAMPLES, table, failure, four_feet, bounded)
        else:

            def run_task(task: int) -> None:
                first = task * CASES_PER_TASK
                cases_kernel(
                    first, min(first + CASES_PER_TASK, n), cases, split, SAMPLES, table, failure, four_feet, bounded
                )

            in_threads(run_task, -(-n // CASES_PER_TASK), used)
    return table, failure


def limits(cases: Designs, split: forces.SplitTerms, threads: int | None = None):
    """(limit table (n, 5), failure table (n, 6)) of every case: columns L_* and F_*."""
    return run_cases(limit_cases, cases, split, LIMIT_WIDTH, threads)


def scalars(cases: Designs, split: forces.SplitTerms, threads: int | None = None):
    """(scalar table (n, 8), failure table (n, 6)) of every case at its own speed: columns S_* and F_*."""
    return run_cases(scalar_cases, cases, split, SCALAR_WIDTH, threads, reads_cones=False)


def stroke_failures(robot: Robot, designs: Designs, failure: np.ndarray) -> None:
    """Mark, in a failure table, the cases whose gait needs more slider travel than the
    robot's strokes (nothing to do when it states none)."""
    if robot.x_stroke == math.inf and robot.z_stroke == math.inf:
        return
    cases = designs.gait
    fields = {"b": cases.rear_end[:, 0], "l": cases.stroke, "k": cases.ratio}
    x_needed, _ = needed_strokes(fields, 0.0, cases.swing_x_law)
    free = failure[:, F_STATUS] == 0
    failure[free & (cases.swing_depth > robot.z_stroke), F_STATUS] = STROKE_Z
    failure[free & (x_needed > robot.x_stroke), F_STATUS] = STROKE_X
