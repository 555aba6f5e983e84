"""The kernel cache's key: every compiled function lies in a module the key hashes."""

from __future__ import annotations

import importlib
import pkgutil
from pathlib import Path

import quadsym
from quadsym.dynamics import jit
from quadsym.precompile import kernels


def test_every_kernel_lies_in_a_stamped_module():
    # Import every module, so that every dispatcher exists; then each one's Python
    # function must come from a file the cache stamp covers (else editing it would
    # load a stale kernel).
    for module in pkgutil.walk_packages(quadsym.__path__, "quadsym."):
        if not module.name.endswith("__main__"):
            importlib.import_module(module.name)
    stamped = {path.resolve() for path in jit.stamped_sources()}
    found = kernels()
    assert len(found) > 50  # the solver's, the studies' and the generated kernels
    outside = sorted(
        name for name, kernel in found.items() if Path(kernel.py_func.__code__.co_filename).resolve() not in stamped
    )
    assert outside == []


def test_uncompiled_folders_are_left_out_and_the_rest_kept():
    stamped = {path.resolve() for path in jit.stamped_sources()}
    package = Path(quadsym.__file__).resolve().parent
    left_out = [path.resolve() for folder in jit.UNCOMPILED_FOLDERS for path in (package / folder).rglob("*.py")]
    assert len(left_out) > 20 and not stamped.intersection(left_out)
    for kept in ("dynamics/jit.py", "model/gait_laws.py", "dynamics/kernels/stepped.py", "__init__.py"):
        assert (package / kept).resolve() in stamped
    assert any(path.parent.name == "generated" for path in stamped)
