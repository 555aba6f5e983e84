"""``python -m quadsym.precompile``: compile every kernel into numba's cache now.

``make install`` runs it, so that the first solve, limit speed, sweep or
optimisation afterwards starts warm (about 0.5 s) instead of compiling.  The
entries are split in two halves compiled side by side in two processes (numba
compiles on one core); numba's cache takes both processes' writes.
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
    robot, gait = quadsym.Robot.paper(), quadsym.Gait(swing_z="septic")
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
    quadsym.limit_slope(robot, quadsym.Gait(swing_z="septic", duty=0.85))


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


def main(argv=None) -> int:
    from quadsym.dynamics.jit import JIT_OPTIONS

    argv = sys.argv[1:] if argv is None else argv
    if argv[:1] == ["--part"] and len(argv) == 2:
        compile_part(argv[1])
        return 0
    if not JIT_OPTIONS["cache"]:
        print("quadsym: the numba cache is not writable; nothing to prepare", file=sys.stderr)
        return 0
    print(
        "quadsym: compiling the kernels into numba's cache: solve (plain, lateral, parallel and four-feet "
        "loops), the limit speed, sweeps, energy and the limit slope (once; about 2 to 3 minutes on 2 cores) ...",
        flush=True,
    )
    print(f"quadsym: done in {compile_all():.0f} s", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
