"""``make bench``: quadsym against its peers on the same work, side by side in one run.

Prints a table, writes bench/results.json (a flat object, one key per figure)
and the README's performance table from it (between the bench markers).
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
REPEATS = 7  # best of: the machine varies by 10-30 % between runs
README = ROOT / "README.md"
TABLE_START, TABLE_END = "<!-- bench table: start -->", "<!-- bench table: end -->"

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


WARM_RUNS = 5


def start_up_seconds() -> tuple[float, float]:
    """Import plus first solve in a fresh process: cold numba cache, then warm (the
    median of WARM_RUNS processes: one start-up varies by 10 % on this machine)."""
    # Python's bytecode compiled first, as installing a package does (in a shell with
    # PYTHONDONTWRITEBYTECODE set, every start would compile the sources anew).
    subprocess.run([sys.executable, "-m", "compileall", "-q", "src", "generated"], cwd=ROOT, check=True)
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        runs = []
        for _ in range(1 + WARM_RUNS):
            done = subprocess.run(
                [sys.executable, "-c", FIRST_SOLVE], env=env, check=True, capture_output=True, text=True
            )
            runs.append(float(done.stdout.strip().splitlines()[-1]))
        return runs[0], float(np.median(runs[1:]))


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
    thread, and the cold start (import and first solve, empty cache; the median of the
    rounds), alternating fresh processes: the ratios are side by side in one run."""
    with tempfile.TemporaryDirectory() as scratch:
        package = Path(scratch) / "package"
        archive = subprocess.run(
            ["git", "archive", revision, "src/quadsym", "generated"], cwd=ROOT, check=True, capture_output=True
        ).stdout
        subprocess.run(["tar", "-x", "-C", scratch], input=archive, check=True)
        package.mkdir()
        (Path(scratch) / "src" / "quadsym").rename(package / "quadsym")
        (Path(scratch) / "generated").rename(package / "quadsym" / "generated")
        # Bytecode compiled for both trees, as installing a package does.
        subprocess.run([sys.executable, "-m", "compileall", "-q", str(package)], check=True, capture_output=True)
        runs = {"baseline": [], "current": []}
        cold = {"baseline": [], "current": []}
        for round_number in range(rounds):
            for name in runs:
                env = dict(os.environ, NUMBA_CACHE_DIR=str(Path(scratch) / f"cache-{name}"))
                if name == "baseline":
                    env["PYTHONPATH"] = str(package)
                # import and first solve with an empty cache of its own
                first = dict(env, NUMBA_CACHE_DIR=str(Path(scratch) / f"cold-{name}-{round_number}"))
                started = subprocess.run(
                    [sys.executable, "-c", FIRST_SOLVE],
                    env=first,
                    check=True,
                    capture_output=True,
                    text=True,
                    cwd=scratch,
                )
                cold[name].append(float(started.stdout.strip().splitlines()[-1]))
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
    # each round's own ratio, its two processes run back to back: on a machine whose speed
    # drifts by 10 % the median of these is steadier than the ratio of the two minima
    paired = np.median(np.array(runs["current"]) / np.array(runs["baseline"]), axis=0)
    return {
        "solve_ratio_median_of_rounds": float(paired[0]),
        "sweep_ratio_median_of_rounds": float(paired[1]),
        "baseline_revision": revision,
        "baseline_solve_ns_per_point_1_thread": float(best["baseline"][0]),
        "current_solve_ns_per_point_1_thread": float(best["current"][0]),
        "solve_ratio_current_over_baseline": float(best["current"][0] / best["baseline"][0]),
        "baseline_sweep_ms_per_case": float(best["baseline"][1]),
        "current_sweep_ms_per_case": float(best["current"][1]),
        "sweep_ratio_current_over_baseline": float(best["current"][1] / best["baseline"][1]),
        "baseline_cold_start_s": float(np.median(cold["baseline"])),
        "current_cold_start_s": float(np.median(cold["current"])),
        "cold_start_ratio_current_over_baseline": float(np.median(cold["current"]) / np.median(cold["baseline"])),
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
sweep = min(timing(lambda: quadsym.sweep(robot, gait, grid)) for _ in range(2))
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


# Eight independent multiply-add chains per element, written out (64 steps each) so
# that the element loop is innermost and LLVM vectorises it; all in the L1 cache.
_CHAIN_STEPS = "\n".join("        " + "; ".join(f"a{j} = a{j} * v + 0.{j + 1}" for j in range(8)) for _ in range(64))
FMA_PROBE = (
    """
import time, numba, numpy as np
numba.set_num_threads(1)
@numba.njit(fastmath={"contract"})
def chains(x, out):
    for i in range(x.shape[0]):
        v = x[i]
        a0 = a1 = a2 = a3 = a4 = a5 = a6 = a7 = 0.5
"""
    + _CHAIN_STEPS
    + """
        out[i] = a0 + a1 + a2 + a3 + a4 + a5 + a6 + a7
x = np.random.default_rng(0).uniform(0.1, 0.9, 4096); out = np.empty_like(x)
chains(x, out)
best = min(timing(lambda: [chains(x, out) for _ in range(200)]) for _ in range(3))
print(200 * x.size * 8 * 64 * 2 / best / 1e9)
"""
)


def peak_operations_per_ns() -> float:
    """Additions and multiplications per ns that one core sustains in fused, vectorised
    multiply-add chains: the arithmetic ceiling of this CPU for the kernels."""
    done = subprocess.run([sys.executable, "-c", TIMING_HELPER + FMA_PROBE], check=True, capture_output=True, text=True)
    return float(done.stdout.split()[-1])


DASK_TIMING = """
import sys, time, numba, numpy as np, quadsym
from distributed import Client, LocalCluster
if __name__ == "__main__":
    robot, gait = quadsym.Robot.paper(), quadsym.Gait(swing_z="septic")
    grid = {"clearance": np.linspace(0.0, 0.1, 100), "h": np.linspace(0.13, 0.17, 100)}
    quadsym.set_threads(1)
    quadsym.sweep(robot, gait, {"clearance": [0.05]})
    serial = min(timing(lambda: quadsym.sweep(robot, gait, grid)) for _ in range(2))
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with Client(cluster) as client:
            quadsym.sweep(robot, gait, {"clearance": [0.05, 0.06]}, client=client)
            spread = min(timing(lambda: quadsym.sweep(robot, gait, grid, client=client)) for _ in range(2))
    print(serial, spread)
"""


def dask_sweep() -> dict:
    """A 10^4-case sweep on one thread here against 2 single-thread Dask worker processes."""
    try:
        import distributed  # noqa: F401
    except ImportError:
        return {"dask_note": "dask not installed: pip install 'quadsym[dask]'"}
    done = subprocess.run(
        [sys.executable, "-c", TIMING_HELPER + DASK_TIMING], check=True, capture_output=True, text=True, cwd=ROOT
    )
    serial, spread = (float(v) for v in done.stdout.split()[-2:])
    return {
        "dask_sweep_cases": 10_000,
        "dask_serial_1_thread_s": serial,
        "dask_2_workers_s": spread,
        "dask_ratio_2_workers_over_serial": spread / serial,
    }


def explore_update(changes: int = 30) -> dict:
    """quadsym explore: from a slider change (v, default grid) reaching the server's
    session to the PATCH-DOC message with the new plot data built, as the server
    sends it; the paper's gait with the septic law, and with four feet down (duty 0.85)."""
    try:
        from bokeh.document import Document
        from bokeh.protocol import Protocol

        from quadsym.explore.app import Explorer
        from quadsym.present.links import Design
    except ImportError:
        return {"peer_note_explore": "the explore extra is not installed"}
    import quadsym

    results = {}
    for key, gait in (("", quadsym.Gait(swing_z="septic")), ("_duty_0.85", quadsym.Gait(swing_z="septic", duty=0.85))):
        explorer = Explorer(Design(gait=gait))
        document = Document()
        document.add_root(explorer.layout.get_root(document))
        events, protocol, seconds = [], Protocol(), []
        document.callbacks.on_change(events.append)
        slider = explorer.inputs["v"].widgets[0]
        for i in range(changes):
            events.clear()
            started = time.perf_counter()
            slider.value = 0.12 + 0.001 * (i % 10 + 1)
            protocol.create("PATCH-DOC", events)
            seconds.append(time.perf_counter() - started)
        results[f"explore_update_ms_median{key}"] = float(np.median(seconds)) * 1e3
        results[f"explore_update_ms_max{key}"] = float(np.max(seconds)) * 1e3
        results[f"explore_update_over_target{key}"] = results[f"explore_update_ms_max{key}"] / 100.0
    return results


TARGETS = {
    "four_feet_motor_power_over_three_feet": ("<=", 3.0),
    "four_feet_actuator_force_over_three_feet": ("<=", 3.0),
    "four_feet_foot_force_over_three_feet": ("<=", 3.0),
    "four_feet_friction_ratio_over_three_feet": ("<=", 10.0),
    "four_feet_mu_0.6_over_unbounded": ("<=", 2.0),
    "explore_update_ms_max": ("<=", 100.0),
    "explore_update_ms_max_duty_0.85": ("<=", 100.0),
    "explore_8_pages_server_update_ms_max": ("<=", 250.0),
    "explore_memory_growth_mb_1000_updates": ("<=", 50.0),
    "explore_closed_sweep_idle_s": ("<=", 10.0),
    "derive_s": ("<=", 20.0),
    "cold_start_s": ("<=", 10.0),
    "warm_start_s": ("<=", 0.5),
    "solve_ns_per_point_1_thread": ("<=", 150.0),
    "limit_speed_ms": ("<=", 5.0),
    "sweep_ms_per_case_1_thread": ("<=", 0.5),
    "dask_ratio_2_workers_over_serial": ("<=", 0.7),
    "solve_ratio_current_over_baseline": ("<=", 1.02),
    "motion_fields_ratio_over_solve": ("<=", 2.0),
    "cold_start_ratio_current_over_baseline": ("<=", 1.05),
    "peer_casadi_c_O3_over_quadsym": (">=", 3.5),
    "crossing_over_flat": ("<=", 1.5),
}


def motion_fields(quadsym, robot, gait, t) -> dict:
    """Result's motion fields (xd, zd, P_D, P_A, foot and the angles, from a fresh
    Result each time) per point, beside the solve, on the current threads."""
    solved = quadsym.solve(robot, gait, t)

    def motion():
        fresh = quadsym.solve(robot, gait, t[:1])  # a Result whose fields are not cached yet
        fresh = type(fresh)(**{**{f: getattr(solved, f) for f in solved.__dataclass_fields__}})
        return fresh.xd, fresh.zd, fresh.P_D, fresh.P_A, fresh.foot, fresh.phi, fresh.alpha, fresh.beta

    motion_ns = timed(motion) / t.size * 1e9
    solve_ns = timed(lambda: quadsym.solve(robot, gait, t)) / t.size * 1e9
    return {"motion_fields_ns_per_point": motion_ns, "motion_fields_ratio_over_solve": motion_ns / solve_ns}


def four_feet(quadsym, robot, t) -> dict:
    """The points with four feet down, per point, beside the three-feet solve: duty 0.9
    (40 % of the points have four feet down), the default split and friction-ratio."""
    results = {}
    paper = quadsym.Gait(swing_z="septic")
    three_ns = timed(lambda: quadsym.solve(robot, paper, t)) / t.size * 1e9
    longer = quadsym.Gait(swing_z="septic", duty=0.9)
    down = quadsym.solve(robot, longer, t).support.all(axis=0)
    four, three = t[down], t[~down]
    cases = (
        ("motor-power", None, "motor_power"),
        ("actuator-force", None, "actuator_force"),
        ("foot-force", None, "foot_force"),
        ("friction-ratio", None, "friction_ratio"),
        ("motor-power", 0.6, "motor_power_mu_0.6"),
    )
    for criterion, mu, key in cases:
        quadsym.solve(robot, longer, four[:100], criterion=criterion, mu=mu)
        seconds = timed(lambda c=criterion, m=mu: quadsym.solve(robot, longer, four, criterion=c, mu=m))
        results[f"four_feet_{key}_ns_per_point"] = seconds / four.size * 1e9
    results["three_feet_at_duty_0.9_ns_per_point"] = (
        timed(lambda: quadsym.solve(robot, longer, three)) / three.size * 1e9
    )
    for key in ("motor_power", "actuator_force", "foot_force", "friction_ratio"):
        results[f"four_feet_{key}_over_three_feet"] = results[f"four_feet_{key}_ns_per_point"] / three_ns
    results["four_feet_mu_0.6_over_unbounded"] = (
        results["four_feet_motor_power_mu_0.6_ns_per_point"] / results["four_feet_motor_power_ns_per_point"]
    )
    return results


def crossing(quadsym, robot, t) -> dict:
    """A solve over stepped ground per point, beside the flat solve on the same grid and
    thread count: five 2 cm stairs, the paper's gait with the septic law, the default
    split (the kernel alone: resolve, without the footholds, clearances and reach test
    that solve adds once per call)."""
    from quadsym.dynamics.engine import resolve
    from quadsym.dynamics.validation import phase_points
    from quadsym.model.gait import schedule

    results = {}
    stairs = quadsym.Ground.stairs(0.02, 0.3, 5, start=1.55)
    for key, ground in (("flat", None), ("crossing", stairs)):
        plan = schedule(robot, quadsym.Gait(swing_z="septic", clearance=0.08, ground=ground))
        phase, since, _ = phase_points(plan, t)
        resolve(robot, plan, phase[:1000], since[:1000])
        results[f"{key}_resolve_ns_per_point"] = (
            timed(lambda p=plan, k=phase, s=since: resolve(robot, p, k, s)) / t.size * 1e9
        )
    results["crossing_over_flat"] = results["crossing_resolve_ns_per_point"] / results["flat_resolve_ns_per_point"]
    return results


def mujoco_engine(quadsym, robot, gait) -> dict:
    """The robot in MuJoCo: a time step of the exported model beside the same model with
    one constraint per loop joint (what the 16 copies cost), the engine's check per
    keyframe, and a simulated second of gait time.  Skipped with a note without the sim extra."""
    try:
        import mujoco
    except ImportError:
        return {"mujoco_note": "the sim extra is not installed: no MuJoCo rows"}
    from quadsym.model.gait import schedule
    from quadsym.sim import mjcf

    def step_us(text: str) -> float:
        model = mujoco.MjModel.from_xml_string(text)
        data = mujoco.MjData(model)
        mujoco.mj_resetDataKeyframe(model, data, 0)
        steps = 2000

        def run():
            for _ in range(steps):
                mujoco.mj_step(model, data)

        return timed(run) / steps * 1e6

    results = {}
    copies = mjcf.LOOP_COPIES
    results["mujoco_step_us"] = step_us(mjcf.mjcf_text(robot, gait, [0.3], friction=10.0))
    mjcf.LOOP_COPIES = 1
    try:
        results["mujoco_step_one_copy_us"] = step_us(mjcf.mjcf_text(robot, gait, [0.3], friction=10.0))
    finally:
        mjcf.LOOP_COPIES = copies
    results["mujoco_step_copies_over_one"] = results["mujoco_step_us"] / results["mujoco_step_one_copy_us"]
    times = np.linspace(0.3, 7.7, 20)
    quadsym.engine_check(robot, gait, times)
    results["engine_check_ms_per_keyframe"] = timed(lambda: quadsym.engine_check(robot, gait, times)) / 20 * 1e3
    simulated = 2.0  # [s] of gait time
    quadsym.simulate(robot, gait, periods=0.05)
    period = schedule(robot, gait).tau
    seconds = timed(lambda: quadsym.simulate(robot, gait, periods=simulated / period), repeats=1)
    results["simulate_s_per_gait_second"] = seconds / simulated
    return results


def main() -> None:
    sys.path.insert(0, str(ROOT / "bench"))
    import explore_load
    import peers

    import quadsym

    robot, gait = quadsym.Robot.paper(), quadsym.Gait(swing_z="septic")
    results = {}
    print("measuring derive, cold compile and warm start (fresh processes) ...", flush=True)
    results["derive_s"] = derive_seconds()
    results["cold_start_s"], results["warm_start_s"] = start_up_seconds()

    t = np.linspace(0.0, 80.0, GRID_POINTS)
    quadsym.solve(robot, gait, t[:20000])
    cores = numba.config.NUMBA_NUM_THREADS
    quadsym.set_threads(1)
    results["solve_ns_per_point_1_thread"] = timed(lambda: quadsym.solve(robot, gait, t)) / t.size * 1e9
    results.update(motion_fields(quadsym, robot, gait, t))
    results.update(four_feet(quadsym, robot, t[:100_000]))
    results.update(crossing(quadsym, robot, t[:100_000] * 0.6))
    quadsym.set_threads(cores)
    results["solve_ns_per_point_all_cores"] = timed(lambda: quadsym.solve(robot, gait, t)) / t.size * 1e9
    results["cores"] = cores
    results["operations_per_point"] = 4 * operations_per_leg()
    results["peak_operations_per_ns"] = peak_operations_per_ns()
    results["arithmetic_floor_ns_per_point"] = results["operations_per_point"] / results["peak_operations_per_ns"]
    results["solve_over_arithmetic_floor"] = (
        results["solve_ns_per_point_1_thread"] / results["arithmetic_floor_ns_per_point"]
    )

    print("the peers on the same work (each checked against quadsym) ...", flush=True)
    quadsym.set_threads(1)
    peer_results, notes = peers.measure(
        robot, gait, t, results["solve_ns_per_point_1_thread"], timed, lambda: quadsym.solve(robot, gait, t), REPEATS
    )
    results.update(peer_results)
    for index, note in enumerate(notes):
        results[f"peer_note_{index}"] = note

    print("limit speed and sweeps ...", flush=True)
    quadsym.limit_speed(robot, gait)
    results["limit_speed_ms"] = timed(lambda: [quadsym.limit_speed(robot, gait) for _ in range(20)]) / 20 * 1e3
    grid = {"clearance": np.linspace(0.0, 0.15, 40), "h": np.linspace(0.12, 0.2, 25)}
    quadsym.sweep(robot, gait, {"clearance": [0.05]})
    for threads, key in ((1, "1_thread"), (cores, "all_cores")):
        quadsym.set_threads(threads)
        results[f"sweep_ms_per_case_{key}"] = timed(lambda: quadsym.sweep(robot, gait, grid)) / 1000 * 1e3
    results["sweep_cases"] = 1000
    results.update(dask_sweep())

    print("quadsym explore: a slider change ...", flush=True)
    results.update(explore_update())
    print("quadsym explore under load: eight pages, 1000 updates, a closed sweep ...", flush=True)
    results.update(explore_load.measure())

    print("the robot in MuJoCo ...", flush=True)
    quadsym.set_threads(cores)
    results.update(mujoco_engine(quadsym, robot, gait))

    print("threads, idle and beside a busy process ...", flush=True)
    results.update(threads_and_contention())

    baseline = os.environ.get("BASELINE", "").strip()
    if baseline:
        print(f"timing against revision {baseline} (alternating fresh processes) ...", flush=True)
        results.update(against_revision(baseline))

    print(f"\n{'figure':44} {'value':>12}  target")
    for key, value in results.items():
        target = ""
        if key in TARGETS:
            op, limit = TARGETS[key]
            met = value <= limit if op == "<=" else value >= limit
            target = f"{op} {limit:g}  {'met' if met else 'MISSED'}"
        shown = f"{value:12.4g}" if isinstance(value, float) else f"{value!s:>12}"
        print(f"{key:44} {shown}  {target}")
    out = ROOT / "bench" / "results.json"
    out.write_text(json.dumps(results, indent=2, sort_keys=True) + "\n")
    write_readme_table(results)
    print(f"\nwrote {out.relative_to(ROOT)} and the table in {README.name}")


def readme_table(results: dict) -> str:
    """The README's performance table from bench results."""

    def get(key, form="{:.3g}"):
        return form.format(results[key]) if key in results else "n/a"

    quadsym_ns = results["solve_ns_per_point_1_thread"]
    rows = [
        ("`make derive`", get("derive_s", "{:.1f} s"), "<= 20 s"),
        ("import + first solve, cold numba cache", get("cold_start_s", "{:.1f} s"), "<= 10 s"),
        ("import + first solve, warm cache", get("warm_start_s", "{:.2f} s"), "<= 0.5 s"),
        ("`solve`, 10^6 points, 1 thread", get("solve_ns_per_point_1_thread", "{:.0f} ns/point"), "<= 150 ns"),
        (
            "motion fields (xd, zd, P_D, P_A, foot, angles), 10^6 points, 1 thread",
            get("motion_fields_ns_per_point", "{:.0f} ns/point"),
            "",
        ),
        (
            "motion fields / solve, per point",
            get("motion_fields_ratio_over_solve", "{:.2f}"),
            "<= 2",
        ),
        (
            "four feet down (duty 0.9), 1 thread: motor-power, actuator-force, foot-force, friction-ratio, "
            "over a three-feet point",
            get("four_feet_motor_power_over_three_feet", "{:.2f}x")
            + ", "
            + get("four_feet_actuator_force_over_three_feet", "{:.2f}x")
            + ", "
            + get("four_feet_foot_force_over_three_feet", "{:.2f}x")
            + ", "
            + get("four_feet_friction_ratio_over_three_feet", "{:.2f}x")
            + " ("
            + get("four_feet_motor_power_ns_per_point", "{:.0f}")
            + " / "
            + get("four_feet_friction_ratio_ns_per_point", "{:.0f} ns/point")
            + ")",
            "<= 3, 3, 3, 10",
        ),
        (
            "four feet down, motor-power inside the cones (mu = 0.6) over unbounded",
            get("four_feet_mu_0.6_over_unbounded", "{:.2f}x"),
            "<= 2",
        ),
        (
            "over five 2 cm stairs (the solver's loop), 1 thread, over flat ground's",
            get("crossing_over_flat", "{:.2f}x")
            + " ("
            + get("crossing_resolve_ns_per_point", "{:.0f}")
            + " / "
            + get("flat_resolve_ns_per_point", "{:.0f} ns/point")
            + ")",
            "<= 1.5",
        ),
        (
            f"`solve`, 10^6 points, {results['cores']} threads",
            get("solve_ns_per_point_all_cores", "{:.0f} ns/point"),
            "",
        ),
        (
            "arithmetic floor: 4 x {} operations at {:.1f} per ns".format(
                results["operations_per_point"] // 4, results["peak_operations_per_ns"]
            ),
            get("arithmetic_floor_ns_per_point", "{:.0f} ns/point")
            + f" (solve is {results['solve_over_arithmetic_floor']:.1f}x it)",
            "",
        ),
    ]
    peer_names = (
        ("lambdify_numpy", "sympy.lambdify numpy, chunked, closed-form split"),
        ("jax_jit_vmap", "JAX jit + vmap (float64)"),
        ("casadi_map", "CasADi `Function.map`"),
        ("casadi_c_O3", "CasADi's generated C, gcc -O3 -march=native, via ctypes"),
    )
    for key, label in peer_names:
        if f"peer_{key}_ns_per_point" in results:
            ratio = results[f"peer_{key}_over_quadsym"]
            reference = results.get(f"peer_{key}_quadsym_ns_per_point", quadsym_ns)
            alternated = f"; quadsym {reference:.0f} ns in alternating runs" if reference != quadsym_ns else ""
            target = ">= 3.5x" if key == "casadi_c_O3" else ""
            rows.append(
                (
                    f"peer: {label}",
                    f"{results[f'peer_{key}_ns_per_point']:.0f} ns/point, {ratio:.1f}x quadsym's time"
                    f" (agrees to {results[f'peer_{key}_max_relative_difference']:.0e}{alternated})",
                    target,
                )
            )
    rows += [
        ("`limit_speed`, one call", get("limit_speed_ms", "{:.2f} ms"), "<= 5 ms"),
        (
            "MuJoCo: a 0.5 ms time step of the exported model (16 constraints per loop joint), "
            "over one constraint per joint",
            get("mujoco_step_us", "{:.0f} us")
            + " ("
            + get("mujoco_step_copies_over_one", "{:.1f}x")
            + " "
            + get("mujoco_step_one_copy_us", "{:.0f} us")
            + ")",
            "",
        ),
        ("the engine's check, per keyframe", get("engine_check_ms_per_keyframe", "{:.1f} ms"), ""),
        ("`quadsym simulate`, wall time per second of gait", get("simulate_s_per_gait_second", "{:.2f} s"), ""),
        (
            "`quadsym explore`: slider change to new plot data sent, median / max (duty 0.85: max)",
            get("explore_update_ms_median", "{:.1f}")
            + " / "
            + get("explore_update_ms_max", "{:.1f} ms")
            + " ("
            + get("explore_update_ms_max_duty_0.85", "{:.1f} ms")
            + ")",
            "<= 100 ms",
        ),
        (
            "`quadsym explore`, 8 chromium pages at once on this machine, each moving a slider: "
            "update in the server, median / p95 / max (in the page, with the pages' drawing)",
            get("explore_8_pages_server_update_ms_median", "{:.0f}")
            + " / "
            + get("explore_8_pages_server_update_ms_p95", "{:.0f}")
            + " / "
            + get("explore_8_pages_server_update_ms_max", "{:.0f} ms")
            + " ("
            + get("explore_8_pages_page_update_ms_median", "{:.0f}")
            + " / "
            + get("explore_8_pages_page_update_ms_p95", "{:.0f}")
            + " / "
            + get("explore_8_pages_page_update_ms_max", "{:.0f} ms")
            + ")",
            "max <= 250 ms",
        ),
        (
            "`quadsym explore`: server memory growth over 1000 updates",
            get("explore_memory_growth_mb_1000_updates", "{:.1f} MB"),
            "<= 50 MB",
        ),
        (
            "`quadsym explore`: a page closed during its sweep, until the server is idle",
            get("explore_closed_sweep_idle_s", "{:.1f} s"),
            "<= 10 s",
        ),
        ("1000-case sweep, 1 thread", get("sweep_ms_per_case_1_thread", "{:.2f} ms per case"), "<= 0.5 ms"),
        (f"1000-case sweep, {results['cores']} threads", get("sweep_ms_per_case_all_cores", "{:.2f} ms per case"), ""),
        (
            "10^4-case sweep, 2 Dask workers (1 thread each) / 1 thread here",
            get("dask_ratio_2_workers_over_serial", "{:.2f}"),
            "<= 0.7",
        ),
        (
            "beside a busy process: default threads / 1 thread (solve, sweep)",
            get("contended_solve_ns_per_point_ratio_default_over_1_thread", "{:.2f}")
            + ", "
            + get("contended_sweep_ms_per_case_ratio_default_over_1_thread", "{:.2f}"),
            "<= 1.2",
        ),
        (
            "idle machine: default threads / 1 thread (solve, sweep)",
            get("idle_solve_ns_per_point_ratio_default_over_1_thread", "{:.2f}")
            + ", "
            + get("idle_sweep_ms_per_case_ratio_default_over_1_thread", "{:.2f}"),
            "",
        ),
    ]
    lines = ["| figure | value | target |", "|---|---|---|"]
    lines += [f"| {a} | {b} | {c} |" for a, b, c in rows]
    notes = [results[k] for k in sorted(results) if k.startswith("peer_note_")]
    if notes:
        lines += ["", "Skipped: " + "; ".join(notes) + "."]
    return "\n".join(lines)


def write_readme_table(results: dict) -> None:
    text = README.read_text()
    start, end = text.find(TABLE_START), text.find(TABLE_END)
    if start < 0 or end < start:
        print(f"note: {README.name} has no bench markers; its table is not updated")
        return
    table = readme_table(results)
    README.write_text(text[: start + len(TABLE_START)] + "\n" + table + "\n" + text[end:])


if __name__ == "__main__":
    main()
