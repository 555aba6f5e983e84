"""The one place that sets quadsym's numba policy."""

from __future__ import annotations

import llvmlite.binding
import numba

# The block kernels store to ~17 output rows per point; LLVM's loop vectorizer
# gives up beyond a small number of runtime alias checks unless allowed more.
# The checks keep the vector code correct; this only lets LLVM use it.
llvmlite.binding.set_option("quadsym", "-vectorize-memory-check-threshold=100000")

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


def block_kernel(function):
    """Loop over a block of points with a straight-line body: LLVM vectorizes it."""
    return numba.njit(**_OPTIONS)(function)


def outlined_kernel(function):
    """A helper on a rarely taken path: kept out of line, so that inlining it
    everywhere does not slow the compilation of the hot loop."""
    return numba.njit(**_OPTIONS)(function)
