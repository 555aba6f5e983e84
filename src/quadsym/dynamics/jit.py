"""The one place that sets quadsym's numba policy; the rules the kernels follow are in NUMBA.md beside it."""

from __future__ import annotations

import contextlib
import functools
import hashlib
import os
import shutil
import sys
import tempfile
import time
import warnings
from pathlib import Path

import llvmlite.binding
import numba
from numba.core.errors import NumbaPerformanceWarning
from numba.misc.appdirs import AppDirs

try:  # numba >= 0.60 names them without the underscore
    from numba.core.caching import CacheImpl, _CacheLocator, _SourceFileBackedLocatorMixin
except ImportError:  # pragma: no cover
    from numba.core.caching import _CacheImpl as CacheImpl
    from numba.core.caching import _CacheLocator, _SourceFileBackedLocatorMixin

import quadsym.generated as generated

# The block kernels store to ~17 output rows per point; LLVM's loop vectorizer
# gives up beyond a small number of runtime alias checks unless allowed more.
# The checks keep the vector code correct; this only lets LLVM use it.
llvmlite.binding.set_option("quadsym", "-vectorize-memory-check-threshold=100000")


def _allow_512_bit_vectors() -> None:
    """On a CPU with AVX-512, let LLVM vectorize with 512-bit registers.

    LLVM tunes such CPUs to prefer 256-bit vectors; the leg kernels, long
    straight-line blocks of FMAs, run about 1.3x faster 8 points at a time (measured
    59 against 80 ns per point).  numba has one code generator per process, so
    this holds for every numba function compiled in it; it is skipped when
    NUMBA_CPU_FEATURES is set (which then decides) or when numba code was compiled
    before quadsym was imported (the generator exists already).
    """
    from numba.core import codegen, registry

    if numba.config.CPU_FEATURES is not None or "_toplevel_target_context" in vars(registry.cpu_target):
        return
    features = codegen.get_host_cpu_features()
    if "+avx512f" in features.split(","):
        numba.config.CPU_FEATURES = features + ",-prefer-256-bit"


_allow_512_bit_vectors()


def _cache_root() -> Path:
    """quadsym's own folder in numba's cache: $NUMBA_CACHE_DIR, else the user's cache folder."""
    base = os.environ.get("NUMBA_CACHE_DIR") or AppDirs(appname="numba", appauthor=False).user_cache_dir
    return Path(base) / "quadsym"


def _package_folders() -> tuple[Path, ...]:
    """quadsym's own source folders: the package (with its subpackages) and generated/."""
    return (Path(__file__).resolve().parent.parent, Path(generated.__file__).resolve().parent)


# Subpackages that hold no compiled code (tests/test_jit.py checks that every kernel's
# function lies outside them): editing a study or the command line keeps the cache.
UNCOMPILED_FOLDERS = ("cli", "explore", "present", "robots", "sim", "studies")


def stamped_sources() -> list[Path]:
    """The modules the cache is keyed on: the package's and generated/'s, but for
    UNCOMPILED_FOLDERS."""
    package, generated_folder = _package_folders()
    skipped = tuple(package / name for name in UNCOMPILED_FOLDERS)
    paths = [path for path in sorted(package.rglob("*.py")) if not any(path.is_relative_to(s) for s in skipped)]
    return paths + sorted(generated_folder.rglob("*.py"))


def _source_stamp() -> str:
    """A hash of every module that may hold compiled code, and of numba's version.

    numba keys a cached function on its own file only, so a kernel that inlines
    a changed callee from another file would be loaded stale; keying every
    kernel on all of those sources cannot be.
    """
    digest = hashlib.sha256(numba.__version__.encode())
    for path in stamped_sources():
        folder = next(f for f in _package_folders() if path.is_relative_to(f))
        digest.update(path.relative_to(folder).as_posix().encode() + path.read_bytes())
    return digest.hexdigest()


class QuadsymCacheLocator(_SourceFileBackedLocatorMixin, _CacheLocator):
    """Caches quadsym's kernels under _cache_root(), never inside the installed package."""

    stamp = None

    def __init__(self, py_func, py_file):
        self._py_file = py_file
        self._lineno = py_func.__code__.co_firstlineno
        self._cache_path = str(_sources_folder() / self.get_suitable_cache_subpath(py_file))

    def get_cache_path(self):
        return self._cache_path

    def get_source_stamp(self):
        if QuadsymCacheLocator.stamp is None:
            QuadsymCacheLocator.stamp = _source_stamp()
        return QuadsymCacheLocator.stamp

    @classmethod
    def from_function(cls, py_func, py_file):
        if not _in_package(os.path.dirname(py_file)):
            return None
        locator = cls(py_func, py_file)
        return locator if _writable(locator.get_cache_path()) else None


