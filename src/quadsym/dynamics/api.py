"""The public entry point: ``solve(robot, gait, t)``."""

from __future__ import annotations

import dataclasses
import functools
import warnings
from dataclasses import dataclass

import numpy as np

from quadsym.dynamics.engine import (
    check_bank,
    check_four_feet_split,
    check_robot_and_gait,
    public_entry,
    raise_on_status,
    resolve,
)
from quadsym.dynamics.kernels import split_three
from quadsym.dynamics.split import Split, chosen_split
from quadsym.dynamics.stepped import check_reachable_stepped, footholds, stepped_notes, swing_clearances
from quadsym.dynamics.validation import (
    as_time_grid,
    check_reachable,
    check_strokes,
    check_time_range,
    leg_plane_notes,
    phase_points,
)
from quadsym.generated import leg_pose as pose
from quadsym.generated.leg_dynamics import STATE, STATE_XD, STATE_ZD
from quadsym.model.gait import Gait, period, schedule
from quadsym.model.robot import LEGS, Robot

SLIDER_ROWS = STATE  # rows of Result.sliders: x, xd, xdd, z, zd, zdd
# The slider rows as data-frame columns, with their units.
MOTION_COLUMNS = (("x_D", "m"), ("xd", "m/s"), ("xdd", "m/s^2"), ("z_A", "m"), ("zd", "m/s"), ("zdd", "m/s^2"))


