"""Seeded faults that the physics tests must catch (``make mutants``).

Each fault scales one term of the model by 1 + 1e-4 (or, for a rule that picks a
discrete thing, such as the tread a foothold stands on, changes the rule), in a
temporary copy of the checkout: a term of the normal forces, the friction split, the x and z thrusts,
each swing law, the gravity term and the mass of one element.  A fault in
derive/ is regenerated in the copy (``python -m derive``), so the drift check
agrees with it.  The suite's physics tests then run against the copy, with an
empty numba cache of its own.

A fault counts as caught when at least one *physics* test fails: a test that
compares the model with something computed without the kernels (balances, the
virtual power, brute force, the printed laws, the paper's statements).  Tests that
compare two of the package's own code paths or formulations with each other, or
printed examples, do not count: an error common to both paths passes them.

python -m tests.mutants                 every fault (2 at a time); exits 1 if one survives
python -m tests.mutants --list          the faults, without running them
python -m tests.mutants FAULT [FAULT]   only these
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time
import xml.etree.ElementTree as ElementTree
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SCALE = "(1.0 + 1e-4)"

# Test files that check the model against something independent of the kernels.
PHYSICS_TESTS = (
    "tests/test_thrusts.py",
    "tests/test_balance.py",
    "tests/test_criteria.py",
    "tests/test_lateral.py",
    "tests/test_accelerating.py",
    "tests/test_kinematics.py",
    "tests/test_swing.py",
    "tests/test_quasi_static.py",
    "tests/test_paper_claims.py",
    "tests/test_limit.py",
    "tests/test_energy.py",
    "tests/test_slopes.py",
    "tests/test_steps.py",
)
# Run beside them to report what else notices a fault (not counted as a catch):
# two formulations of the derivation compared with each other.
OTHER_TESTS = ("tests/test_codegen.py::test_hoisted_kernels_equal_the_per_element_formulation",)


@dataclass(frozen=True)
class Edit:
    path: str
    find: str
    replace: str


@dataclass(frozen=True)
class Fault:
    name: str
    what: str
    edits: tuple[Edit, ...]
    # A rule changed rather than a term scaled: a foothold picks a tread, a step function
    # that a 1e-4 change of its position would leave alone.
    rule: bool = False


def _scaled(path: str, find: str, term: str) -> Edit:
    """An edit that multiplies ``term``, which occurs once in ``find``, by 1 + 1e-4."""
    assert find.count(term) == 1, (find, term)
    return Edit(path, find, find.replace(term, f"{term} * {SCALE}"))


WHOLE_ROBOT = "src/quadsym/dynamics/kernels/whole_robot.py"
SPLIT = "src/quadsym/dynamics/kernels/split_three.py"
SWING = "src/quadsym/model/swing.py"
SLIDERS = "src/quadsym/dynamics/kernels/sliders.py"
DYNAMICS = "derive/dynamics.py"
STEPPED = "src/quadsym/dynamics/kernels/stepped.py"

FAULTS = (
    Fault(
        "normal-forces",
        "N_a: the moment term of Cramer's rule",
        (
            _scaled(
                WHOLE_ROBOT,
                "n_a = (total_n * (yb * xc - yc * xb) - moment_n_y * (xc - xb) + moment_n_x * (yc - yb)) / det",
                "moment_n_y * (xc - xb)",
            ),
        ),
    ),
    Fault(
        "friction-split",
        "the first support leg's share of the criterion step",
        (_scaled(SPLIT, "numerator = sum_a[0] + sum_b[0] + (sum_c[0] if all_legs else 0.0)", "numerator = sum_a[0]"),),
    ),
    Fault(
        "x-thrust",
        "F_D: the leg's Jourdain force Q_x",
        (
            _scaled(
                WHOLE_ROBOT,
                "thrust_x = -terms[leg, dyn.Q_X, j] - f * terms[leg, dyn.FOOT_VX_PER_XD, j]",
                "-terms[leg, dyn.Q_X, j]",
            ),
        ),
    ),
    Fault(
        "z-thrust",
        "F_A: the normal force's term N dz_foot/dz_A",
        (
            _scaled(
                WHOLE_ROBOT,
                "thrust_z = thrust_z - n * terms[leg, dyn.FOOT_VZ_PER_ZD, j]",
                "n * terms[leg, dyn.FOOT_VZ_PER_ZD, j]",
            ),
        ),
    ),
    Fault(
        "z-thrust-derivation",
        "derive/: the foot's partial velocity per z' (both formulations)",
        (
            _scaled(
                DYNAMICS, "foot_per_zd = virtual_velocity(foot_velocity, zd)", "virtual_velocity(foot_velocity, zd)"
            ),
            _scaled(DYNAMICS, "foot_per_zd = _linear_map(foot, per_zd)", "_linear_map(foot, per_zd)"),
        ),
    ),
    Fault(
        "swing-x-paper",
        "the paper's series (eq 14): the third sine harmonic of x_D",
        (_scaled(SLIDERS, "x = a1 * s1 + a2 * c1 + a3 * s2 + a4 * c2 + a5 * s3 + a6 * c3", "a5 * s3"),),
    ),
    Fault(
        "swing-x-quintic",
        "the quintic law: the acceleration of x_D",
        (_scaled(SLIDERS, "return value, first / T, second / (T * T)", "second / (T * T)"),),
    ),
    Fault(
        "swing-z-quartic",
        "the quartic height law (eq 17.1): its u^2 coefficient",
        (_scaled(SWING, '"quartic": (0.0, 0.0, 16.0, -32.0', "16.0"),),
    ),
    Fault(
        "swing-z-septic",
        "the septic height law: its scale",
        (_scaled(SWING, "_SEPTIC_SCALE = 823543.0 / 6912.0", "823543.0 / 6912.0"),),
    ),
    Fault(
        "gravity",
        "derive/: the weight of every leg element (both formulations)",
        (
            _scaled(
                DYNAMICS,
                "f = -element.mass * (a_C * i_hat + acceleration) - element.mass * g * k_hat",
                "element.mass * g",
            ),
            _scaled(DYNAMICS, "\n            - element.mass * g * k_hat\n", "element.mass * g"),
        ),
    ),
    Fault(
        "gravity-sideways",
        "derive/: a bank's gravity along y on every leg element (both formulations)",
        (
            _scaled(
                DYNAMICS,
                "- element.mass * g * k_hat + element.mass * g_y * j_hat",
                "element.mass * g_y",
            ),
            _scaled(DYNAMICS, "\n            + element.mass * g_y * j_hat\n", "element.mass * g_y"),
        ),
    ),
    Fault(
        "body-vertical-acceleration",
        "stepped ground: the body's vertical acceleration a_z = z_b'' v^2 in every mass",
        (_scaled(STEPPED, "    return curvature * v * v\n", "curvature * v * v"),),
    ),
    Fault(
        "foothold-rule",
        "stepped ground: a foot's foothold taken at the rear end of its stroke, not the front",
        (
            Edit(
                STEPPED,
                "    X = v * touch_down + x_A + ratio * (rear_end + l - x_A)\n",
                "    X = v * touch_down + x_A + ratio * (rear_end - x_A)\n",
            ),
        ),
        rule=True,
    ),
    Fault(
        "element-mass",
        "derive/: the mass of the foot particle m5",
        (_scaled("derive/geometry.py", 'MassElement("foot_C5", m5, p["C5"])', "m5"),),
    ),
)


@dataclass
class Outcome:
    fault: Fault
    physics: list[str]  # physics tests that failed
    other: list[str]  # other tests that failed
    seconds: float
    error: str = ""

    @property
    def caught(self) -> bool:
        return bool(self.physics) and not self.error


def _checkout_files() -> list[str]:
    """The checkout's files as git sees them, uncommitted changes and new files included."""
    listed = subprocess.run(
        ["git", "ls-files", "--cached", "--others", "--exclude-standard"],
        cwd=ROOT,
        check=True,
        capture_output=True,
        text=True,
    ).stdout.split("\n")
    return [name for name in listed if name and (ROOT / name).is_file()]


