"""The internal layer that solve, limit_speed, sweep and the period curves share:
robot -> kernel arguments, option checks, one call of the numba solver, and
its status codes turned into errors.  Nothing here is user-facing API."""

from __future__ import annotations

import concurrent.futures
import contextlib
import dataclasses
import functools
import itertools
import math
import threading

import numba
import numpy as np

from quadsym._startup import collector_paused
from quadsym.dynamics.criteria import CRITERIA, CRITERION_TABLE, MOTOR_POWER
from quadsym.dynamics.forces import BLOCK, Forces, GroundTerms, LegTerms, SplitTerms, empty_forces
from quadsym.dynamics.jit import announce_compilation, mark_compiled, serial_pipeline_note_off
from quadsym.dynamics.kernels import loops
from quadsym.dynamics.legs import leg_geometry, leg_lift_constants, leg_weights
from quadsym.dynamics.status import NO_LEG_PLANE, NOT_FINITE, OK, UNREACHABLE
from quadsym.dynamics.validation import check_reachable
from quadsym.model.gait import PAPER_DUTY, Gait, Schedule, gravity_parts
from quadsym.model.inputs import choice, flag, real, real_sequence
from quadsym.model.robot import LEGS, PER_LEG_FIELDS, Robot

# Small grids use fewer parallel chunks: each chunk costs a thread hand-off.
POINTS_PER_CHUNK = 256
# Below this many points a solve runs on one thread.  Measured on 2 cores: idle,
# 2 threads win from about 1e3 points (400 against 530 ns/point), but beside one
# busy process a 1e3-point region took 7800 ns/point against 970 on one thread
# (a parallel region waits for its slowest thread, and a descheduled one stalls
# it); from 1e4 points 2 threads win by about 2x either way.  (Sweeps parallelise
# across cases instead: batch.py.)
PARALLEL_POINTS = 10_000


def set_threads(count: int) -> None:
    """Threads for large solves and for sweeps (at most NUMBA_NUM_THREADS, the cores by default)."""
    if isinstance(count, bool) or not isinstance(count, int) or not 1 <= count <= numba.config.NUMBA_NUM_THREADS:
        raise ValueError(f"threads must be a whole number from 1 to {numba.config.NUMBA_NUM_THREADS}, got {count!r}")
    numba.set_num_threads(count)


def public_entry(function):
    """A public entry point: numpy's floating-point warnings off (non-finite results
    are detected explicitly and raised as ValueError), a note on stderr while the
    kernels compile for the first time, and until its first call returns (which
    loads or compiles its kernels) the garbage collector paused."""
    loaded = False

    @functools.wraps(function)
    def wrapper(*args, **kwargs):
        nonlocal loaded
        announce_compilation(function.__name__)
        with contextlib.nullcontext() if loaded else collector_paused(), np.errstate(all="ignore"):
            result = function(*args, **kwargs)
        loaded = True
        mark_compiled(function.__name__)
        return result

    return wrapper


def in_threads(task, count: int, threads: int) -> None:
    """task(i) for i = 0..count-1 on ``threads`` threads, each taking the next i as it
    frees up: a thread the machine deschedules holds back only its current task.

    Python threads, not a numba prange: the kernels release the GIL, and a prange
    loop compiles into four functions, each of which links in and generates the
    machine code of the whole solver anew (about 10 s of a first sweep's
    compilation).
    """
    tasks = itertools.count()  # next() on it is atomic under the GIL
    stopped = threading.Event()  # an error, or Ctrl-C here: no thread takes another task

    def take_tasks() -> None:
        while not stopped.is_set() and (i := next(tasks)) < count:
            try:
                task(i)
            except BaseException:
                stopped.set()
                raise

    with concurrent.futures.ThreadPoolExecutor(threads, thread_name_prefix="quadsym") as pool:
        try:
            for done in [pool.submit(take_tasks) for _ in range(threads)]:
                done.result()
        except BaseException:
            stopped.set()
            raise


def leg_terms(robot: Robot, a_C: float = 0.0, slope: float = 0.0, bank: float = 0.0) -> LegTerms:
    """The robot as the numba solver takes it, on ground of that slope and bank (a
    slope's share of gravity along x acts as a body acceleration).  Writable copies of
    the cached arrays: the batch kernels pass writable arrays, and one array type means
    one compiled solver."""
    along_x, down, sideways = (float(part) for part in gravity_parts(robot.g, slope, bank))
    accelerating = a_C + along_x
    geometry = leg_geometry(robot).copy()
    weights = leg_weights(robot, accelerating, (down, sideways)).copy()
    return LegTerms(geometry, weights, robot.m, robot.total_mass, down, accelerating, sideways)