@dataclass(frozen=True, repr=False)
class Result:
    """Forces over a time grid.  Arrays have shape (4, len(t)), rows B1..B4, in N.

    N: normal ground force (> 0 pushes the foot up); F: friction along x (> 0
    pushes the foot forward); F_D: horizontal motor force on S_ix (> 0 forward);
    F_A: vertical motor force on S_iz (> 0 up); support: True while the foot is down.
    F_y: lateral friction, modelled only with ``lateral=True`` (zeros otherwise).
    stability_margin: signed distance [m] from the ground projection of the whole
    robot's centre of mass to the nearest edge of the support triangle (> 0 inside).

    pulled_off: per leg, whether its support N goes below zero (the foot would lift:
    the gait cannot be walked at this speed); phi_excursion: each leg plane's worst
    turn beyond its range over the gait [rad]; notes: the warnings given, one line
    each (a GaitWarning when a foot is pulled off, or a leg plane turns further
    than Robot.phi_slack beyond its range).

    From the forces, on first access: mu_required: |F|/N per support foot
    (|(F, F_y)|/N with lateral friction), the friction coefficient it needs; NaN
    for swing feet (this field alone may hold NaN), inf for an unloaded foot with
    friction.  min_normal: the smallest normal force among the support feet [N].

    The motion, computed on first access: sliders: (4, 6, n) every slider state
    (rows SLIDER_ROWS: x_D, its rate and acceleration, z_A, its rate and acceleration);
    xd, zd: slider rates dx_D/dt, dz_A/dt [m/s]; P_D = F_D xd, P_A = F_A zd: motor
    powers [W] (> 0 when the motor does work); foot: foot position C5 in the body
    frame, shape (3, 4, n) (x, y, z) [m]; phi, alpha, beta: leg-plane and bar
    angles [rad] (docs/model.md, "Mechanism").  Together they cost about as much
    per point as the forces; they are read-only views into two cached arrays.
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
    stability_margin: np.ndarray  # (n,) [m], > 0 when the centre of mass is inside the support triangle
    phi_excursion: np.ndarray  # (4,) [rad] each leg plane's worst turn beyond phi_min..phi_max over the gait
    notes: tuple = ()  # the one-line warnings this solve gave (GaitWarning)
    split: Split = Split()  # the friction split the forces follow (criterion, stiffness, lateral, mu)
    footholds: tuple = ()  # stepped ground: a quadsym.Foothold per stance overlapping the grid
    swing_clearance: tuple = ()  # stepped ground: a quadsym.SwingClearance per swing overlapping the grid

    @property
    def mu(self) -> float | None:
        """The feet's friction coefficient the split honours; None for unbounded friction."""
        return self.split.mu

    @property
    def slipping(self) -> np.ndarray:
        """(4, n) True where a support foot's friction leaves its cone, |(F, F_y)| > mu N
        (beyond 1e-9 of the weight): no split keeps every foot inside its cone there, and
        the split given is the one that needs the least mu.  All False with mu None."""
        if self.mu is None:
            return np.zeros_like(self.support)
        weight = self.robot.total_mass * self.robot.g
        excess = np.hypot(self.F, self.F_y) - self.mu * np.maximum(self.N, 0.0)
        return self.support & (excess > PULLED_OFF * weight)

    @property
    def pulled_off(self) -> np.ndarray:
        """(4,) True for a leg whose support normal force goes below zero on the grid
        (beyond 1e-9 of the weight): the foot would be pulled off the ground, and the
        gait cannot be walked at this speed."""
        floor = -PULLED_OFF * self.robot.total_mass * self.robot.g
        return np.min(self.N, axis=1, where=self.support, initial=np.inf) < floor

    @functools.cached_property
    def _ratios(self) -> tuple:
        ratio, smallest = np.empty_like(self.N), np.empty(self.t.size)
        small = 1e-9 * self.robot.total_mass * self.robot.g
        split_three.friction_ratios(self.N, self.F, self.F_y, self.support, small, ratio, smallest)
        return ratio, smallest

    @property
    def mu_required(self) -> np.ndarray:
        """(4, n) |F|/N (|(F, F_y)|/N with lateral friction); NaN for swing legs (the only
        field that may hold NaN), inf for an unloaded foot with friction (computed on first access)."""
        return self._ratios[0]

    @property
    def min_normal(self) -> np.ndarray:
        """(n,) the smallest normal force among the support legs [N] (computed on first access)."""
        return self._ratios[1]

    @functools.cached_property
    def sliders(self) -> np.ndarray:
        """(4, 6, n) the slider states of each leg, rows SLIDER_ROWS: x_D [m], dx_D/dt [m/s],
        d2x_D/dt2 [m/s^2], z_A [m], dz_A/dt [m/s], d2z_A/dt2 [m/s^2] (computed on first
        access, from the gait laws alone: fast)."""
        from quadsym.dynamics.kinematics import slider_rows

        if self.gait.stepped:
            return self._stepped_motion[0]
        return _read_only(slider_rows(schedule(self.robot, self.gait, horizon=float(self.t.max())), self.t))

    @functools.cached_property
    def _stepped_motion(self) -> tuple:
        from quadsym.dynamics.stepped import stepped_motion

        rows, _, body = stepped_motion(self.robot, schedule(self.robot, self.gait), self.t)
        return _read_only(rows), _read_only(body)

    @property
    def body_height(self) -> np.ndarray:
        """(n,) the body's height above its flat-ground height, z_b(v t) [m] (zeros on flat ground)."""
        if not self.gait.stepped:
            return np.zeros(self.t.size)
        return self._stepped_motion[1][0]

    @property
    def body_vertical_acceleration(self) -> np.ndarray:
        """(n,) the body's vertical acceleration a_z = z_b'' v^2 [m/s^2] (zeros on flat ground)."""
        if not self.gait.stepped:
            return np.zeros(self.t.size)
        return self._stepped_motion[1][2]

    @functools.cached_property
    def _pose(self) -> np.ndarray:
        from quadsym.dynamics.kinematics import leg_pose_grid

        return _read_only(leg_pose_grid(self.robot, self.sliders))  # (4, leg_pose.N_OUTPUTS, n)

    @functools.cached_property
    def xd(self) -> np.ndarray:
        """(4, n) rate of the horizontal slider dx_D/dt [m/s]."""
        return self.sliders[:, STATE_XD]

    @functools.cached_property
    def zd(self) -> np.ndarray:
        """(4, n) rate of the vertical slider dz_A/dt [m/s]."""
        return self.sliders[:, STATE_ZD]

    @property
    def P_D(self) -> np.ndarray:
        """(4, n) power of the horizontal motor, F_D xd [W]."""
        return self.F_D * self.xd

    @property
    def P_A(self) -> np.ndarray:
        """(4, n) power of the vertical motor, F_A zd [W]."""
        return self.F_A * self.zd

    @functools.cached_property
    def foot(self) -> np.ndarray:
        """(3, 4, n) foot position C5 relative to C in the body frame, (x, y, z) [m]."""
        return self._pose[:, pose.FOOT_C5_PX : pose.FOOT_C5_PZ + 1].transpose(1, 0, 2)

    @functools.cached_property
    def phi(self) -> np.ndarray:
        """(4, n) leg-plane angle [rad] (atan2 of D - A in the horizontal plane)."""
        return self._pose[:, pose.PHI]

    @functools.cached_property
    def alpha(self) -> np.ndarray:
        """(4, n) angle of bars 1 and 3 from +z in the leg plane [rad]."""
        return self._pose[:, pose.ALPHA]

    @functools.cached_property
    def beta(self) -> np.ndarray:
        """(4, n) angle of bars 2 and 4 from +z in the leg plane [rad]."""
        return self._pose[:, pose.BETA]

    def __repr__(self) -> str:
        t = self.t
        return (
            f"Result({t.size} points, t = {t.min():.4g}..{t.max():.4g} s, T = {self.T:.4g} s, tau = {self.tau:.4g} s, "
            f"criterion={self.criterion!r}, lateral={self.lateral}, peak N = {np.max(self.N):.4g} N, "
            f"peak abs(F_D) = {np.max(np.abs(self.F_D)):.4g} N, peak F_A = {np.max(self.F_A):.4g} N)"
        )

    def to_dataframe(self, motion: bool = False):
        """A pandas DataFrame, a row per time point: t, phase, stability_margin and per
        leg support_B1, N_B1, F_B1, F_y_B1, F_D_B1, F_A_B1 and mu_required_B1 (B1..B4).
        ``motion=True`` adds per leg x_D, xd, xdd, z_A, zd, zdd (the sliders), P_D,
        P_A, foot_x, foot_y, foot_z, phi, alpha and beta.  Column names carry no units:
        ``frame.attrs["units"]`` maps each column to its unit (SI, angles in rad)."""
        pandas = require_pandas("Result.to_dataframe")
        columns = {"t": self.t, "phase": self.phase, "stability_margin": self.stability_margin}
        units = {"t": "s", "phase": "", "stability_margin": "m"}
        for leg, name in enumerate(LEGS):
            columns[f"support_{name}"] = self.support[leg]
            for quantity in ("N", "F", "F_y", "F_D", "F_A"):
                columns[f"{quantity}_{name}"] = getattr(self, quantity)[leg]
            columns[f"mu_required_{name}"] = self.mu_required[leg]
            units.update({f"{q}_{name}": "N" for q in ("N", "F", "F_y", "F_D", "F_A")})
            units.update({f"support_{name}": "", f"mu_required_{name}": ""})
            if motion:
                self._motion_columns(leg, name, columns, units)
        frame = pandas.DataFrame(columns)
        frame.attrs["units"] = units
        return frame

    def _motion_columns(self, leg: int, name: str, columns: dict, units: dict) -> None:
        """A leg's motion columns and their units, for to_dataframe(motion=True)."""
        for row, (label, unit) in enumerate(MOTION_COLUMNS):
            columns[f"{label}_{name}"] = self.sliders[leg, row]
            units[f"{label}_{name}"] = unit
        pieces = {"P_D": (self.P_D[leg], "W"), "P_A": (self.P_A[leg], "W")}
        pieces.update({f"foot_{axis}": (self.foot[i, leg], "m") for i, axis in enumerate("xyz")})
        pieces.update({angle: (getattr(self, angle)[leg], "rad") for angle in ("phi", "alpha", "beta")})
        for label, (values, unit) in pieces.items():
            columns[f"{label}_{name}"] = values
            units[f"{label}_{name}"] = unit

    @property
    def tau(self) -> float:
        """Gait period 4 T [s] at constant speed; the first four phases of an accelerating
        gait (fewer when a braking body cannot complete four)."""
        return period(self.phase_start)