def _copy_with(fault: Fault, destination: Path) -> None:
    for name in _checkout_files():
        target = destination / name
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(ROOT / name, target)
    for edit in fault.edits:
        path = destination / edit.path
        text = path.read_text()
        if text.count(edit.find) != 1:
            raise RuntimeError(f"{fault.name}: {edit.path} holds {text.count(edit.find)} copies of {edit.find!r}")
        path.write_text(text.replace(edit.find, edit.replace))


def _run(command: list[str], cwd: Path, env: dict, what: str) -> None:
    done = subprocess.run(command, cwd=cwd, env=env, capture_output=True, text=True)
    if done.returncode != 0:
        tail = (done.stdout + done.stderr).strip().splitlines()[-5:]
        raise RuntimeError(f"{what} failed: {' | '.join(tail)}")


def _failed_tests(report: Path) -> list[str]:
    failed = []
    for case in ElementTree.parse(report).iter("testcase"):
        if case.find("failure") is not None or case.find("error") is not None:
            failed.append(f"{case.get('classname', '').replace('.', '/')}.py::{case.get('name')}")
    return failed


def run_fault(fault: Fault) -> Outcome:
    started = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix=f"quadsym-{fault.name}-") as folder:
        copy = Path(folder) / "checkout"
        env = dict(os.environ, NUMBA_CACHE_DIR=str(Path(folder) / "numba"), PYTHONDONTWRITEBYTECODE="1")
        # The copy's own sources come first on the path (the installed package is editable).
        env["PYTHONPATH"] = os.pathsep.join([str(copy / "src"), str(copy)])
        try:
            _copy_with(fault, copy)
            if any(edit.path.startswith("derive/") for edit in fault.edits):
                _run([sys.executable, "-m", "derive"], copy, env, "python -m derive")
            shutil.copytree(copy / "generated", copy / "src" / "quadsym" / "generated")
            probe = "import quadsym, quadsym.generated as g; print(quadsym.__file__); print(g.__file__)"
            located = subprocess.run(
                [sys.executable, "-c", probe], cwd=copy, env=env, capture_output=True, text=True, check=True
            )
            if any(not line.startswith(str(copy)) for line in located.stdout.split()):
                raise RuntimeError(f"the copy imports quadsym from elsewhere: {located.stdout.split()}")
            report = Path(folder) / "report.xml"
            command = [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "--tb=no"]
            subprocess.run(
                [*command, f"--junitxml={report}", *PHYSICS_TESTS, *OTHER_TESTS],
                cwd=copy,
                env=env,
                capture_output=True,
                text=True,
            )
            failed = _failed_tests(report)
        except (RuntimeError, subprocess.CalledProcessError, OSError, ElementTree.ParseError) as exc:
            return Outcome(fault, [], [], time.perf_counter() - started, error=str(exc).splitlines()[0])
    physics = [name for name in failed if name.split("::")[0] in PHYSICS_TESTS]
    other = [name for name in failed if name not in physics]
    return Outcome(fault, physics, other, time.perf_counter() - started)


