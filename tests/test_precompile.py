"""A kernel loaded from numba's cache gives the bits of a freshly compiled one, and a
cold cache says once that it compiles; the precompile's own check (``python -m
quadsym.precompile --check``, run by ``make test`` before the tests) on a faulty
kernel; and the README's Python and commands reach no kernel signature that the
precompile's entries leave out."""

import json
import os
import re
import subprocess
import sys
from pathlib import Path

# Forces and sweep scalars as exact bits: a worker that loads the kernels from the
# cache must give the numbers of a process that compiled them (Dask relies on it).
RESULT_BITS = (
    "import hashlib, numpy as np, quadsym\n"
    "r, g = quadsym.Robot.paper(), quadsym.Gait(swing_z='septic')\n"
    "res = quadsym.solve(r, g, np.linspace(0, 8, 3001))\n"
    "swept = quadsym.sweep(r, g, {'h': np.linspace(0.12, 0.18, 7), 'L2': np.linspace(0.4, 0.5, 5)})\n"
    "arrays = [res.N, res.F, res.F_D, res.F_A, res.stability_margin, swept.v_max, swept.peak_F_A]\n"
    "print(hashlib.sha256(b''.join(np.ascontiguousarray(a).tobytes() for a in arrays)).hexdigest())\n"
)


def test_kernels_from_the_cache_give_the_bits_of_freshly_compiled_ones(tmp_path):
    """The same results twice into an empty cache: the first process compiles (and, as
    asked, says once per entry point that it does, though it solves twice), the second
    loads every kernel, says nothing, and gets the first one's bits."""
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path), QUADSYM_COMPILE_NOTICE="1")
    code = RESULT_BITS + "quadsym.solve(r, g, np.array([1.0]))\n"
    runs = [subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True) for _ in "12"]
    for done in runs:
        assert done.returncode == 0, done.stderr
    compiled, loaded = (done.stdout.strip() for done in runs)
    assert len(compiled) == 64 and compiled == loaded
    notices = runs[0].stderr
    assert notices.count("quadsym: compiling the kernels solve needs (once") == 1
    assert notices.count("quadsym: compiling the kernels sweep needs (once") == 1
    assert "compiling" not in runs[1].stderr  # warm: silent


def test_the_check_names_a_kernel_the_precompile_left_out(monkeypatch, capsys):
    """The check counts, per kernel, the signatures this process compiled: one
    compiled signature fails it with the kernel's name; loaded ones pass."""
    from quadsym import precompile

    monkeypatch.setattr(precompile, "compile_all", lambda: 0.0)
    monkeypatch.setattr(precompile, "compile_part", lambda part: None)

    def kernel_with(misses):
        stats = type("Stats", (), {"cache_misses": misses})()
        return type("Kernel", (), {"signatures": ["signature"], "stats": stats})()

    loaded = kernel_with({})
    monkeypatch.setattr(
        precompile, "kernels", lambda: {"grids.pose_grid": loaded, "x.y": kernel_with({"signature": 1})}
    )
    assert precompile.check() == 1
    err = capsys.readouterr().err
    assert "x.y (1 signatures)" in err and "pose_grid" not in err
    monkeypatch.setattr(precompile, "kernels", lambda: {"grids.pose_grid": loaded, "x.y": loaded})
    assert precompile.check() == 0
    assert "loaded from the cache (2 checked)" in capsys.readouterr().out


def test_the_kernels_are_found_by_module_and_name():
    """The check and the README's test look at every numba kernel of quadsym's modules."""
    from quadsym import precompile
    from quadsym.dynamics.kernels import grids, loops

    found = precompile.kernels()
    assert found["loops.resolve_points"] is loops.resolve_points
    assert found["grids.kinematics_grid"] is grids.kinematics_grid
    assert "generated.leg_weights.leg_weights" in found


def test_an_unknown_part_is_refused_by_name():
    done = subprocess.run(
        [sys.executable, "-m", "quadsym.precompile", "--part", "nonsense"], capture_output=True, text=True
    )
    assert done.returncode != 0 and "unknown precompile part 'nonsense'; known: solve, studies" in done.stderr