def _read_only(values: np.ndarray) -> np.ndarray:
    """A cached motion array, locked: the fields are views into it."""
    values.flags.writeable = False
    return values


def require_pandas(what: str):
    """pandas, or an ImportError that names the extra to install."""
    try:
        import pandas
    except ImportError:
        raise ImportError(f"{what} needs pandas: pip install 'quadsym[pandas]'") from None
    return pandas


@public_entry
def solve(
    robot: Robot,
    gait: Gait,
    t,
    criterion: str = "motor-power",
    stiffness: tuple = (1.0, 1.0),
    lateral: bool = False,
    mu: float | None = None,
    split: Split | None = None,
) -> Result:
    """Ground forces, friction and motor thrusts of the crawl gait at the times t.

    ``criterion`` fixes the split of friction the five equations leave free:
    "motor-power" (the paper's), "all-motor-power", "actuator-force",
    "foot-force" (with ``stiffness`` = (normal, tangential) weights) or
    "friction-ratio"; see the README for the formulas.  ``lateral=True`` adds
    friction F_y at the support feet and the sum F_y equation (six equations).
    ``mu``, the feet's friction coefficient, keeps the split inside every support
    foot's friction cone |F| <= mu N (None: friction unbounded, the paper's model);
    where no split can, ``Result.slipping`` marks it and a GaitWarning says so.
    ``split=quadsym.Split(...)`` gives the same options as one value.

    t is any 1-D array of times [s]: unsorted, beyond one period, anything finite
    (and >= 0 for an accelerating gait, which starts at t = 0).  A time on a
    phase boundary belongs to the phase that starts there.
    """
    check_robot_and_gait(robot, gait)
    chosen = chosen_split(split, criterion, stiffness, lateral, mu)
    split = chosen.terms
    check_bank(gait.bank, split.lateral)
    check_four_feet_split(gait.duty, split)
    times = as_time_grid(t)
    if not gait.periodic and times.min() < 0.0:
        raise ValueError(f"t must be >= 0 for an accelerating gait (it starts at t = 0), got {times.min():g} s")
    plan = schedule(robot, gait, horizon=float(times.max()))
    check_time_range(times, plan)
    if plan.stepped:
        check_reachable_stepped(robot, plan, times)
    else:
        check_reachable(robot, plan)
    check_strokes(robot, gait, plan)
    phase, since, cycle = phase_points(plan, times)
    forces = resolve(robot, plan, phase, since, split)
    raise_on_status(forces, times, robot, plan, gait)
    excursion, notes = gait_notes(robot, gait, plan)
    result = Result(
        t=times,
        N=forces.normal,
        F=forces.friction,
        F_D=forces.thrust_x,
        F_A=forces.thrust_z,
        support=forces.support,
        phase=cycle,
        T=plan.T,
        robot=robot,
        gait=gait,
        phase_start=plan.phase_start,
        criterion=chosen.criterion,
        lateral=split.lateral,
        F_y=forces.friction_y,
        stability_margin=forces.margin,
        phi_excursion=excursion,
        split=chosen,
    )
    stepped = []
    if plan.stepped:
        stances = footholds(robot, plan, float(times.min()), float(times.max()))
        swings = swing_clearances(robot, plan, float(times.min()), float(times.max()))
        result = dataclasses.replace(result, footholds=stances, swing_clearance=swings)
        stepped = stepped_notes(stances, swings, plan.ground)
        for note in stepped:
            warnings.warn(GaitWarning(note, "edge" if "edge_margin" in note else "riser"), stacklevel=3)
    pulled = pulled_off_notes(result)
    for note in pulled:
        warnings.warn(GaitWarning(note, "pulled-off"), stacklevel=3)
    friction = friction_notes(result)
    for note in friction:
        warnings.warn(GaitWarning(note, "slipping" if result.mu is not None else "friction"), stacklevel=3)
    for note in notes:
        warnings.warn(GaitWarning(note, "phi-range"), stacklevel=3)
    notes = (*stepped, *pulled, *friction, *notes)
    return dataclasses.replace(result, notes=notes) if notes else result


