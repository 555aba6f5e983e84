"""The public entry point: ``solve(robot, gait, t)``."""

from __future__ import annotations

import dataclasses
import functools
from dataclasses import dataclass

import numba
import numpy as np

from quadsym.generated import leg_weights as lw

from . import solver
from .gait import Gait, schedule
from .inputs import choice, flag, real_sequence
from .robot import LEGS, PER_LEG_FIELDS, Robot
from .validation import as_time_grid, check_reachable, check_time_range


def quiet_numpy(function):
    """Run ``function`` with numpy's floating-point warnings off: non-finite
    results are detected explicitly and raised as ValueError."""

    @functools.wraps(function)
    def wrapper(*args, **kwargs):
        with np.errstate(all="ignore"):
            return function(*args, **kwargs)

    return wrapper


# Small grids use fewer parallel chunks: each chunk costs a thread hand-off.
POINTS_PER_CHUNK = 256


@dataclass(frozen=True)
class Result:
    """Forces over a time grid.  Arrays have shape (4, len(t)), rows B1..B4, in N.

    N: normal ground force (> 0 pushes the foot up); F: friction along x (> 0
    pushes the foot forward); F_D: horizontal motor force on S_ix (> 0 forward);
    F_A: vertical motor force on S_iz (> 0 up); support: True while the foot is down.
    F_y: lateral friction, modelled only with ``lateral=True`` (zeros otherwise).
    mu_required: |F|/N per support foot (|(F, F_y)|/N with lateral friction), the
    friction coefficient it needs; NaN for
    swing feet (this field alone may hold NaN), inf for an unloaded foot with friction.
    stability_margin: signed distance [m] from the ground projection of the whole
    robot's centre of mass to the nearest edge of the support triangle (> 0 inside).
    min_normal: the smallest normal force among the support feet [N].
    """

    t: np.ndarray
    N: np.ndarray
    F: np.ndarray
    F_D: np.ndarray
    F_A: np.ndarray
    support: np.ndarray
    phase: np.ndarray
    T: float
    robot: Robot
    gait: Gait
    phase_start: np.ndarray  # start times of the tabulated phases (one period at constant speed)
    criterion: str
    lateral: bool
    F_y: np.ndarray  # (4, n) lateral friction [N] (> 0 pushes the foot to the left); zero unless lateral
    mu_required: np.ndarray  # (4, n) |F|/N; NaN for swing legs (the only field that may hold NaN)
    stability_margin: np.ndarray  # (n,) [m], > 0 when the centre of mass is inside the support triangle
    min_normal: np.ndarray  # (n,) smallest normal force among the support legs [N]

    @property
    def tau(self) -> float:
        """Gait period 4 T [s] at constant speed; the first four phases of an accelerating
        gait (fewer when a braking body cannot complete four)."""
        return float(self.phase_start[min(4, self.phase_start.size - 1)])


def leg_constants(robot: Robot, a_C: float = 0.0) -> np.ndarray:
    """Per-leg arguments of the generated ``leg_weights`` kernel, shape (4, 20)."""
    return np.array(
        [
            [
                robot.x_A[i],
                robot.y_A[i],
                robot.y_D[i],
                robot.z_D,
                robot.d9[i],
                robot.d10[i],
                robot.L1,
                robot.L2,
                *robot.leg_masses,
                robot.g,
                a_C,
            ]
            for i in range(4)
        ]
    )


@functools.lru_cache(maxsize=256)
def leg_weights(robot: Robot, a_C: float = 0.0) -> np.ndarray:
    """Robot-only weights of the dynamics kernel per leg, shape (4, N_OUTPUTS of leg_weights).

    Cached per robot (sweeps ask again and again); the array is read-only.
    """
    weights = np.empty((4, lw.N_OUTPUTS))
    for leg, constants in enumerate(leg_constants(robot, a_C)):
        lw.leg_weights(*constants, weights[leg])
    weights.flags.writeable = False
    return weights


@functools.lru_cache(maxsize=256)
def leg_geometry(robot: Robot) -> np.ndarray:
    """Per-leg hinge geometry the dynamics kernel takes: x_A, y_A, y_D, z_D, L1; shape (4, 5), read-only."""
    geometry = np.array([[robot.x_A[i], robot.y_A[i], robot.y_D[i], robot.z_D, robot.L1] for i in range(4)])
    geometry.flags.writeable = False
    return geometry


@quiet_numpy
def solve(
    robot: Robot, gait: Gait, t, criterion: str = "motor-power", stiffness: tuple = (1.0, 1.0), lateral: bool = False
) -> Result:
    """Ground forces, friction and motor thrusts of the crawl gait at the times t.

    ``criterion`` fixes the split of friction the five equations leave free:
    "motor-power" (the paper's), "all-motor-power", "actuator-force",
    "foot-force" (with ``stiffness`` = (normal, tangential) weights) or
    "friction-ratio"; see the README for the formulas.  ``lateral=True`` adds
    friction F_y at the support feet and the sum F_y equation (six equations).

    t is any 1-D array of times [s]: unsorted, beyond one period, anything finite
    (and >= 0 for an accelerating gait, which starts at t = 0).  A time on a
    phase boundary belongs to the phase that starts there.
    """
    check_robot_and_gait(robot, gait)
    tangential, lateral = solver_options(criterion, stiffness, lateral)
    times = as_time_grid(t)
    if not gait.periodic and times.min() < 0.0:
        raise ValueError(f"t must be >= 0 for an accelerating gait (it starts at t = 0), got {times.min():g} s")
    plan = schedule(robot, gait, horizon=float(times.max()))
    check_time_range(times, plan)
    check_reachable(robot, plan)

    n = times.shape[0]
    phase = np.empty(n, dtype=np.int64)
    since = np.empty(n)
    solver.phase_grid(times, plan.laws, phase, since)
    margin, min_normal = np.empty(n), np.empty(n)
    friction_y, mu = np.empty((4, n)), np.empty((4, n))
    outputs, support, status = resolve(
        robot,
        plan,
        phase,
        since,
        criterion=criterion,
        tangential_stiffness=tangential,
        margin=margin,
        lateral=lateral,
        friction_y=friction_y,
        mu=mu,
        min_normal=min_normal,
    )
    raise_on_status(status, times, support, robot, plan, gait)
    normal, friction, thrust_x, thrust_z = outputs
    return Result(
        t=times,
        N=normal,
        F=friction,
        F_D=thrust_x,
        F_A=thrust_z,
        support=support,
        phase=(phase % 4).astype(np.int8),
        T=plan.T,
        robot=robot,
        gait=gait,
        phase_start=plan.phase_start,
        criterion=criterion,
        lateral=bool(lateral),
        F_y=friction_y,
        mu_required=mu,
        stability_margin=margin,
        min_normal=min_normal,
    )