def check_robot_and_gait(robot, gait, study: str | None = None) -> None:
    """The types; and a ``study`` that does not take stepped ground yet refuses it in
    one line rather than answer for flat ground."""
    if not isinstance(robot, Robot):
        raise ValueError(f"robot must be a quadsym.Robot, got {type(robot).__name__}")
    if not isinstance(gait, Gait):
        raise ValueError(f"gait must be a quadsym.Gait, got {type(gait).__name__}")
    if study is not None and gait.stepped:
        raise ValueError(
            f"{study} does not take stepped ground (Gait.ground with steps) yet: "
            "quadsym.solve gives the forces over a crossing"
        )


def check_bank(bank, lateral: bool) -> None:
    """A banked ground pulls the robot sideways: only the lateral-friction model (six
    equations, friction F_y at the feet) can hold it."""
    banked = np.any(np.asarray(bank, dtype=np.float64) != 0.0)
    if banked and not lateral:
        raise ValueError(
            "Gait.bank needs the lateral-friction model: pass lateral=True (--lateral on the command line)"
        )


def check_four_feet_split(duty, split: SplitTerms) -> None:
    """Refuse a criterion the table does not offer with four feet down (or not with
    lateral friction there): friction-ratio with lateral friction is an SOCP, not a
    linear programme, with four feet down (three feet down share F in proportion to N)."""
    four_feet = np.any(np.asarray(duty, dtype=np.float64) != PAPER_DUTY)
    if not four_feet or split.criterion < 0:
        return
    row = CRITERION_TABLE[split.criterion]
    if not row.four_feet or (split.lateral and not row.four_feet_lateral):
        with_lateral = " with lateral friction" if row.four_feet else ""
        raise ValueError(
            f"criterion {row.name}{with_lateral} is not available with four feet down "
            "(Gait.duty > 0.75): choose another criterion" + (", or lateral=False" if row.four_feet else "")
        )


def solver_options(criterion="motor-power", stiffness=(1.0, 1.0), lateral=False, mu=None) -> SplitTerms:
    """Check the friction-split options and bundle them for the solver.

    Only the ratio of the foot stiffness weights matters, the normal forces being fixed.
    ``mu`` None leaves friction unbounded (inf in the bundle).
    """
    choice("criterion", criterion, tuple(CRITERIA))
    normal, tangential = real_sequence("stiffness (normal, tangential)", stiffness, 2)
    for name, value in (("normal", normal), ("tangential", tangential)):
        if not value > 0:
            raise ValueError(f"stiffness {name} weight must be > 0, got {value!r}")
    lateral = flag("lateral", lateral)
    return SplitTerms(CRITERIA[criterion], tangential / normal, lateral, friction_coefficient(mu))


def friction_coefficient(mu) -> float:
    """The feet's friction coefficient as the kernels take it: inf for None (unbounded)."""
    if mu is None:
        return math.inf
    mu = real("mu", mu)
    if not 0.0 < mu < math.inf:
        raise ValueError(f"mu (the feet's friction coefficient) must be > 0 and finite, or None, got {mu!r}")
    return mu


DEFAULT_SPLIT = SplitTerms(MOTOR_POWER, 1.0, False, math.inf)


def ground_terms(plan: Schedule) -> GroundTerms:
    """A stepped plan's ground as the kernels take it."""
    return GroundTerms(plan.ground.edges, plan.ground.rises, float(plan.ramp))


def stepped_loop(robot: Robot, plan: Schedule):
    """The loop over stepped ground, with the loops' own signature: its ground and the
    legs' lift constants bound in."""
    from quadsym.dynamics.kernels.stepped import resolve_stepped

    ground = ground_terms(plan)
    constants = leg_lift_constants(robot).copy()  # writable, as the other arrays: one compiled loop

    def loop(start, stop, phase, since, laws, terms, split, per_leg, per_point, support, status):
        resolve_stepped(
            start, stop, phase, since, laws, terms, split, ground, constants, per_leg, per_point, support, status
        )

    return loop