class GaitWarning(UserWarning):
    """The gait leaves what the robot can do: a foot pulled off the ground
    (``kind`` "pulled-off"), a foot that would slip however the friction is split
    ("slipping", with mu), a split that needs more friction than a real foot has
    ("friction", without mu), a leg plane beyond its mechanical range ("phi-range"), a
    foothold within the ground's edge margin of an edge ("edge"), a swing foot that would
    hit a riser or cut into a tread ("riser")."""

    def __init__(self, message: str, kind: str = ""):
        super().__init__(message)
        self.kind = kind


# A support normal force below -PULLED_OFF of the weight pulls the foot off.
PULLED_OFF = 1e-9


def pulled_off_notes(result: Result) -> list[str]:
    """One line if a support foot's N goes below zero on the solve's grid."""
    legs = np.flatnonzero(result.pulled_off)
    if not legs.size:
        return []
    lowest = np.min(result.N, axis=1, where=result.support, initial=np.inf)
    leg = int(legs[np.argmin(lowest[legs])])
    i = int(np.argmin(np.where(result.support[leg], result.N[leg], np.inf)))
    names = ", ".join(LEGS[j] for j in legs)
    return [
        f"the normal force of {names} goes below zero (down to {lowest[leg]:.4g} N, {LEGS[leg]} at t = "
        f"{result.t[i]:.4g} s): the foot would be pulled off the ground, so the gait cannot be walked "
        + (
            f"at v = {result.gait.v:g} m/s (limit_speed gives the fastest that can)"
            if result.gait.periodic
            else f"with this acceleration (a = {result.gait.a:g} m/s^2 from v = {result.gait.v:g} m/s)"
        )
        + (
            "; over steps at duty 3/4 the foot that lands at a diagonal transition carries no load, and a "
            "step takes it below zero at any speed: walk steps with Gait.duty > 0.75"
            if result.gait.stepped and not result.gait.four_feet
            else ""
        )
    ]


