"""``python -m quadsym.precompile``: compile every kernel into numba's cache now.

``make install`` runs it, so that the first solve, limit speed, sweep or
optimisation afterwards, and the README's commands, start warm (about 0.5 s)
instead of compiling.  The entries are split in two halves compiled side by side in
two processes (numba compiles on one core); numba's cache takes both processes'
writes.  ``--check`` precompiles the same way, then runs every entry in this
process, which has compiled nothing, and fails if any kernel had to compile
instead of loading from the cache (``make test`` runs it before the tests).

The limit-speed batch kernel compiles once per combination of two flags, four feet
down and friction cones, the sweep scalars' once per the first (``batch.run_cases``):
the entries reach every combination.  tests/test_precompile.py runs the README's commands
after the entries and fails on any kernel signature they add.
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
    # The slider states and leg kinematics on a grid: the animation and the explorer
    # (frames_at), the report's criterion table (slider_states).
    from quadsym.present.animation import frames_at

    frames_at(robot, gait, np.linspace(0.0, 8.0, 11))
    # Sweeps with the friction cones (three feet) and with four feet down but no cones:
    # the batch kernels' combinations the studies half leaves out, here to even the
    # halves' times (terrain, optimize over duty, limit_speed with mu, motors --at-limit).
    quadsym.sweep(robot, gait, {"h": [0.15, 0.16]}, mu=0.6)
    quadsym.sweep(robot, quadsym.Gait(swing_z="septic", duty=0.85), {"h": [0.15, 0.16]})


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
    _stepped_entries(quadsym, robot)


def _stepped_entries(quadsym, robot) -> None:
    """Stepped ground: the solve's loop for every kind of split, three and four feet down,
    its motion, and the crossing's studies (quadsym steps, the animation, the explorer)."""
    from quadsym.dynamics.criteria import CRITERIA
    from quadsym.present.animation import frames_at

    step = quadsym.Ground(steps=((1.55, 0.03),))
    t = np.linspace(0.0, 32.0, 11)
    for duty in (0.75, 0.85):
        gait = quadsym.Gait(swing_z="septic", clearance=0.08, duty=duty, ground=step)
        for criterion in CRITERIA:
            quadsym.solve(robot, gait, t, criterion=criterion)
        quadsym.solve(robot, gait, t, mu=0.6)
        quadsym.solve(robot, gait, t, lateral=True)
        quadsym.solve(robot, gait, t, lateral=True, mu=0.6)
    quadsym.limit_speed(robot, gait)
    quadsym.limit_speed(robot, gait, mu=0.6)
    quadsym.limit_step(robot, gait)
    quadsym.energy(robot, gait)
    frames_at(robot, gait, np.linspace(0.0, 8.0, 5))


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


def kernels() -> dict:
    """Every numba kernel of quadsym's modules imported so far, by module and name
    (``loops.resolve_points``, ``generated.leg_weights.leg_weights``)."""
    from numba.core.dispatcher import Dispatcher

    found = {}
    for module_name, module in list(sys.modules.items()):
        if module is None or not (module_name == "quadsym" or module_name.startswith("quadsym.")):
            continue
        for name, value in list(vars(module).items()):
            if isinstance(value, Dispatcher) and value.py_func.__module__ == module_name:
                short = module_name.removeprefix("quadsym.").removeprefix("dynamics.kernels.")
                found[f"{short}.{name}"] = value
    return found


def signatures() -> dict:
    """The signatures each kernel has in this process (compiled or loaded), as text."""
    return {name: {str(s) for s in kernel.signatures} for name, kernel in kernels().items() if kernel.signatures}


def check() -> int:
    """Precompile in child processes, then run every part here and count, over every
    kernel, the signatures that compiled instead of loading from the cache: none may."""
    compile_all()
    for part in PARTS:
        compile_part(part)
    misses = []
    found = kernels()
    for name, kernel in sorted(found.items()):
        missed = sum(1 for signature in kernel.signatures if kernel.stats.cache_misses.get(signature, 0))
        if missed:
            misses.append(f"{name} ({missed} signatures)")
    if misses:
        print(f"quadsym: the precompile left out, and this process compiled: {', '.join(misses)}", file=sys.stderr)
        return 1
    loaded = sum(1 for kernel in found.values() if kernel.signatures)
    print(f"quadsym: every kernel of the precompile's entries loaded from the cache ({loaded} checked)")
    return 0


def main(argv=None) -> int:
    from quadsym.dynamics.jit import JIT_OPTIONS

    argv = sys.argv[1:] if argv is None else argv
    if argv[:1] == ["--part"] and len(argv) == 2:
        start = time.perf_counter()
        compile_part(argv[1])
        print(f"quadsym: precompiled the {argv[1]} half in {time.perf_counter() - start:.0f} s", flush=True)
        return 0
    if argv == ["--check"]:
        return check() if JIT_OPTIONS["cache"] else 0
    if not JIT_OPTIONS["cache"]:
        print("quadsym: the numba cache is not writable; nothing to prepare", file=sys.stderr)
        return 0
    print(
        "quadsym: compiling the kernels into numba's cache: solve (every criterion; plain, lateral, parallel "
        "and four-feet loops; the kinematics grids), the limit speeds and sweeps (three and four feet down, "
        "with and without friction cones), energy and the limit slope (once; about 8 minutes on 2 cores) ...",
        flush=True,
    )
    print(f"quadsym: done in {compile_all():.0f} s", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