def resolve(robot: Robot, plan: Schedule, phase, since, split: SplitTerms = DEFAULT_SPLIT) -> Forces:
    """Run the numba solver at points given as (phase index, time since phase start).

    Points the solver could not resolve carry a status code (``raise_on_status``),
    non-finite outputs included.
    """
    phase = np.ascontiguousarray(phase, dtype=np.int64)
    since = np.ascontiguousarray(since, dtype=np.float64)
    n = phase.shape[0]
    out = empty_forces(n)
    terms = leg_terms(robot, plan.a, plan.slope, plan.bank)
    arrays = (out.per_leg, out.per_point, out.support, out.status)
    # the loop for this kind of split and gait (each compiles on first use)
    loop = loops.LOOPS[loops.loop_kind(split, plan.four_feet)]
    if plan.stepped:
        loop = stepped_loop(robot, plan)
    with serial_pipeline_note_off():
        # (numba starts its thread pool when first asked for its size: small grids never do)
        if n < PARALLEL_POINTS or (threads := numba.get_num_threads()) == 1:
            loop(0, n, phase, since, plan.laws, terms, split, *arrays)
        else:
            chunks = max(1, min(8 * threads, n // POINTS_PER_CHUNK))

            def solve_chunk(chunk: int) -> None:
                # Chunks start on a multiple of BLOCK: the blocks, and so every bit of
                # the results, are those of a solve on one thread.
                start = chunk * n // chunks // BLOCK * BLOCK
                stop = n if chunk == chunks - 1 else (chunk + 1) * n // chunks // BLOCK * BLOCK
                loop(start, stop, phase, since, plan.laws, terms, split, *arrays)

            in_threads(solve_chunk, chunks, threads)
    # Outside the kernels: their fastmath flags may fold a finiteness test away.
    # checksum[i] sums every output at point i: finite only if each is (or, should it
    # overflow, the outputs are out of range anyway).
    if not np.isfinite(np.sum(out.checksum)):
        out.status[~np.isfinite(out.checksum) & (out.status == OK)] = NOT_FINITE
    return out


# Beyond these factors from the paper's robot (or these speeds) a number is out of
# any walking machine's range: named as the likely cause of non-finite forces.
EXTREME_RATIO = 1e6
EXTREME_SPEED = (1e-6, 1e3)  # [m/s]


def likely_causes(robot: Robot, gait: Gait | None) -> list[str]:
    """Parameters far outside the range of a walking machine, in words."""
    paper = Robot.paper()
    causes = []
    for name in (f.name for f in dataclasses.fields(Robot)):
        values, references = getattr(robot, name), getattr(paper, name)
        pairs = zip(values, references) if name in PER_LEG_FIELDS else [(values, references)]
        for value, reference in pairs:
            ratio = abs(value / reference) if reference else 0.0
            if ratio > EXTREME_RATIO or 0.0 < ratio < 1.0 / EXTREME_RATIO:
                causes.append(f"Robot.{name} = {value:g} (the paper's robot: {reference:g})")
                break
    if gait is not None:
        for name in ("v", "a"):
            value = abs(getattr(gait, name))
            if value > EXTREME_SPEED[1] or 0.0 < value < EXTREME_SPEED[0]:
                causes.append(f"Gait.{name} = {getattr(gait, name):g}")
        if gait.clearance > EXTREME_SPEED[1]:
            causes.append(f"Gait.clearance = {gait.clearance:g} m")
    return causes


def cause_text(causes: list[str]) -> str:
    return "likely cause: " + "; ".join(causes[:4]) if causes else "a parameter is out of range"


def raise_on_status(forces: Forces, times, robot, plan, gait=None) -> None:
    """Raise ValueError for the first time point the solver could not resolve."""
    status, support = forces.status, forces.support
    bad = np.flatnonzero(status != OK)
    if bad.size == 0:
        return
    i = int(bad[0])
    if status[i] in (UNREACHABLE, NO_LEG_PLANE) and not plan.stepped:
        check_reachable(robot, plan, times[i : i + 1])  # raises with the leg and the numbers
    legs = [j for j in range(4) if support[j, i]]
    if status[i] == NOT_FINITE:
        raise ValueError(not_finite_message(times[i], robot, gait, bad.size))
    raise ValueError(collinear_message(legs, times[i]))


def not_finite_message(t: float, robot, gait, count: int | None = None) -> str:
    where = f"t = {t:.6g} s (the first of {count} such points)" if count else f"t = {t:.6g} s"
    return f"the forces are not finite at {where}: " + cause_text(likely_causes(robot, gait))


def collinear_message(legs, t: float) -> str:
    names = ", ".join(LEGS[j] for j in legs)
    return f"support feet {names} are collinear at t = {t:.6g} s: the normal forces are not determined"