def _sources_folder() -> Path:
    """The cache folder of these sources: numba unpickles a cached kernel's index
    before it compares the stamp, so an index written by other sources (a class
    renamed since) must never be read."""
    if QuadsymCacheLocator.stamp is None:
        QuadsymCacheLocator.stamp = _source_stamp()
    return _cache_root() / f"sources-{QuadsymCacheLocator.stamp[:16]}"


# Cache folders of other sources untouched for this long are removed.
STALE_CACHE_DAYS = 7


def _remove_stale_caches(root: Path, current: Path) -> None:
    """Remove the cache folders of other sources that no process has used for STALE_CACHE_DAYS."""
    now = time.time()
    for folder in root.iterdir():
        try:
            stale = folder != current and now - folder.stat().st_mtime > STALE_CACHE_DAYS * 86400
        except OSError:
            continue
        if stale and folder.is_dir():
            shutil.rmtree(folder, ignore_errors=True)


# numba asks the locator once per kernel (about 90 at import): each folder is
# resolved, and each cache folder tried for writing, once per process.
@functools.cache
def _in_package(folder: str) -> bool:
    resolved = Path(folder).resolve()
    return any(resolved == root or root in resolved.parents for root in _package_folders())


@functools.cache
def _writable(cache_path: str) -> bool:
    try:
        os.makedirs(cache_path, exist_ok=True)
        tempfile.TemporaryFile(dir=cache_path).close()
    except OSError:
        return False
    return True


def _cache_available() -> bool:
    """Register the locator if its folder is writable; else say once that nothing is cached."""
    root = _cache_root()
    try:
        root.mkdir(parents=True, exist_ok=True)
        tempfile.TemporaryFile(dir=root).close()
    except OSError as exc:
        print(
            f"quadsym: note: compiled kernels are not cached on disk ({root} is not writable: "
            f"{exc.strerror or exc}); set NUMBA_CACHE_DIR to a writable folder",
            file=sys.stderr,
        )
        return False
    current = _sources_folder()
    with contextlib.suppress(OSError):
        current.mkdir(exist_ok=True)
        os.utime(current)  # in use: not stale
        _remove_stale_caches(root, current)
    if QuadsymCacheLocator not in CacheImpl._locator_classes:
        CacheImpl._locator_classes.insert(0, QuadsymCacheLocator)
    return True


# error_model="numpy": division by zero gives inf/nan instead of raising, so the
# kernels carry no per-division checks.  Inputs are validated before any kernel
# runs and results are checked for finiteness afterwards, outside the kernels:
# the fastmath flags may fold a finiteness test inside them away.
# No "reassoc": with it the rounding of a kernel depended on how it was compiled
# (in this process, or loaded from the cache: 1e-13 apart), and a sweep on Dask
# workers must give the same bits as one here.  It cost about 6 % (182 against
# 171 ns/point).
JIT_OPTIONS = dict(cache=_cache_available(), nogil=True, error_model="numpy", fastmath={"contract", "arcp", "nsz"})


def kernel(function):
    """A kernel that reads arrays, inlined at numba-IR level into its callers.

    Inlined, its array arguments cost no reference counts per call, and the
    block loops around it vectorize (a call that stays a call stops LLVM's
    vectorizer).  Each copy is typed anew, which costs compile time.  (Left to
    LLVM, inlining would depend on whether the callee was compiled in this process
    or loaded from the cache, and with it the rounding of the results.)
    """
    return numba.njit(inline="always", **JIT_OPTIONS)(function)


def parallel_kernel(function):
    """Grid loop over time points with prange."""
    return numba.njit(parallel=True, **JIT_OPTIONS)(function)


# numba's "noalias" flag (set by its own parallel lowering) marks a function's array
# arguments as not overlapping; it has no decorator option, so one is registered here.
if not hasattr(numba.core.cpu.CPUTargetOptions, "noalias"):
    numba.core.cpu.CPUTargetOptions.noalias = numba.core.options.TargetOptions.Mapping("noalias")


