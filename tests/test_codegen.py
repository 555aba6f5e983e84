"""Generated code: equal to sympy.lambdify, free of drift, byte-reproducible."""

import os
import re
import shutil
import subprocess
import sys
import zlib
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

from derive import __main__ as derive_main
from derive.dynamics import leg_terms
from derive.emit import BANNER
from derive.geometry import LEG_CONSTANTS, SLIDER_INPUTS, to_trig_symbols
from derive.kernels import KERNEL_MODULES, _intermediates, composed_leg_dynamics, expand_intermediates
from quadsym.dynamics.legs import leg_lift_constants
from quadsym.generated import leg_dynamics, leg_kinematics, leg_lift, leg_pose, leg_weights
from tests.cases import ASYMMETRIC, PAPER
from tests.reference import FIRST, STENCIL, leg_points

ROOT = Path(__file__).resolve().parent.parent
GENERATED_MODULES = {
    "leg_kinematics.py": leg_kinematics,
    "leg_weights.py": leg_weights,
    "leg_dynamics.py": leg_dynamics,
    "leg_pose.py": leg_pose,
    "leg_lift.py": leg_lift,
}


def expanded_outputs(kernel):
    return expand_intermediates(kernel.outputs.values(), dict(kernel.intermediates))


def random_arguments(names, rng):
    """Valid random inputs around the paper's robot: reachable legs, any rates."""
    base = dict(
        x=0.2,
        xd=-0.03,
        xdd=0.01,
        z=-0.02,
        zd=0.01,
        zdd=-0.05,
        x_A=0.06,
        y_A=-0.25,
        y_D=-0.28,
        z_D=-0.05,
        d9=0.09,
        d10=0.06,
        L1=0.15,
        L2=0.45,
        g=9.81,
        a_C=0.05,
    )
    seed = int(rng.integers(2**32))
    while True:
        values = {}
        for name in names:  # a generator per name: adding an input leaves the others' values
            own = np.random.default_rng([seed, zlib.crc32(name.encode())])
            nominal = base.get(name, 1.0)  # masses m1..m10 around 1 kg
            values[name] = nominal * own.uniform(0.7, 1.3) + (own.normal(0, 0.02) if name.endswith("d") else 0.0)
        if _reachable({**base, **values}):
            return values
        seed += 1


def _reachable(values: dict) -> bool:
    """The leg reaches its sliders: |AD| below 2 L1 with a margin, rho above zero."""
    rho = np.hypot(values["x"] - values["x_A"], values["y_D"] - values["y_A"])
    return bool(np.hypot(rho, values["z"] - values["z_D"]) < 1.9 * values["L1"] and rho > 1e-3)


@pytest.fixture(scope="module")
def kernels():
    return {name: factory() for name, (_, factory, _) in KERNEL_MODULES.items()}


def call_kernel(module, name: str, arrays: list, out: np.ndarray) -> None:
    """A generated kernel at one point: the per-point kernel, or the block kernel
    (the only form some modules emit) over a block of one point."""
    if hasattr(module, name):
        getattr(module, name)(*arrays, out)
        return
    block = out[:, None].copy()
    getattr(module, f"{name}_block")(np.ascontiguousarray(arrays[0][:, None]), *arrays[1:], block)
    out[:] = block[:, 0]


def layout(module, name) -> list[str]:
    """The element names of a generated kernel's array argument (weights: leg_weights' outputs)."""
    return list(leg_weights.OUTPUTS) if name == "weights" else list(getattr(module, name.upper()))


@pytest.mark.parametrize("filename", list(KERNEL_MODULES))
def test_generated_kernel_equals_lambdify(kernels, filename):
    kernel = kernels[filename]
    module = GENERATED_MODULES[filename]
    symbols = [symbol for elements in kernel.inputs.values() for symbol in elements]
    reference = sp.lambdify(symbols, expanded_outputs(kernel), "numpy", cse=True)
    assert list(module.ARGUMENTS) == [*kernel.inputs, "out"] and list(module.OUTPUTS) == list(kernel.outputs)
    for name, elements in kernel.inputs.items():
        assert layout(module, name) == [str(s) for s in elements]
        for index, element in enumerate(elements):  # the index constants match the layout
            if name != "weights":
                assert getattr(module, f"{name.upper()}_{str(element).upper()}") == index
    rng = np.random.default_rng(7)
    out = np.empty(module.N_OUTPUTS)
    for _ in range(25):
        values = random_arguments([str(s) for s in symbols], rng)
        arrays = [np.array([values[str(s)] for s in elements]) for elements in kernel.inputs.values()]
        call_kernel(module, kernel.name, arrays, out)
        expected = np.array(reference(*[values[str(s)] for s in symbols]), dtype=float)
        np.testing.assert_allclose(out, expected, rtol=1e-10, atol=1e-12)
    # every output index constant points at its output
    for index, name in enumerate(module.OUTPUTS):
        assert getattr(module, name.upper()) == index


