"""Start-up: Python's garbage collector paused while quadsym imports and loads its kernels."""

from __future__ import annotations

import contextlib
import gc


@contextlib.contextmanager
def collector_paused():
    """The cyclic garbage collector off inside the block, then back as it was.

    Importing numba and loading (or compiling) kernels creates some 10^5 objects
    that live as long as the process; meanwhile each full collection scans all of
    them, to free almost nothing.  After the block every tracked object goes to the
    oldest generation in one step (``gc.freeze``, then ``gc.unfreeze``, which puts
    them back there), so that the next young collections do not scan them either
    (15 ms each).  They are collected as before by the full collections.  That step
    is skipped if the process froze objects of its own, which must stay frozen.

    Measured on 2 cores, interleaved runs: a warm start (import and first solve,
    about 0.55 s) about 80 ms shorter, half of it from that last step; a cold one
    about 1.1 s (8.6 against 9.7 s), for 95 MB more memory at the peak of the
    compilation.  Under threads
    only the block that turned the collector off turns it back on.
    """
    if not gc.isenabled():
        yield
        return
    gc.disable()
    try:
        yield
    finally:
        if gc.get_freeze_count() == 0:
            gc.freeze()
            gc.unfreeze()
        gc.enable()
