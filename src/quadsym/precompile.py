"""``python -m quadsym.precompile``: compile every kernel into numba's cache now.

``make install`` runs it, so that the first solve, limit speed, sweep or
optimisation afterwards, and the README's commands, start warm (about 0.5 s)
instead of compiling.  The entries are split in two halves compiled side by side in
two processes (numba compiles on one core); numba's cache takes both processes'
writes.  ``--check`` precompiles the same way, then runs every entry in this
process, which has compiled nothing, and fails if any of its kernels had to compile
instead of loading from the cache (``make test`` runs it before the tests).
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
import warnings

import numpy as np

PARTS = ("solve", "studies")


def compile_part(part: str) -> None:
    """Run the entry points of one part once on a small case."""
    import quadsym

    with warnings.catch_warnings():  # the cases are there to compile, not to be judged
        warnings.simplefilter("ignore", quadsym.GaitWarning)
        if part == "solve":
            _solve_entries(quadsym)
        elif part == "studies":
            _study_entries(quadsym)
        else:
            raise ValueError(f"unknown precompile part {part!r}; known: {', '.join(PARTS)}")


def _solve_entries(quadsym) -> None:
    from quadsym.dynamics.criteria import CRITERIA

    robot, gait = quadsym.Robot.paper(), quadsym.Gait(swing_z="septic")
    for criterion in CRITERIA:  # the paper's report solves with each
        quadsym.solve(robot, gait, np.linspace(0.0, 8.0, 11), criterion=criterion)
        quadsym.solve(robot, quadsym.Gait(swing_z="septic", duty=0.85), [0.5, 7.5], criterion=criterion)
    result = quadsym.solve(robot, gait, np.linspace(0.0, 8.0, 11))
    kinematics = result.foot, result.phi  # computed on access: the kinematics kernels
    if not all(np.all(np.isfinite(k)) for k in kinematics) or not np.any(result.mu_required > 0.0):
        raise RuntimeError("the kinematics or friction ratios of the paper's robot are not finite")
    quadsym.solve(robot, gait, np.linspace(0.0, 8.0, 11), lateral=True)  # the general loop
    quadsym.solve(robot, gait, np.linspace(0.0, 8.0, 20_000))  # the parallel loop
    quadsym.solve(robot, quadsym.Gait(v=0.0, a=0.02), np.linspace(0.0, 4.0, 11))
    quadsym.solve(robot, quadsym.Gait(swing_z="septic", duty=0.85), np.linspace(0.0, 8.0, 11))  # four feet down


def _study_entries(quadsym) -> None:
    robot, gait = quadsym.Robot.paper(), quadsym.Gait(swing_z="septic")
    quadsym.limit_speed(robot, gait)
    quadsym.sweep(robot, gait, {"h": [0.15, 0.16]})
    quadsym.energy(robot, gait)
    four_feet = quadsym.Gait(swing_z="septic", duty=0.85)
    quadsym.limit_slope(robot, four_feet)
    quadsym.limit_speed(robot, four_feet)  # the four-feet limit (the report, terrain)
    quadsym.limit_speed(robot, four_feet, mu=0.6)  # the limit with friction cones
    quadsym.sweep(robot, four_feet, {"slope": [0.0, 0.1]}, mu=0.6)  # terrain's speeds on slopes


def compile_all() -> float:
    """Compile every part, the parts side by side in child processes; the seconds it took."""
    start = time.perf_counter()
    children = [
        subprocess.Popen([sys.executable, "-m", "quadsym.precompile", "--part", part], env=dict(os.environ))
        for part in PARTS
    ]
    failed = [part for part, child in zip(PARTS, children) if child.wait() != 0]
    if failed:
        raise RuntimeError(f"precompiling {', '.join(failed)} failed (see above)")
    return time.perf_counter() - start


# The kernels every entry above reaches (numba dispatchers compiled on their own).
ENTRY_KERNELS = (
    "loops.resolve_points",
    "limit_search.limit_cases",
    "sweep_scalars.scalar_cases",
    "split_three.friction_ratios",
    "slope_limit.slope_limit",
)


def check() -> int:
    """Precompile in child processes, then run every part here and count the kernels
    that compiled instead of loading from the cache: none may."""
    import importlib

    compile_all()
    for part in PARTS:
        compile_part(part)
    misses = []
    for name in ENTRY_KERNELS:
        module, function = name.split(".")
        kernel = getattr(importlib.import_module(f"quadsym.dynamics.kernels.{module}"), function)
        missed = sum(kernel.stats.cache_misses.get(signature, 0) for signature in kernel.signatures)
        if missed:
            misses.append(f"{name} ({missed} signatures)")
    if misses:
        print(f"quadsym: the precompile left out, and this process compiled: {', '.join(misses)}", file=sys.stderr)
        return 1
    print(f"quadsym: every kernel of the precompile's entries loaded from the cache ({len(ENTRY_KERNELS)} checked)")
    return 0


def main(argv=None) -> int:
    from quadsym.dynamics.jit import JIT_OPTIONS

    argv = sys.argv[1:] if argv is None else argv
    if argv[:1] == ["--part"] and len(argv) == 2:
        compile_part(argv[1])
        return 0
    if argv == ["--check"]:
        return check() if JIT_OPTIONS["cache"] else 0
    if not JIT_OPTIONS["cache"]:
        print("quadsym: the numba cache is not writable; nothing to prepare", file=sys.stderr)
        return 0
    print(
        "quadsym: compiling the kernels into numba's cache: solve (every criterion; plain, lateral, parallel "
        "and four-feet loops), the limit speeds, sweeps, energy and the limit slope (once; about 10 "
        "minutes on 2 cores) ...",
        flush=True,
    )
    print(f"quadsym: done in {compile_all():.0f} s", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
