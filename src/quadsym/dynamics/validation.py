"""Input checks that need the gait: time grids and reachable geometry."""

from __future__ import annotations

import functools

import numpy as np

from quadsym.dynamics.kernels.reach import SAMPLES_PER_PHASE, first_unreachable, phase_grid
from quadsym.dynamics.kinematics import slider_states_at
from quadsym.dynamics.legs import leg_geometry
from quadsym.dynamics.status import NO_LEG_PLANE, REACHABLE
from quadsym.generated import leg_dynamics as dyn
from quadsym.model.gait import IS_FRONT, Schedule
from quadsym.model.inputs import short
from quadsym.model.robot import LEGS, Robot, phi_beyond_range
from quadsym.model.swing import SWING_X_LAWS, basis_values, swing_x_coefficients

# Beyond this many periods from t = 0, float64 cannot place a time within
# BOUNDARY_TOLERANCE * T of its phase boundary (t / T carries ~2e-16 relative error).
MAX_PERIODS = 1e6
# The most time points one solve takes: its results hold about 0.8 kB a point.
MAX_TIME_POINTS = 10_000_000


def as_time_grid(t) -> np.ndarray:
    """t as a contiguous 1-D float64 array of finite times [s], or ValueError."""
    if np.ma.isMaskedArray(t):
        raise ValueError("t must be a plain array of times in seconds, not a masked array")
    try:
        times = np.asarray(t)
    except (TypeError, ValueError):
        raise ValueError(f"t must be a 1-D array of times in seconds, got {short(t)}") from None
    if times.dtype.kind not in "iuf":
        raise ValueError(f"t must hold real numbers (int or float) in seconds, got dtype {times.dtype}: {short(t)}")
    times = times.astype(np.float64)
    if times.ndim == 0:
        times = times.reshape(1)
    if times.ndim != 1:
        raise ValueError(f"t must be 1-D, got shape {times.shape}")
    if times.size == 0:
        raise ValueError("t must hold at least one time point")
    if times.size > MAX_TIME_POINTS:
        raise ValueError(f"t holds {times.size:,} time points; at most {MAX_TIME_POINTS:,} in one solve")
    if not np.all(np.isfinite(times)):
        bad = times[~np.isfinite(times)][0]
        raise ValueError(f"t must be finite, got {bad!r}")
    return np.ascontiguousarray(times)


def check_time_range(times: np.ndarray, plan: Schedule) -> None:
    """Refuse times at which the phase can no longer be resolved to 1e-9 T in float64."""
    if not plan.periodic:
        return  # bounded by the tabulated phases
    limit = MAX_PERIODS * plan.tau
    largest = max(float(times.max()), -float(times.min()))  # max |t| without a temporary array
    if largest > limit:
        raise ValueError(
            f"t = {largest:.6g} s is more than {MAX_PERIODS:g} gait periods (tau = {plan.tau:.6g} s) from t = 0, "
            f"where float64 can no longer place a time within 1e-9 T of its phase; keep |t| <= {limit:.6g} s "
            "(the gait is periodic: shift the times by whole periods)"
        )


# Why a leg cannot take its slider positions (status codes shared with the solver).


def check_reachable(robot: Robot, plan: Schedule, times: np.ndarray | None = None) -> None:
    """Raise if a leg cannot reach its slider positions anywhere in the gait.

    Checks a dense sampling of every tabulated phase (both ends included), or
    only ``times`` when given: |AD| must stay below 2 L1 and rho above zero.
    The solver repeats the test exactly at every requested time.
    """
    if times is None:
        k, since = gait_samples(plan)
    else:
        k, since, _ = phase_points(plan, np.asarray(times, dtype=np.float64))
    point, leg, status = first_unreachable(k, since, plan.laws, leg_geometry(robot))
    if status == REACHABLE:
        return
    if status == NO_LEG_PLANE:
        raise ValueError(no_leg_plane_message(leg))
    states, _ = slider_states_at(plan, k[point : point + 1], since[point : point + 1])
    x_D, z_A = states[0, leg, dyn.STATE_X], states[0, leg, dyn.STATE_Z]
    raise ValueError(unreachable_message(robot, leg, plan.phase_start[k[point]] + since[point], x_D, z_A))


