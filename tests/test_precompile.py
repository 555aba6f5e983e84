"""python -m quadsym.precompile fills the numba cache, so that a fresh process starts warm."""

import os
import subprocess
import sys


def test_after_precompiling_a_fresh_process_compiles_nothing(tmp_path):
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path))
    done = subprocess.run([sys.executable, "-m", "quadsym.precompile"], env=env, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert "compiling the kernels into numba's cache" in done.stdout
    probe = (
        "import numpy as np, quadsym\n"
        "from quadsym.dynamics.kernels import limit_search, loops, split_three, sweep_scalars\n"
        "r, g = quadsym.Robot.paper(), quadsym.Gait(swing_z='septic')\n"
        "res = quadsym.solve(r, g, np.linspace(0, 8, 101)); res.mu_required; quadsym.limit_speed(r, g)\n"
        "quadsym.sweep(r, g, {'h': [0.15]})\n"
        "kernels = (loops.resolve_points, limit_search.limit_cases, sweep_scalars.scalar_cases,"
        " split_three.friction_ratios)\n"
        "print(sum(k.stats.cache_misses.get(s, 0) for k in kernels for s in k.signatures))\n"
        "print(sum(len(k.stats.cache_hits) for k in kernels))\n"
    )
    done = subprocess.run([sys.executable, "-c", probe], env=env, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    misses, hits = (int(v) for v in done.stdout.split())
    assert misses == 0 and hits == 4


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
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path))
    runs = [subprocess.run([sys.executable, "-c", RESULT_BITS], env=env, capture_output=True, text=True) for _ in "12"]
    for done in runs:
        assert done.returncode == 0, done.stderr
    compiled, loaded = (done.stdout.strip() for done in runs)
    assert len(compiled) == 64 and compiled == loaded
