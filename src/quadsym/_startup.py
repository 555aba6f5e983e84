"""Start-up: Python's garbage collector paused while quadsym imports and loads its kernels."""

from __future__ import annotations

import contextlib
import gc


@contextlib.contextmanager
def collector_paused():
    """The cyclic garbage collector off inside the block, then back as it was.

    Importing numba and loading (or compiling) kernels creates some 10^5 objects
    that live as long as the process; meanwhile each full collection scans all of
    them, to free almost nothing.  Paused, measured on 2 cores: a warm start
    (import and first solve) about 40 ms faster (0.53 against 0.57 s, interleaved
    runs), a cold one about 1.1 s (8.6 against 9.7 s), for 95 MB more memory at
    the peak of the compilation.  Under threads only the block that turned the
    collector off turns it back on.
    """
    if not gc.isenabled():
        yield
        return
    gc.disable()
    try:
        yield
    finally:
        gc.enable()