def check_robot_and_gait(robot, gait) -> None:
    if not isinstance(robot, Robot):
        raise ValueError(f"robot must be a quadsym.Robot, got {type(robot).__name__}")
    if not isinstance(gait, Gait):
        raise ValueError(f"gait must be a quadsym.Gait, got {type(gait).__name__}")


def solver_options(criterion, stiffness, lateral) -> tuple[float, bool]:
    """Check the friction-split options; (tangential over normal stiffness weight, lateral).

    Only the ratio of the foot stiffness weights matters, the normal forces being fixed.
    """
    choice("criterion", criterion, tuple(solver.CRITERIA))
    normal, tangential = real_sequence("stiffness (normal, tangential)", stiffness, 2)
    for name, value in (("normal", normal), ("tangential", tangential)):
        if not value > 0:
            raise ValueError(f"stiffness {name} weight must be > 0, got {value!r}")
    return tangential / normal, flag("lateral", lateral)


def resolve(
    robot: Robot,
    plan,
    phase: np.ndarray,
    since: np.ndarray,
    geometry=None,
    weights=None,
    criterion: str = "motor-power",
    tangential_stiffness: float = 1.0,
    margin: np.ndarray | None = None,
    lateral: bool = False,
    friction_y: np.ndarray | None = None,
    mu: np.ndarray | None = None,
    min_normal: np.ndarray | None = None,
):
    """Run the numba solver at points given as (phase index, time since phase start).

    Returns ([N, F, F_D, F_A] each (4, n), support (4, n), status (n,)); the
    stability margin goes into ``margin`` when given.  ``geometry`` and
    ``weights`` may be passed precomputed for the robot.
    """
    geometry = leg_geometry(robot) if geometry is None else geometry
    weights = leg_weights(robot, plan.a) if weights is None else weights
    phase = np.ascontiguousarray(phase, dtype=np.int64)
    n = phase.shape[0]
    outputs = [np.empty((4, n)) for _ in range(4)]
    support = np.empty((4, n), dtype=np.bool_)
    status = np.empty(n, dtype=np.int8)
    margin = np.empty(n) if margin is None else margin
    friction_y = np.empty((4, n)) if friction_y is None else friction_y
    mu = np.empty((4, n)) if mu is None else mu
    min_normal = np.empty(n) if min_normal is None else min_normal
    normal, friction, thrust_x, thrust_z = outputs
    checksum = np.empty(n)
    arguments = (
        phase,
        since,
        plan.laws,
        geometry,
        weights,
        robot.m,
        robot.g,
        plan.a,
        solver.CRITERIA[criterion],
        tangential_stiffness,
        robot.total_mass,
        bool(lateral),
        normal,
        friction,
        friction_y,
        thrust_x,
        thrust_z,
        margin,
        mu,
        min_normal,
        checksum,
        support,
        status,
    )
    solver.resolve_grid(*arguments, max(1, min(8 * numba.get_num_threads(), n // POINTS_PER_CHUNK)))
    # Outside the kernels: their fastmath flags may fold a finiteness test away.
    # checksum[i] sums every output at point i: finite only if each is (or, should it
    # overflow, the outputs are out of range anyway).
    if not np.isfinite(np.sum(checksum)):
        status[~np.isfinite(checksum) & (status == solver.OK)] = solver.NOT_FINITE
    return outputs, support, status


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


def raise_on_status(status, times, support, robot, plan, gait=None):
    """Raise ValueError for the first time point the solver could not resolve."""
    bad = np.flatnonzero(status != solver.OK)
    if bad.size == 0:
        return
    i = int(bad[0])
    if status[i] in (solver.UNREACHABLE, solver.NO_LEG_PLANE):
        check_reachable(robot, plan, times[i : i + 1])  # raises with the leg and the numbers
    legs = ", ".join(LEGS[j] for j in range(4) if support[j, i])
    if status[i] == solver.NOT_FINITE:
        causes = likely_causes(robot, gait)
        raise ValueError(
            f"the forces are not finite at t = {times[i]:.6g} s (the first of {bad.size} such points): "
            + cause_text(causes)
        )
    if status[i] == solver.DEGENERATE_SUPPORT:
        raise ValueError(
            f"support feet {legs} are collinear at t = {times[i]:.6g} s: the normal forces are not determined"
        )
    raise ValueError(
        f"the minimum-motor-power criterion does not fix the friction split at t = {times[i]:.6g} s (feet {legs})"
    )
