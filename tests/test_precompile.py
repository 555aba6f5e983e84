"""python -m quadsym.precompile fills the numba cache, so that a fresh process starts warm,
and a kernel loaded from the cache gives the bits of a freshly compiled one."""

import os
import subprocess
import sys

# Forces and sweep scalars as exact bits: a worker that loads the kernels from the
# cache must give the numbers of a process that compiled them (Dask relies on it).
RESULT_BITS = (
    "import hashlib, numpy as np, quadsym\n"
    "r, g = quadsym.Robot.paper(), quadsym.Gait(swing_z='septic')\n"
    "res = quadsym.solve(r, g, np.linspace(0, 8, 3001))\n"
    "swept = quadsym.sweep(r, g, {'h': np.linspace(0.12, 0.18, 7), 'L2': np.linspace(0.4, 0.5, 5)})\n"
    "slope = quadsym.limit_slope(r, quadsym.Gait(swing_z='septic', duty=0.85), mu=0.3).slope\n"
    "arrays = [res.N, res.F, res.F_D, res.F_A, res.stability_margin, swept.v_max, swept.peak_F_A, np.array(slope)]\n"
    "print(hashlib.sha256(b''.join(np.ascontiguousarray(a).tobytes() for a in arrays)).hexdigest())\n"
)

# What a fresh process uses after the precompile: nothing may compile.
PROBE = (
    "import numpy as np, quadsym\n"
    "from quadsym.dynamics.kernels import limit_search, loops, slope_limit, split_three, sweep_scalars\n"
    "r, g = quadsym.Robot.paper(), quadsym.Gait(swing_z='septic')\n"
    "res = quadsym.solve(r, g, np.linspace(0, 8, 101)); res.mu_required; quadsym.limit_speed(r, g)\n"
    "quadsym.sweep(r, g, {'h': [0.15]})\n"
    "quadsym.limit_slope(r, quadsym.Gait(swing_z='septic', duty=0.9))\n"
    "kernels = (loops.resolve_points, limit_search.limit_cases, sweep_scalars.scalar_cases,"
    " split_three.friction_ratios, slope_limit.slope_limit)\n"
    "print(sum(k.stats.cache_misses.get(s, 0) for k in kernels for s in k.signatures))\n"
    "print(sum(len(k.stats.cache_hits) for k in kernels))\n"
)


def test_after_precompiling_a_fresh_process_compiles_nothing_and_gets_the_same_bits(tmp_path):
    """One process compiles every part of the precompile into an empty cache and
    computes results; a fresh one then loads every kernel it uses and gets their bits."""
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path))
    compiling = (
        "import quadsym\n"
        "from quadsym.precompile import PARTS, compile_part\n"
        "for part in PARTS:\n"
        "    compile_part(part)\n" + RESULT_BITS
    )
    compiled = subprocess.run([sys.executable, "-c", compiling], env=env, capture_output=True, text=True)
    assert compiled.returncode == 0, compiled.stderr
    probe = PROBE + RESULT_BITS
    loaded = subprocess.run([sys.executable, "-c", probe], env=env, capture_output=True, text=True)
    assert loaded.returncode == 0, loaded.stderr
    misses, hits, bits = loaded.stdout.split()
    assert int(misses) == 0 and int(hits) == 5
    assert len(bits) == 64 and bits == compiled.stdout.strip()


def test_an_unknown_part_is_refused_by_name():
    done = subprocess.run(
        [sys.executable, "-m", "quadsym.precompile", "--part", "nonsense"], capture_output=True, text=True
    )
    assert done.returncode != 0 and "unknown precompile part 'nonsense'; known: solve, studies" in done.stderr