def no_leg_plane_message(leg: int) -> str:
    return (
        f"degenerate geometry: leg {LEGS[leg]} has rho = 0 (hinge D straight above or below A) "
        f"during the gait, so the leg-plane angle phi is undefined; need rho > 0"
    )


def unreachable_message(robot: Robot, leg: int, t: float, x_D: float, z_A: float) -> str:
    """Why leg ``leg`` cannot take slider positions x_D, z_A at time t, with the numbers."""
    rho = np.hypot(x_D - robot.x_A[leg], robot.y_D[leg] - robot.y_A[leg])
    return (
        f"unreachable geometry: leg {LEGS[leg]} needs |AD| = {np.hypot(rho, z_A - robot.z_D):.4g} m at "
        f"t = {t:.4g} s, but the pantograph reaches at most "
        f"2*L1 = {2.0 * robot.L1:.4g} m (x_D = {x_D:.4g} m, z_A = {z_A:.4g} m)"
    )


def phase_points(plan: Schedule, times: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(phase index, time since the phase started, phase within the cycle 0..3 as int8)
    of every time [s]."""
    phase = np.empty(times.size, dtype=np.int64)
    since = np.empty(times.size)
    cycle = np.empty(times.size, dtype=np.int8)
    phase_grid(times, plan.laws, phase, since, cycle)
    return phase, since, cycle


def gait_samples(plan: Schedule) -> tuple[np.ndarray, np.ndarray]:
    """(phase index k, time since it started) of the dense sampling of every tabulated
    phase, both ends included, that the whole-gait checks use."""
    phases = plan.phase_T.size
    per_phase = SAMPLES_PER_PHASE if phases <= 64 else 64
    fraction = np.linspace(0.0, 1.0, per_phase + 1)
    k = np.repeat(np.arange(phases), fraction.size)
    return k, np.tile(fraction, phases) * plan.phase_T[k]


def leg_plane_excursions(robot: Robot, plan: Schedule) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(angle [rad] beyond phi_min..phi_max, the phi there [rad], its time [s]) of each
    leg's worst excursion over the gait, on the dense sampling of every phase.

    phi = atan2(y_D - y_A, x_D - x_A) is monotonic in x_D, so the samples find the
    extremes of the slider to (pi / SAMPLES_PER_PHASE)^2 of the swing's amplitude:
    the excursion to about 1e-3 deg.  At constant speed the slider's own range comes
    from the swing's two shapes (swing_x_shapes) and the support stroke, in numpy.
    """
    if plan.periodic:
        return _periodic_excursions(robot, plan)
    k, since = gait_samples(plan)
    states, _ = slider_states_at(plan, k, since)
    x_D = states[:, :, dyn.STATE_X].T  # (4, samples)
    phi = np.arctan2(
        np.asarray(robot.y_D)[:, None] - np.asarray(robot.y_A)[:, None], x_D - np.asarray(robot.x_A)[:, None]
    )
    beyond = np.stack([phi_beyond_range(phi[leg], robot.phi_min[leg], robot.phi_max[leg]) for leg in range(4)])
    worst = np.argmax(beyond, axis=1)
    legs = np.arange(4)
    return beyond[legs, worst], phi[legs, worst], plan.phase_start[k[worst]] + since[worst]


def _periodic_excursions(robot: Robot, plan: Schedule) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """leg_plane_excursions at constant speed: each leg's x_D over its swing,
    x0 P(u) + l Q(u), and its support stroke [x0, x0 + l] from touch-down to lift-off."""
    offset, shape = swing_x_shapes(plan.swing_x_law)
    u = np.linspace(0.0, 1.0, SWING_SHAPE_SAMPLES)
    T = plan.swing_T[0]
    results = []
    for leg in range(4):
        x0, lift_off = plan.rear_end[leg], plan.phase_start[plan.swing_phases[leg]]
        x = np.concatenate([x0 * offset + plan.stroke * shape, [x0, x0 + plan.stroke]])
        t = np.concatenate([lift_off + u * T, [lift_off, lift_off + T]])
        phi = np.arctan2(robot.y_D[leg] - robot.y_A[leg], x - robot.x_A[leg])
        beyond = phi_beyond_range(phi, robot.phi_min[leg], robot.phi_max[leg])
        worst = int(np.argmax(beyond))
        results.append((beyond[worst], phi[worst], t[worst]))
    return tuple(np.array(column) for column in zip(*results))


def leg_plane_notes(robot: Robot, plan: Schedule) -> tuple[np.ndarray, list[str]]:
    """(each leg's worst excursion beyond its phi range [rad], one line when a leg plane
    turns further than Robot.phi_slack beyond its range: the worst leg, and the others)."""
    beyond, phi, when = leg_plane_excursions(robot, plan)
    legs = np.flatnonzero(beyond > robot.phi_slack)
    if not legs.size:
        return beyond, []
    leg = int(legs[np.argmax(beyond[legs])])
    low, high = np.degrees(robot.phi_min[leg]), np.degrees(robot.phi_max[leg])
    text = (
        f"{LEGS[leg]}'s leg plane turns to {np.degrees(phi[leg]) % 360.0:.2f} deg at t = {when[leg]:.4g} s, "
        f"{np.degrees(beyond[leg]):.2f} deg beyond its range {low:g}-{high:g} deg "
        f"(Robot.phi_slack {np.degrees(robot.phi_slack):g} deg)"
    )
    rear_end = robot.b if IS_FRONT[leg] else -(robot.b + robot.l)
    ends = np.array((rear_end, rear_end + robot.l))
    stroke = np.arctan2(robot.y_D[leg] - robot.y_A[leg], ends - robot.x_A[leg])
    outside = phi_beyond_range(stroke, robot.phi_min[leg], robot.phi_max[leg])
    if outside.max() > 0.0:
        end = int(np.argmax(outside))
        text += (
            f"; an end of its support stroke alone (x_D = {ends[end]:g} m) is at "
            f"{np.degrees(stroke[end]) % 360.0:.2f} deg: the range is narrower than the stroke"
        )
    others = [f"{LEGS[j]} by {np.degrees(beyond[j]):.2f} deg" for j in legs if j != leg]
    if others:
        text += "; also " + ", ".join(others)
    return beyond, [text]


# Swing-x law names by id.
SWING_X_NAMES = {code: name for name, code in SWING_X_LAWS.items()}


@functools.lru_cache(maxsize=4)
def swing_x_shapes(law: int) -> tuple[np.ndarray, np.ndarray]:
    """(P, Q) on SWING_SHAPE_SAMPLES points of a swing: at constant speed a swing from
    x0 to x0 + l is x_D = x0 P(u) + l Q(u), u = s / T.

    The boundary rates, in the law's own variable, are -l / 3 (the support rate -v / k
    over a phase T = k l / (3 v)), so speed and pantograph ratio drop out.  P is not 1
    for the paper's series, which has no constant term: its swing depends on where the
    stroke lies, not only on its length.
    """
    name = SWING_X_NAMES[law]
    basis = basis_values(law, np.linspace(0.0, 1.0, SWING_SHAPE_SAMPLES))
    shapes = []
    for start, end in (((1.0, 0.0, 0.0), (1.0, 0.0, 0.0)), ((0.0, -1.0 / 3.0, 0.0), (1.0, -1.0 / 3.0, 0.0))):
        shapes.append(swing_x_coefficients(name, 1.0, start, end) @ basis)
    return shapes[0], shapes[1]


# Samples of a swing for its extremes, refined by a parabola through the largest
# sample and its neighbours: the travel to about 1e-12 m on the paper's robot.
SWING_SHAPE_SAMPLES = 2049


def refined_maximum(values: np.ndarray) -> np.ndarray:
    """The largest value along the last axis of a smooth function's samples, refined by
    the parabola through the largest sample and its two neighbours (the sample itself
    at either end)."""
    top = np.argmax(values, axis=-1)[..., None]
    inner = np.clip(top, 1, values.shape[-1] - 2)
    before, at, after = (np.take_along_axis(values, inner + d, axis=-1)[..., 0] for d in (-1, 0, 1))
    curvature = before - 2.0 * at + after
    safe = np.where(curvature < 0.0, curvature, -1.0)
    vertex = np.where(curvature < 0.0, at - (after - before) ** 2 / (8.0 * safe), at)
    edge = (top[..., 0] == 0) | (top[..., 0] == values.shape[-1] - 1)
    return np.where(edge, np.max(values, axis=-1), np.maximum(vertex, np.max(values, axis=-1)))


def needed_strokes(robot_fields: dict, clearance, law) -> tuple:
    """(x, z) slider travel [m] a gait at constant speed needs: each leg's support
    stroke [x0, x0 + l] widened by its swing's overshoot (front legs x0 = b, rear legs
    x0 = -(b + l)), and the swing's drop of A, H / (k - 1).  ``robot_fields``: b, l and
    k as floats or (n,) arrays; clearance and law (swing-x law ids) alike."""
    b, l, k = (np.asarray(robot_fields[name], dtype=np.float64) for name in ("b", "l", "k"))
    laws = np.asarray(law)
    x_needed = np.zeros(np.broadcast(b, l, laws).shape)
    for code in np.unique(laws):
        offset, shape = swing_x_shapes(int(code))
        mine = laws == code
        for x0 in (b, -(b + l)):
            swing = x0[..., None] * offset + l[..., None] * shape
            low = np.minimum(-refined_maximum(-swing), x0)
            high = np.maximum(refined_maximum(swing), x0 + l)
            x_needed = np.where(mine, np.maximum(x_needed, high - low), x_needed)
    return x_needed, np.asarray(clearance) / (k - 1.0)


def stroke_message(robot: Robot, slider: str, needed: float, extra: str = "") -> str:
    limit = robot.x_stroke if slider == "x" else robot.z_stroke
    what = "horizontal (x_D)" if slider == "x" else "vertical (z_A)"
    return (
        f"the gait needs a {what} slider stroke of {needed:.4g} m{extra}, but Robot.{slider}_stroke is "
        f"{limit:g} m" + (": lower the clearance" if slider == "z" else ": shorten the support stroke l")
    )


def check_strokes(robot: Robot, gait, plan: Schedule | None) -> None:
    """Refuse a gait whose sliders travel further than the robot's strokes (where set):
    in closed form at constant speed, on the dense sampling of every phase when accelerating."""
    if robot.x_stroke == np.inf and robot.z_stroke == np.inf:
        return
    if gait.periodic or plan is None:
        fields = {"b": robot.b, "l": robot.l, "k": robot.k}
        x_needed, z_needed = needed_strokes(fields, gait.clearance, SWING_X_LAWS[gait.swing_x])
    else:
        k, since = gait_samples(plan)
        states, _ = slider_states_at(plan, k, since)
        x_needed = float(np.max(np.ptp(states[:, :, dyn.STATE_X], axis=0)))
        z_needed = float(np.max(np.ptp(states[:, :, dyn.STATE_Z], axis=0)))
    if x_needed > robot.x_stroke:
        raise ValueError(
            stroke_message(robot, "x", float(x_needed), " (the support stroke l and the swing's overshoot)")
        )
    if z_needed > robot.z_stroke:
        raise ValueError(stroke_message(robot, "z", float(z_needed), f" (clearance {gait.clearance:g} m / (k - 1))"))