def _file_counts(names: list[str]) -> str:
    counts: dict[str, int] = {}
    for name in names:
        stem = Path(name.split("::")[0]).stem.removeprefix("test_")
        counts[stem] = counts.get(stem, 0) + 1
    return ", ".join(f"{stem} {count}" for stem, count in sorted(counts.items(), key=lambda item: -item[1])) or "-"


def table(outcomes: list[Outcome]) -> str:
    """A Markdown table: each fault, the physics tests that caught it (failures per
    file), the first of them, and what else failed."""
    lines = [
        "| fault | scaled by 1 + 1e-4 | physics tests failing (per file) | first physics failure | others failing |",
        "|---|---|---|---|---|",
    ]
    for outcome in outcomes:
        if outcome.error:
            first, physics = f"error: {outcome.error}", "-"
        else:
            first = outcome.physics[0].split("::", 1)[1] if outcome.physics else "**survived**"
            physics = _file_counts(outcome.physics)
        row = (outcome.fault.name, outcome.fault.what, physics, f"`{first}`", _file_counts(outcome.other))
        lines.append("| " + " | ".join(row) + " |")
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m tests.mutants", description=__doc__.splitlines()[0])
    parser.add_argument("faults", nargs="*", help="names of the faults to run (default: all)")
    parser.add_argument("--list", action="store_true", help="list the faults and exit")
    parser.add_argument("--jobs", type=int, default=2, help="faults run at once (default 2)")
    args = parser.parse_args(argv)
    known = {fault.name: fault for fault in FAULTS}
    if args.list:
        for fault in FAULTS:
            print(f"{fault.name:22} {fault.what}")
        return 0
    unknown = [name for name in args.faults if name not in known]
    if unknown:
        parser.error(f"unknown fault(s) {', '.join(unknown)}; known: {', '.join(known)}")
    if not 1 <= args.jobs <= 8:
        parser.error(f"--jobs must be 1 to 8, got {args.jobs}")
    chosen = [known[name] for name in args.faults] or list(FAULTS)
    print(f"{len(chosen)} seeded faults, {args.jobs} at a time; each copy regenerates and recompiles (minutes each)")
    outcomes = []
    with ThreadPoolExecutor(args.jobs) as pool:
        for outcome in pool.map(run_fault, chosen):
            verdict = "caught" if outcome.caught else ("ERROR" if outcome.error else "SURVIVED")
            failures = len(outcome.physics)
            print(f"  {outcome.fault.name:22} {verdict:8} {failures:3} physics failures  {outcome.seconds:5.0f} s")
            outcomes.append(outcome)
    print()
    print(table(outcomes))
    survivors = [outcome.fault.name for outcome in outcomes if not outcome.caught]
    if survivors:
        print(f"\n{len(survivors)} fault(s) not caught by a physics test: {', '.join(survivors)}")
        return 1
    print(f"\nevery fault is caught by a physics test ({len(outcomes)} of {len(outcomes)})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
