"""The one place that sets quadsym's numba policy."""

from __future__ import annotations

import numba

# error_model="numpy": division by zero gives inf/nan instead of raising, so the
# kernels carry no per-division checks.  Inputs are validated before any kernel
# runs and results are checked for finiteness afterwards.
_OPTIONS = dict(cache=True, nogil=True, error_model="numpy", fastmath={'contract','arcp'})


def kernel(function):
    """Scalar kernel: inlined into its callers by LLVM where profitable."""
    return numba.njit(**_OPTIONS)(function)


def parallel_kernel(function):
    """Grid loop over time points with prange."""
    return numba.njit(parallel=True, **_OPTIONS)(function)
