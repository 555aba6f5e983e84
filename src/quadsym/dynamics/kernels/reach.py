"""The reach test inside numba: whether a leg can take its slider positions (|AD| < 2 L1)
and has a leg plane, and the phase of each time point."""

from __future__ import annotations

import numpy as np

from quadsym.dynamics.jit import kernel, outlined_kernel
from quadsym.dynamics.kernels.sliders import phase_of, slider_state
from quadsym.dynamics.status import NO_LEG_PLANE, REACHABLE, UNREACHABLE
from quadsym.generated import leg_dynamics as dyn

# Samples per phase used to check the whole gait, in addition to the user's grid.
SAMPLES_PER_PHASE = 500


@kernel
def reach_status_of(x_D: float, z_A: float, x_A: float, y_offset: float, z_D: float, L1: float) -> int:
    """REACHABLE, or why a leg with hinges x_A, y_D - y_A = y_offset, z_D and short link L1
    cannot take slider positions x_D, z_A: the one home of the reachability test."""
    # Products, not ** 2: numba's integer power is a loop, which would keep LLVM
    # from vectorizing the solver's block loop around this test.
    dx, dz = x_D - x_A, z_A - z_D
    rho_squared = dx * dx + y_offset * y_offset
    unreachable = rho_squared + dz * dz >= 4.0 * (L1 * L1)
    return UNREACHABLE if unreachable else (NO_LEG_PLANE if rho_squared == 0.0 else REACHABLE)


@kernel
def reach_status(x_D: float, z_A: float, geometry: np.ndarray, leg: int) -> int:
    """reach_status_of leg ``leg`` (geometry in the layout leg_dynamics.GEOMETRY)."""
    return reach_status_of(
        x_D,
        z_A,
        geometry[leg, dyn.GEOMETRY_X_A],
        geometry[leg, dyn.GEOMETRY_Y_D] - geometry[leg, dyn.GEOMETRY_Y_A],
        geometry[leg, dyn.GEOMETRY_Z_D],
        geometry[leg, dyn.GEOMETRY_L1],
    )


@outlined_kernel
def first_unreachable(k, since, laws, geometry) -> tuple:
    """(point, leg, status) of the first point where a leg cannot take its slider
    positions, or (-1, -1, REACHABLE).  A leg with y_D = y_A must also keep
    x_D - x_A of one sign over the points: rho passes zero between them otherwise."""
    for leg in range(4):
        lowest = np.inf
        highest = -np.inf
        for i in range(k.shape[0]):
            status, lowest, highest = reach_sample(leg, k[i], since[i], laws, geometry, lowest, highest)
            if status != REACHABLE:
                return i, leg, status
        if crosses_leg_plane(geometry, leg, lowest, highest):
            return -1, leg, NO_LEG_PLANE
    return -1, -1, REACHABLE


@kernel
def reach_sample(leg, k, since, laws, geometry, lowest, highest) -> tuple:
    """(status, lowest, highest) of leg ``leg`` at one point: its reach status, and
    the range of x_D - x_A so far extended by the point."""
    _, x_D, _, _, z_A, _, _ = slider_state(leg, k, since, laws)
    dx = x_D - geometry[leg, dyn.GEOMETRY_X_A]
    return reach_status(x_D, z_A, geometry, leg), min(lowest, dx), max(highest, dx)


@kernel
def crosses_leg_plane(geometry, leg, lowest, highest) -> bool:
    """With y_D = y_A, rho passes zero between points where x_D - x_A changes sign."""
    return geometry[leg, dyn.GEOMETRY_Y_D] == geometry[leg, dyn.GEOMETRY_Y_A] and lowest < 0.0 < highest


@outlined_kernel
def phase_grid(t: np.ndarray, laws, phase: np.ndarray, since: np.ndarray, cycle: np.ndarray) -> None:
    for i in range(t.shape[0]):
        phase[i], since[i] = phase_of(t[i], laws)
        cycle[i] = phase[i] % 4