def test_hoisted_kernels_equal_the_per_element_formulation():
    """Two derivations agree: leg_weights + leg_dynamics (bilinear forms in a few
    vectors) against the direct sum over the ten mass elements."""
    intermediates, partial_map = _intermediates()
    direct_terms = leg_terms(partial_map)
    direct = expand_intermediates([to_trig_symbols(e) for e in direct_terms.values()], dict(intermediates))
    arguments = [*SLIDER_INPUTS, *LEG_CONSTANTS]
    reference = sp.lambdify(arguments, direct, "numpy", cse=True)
    composed_arguments, composed = composed_leg_dynamics()
    assert list(composed_arguments) == arguments
    hoisted = sp.lambdify(arguments, composed, "numpy", cse=True)
    names = [str(a) for a in arguments]
    assert list(leg_dynamics.OUTPUTS) == list(direct_terms)
    rng = np.random.default_rng(11)
    weights = np.empty(leg_weights.N_OUTPUTS)
    out = np.empty(leg_dynamics.N_OUTPUTS)
    for _ in range(25):
        values = random_arguments(names, rng)
        leg_weights.leg_weights(np.array([values[n] for n in leg_weights.CONSTANTS]), weights)
        state = np.array([values[n] for n in leg_dynamics.STATE])
        geometry = np.array([values[n] for n in leg_dynamics.GEOMETRY])
        call_kernel(leg_dynamics, "leg_dynamics", [state, geometry, weights], out)
        expected = np.array(reference(*[values[n] for n in names]), dtype=float)
        np.testing.assert_allclose(out, expected, rtol=1e-9, atol=1e-10)
        same_expressions = np.array(hoisted(*[values[n] for n in names]), dtype=float)
        np.testing.assert_allclose(out, same_expressions, rtol=1e-10, atol=1e-12)


def test_generated_files_carry_banner_without_volatile_content():
    for path in sorted((ROOT / "generated").glob("*.py")):
        text = path.read_text()
        assert text.startswith(BANNER), path.name
        assert "make derive" in text.splitlines()[2]
        for volatile in (sp.__version__, "2026", "2025", "/work/", "/tmp/"):
            assert volatile not in text, (path.name, volatile)


def test_check_passes_on_the_committed_tree():
    assert derive_main.check(ROOT / "generated") == ""


def test_check_fails_on_a_hand_edit(tmp_path, capsys):
    copy = tmp_path / "generated"
    shutil.copytree(ROOT / "generated", copy, ignore=shutil.ignore_patterns("__pycache__"))
    target = copy / "leg_dynamics.py"
    target.write_text(target.read_text().replace("out_force_x[point] = ", "out_force_x[point] = 1.0 + ", 1))
    assert derive_main.main(["--check", "--dir", str(copy)]) == 1
    printed = capsys.readouterr().out
    assert "--- generated/leg_dynamics.py (on disk)" in printed
    assert "+++ generated/leg_dynamics.py (derived)" in printed
    assert "-        out_force_x[point] = 1.0 + " in printed
    assert "Run `make derive`" in printed


def test_check_fails_on_a_missing_and_an_extra_file(tmp_path):
    copy = tmp_path / "generated"
    shutil.copytree(ROOT / "generated", copy, ignore=shutil.ignore_patterns("__pycache__"))
    (copy / "leg_kinematics.py").unlink()
    (copy / "stray.py").write_text("x = 1\n")
    diff = derive_main.check(copy)
    assert "leg_kinematics.py (derived)" in diff and "stray.py (on disk)" in diff


def test_same_bytes_whatever_the_hash_seed(tmp_path):
    """Two derivations under different PYTHONHASHSEED write the committed bytes."""
    for seed in ("0", "12345"):
        out = tmp_path / f"seed{seed}"
        env = dict(os.environ, PYTHONHASHSEED=seed)
        subprocess.run(
            [sys.executable, "-m", "derive", "--dir", str(out)], cwd=ROOT, env=env, check=True, capture_output=True
        )
        for path in sorted((ROOT / "generated").glob("*.py")):
            assert (out / path.name).read_bytes() == path.read_bytes(), (seed, path.name)


def test_write_skips_unchanged_files(tmp_path):
    out = tmp_path / "generated"
    derive_main.write(out)
    stamps = {p.name: p.stat().st_mtime_ns for p in out.glob("*.py")}
    assert derive_main.write(out) == []
    assert stamps == {p.name: p.stat().st_mtime_ns for p in out.glob("*.py")}