def block_kernel(function):
    """Loop over a block of points with a straight-line body: LLVM vectorizes it.

    Compiled with non-overlapping array arguments (every caller passes distinct
    arrays): without that promise LLVM guards the vector loop with a runtime
    overlap test of every pair of rows it reads and writes, thousands of
    comparisons per call.
    """
    return numba.njit(noalias=True, **JIT_OPTIONS)(function)


def outlined_kernel(function):
    """A helper on a rarely taken path: kept out of line, so that inlining it
    everywhere does not slow the compilation of the hot loop."""
    return numba.njit(**JIT_OPTIONS)(function)


# numba's parallel pipeline with every parallel transformation off: the code runs
# on the calling thread (so it may be called inside a prange), and the pipeline's
# own passes make the solver loop about 1.35x faster than the default one does
# (measured: 173 against 233 ns/point).  numba warns that nothing was
# parallelised; ``serial_pipeline_note_off`` silences exactly that note.
_SERIAL_PIPELINE = dict.fromkeys(
    ("comprehension", "prange", "setitem", "numpy", "reduction", "stencil", "fusion", "inplace_binop"), False
)


def serial_kernel(function):
    """A hot loop on the calling thread (see _SERIAL_PIPELINE)."""
    return numba.njit(parallel=_SERIAL_PIPELINE, **JIT_OPTIONS)(function)


@contextlib.contextmanager
def serial_pipeline_note_off():
    """Around a call that may compile a serial kernel: no note that it is not parallel."""
    with warnings.catch_warnings():
        warnings.filterwarnings(
            "ignore", message=r"(?s).*'parallel=True' was specified", category=NumbaPerformanceWarning
        )
        yield


def checked_kernel(function):
    """A driver that tests results for NaN or inf: compiled without fastmath, which
    could fold such a test away.  Its hot work goes through outlined kernels."""
    return numba.njit(**dict(JIT_OPTIONS, fastmath=False))(function)


def checked_helper(function):
    """A helper of checked kernels, inlined into them at numba-IR level (fastmath
    off, as theirs: only checked kernels may call it).  A function compiled on its
    own links in, and generates machine code anew for, everything it calls: each one
    fewer on the call chain from a batch grid down to the solver loops saves seconds
    of compilation."""
    return numba.njit(inline="always", **dict(JIT_OPTIONS, fastmath=False))(function)


# What a first call compiles, per entry point, when the cache is cold: measured on a
# 2-core machine (the first solve includes importing numba's compiler).
COMPILE_SECONDS = {
    "solve": "10 to 20 s",  # 10 s measured
    "energy": "15 to 30 s",  # 16 s
    "limit_speed": "40 to 60 s",  # 37 s: the batch kernels
    "sweep": "40 to 60 s",  # 41 s
    "optimize": "40 to 60 s",  # 41 s
}
_announced: set[str] = set()


def announce_compilation(entry: str) -> None:
    """Say once per process and entry point, on stderr, that the kernels ``entry``
    needs compile now, when the cache is cold (interactive sessions only, or as
    QUADSYM_COMPILE_NOTICE says)."""
    if entry in _announced:
        return
    _announced.add(entry)
    if JIT_OPTIONS["cache"] and _ready_marker(entry).exists():
        return
    # On a terminal or in a notebook; not in pipes, where stderr carries only errors
    # (QUADSYM_COMPILE_NOTICE=1 or 0 decides otherwise).
    wanted = os.environ.get("QUADSYM_COMPILE_NOTICE")
    interactive = sys.stderr.isatty() or "IPython" in sys.modules
    if not (interactive if wanted is None else wanted == "1"):
        return
    once = "once" if JIT_OPTIONS["cache"] else "not cached: in every process"
    duration = COMPILE_SECONDS.get(entry, "up to a minute")
    print(
        f"quadsym: compiling the kernels {entry} needs ({once}; about {duration} on 2 cores) ...",
        file=sys.stderr,
        flush=True,
    )


def mark_compiled(entry: str) -> None:
    """Record that the kernels ``entry`` needs are in the cache for these sources."""
    if JIT_OPTIONS["cache"]:
        try:
            _ready_marker(entry).touch()
        except OSError:
            pass


def _ready_marker(entry: str) -> Path:
    if QuadsymCacheLocator.stamp is None:
        QuadsymCacheLocator.stamp = _source_stamp()
    return _cache_root() / f"compiled-{QuadsymCacheLocator.stamp[:16]}-{entry}"
