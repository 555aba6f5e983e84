"""Input checks that need the gait: time grids and reachable geometry."""

from __future__ import annotations

import numpy as np

from ._jit import outlined_kernel
from .gait import Schedule, slider_state
from .inputs import short
from .kinematics import slider_states, slider_states_at
from .robot import LEGS, Robot

# Samples per phase used to check the whole gait, in addition to the user's grid.
SAMPLES_PER_PHASE = 500


# Beyond this many periods from t = 0, float64 cannot place a time within
# BOUNDARY_TOLERANCE * T of its phase boundary (t / T carries ~2e-16 relative error).
MAX_PERIODS = 1e6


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
    if not np.all(np.isfinite(times)):
        bad = times[~np.isfinite(times)][0]
        raise ValueError(f"t must be finite, got {bad!r}")
    return np.ascontiguousarray(times)


def check_time_range(times: np.ndarray, plan: Schedule) -> None:
    """Refuse times at which the phase can no longer be resolved to 1e-9 T in float64."""
    if not plan.periodic:
        return  # bounded by the tabulated phases
    limit = MAX_PERIODS * plan.tau
    largest = float(np.max(np.abs(times)))
    if largest > limit:
        raise ValueError(
            f"t = {largest:.6g} s is more than {MAX_PERIODS:g} gait periods (tau = {plan.tau:.6g} s) from t = 0, "
            f"where float64 can no longer place a time within 1e-9 T of its phase; keep |t| <= {limit:.6g} s "
            "(the gait is periodic: shift the times by whole periods)"
        )


def check_reachable(robot: Robot, plan: Schedule, times: np.ndarray | None = None) -> None:
    """Raise if a leg cannot reach its slider positions anywhere in the gait.

    Checks a dense sampling of one period (every phase, both ends included),
    or only ``times`` when given: |AD| must stay below 2 L1 and rho above
    zero.  The solver repeats the test exactly at every requested time.
    """
    if times is None:
        phases = plan.phase_T.size
        per_phase = SAMPLES_PER_PHASE if phases <= 64 else 64
        fraction = np.linspace(0.0, 1.0, per_phase + 1)
        k = np.repeat(np.arange(phases), fraction.size)
        since = np.tile(fraction, phases) * plan.phase_T[k]
        gait_times = plan.phase_start[k] + since
        geometry = np.array([[robot.x_A[i], robot.y_A[i], robot.y_D[i]] for i in range(4)])
        if _sampled_within_reach(k, since, plan.laws, geometry, robot.z_D, robot.L1):
            return  # the common case, without building the states
        states, _ = slider_states_at(plan, k, since)
    else:
        gait_times = np.asarray(times, dtype=np.float64)
        states, _, _ = slider_states(plan, gait_times)
    x_D = states[:, :, 0]
    z_A = states[:, :, 3]
    dx = x_D - np.array(robot.x_A)
    dy = np.array(robot.y_D) - np.array(robot.y_A)
    rho = np.hypot(dx, dy)
    ad = np.hypot(rho, z_A - robot.z_D)
    reach = 2.0 * robot.L1
    worst = np.unravel_index(np.argmax(ad), ad.shape)
    if ad[worst] >= reach:
        i, leg = worst
        raise ValueError(
            f"unreachable geometry: leg {LEGS[leg]} needs |AD| = {ad[worst]:.4g} m at t = {gait_times[i]:.4g} s, "
            f"but the pantograph reaches at most 2*L1 = {reach:.4g} m "
            f"(x_D = {x_D[worst]:.4g} m, z_A = {z_A[worst]:.4g} m)"
        )
    tiny = 1e-9 * max(robot.L1, robot.l)
    closest = np.unravel_index(np.argmin(rho), rho.shape)
    crosses = (dy == 0) & (np.min(dx, axis=0) < 0) & (np.max(dx, axis=0) > 0)
    if rho[closest] <= tiny or np.any(crosses):
        leg = closest[1] if rho[closest] <= tiny else int(np.argmax(crosses))
        raise ValueError(
            f"degenerate geometry: leg {LEGS[leg]} has rho = 0 (hinge D straight above or below A) "
            f"during the gait, so the leg-plane angle phi is undefined; need rho > 0"
        )


@outlined_kernel
def _sampled_within_reach(k, since, laws, geometry, z_D, L1) -> bool:
    """True when every leg at the sample points (k, since) has rho > 0 and |AD| < 2 L1.

    A leg with y_D = y_A must also keep x_D - x_A of one sign: rho passes zero otherwise.
    """
    state = np.empty(6)
    reach_squared = 4.0 * L1 * L1
    for leg in range(4):
        dy = geometry[leg, 2] - geometry[leg, 1]
        lowest = np.inf
        highest = -np.inf
        for i in range(k.shape[0]):
            slider_state(leg, k[i], since[i], laws, state)
            dx = state[0] - geometry[leg, 0]
            lowest = min(lowest, dx)
            highest = max(highest, dx)
            rho_squared = dx * dx + dy * dy
            if rho_squared == 0.0 or rho_squared + (state[3] - z_D) ** 2 >= reach_squared:
                return False
        if dy == 0.0 and lowest < 0.0 < highest:
            return False
    return True