def test_generated_code_is_readable():
    """Wrapped lines, section comments with operation counts, no trailing blanks, one quote style."""
    for path in sorted((ROOT / "generated").glob("*.py")):
        lines = path.read_text().splitlines()
        assert max(len(line) for line in lines) <= 120, path.name
        assert not [line for line in lines if line != line.rstrip()], path.name
        assert not [line for line in lines if re.search(r"[=(,]\s*'", line)], path.name  # double quotes only
        if path.name != "__init__.py":
            assert any(line.strip().startswith("# Intermediate terms (") for line in lines)
            assert any(line.strip().startswith("# Outputs (") and "operations)" in line for line in lines)


def test_block_kernel_gives_each_point_its_own_result():
    """Over a block of different points, each column equals the kernel on that point alone."""
    rng = np.random.default_rng(3)
    values = random_arguments(list(leg_dynamics.STATE) + list(leg_dynamics.GEOMETRY) + ["g", "a_C"], rng)
    states = np.array([[values[n] * rng.uniform(0.98, 1.02) for n in leg_dynamics.STATE] for _ in range(9)]).T
    geometry = np.array([values[n] for n in leg_dynamics.GEOMETRY])
    weights = rng.normal(0.0, 1.0, leg_weights.N_OUTPUTS)
    block = np.empty((leg_dynamics.N_OUTPUTS, states.shape[1]))
    leg_dynamics.leg_dynamics_block(np.ascontiguousarray(states), geometry, weights, block)
    single = np.empty(leg_dynamics.N_OUTPUTS)
    for point in range(states.shape[1]):
        call_kernel(leg_dynamics, "leg_dynamics", [np.ascontiguousarray(states[:, point]), geometry, weights], single)
        np.testing.assert_allclose(block[:, point], single, rtol=1e-13, atol=1e-13)


def mass_height(robot, leg: int, x_D: np.ndarray, z_A: np.ndarray) -> np.ndarray:
    """sum_j m_j z_j over the leg's ten mass elements, from the independent reference model."""
    return sum(mass * position[..., 2] for position, mass, _, _ in leg_points(robot, leg, x_D, z_A)["elements"])


def reachable_sliders(robot, leg: int, count: int, rng) -> np.ndarray:
    """(x_D, z_A) pairs, shape (2, count): x_D over the leg's stroke, z_A from the foot 5 mm
    below a support leg's to a 5 cm lift, away from the stretched leg (|AD| near 2 L1)."""
    low, high = (robot.b, robot.b + robot.l) if leg < 2 else (-(robot.b + robot.l), -robot.b)
    pairs = []
    while len(pairs) < count:
        x_D = rng.uniform(low, high)
        z_A = robot.z0 - rng.uniform(-0.005, 0.05) / (robot.k - 1.0)
        rho = np.hypot(x_D - robot.x_A[leg], robot.y_D[leg] - robot.y_A[leg])
        if rho > 0.02 and np.hypot(rho, z_A - robot.z_D) < 0.95 * 2 * robot.L1:
            pairs.append((x_D, z_A))
    return np.array(pairs).T


@pytest.mark.parametrize("robot", [PAPER, ASYMMETRIC], ids=["paper", "asymmetric"])
def test_leg_lift_is_the_slope_of_the_reference_mass_height(robot):
    """mass_vz_per_xd and mass_vz_per_zd are d/dx_D and d/dz_A of sum_j m_j z_j, taken by
    central differences of the reference model's positions (nothing from derive/)."""
    constants = leg_lift_constants(robot)
    assert constants.shape == (4, len(leg_lift.CONSTANTS)) and not constants.flags.writeable
    rng = np.random.default_rng(5)
    step = 1e-4  # the five-point stencil: truncation ~1e-10, rounding ~1e-11 [kg]
    for leg in range(4):
        x_D, z_A = reachable_sliders(robot, leg, 12, rng)
        state = np.zeros((len(leg_lift.STATE), x_D.size))
        state[leg_lift.STATE_X], state[leg_lift.STATE_Z] = x_D, z_A
        state[leg_lift.STATE_XD], state[leg_lift.STATE_ZDD] = 0.3, -2.0  # rates do not enter
        out = np.empty((leg_lift.N_OUTPUTS, x_D.size))
        leg_lift.leg_lift_block(state, constants[leg], out)
        shifts = np.outer(STENCIL * step, np.ones(x_D.size))  # (stencil, point)
        x_fixed, z_fixed = np.broadcast_to(x_D, shifts.shape), np.broadcast_to(z_A, shifts.shape)
        per_x_D = FIRST @ mass_height(robot, leg, x_D + shifts, z_fixed) / step
        per_z_A = FIRST @ mass_height(robot, leg, x_fixed, z_A + shifts) / step
        np.testing.assert_allclose(out[leg_lift.MASS_VZ_PER_XD], per_x_D, rtol=1e-7, atol=1e-9)
        np.testing.assert_allclose(out[leg_lift.MASS_VZ_PER_ZD], per_z_A, rtol=1e-7, atol=1e-9)
