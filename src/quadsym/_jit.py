"""The one place that sets quadsym's numba policy."""

from __future__ import annotations

import numba

# error_model="numpy": division by zero gives inf/nan instead of raising, so the
# kernels carry no per-division checks.  Inputs are validated before any kernel
# runs and results are checked for finiteness afterwards.
_OPTIONS = dict(cache=True, nogil=True, error_model="numpy", fastmath={'contract', 'arcp', 'nsz', 'reassoc'})


def kernel(function):
    """Scalar kernel, inlined at numba-IR level into its callers.

    Inlining the leg kernels into the grid loop lets the four legs' independent
    square-root and division chains overlap: about 1.3x faster per time point,
    for a few seconds more of one-time compilation.
    """
    return numba.njit(inline="always", **_OPTIONS)(function)


def parallel_kernel(function):
    """Grid loop over time points with prange."""
    return numba.njit(parallel=True, **_OPTIONS)(function)