# One run of each command of the README's command table, cut down in size: a kernel
# compiles per kind of input (three or four feet down, friction cones or none, the
# grids a figure draws), not per size.  The figures are drawn but not rendered.
README_COMMANDS = {
    "paper": ["paper", "--no-progress"],
    "solve": ["solve", "--n", "41"],
    "limit-speed": ["limit-speed"],
    "sweep": ["sweep", "--grid", "swing_z=quartic,septic", "--grid", "swing_x=paper,quintic"],
    "plot": ["plot", "{out}/sweep/sweep.csv", "--scalar", "v_max"],
    "optimize": ["optimize", "--swing-z", "septic", "--bound", "duty=0.75:0.95", "--maximize", "v_max"]
    + ["--generations", "2", "--no-polish"],
    "animate": ["animate", "--swing-z", "septic", "--fps", "1", "--periods", "0.1", "--no-progress"],
    "motors": ["motors", "--swing-z", "septic", "--at-limit", "--mu", "0.6"],
    "terrain": ["terrain", "--mu", "0.5:0.6:2", "--duties", "0.75,0.85", "--no-progress"],
    "energy": ["energy", "--v", "0.05:0.1:2"],
    "steps": ["steps", "--step", "1.55:0.03", "--duty", "0.85", "--swing-z", "septic", "--clearance", "0.08"]
    + ["--speeds", "0.12", "--no-progress"],
    "export": ["export", "--mjcf", "{out}/walker.xml", "--times", "0.5,2.5", "--check"],
    "simulate": ["simulate", "--swing-z", "septic", "--periods", "0.02", "--no-animation", "--no-progress"],
}

# In a fresh process: the precompile's entries, then the README's quick-start Python
# block as it stands, every command above and the explorer's views (quadsym explore);
# the kernel signatures the README added, as JSON.
AFTER_THE_ENTRIES = """
import json, sys
from quadsym import precompile
from quadsym.cli import main
from quadsym.present import plots

readme_python, commands, out, report = json.loads(sys.argv[1])
for part in precompile.PARTS:
    precompile.compile_part(part)
entries = precompile.signatures()
plots.figure_files = lambda figure, stem, title=True: {}
exec(compile(readme_python, "README.md", "exec"), {"__name__": "readme"})
from quadsym.cli import COMMAND_MODULES
writes = {module.NAME: getattr(module, "WRITES_FILES", True) for module in COMMAND_MODULES}
for name, argv in commands.items():
    words = [word.replace("{out}", out) for word in argv] + (["--out", f"{out}/{name}"] if writes[name] else [])
    if main(words) != 0:
        raise SystemExit(f"quadsym {name} failed")
from quadsym.explore.views import design_views
from quadsym.present.links import Design
design_views(Design())
added = {name: sorted(s - entries.get(name, set())) for name, s in precompile.signatures().items()}
with open(report, "w") as file:
    json.dump({name: s for name, s in added.items() if s}, file)
"""


def readme_text() -> str:
    return (Path(__file__).resolve().parent.parent / "README.md").read_text()


def test_the_commands_table_of_the_readme_is_covered_here():
    """A command the README's table adds needs its run above."""
    table = readme_text().split("\n| command | writes |\n", 1)[1].split("\n\n", 1)[0]
    listed = set(re.findall(r"^\| `quadsym ([a-z-]+)", table, flags=re.MULTILINE))
    assert "paper" in listed and listed == set(README_COMMANDS)


def test_the_readme_compiles_nothing_the_precompile_leaves_out(tmp_path):
    """Every kernel signature the README's Python quick start and commands reach is one
    the precompile's entries compile (or load): a kernel or a combination of flags they
    leave out would compile on a user's first run instead.  Quick where the cache is
    warm (make test precompiles first); signatures do not depend on the cache."""
    python = re.search(r"```python\n(import numpy as np, quadsym\n.*?)```", readme_text(), flags=re.DOTALL)
    assert python is not None and "quadsym.limit_speed(robot, gait, mu=0.6)" in python.group(1)
    report = tmp_path / "added.json"
    payload = json.dumps([python.group(1), README_COMMANDS, str(tmp_path), str(report)])
    env = dict(os.environ, QUADSYM_COMPILE_NOTICE="0")
    done = subprocess.run([sys.executable, "-c", AFTER_THE_ENTRIES, payload], env=env, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr[-3000:]
    added = json.loads(report.read_text())
    assert added == {}, f"kernel signatures the precompile leaves out: {added}"
