"""``make bench``: quadsym against a sympy.lambdify baseline, side by side in one run.

Prints a table and writes bench/results.json (a flat object, one key per figure).
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numba
import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

GRID_POINTS = 1_000_000
BASELINE_CHUNK = 100_000  # lambdify keeps every CSE temporary alive: evaluate in chunks
REPEATS = 3

FIRST_SOLVE = (
    "import time; t0 = time.perf_counter(); import numpy as np, quadsym; "
    "quadsym.solve(quadsym.Robot.paper(), quadsym.Gait(), np.linspace(0, 8, 101)); "
    "print(time.perf_counter() - t0)"
)


def timed(function, repeats=REPEATS):
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        best = min(best, time.perf_counter() - start)
    return best


def derive_seconds() -> float:
    with tempfile.TemporaryDirectory() as out:
        start = time.perf_counter()
        subprocess.run([sys.executable, "-m", "derive", "--dir", out], cwd=ROOT, check=True, capture_output=True)
        return time.perf_counter() - start


def start_up_seconds() -> tuple[float, float]:
    """Import plus first solve in a fresh process: cold numba cache, then warm."""
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        runs = []
        for _ in range(2):
            done = subprocess.run(
                [sys.executable, "-c", FIRST_SOLVE], env=env, check=True, capture_output=True, text=True
            )
            runs.append(float(done.stdout.strip().splitlines()[-1]))
        return runs[0], runs[1]


# Per-point and sweep timing through the public API only, so that any revision runs it.
REVISION_TIMING = """
import sys, time, numba, numpy as np, quadsym
numba.set_num_threads(1)
robot, gait = quadsym.Robot.paper(), quadsym.Gait(swing_z="septic")
t = np.linspace(0.0, 80.0, 1_000_000)
quadsym.solve(robot, gait, t[:1000])
best = min(timing(lambda: quadsym.solve(robot, gait, t)) for _ in range(3))
grid = {"clearance": np.linspace(0.0, 0.1, 25), "h": [0.14, 0.15, 0.16, 0.17]}
quadsym.sweep(robot, gait, {"clearance": [0.05]})
sweep = min(timing(lambda: quadsym.sweep(robot, gait, grid)) for _ in range(2))
print(best / t.size * 1e9, sweep / 100 * 1e3)
"""
TIMING_HELPER = "import time\ndef timing(f):\n    s = time.perf_counter(); f(); return time.perf_counter() - s\n"


def against_revision(revision: str, rounds: int = 3) -> dict:
    """Solve ns/point and sweep ms/case of this tree and of ``revision`` (git), on one
    thread, alternating fresh processes: the ratios are side by side in one run."""
    with tempfile.TemporaryDirectory() as scratch:
        package = Path(scratch) / "package"
        archive = subprocess.run(
            ["git", "archive", revision, "src/quadsym", "generated"], cwd=ROOT, check=True, capture_output=True
        ).stdout
        subprocess.run(["tar", "-x", "-C", scratch], input=archive, check=True)
        package.mkdir()
        (Path(scratch) / "src" / "quadsym").rename(package / "quadsym")
        (Path(scratch) / "generated").rename(package / "quadsym" / "generated")
        runs = {"baseline": [], "current": []}
        for _ in range(rounds):
            for name in runs:
                env = dict(os.environ, NUMBA_CACHE_DIR=str(Path(scratch) / f"cache-{name}"))
                if name == "baseline":
                    env["PYTHONPATH"] = str(package)
                done = subprocess.run(
                    [sys.executable, "-c", TIMING_HELPER + REVISION_TIMING],
                    env=env,
                    check=True,
                    capture_output=True,
                    text=True,
                    cwd=scratch,
                )
                runs[name].append([float(v) for v in done.stdout.split()[-2:]])
    best = {name: np.min(np.array(values), axis=0) for name, values in runs.items()}
    return {
        "baseline_revision": revision,
        "baseline_solve_ns_per_point_1_thread": float(best["baseline"][0]),
        "current_solve_ns_per_point_1_thread": float(best["current"][0]),
        "solve_ratio_current_over_baseline": float(best["current"][0] / best["baseline"][0]),
        "baseline_sweep_ms_per_case": float(best["baseline"][1]),
        "current_sweep_ms_per_case": float(best["current"][1]),
        "sweep_ratio_current_over_baseline": float(best["current"][1] / best["baseline"][1]),
    }


CONTENTION_TIMING = """
import sys, time, numba, numpy as np, quadsym
threads = int(sys.argv[1])
quadsym.set_threads(threads)
robot, gait = quadsym.Robot.paper(), quadsym.Gait(swing_z="septic")
t = np.linspace(0.0, 80.0, 1_000_000)
quadsym.solve(robot, gait, t[:20000])
grid = {"clearance": np.linspace(0.0, 0.1, 50), "h": np.linspace(0.13, 0.17, 40)}
quadsym.sweep(robot, gait, {"clearance": [0.05]})
solve = min(timing(lambda: quadsym.solve(robot, gait, t)) for _ in range(3))
sweep = timing(lambda: quadsym.sweep(robot, gait, grid))
print(solve / t.size * 1e9, sweep / 2000 * 1e3)
"""


def threads_and_contention() -> dict:
    """1e6-point solve and 2000-case sweep, default threads against 1, on an idle
    machine and beside one CPU-bound process (fresh processes, same cache)."""
    cores = numba.config.NUMBA_NUM_THREADS
    results = {}
    with tempfile.TemporaryDirectory() as scratch:
        env = dict(os.environ, NUMBA_CACHE_DIR=str(Path(scratch) / "cache"))
        script = TIMING_HELPER + CONTENTION_TIMING
        subprocess.run([sys.executable, "-c", script, "1"], env=env, check=True, capture_output=True)  # warm the cache
        for load in ("idle", "contended"):
            busy = None
            if load == "contended":
                busy = subprocess.Popen([sys.executable, "-c", "while True: pass"])
            try:
                for threads in sorted({1, cores}):
                    done = subprocess.run(
                        [sys.executable, "-c", script, str(threads)],
                        env=env,
                        check=True,
                        capture_output=True,
                        text=True,
                    )
                    solve, sweep = (float(v) for v in done.stdout.split()[-2:])
                    results[f"{load}_solve_ns_per_point_{threads}_threads"] = solve
                    results[f"{load}_sweep_ms_per_case_{threads}_threads"] = sweep
            finally:
                if busy is not None:
                    busy.kill()
                    busy.wait()
        for load in ("idle", "contended"):
            for what in ("solve_ns_per_point", "sweep_ms_per_case"):
                results[f"{load}_{what}_ratio_default_over_1_thread"] = (
                    results[f"{load}_{what}_{cores}_threads"] / results[f"{load}_{what}_1_threads"]
                )
    return results


def operations_per_leg() -> int:
    text = (ROOT / "generated" / "leg_dynamics.py").read_text()
    return int(re.search(r"Cost: (\d+) operations", text).group(1))


class LambdifyBaseline:
    """The same leg expressions through sympy.lambdify(..., "numpy", cse=True) and a numpy solve."""

    def __init__(self, robot, gait):
        import sympy as sp

        from derive.kernels import composed_leg_dynamics
        from quadsym.gait import schedule
        from quadsym.generated import leg_dynamics, leg_weights
        from quadsym.legs import leg_arrays

        arguments, outputs = composed_leg_dynamics()
        start = time.perf_counter()
        self.function = sp.lambdify(arguments, outputs, "numpy", cse=True)
        self.lambdify_seconds = time.perf_counter() - start
        self.names = list(leg_dynamics.OUTPUTS)
        self.robot = robot
        self.plan = schedule(robot, gait)
        self.constants = leg_arrays(robot, leg_weights.CONSTANTS)

    def solve(self, t):
        from quadsym.kinematics import slider_states

        states, support, phase = slider_states(self.plan, t)
        index = {name: i for i, name in enumerate(self.names)}
        n = t.size
        terms = np.empty((4, len(self.names), n))
        for leg in range(4):
            values = self.function(*[states[:, leg, j] for j in range(6)], *self.constants[leg])
            for i, value in enumerate(values):
                terms[leg, i] = value
        rhs = np.zeros((n, 6))
        rhs[:, 0] = -terms[:, index["force_x"]].sum(0)
        rhs[:, 1] = -terms[:, index["force_z"]].sum(0) + self.robot.m * self.robot.g
        rhs[:, 2] = -terms[:, index["moment_x"]].sum(0)
        rhs[:, 3] = -terms[:, index["moment_y"]].sum(0)
        rhs[:, 4] = -terms[:, index["moment_z"]].sum(0)
        matrix = np.zeros((n, 6, 6))
        slots = np.cumsum(support, axis=1) - 1  # column pair of each support leg
        rows = np.arange(n)
        double_first = np.where(phase <= 1, 0, 1)
        for leg in range(4):
            on = support[:, leg]
            r, s = rows[on], slots[on, leg]
            fx, fy, fz = (terms[leg, index[f"foot_{a}"], on] for a in "xyz")
            matrix[r, 0, 2 * s + 1] = 1.0
            matrix[r, 1, 2 * s] = 1.0
            matrix[r, 2, 2 * s] = fy
            matrix[r, 3, 2 * s] = -fx
            matrix[r, 3, 2 * s + 1] = fz
            matrix[r, 4, 2 * s + 1] = -fy
            # stationarity of sum (F_D xd)^2 along F_a = -F_b: w_a k F_D,a - w_b k F_D,b = 0
            for sign, first in ((1.0, True), (-1.0, False)):
                sel = on & (double_first + (0 if first else 2) == leg)
                r2, s2 = rows[sel], slots[sel, leg]
                w = states[sel, leg, 1] ** 2 * terms[leg, index["foot_vx_per_xd"], sel]
                matrix[r2, 5, 2 * s2 + 1] += -sign * w * terms[leg, index["foot_vx_per_xd"], sel]
                matrix[r2, 5, 2 * s2] += -sign * w * terms[leg, index["foot_vz_per_xd"], sel]
                rhs[r2, 5] += sign * w * terms[leg, index["Q_x"], sel]
        return np.linalg.solve(matrix, rhs[..., None])[..., 0]


def main() -> None:
    import quadsym

    robot, gait = quadsym.Robot.paper(), quadsym.Gait()
    results = {}
    print("measuring derive, cold compile and warm start (fresh processes) ...", flush=True)
    results["derive_s"] = derive_seconds()
    results["cold_start_s"], results["warm_start_s"] = start_up_seconds()

    t = np.linspace(0.0, 8.0, GRID_POINTS)
    quadsym.solve(robot, gait, t[:100])
    cores = numba.config.NUMBA_NUM_THREADS
    numba.set_num_threads(1)
    results["solve_ns_per_point_1_thread"] = timed(lambda: quadsym.solve(robot, gait, t)) / t.size * 1e9
    numba.set_num_threads(cores)
    results["solve_ns_per_point_all_cores"] = timed(lambda: quadsym.solve(robot, gait, t)) / t.size * 1e9
    results["cores"] = cores

    print("building the lambdify baseline ...", flush=True)
    baseline = LambdifyBaseline(robot, gait)
    chunks = [t[i : i + BASELINE_CHUNK] for i in range(0, t.size, BASELINE_CHUNK)]
    check = baseline.solve(t[:2000])
    reference = quadsym.solve(robot, gait, t[:2000])
    ours = np.stack([reference.N, reference.F], axis=1)  # (4, 2, n)
    baseline_by_leg = np.zeros_like(ours)
    for i in range(2000):
        legs = np.flatnonzero(reference.support[:, i])
        for slot, leg in enumerate(legs):
            baseline_by_leg[leg, :, i] = check[i, 2 * slot], check[i, 2 * slot + 1]
    results["baseline_max_abs_difference_N"] = float(np.max(np.abs(ours - baseline_by_leg)))
    results["baseline_ns_per_point"] = timed(lambda: [baseline.solve(c) for c in chunks], repeats=1) / t.size * 1e9
    results["lambdify_build_s"] = baseline.lambdify_seconds
    results["speedup_vs_lambdify"] = results["baseline_ns_per_point"] / results["solve_ns_per_point_1_thread"]
    results["speedup_vs_lambdify_all_cores"] = (
        results["baseline_ns_per_point"] / results["solve_ns_per_point_all_cores"]
    )
    results["operations_per_leg"] = operations_per_leg()
    results["operations_per_point"] = 4 * results["operations_per_leg"]
    results["ns_per_operation_1_thread"] = results["solve_ns_per_point_1_thread"] / results["operations_per_point"]

    print("running a 1000-case sweep ...", flush=True)
    grid = {"clearance": np.linspace(0.0, 0.15, 40), "h": np.linspace(0.12, 0.2, 25)}
    septic = quadsym.Gait(swing_z="septic")
    quadsym.sweep(robot, septic, {"clearance": [0.05]})
    start = time.perf_counter()
    swept = quadsym.sweep(robot, septic, grid)
    results["sweep_ms_per_case"] = (time.perf_counter() - start) / swept.valid.size * 1e3
    results["sweep_cases"] = int(swept.valid.size)

    print("threads, idle and beside a busy process ...", flush=True)
    results.update(threads_and_contention())

    baseline = os.environ.get("BASELINE", "").strip()
    if baseline:
        print(f"timing against revision {baseline} (alternating fresh processes) ...", flush=True)
        results.update(against_revision(baseline))

    targets = {
        "derive_s": ("<=", 20.0),
        "cold_start_s": ("<=", 20.0),
        "warm_start_s": ("<=", 1.5),
        "solve_ns_per_point_1_thread": ("<=", 500.0),
        "speedup_vs_lambdify": (">=", 20.0),
        "sweep_ms_per_case": ("<=", 2.0),
    }
    print(f"\n{'figure':36} {'value':>12}  target")
    for key, value in results.items():
        target = ""
        if key in targets:
            op, limit = targets[key]
            met = value <= limit if op == "<=" else value >= limit
            target = f"{op} {limit:g}  {'met' if met else 'MISSED'}"
        shown = f"{value:12.4g}" if isinstance(value, float) else f"{value:>12}"
        print(f"{key:36} {shown}  {target}")
    out = ROOT / "bench" / "results.json"
    out.write_text(json.dumps(results, indent=2, sort_keys=True) + "\n")
    print(f"\nwrote {out.relative_to(ROOT)}")


if __name__ == "__main__":
    main()