# Without mu, a split that needs |F|/N above this needs more friction than any real
# foot has (rubber on dry concrete reaches about 1).
REAL_FRICTION = 1.0


def friction_notes(result: Result) -> list[str]:
    """One line where the split leaves the friction cone: with mu, where no split
    keeps the feet inside it; without, where the split needs |F|/N > REAL_FRICTION."""
    support = result.support
    if not support.any():
        return []
    ratio = np.where(support, result.mu_required, 0.0)
    over = result.slipping if result.mu is not None else support & (ratio > REAL_FRICTION)
    if not over.any():
        return []
    share = 100.0 * np.count_nonzero(over) / np.count_nonzero(support)
    finite = over & np.isfinite(ratio)
    worst = "no finite ratio"
    if finite.any():
        leg, i = np.unravel_index(np.argmax(np.where(finite, ratio, -np.inf)), ratio.shape)
        worst = f"{ratio[leg, i]:.4g}, {LEGS[leg]} at t = {result.t[i]:.4g} s"
    unbounded = over & np.isinf(ratio)
    if unbounded.any():
        leg, i = np.unravel_index(np.argmax(unbounded), ratio.shape)
        worst += f"; unbounded at {LEGS[leg]}, t = {result.t[i]:.4g} s, where a foot without load is given friction"
    share_text = f"{share:.3g} % of the support time on this grid"
    if result.mu is not None:
        names = ", ".join(LEGS[j] for j in np.flatnonzero(over.any(axis=1)))
        return [
            f"no split keeps every support foot inside the friction cone mu = {result.mu:g} for {share_text} "
            f"({names}; the worst needs |F|/N = {worst}): those feet would slip, and the split "
            "given there is the one that needs the least mu (Result.slipping marks the points)"
        ]
    return [
        f"the {result.criterion} split needs |F|/N > {REAL_FRICTION:g}, more friction than a real foot has, for "
        f"{share_text} (up to {worst}): pass mu (--mu on the command line) to keep the split inside "
        "the feet's friction cone"
    ]


@functools.lru_cache(maxsize=64)
def _periodic_gait_notes(robot: Robot, gait: Gait) -> tuple:
    return leg_plane_notes(robot, schedule(robot, gait))


def gait_notes(robot: Robot, gait: Gait, plan) -> tuple:
    """(each leg plane's worst excursion [rad], the warnings about it), once per
    design at constant speed, over the tabulated phases when accelerating."""
    if gait.periodic:
        excursion, notes = _periodic_gait_notes(robot, gait)
        return excursion.copy(), tuple(notes)
    excursion, notes = leg_plane_notes(robot, plan)
    return excursion, tuple(notes)
