"""A kernel loaded from numba's cache gives the bits of a freshly compiled one, and a
cold cache says once that it compiles; the precompile's own check (``python -m
quadsym.precompile --check``, run by ``make test`` before the tests) on a faulty list."""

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
    """The check counts, per entry kernel, the signatures this process compiled: one
    compiled signature fails it with the kernel's name; loaded ones pass."""
    from quadsym import precompile
    from quadsym.dynamics.kernels import split_three

    monkeypatch.setattr(precompile, "compile_all", lambda: 0.0)
    monkeypatch.setattr(precompile, "compile_part", lambda part: None)
    monkeypatch.setattr(precompile, "ENTRY_KERNELS", ("split_three.friction_ratios",))

    def kernel_with(misses):
        stats = type("Stats", (), {"cache_misses": misses})()
        return type("Kernel", (), {"signatures": ["signature"], "stats": stats})()

    monkeypatch.setattr(split_three, "friction_ratios", kernel_with({"signature": 1}))
    assert precompile.check() == 1
    assert "split_three.friction_ratios (1 signatures)" in capsys.readouterr().err
    monkeypatch.setattr(split_three, "friction_ratios", kernel_with({}))
    assert precompile.check() == 0
    assert "loaded from the cache (1 checked)" in capsys.readouterr().out


def test_an_unknown_part_is_refused_by_name():
    done = subprocess.run(
        [sys.executable, "-m", "quadsym.precompile", "--part", "nonsense"], capture_output=True, text=True
    )
    assert done.returncode != 0 and "unknown precompile part 'nonsense'; known: solve, studies" in done.stderr
