"""Peers of ``make bench``: the same per-point work in other tools, checked equal.

The work per time point: the four legs' generated dynamics expressions (the
composed SymPy expressions of derive/, the very ones quadsym's kernels are
emitted from), the five whole-robot equations solved in closed form for the
normal forces and the least-norm friction, the paper's motor-power criterion
(eq 24) for the free friction direction, and the eight motor forces by
Jourdain's principle.  Outputs: N, F, F_D and F_A of the four legs.

The peers start from precomputed slider states and support roles (not timed);
quadsym's time includes computing them from the gait laws, and its margins
and friction ratios besides.  Each peer is skipped with a note if its package
or a C compiler is missing.
"""

from __future__ import annotations

import ctypes
import shutil
import subprocess
import tempfile
from pathlib import Path

import numpy as np

OUTPUTS = ("N", "F", "F_D", "F_A")  # each of the four legs, in this order
# Rows of the role one-hots: the double-support pair a, b and the third support foot.
ROLES = 3


class Work:
    """The inputs the peers share: leg expressions, robot constants, states and roles."""

    def __init__(self, robot, gait, t):
        import sympy as sp

        import quadsym
        from derive.kernels import composed_leg_dynamics
        from quadsym.dynamics.kinematics import slider_states
        from quadsym.dynamics.legs import leg_arrays
        from quadsym.generated import leg_dynamics, leg_weights
        from quadsym.model.gait import DOUBLE_SUPPORT_FIRST, schedule

        self.robot = robot
        self.arguments, self.expressions = composed_leg_dynamics()
        self.sympy = sp
        self.names = list(leg_dynamics.OUTPUTS)
        self.constants = leg_arrays(robot, leg_weights.CONSTANTS)
        plan = schedule(robot, gait)
        states, support, phase = slider_states(plan, t)
        self.states = np.ascontiguousarray(states)  # (n, 4, 6)
        roles = np.zeros((t.size, ROLES, 4))
        first = np.array(DOUBLE_SUPPORT_FIRST)[phase % 4]
        rows = np.arange(t.size)
        roles[rows, 0, first] = 1.0
        roles[rows, 1, first + 2] = 1.0
        single = np.where(support[rows, 1 - first], 1 - first, 3 - first)
        roles[rows, 2, single] = 1.0
        self.roles = roles
        result = quadsym.solve(robot, gait, t)
        self.reference = np.concatenate([result.N, result.F, result.F_D, result.F_A])  # (16, n)

    def leg_function(self, modules):
        """The leg expressions as a function of (6 slider inputs, robot constants)."""
        return self.sympy.lambdify(self.arguments, self.expressions, modules, cse=True)

    def difference(self, outputs: np.ndarray) -> float:
        """Largest difference from quadsym (outputs (16, n) at the first n points) over
        each quantity's largest magnitude."""
        worst = 0.0
        reference = self.reference[:, : outputs.shape[1]]
        for k in range(len(OUTPUTS)):
            rows = slice(4 * k, 4 * k + 4)
            scale = np.max(np.abs(reference[rows]))
            worst = max(worst, float(np.max(np.abs(outputs[rows] - reference[rows])) / scale))
        return worst


def split(legs, states, roles, body_mass: float, g: float):
    """The closed-form solution, in arithmetic alone (numpy arrays, JAX tracers and
    CasADi symbols alike): legs[l][name], states[l][j], roles[r][l] -> 16 outputs."""
    total = {
        name: legs[0][name] + legs[1][name] + legs[2][name] + legs[3][name]
        for name in ("force_x", "force_y", "force_z", "moment_x", "moment_y", "moment_z")
    }
    force_x, force_z = total["force_x"], total["force_z"] - body_mass * g
    moment_x, moment_y, moment_z = total["moment_x"], total["moment_y"], total["moment_z"]

    def role(r, name):
        return sum(roles[r][leg] * legs[leg][name] for leg in range(4))

    def role_state(r, j):
        return sum(roles[r][leg] * states[leg][j] for leg in range(4))

    xa, ya, xb, yb, xc, yc = (role(r, f"foot_{a}") for r in range(3) for a in "xy")
    z_ground = (role(0, "foot_z") + role(1, "foot_z") + role(2, "foot_z")) / 3.0
    total_n = -force_z
    moment_n_y = -moment_x
    moment_n_x = moment_y - z_ground * force_x
    det = (yb - ya) * (xc - xa) - (yc - ya) * (xb - xa)
    n_a = (total_n * (yb * xc - yc * xb) - moment_n_y * (xc - xb) + moment_n_x * (yc - yb)) / det
    n_b = (total_n * (yc * xa - ya * xc) - moment_n_y * (xa - xc) + moment_n_x * (ya - yc)) / det
    n_c = total_n - n_a - n_b
    # Least-norm friction of sum F = -R_x and sum y F = M_z, and the free direction.
    total_f, moment_f = -force_x, moment_z
    sum_y = ya + yb + yc
    sum_yy = ya * ya + yb * yb + yc * yc
    gram = 3.0 * sum_yy - sum_y * sum_y
    lam0 = (sum_yy * total_f - sum_y * moment_f) / gram
    lam1 = (3.0 * moment_f - sum_y * total_f) / gram
    friction = (lam0 + lam1 * ya, lam0 + lam1 * yb, lam0 + lam1 * yc)
    null = (yb - yc, yc - ya, ya - yb)
    normal = (n_a, n_b, n_c)
    # Motor power of the double-support pair, (F_D,a x'_a)^2 + (F_D,b x'_b)^2, minimised along null.
    numerator = 0.0
    denominator = 0.0
    for r in (0, 1):
        k = role(r, "foot_vx_per_xd")
        alpha = -role(r, "Q_x") - friction[r] * k - normal[r] * role(r, "foot_vz_per_xd")
        beta = -k * null[r]
        weight = role_state(r, 1) ** 2
        numerator = numerator + weight * alpha * beta
        denominator = denominator + weight * beta * beta
    step = -numerator / denominator
    outputs = {"N": [], "F": [], "F_D": [], "F_A": []}
    for leg in range(4):
        n = sum(roles[r][leg] * normal[r] for r in range(3))
        f = sum(roles[r][leg] * (friction[r] + step * null[r]) for r in range(3))
        outputs["N"].append(n)
        outputs["F"].append(f)
        outputs["F_D"].append(-legs[leg]["Q_x"] - f * legs[leg]["foot_vx_per_xd"] - n * legs[leg]["foot_vz_per_xd"])
        outputs["F_A"].append(-legs[leg]["Q_z"] - f * legs[leg]["foot_vx_per_zd"] - n * legs[leg]["foot_vz_per_zd"])
    return [value for name in OUTPUTS for value in outputs[name]]


def numpy_peer(work: Work, points: np.ndarray, chunk: int = 8192):
    """sympy.lambdify to numpy with CSE, evaluated in cache-sized chunks."""
    leg_function = work.leg_function("numpy")
    robot = work.robot

    def solve(index):
        out = np.empty((16, index.size))
        for start in range(0, index.size, chunk):
            rows = index[start : start + chunk]
            states = work.states[rows]
            legs = []
            for leg in range(4):
                values = leg_function(*(states[:, leg, j] for j in range(6)), *work.constants[leg])
                legs.append(dict(zip(work.names, values)))
            roles = [[work.roles[rows, r, leg] for leg in range(4)] for r in range(ROLES)]
            leg_states = [[states[:, leg, j] for j in range(6)] for leg in range(4)]
            out[:, start : start + rows.size] = split(legs, leg_states, roles, robot.m, robot.g)
        return out

    return solve


def jax_peer(work: Work):
    """The per-point function through jax.jit(jax.vmap(...)), float64, arrays kept in JAX."""
    import jax

    jax.config.update("jax_enable_x64", True)
    import jax.numpy as jnp

    leg_function = work.leg_function("jax")
    robot = work.robot
    constants = [[float(c) for c in work.constants[leg]] for leg in range(4)]

    def point(states, roles):
        legs = [dict(zip(work.names, leg_function(*states[leg], *constants[leg]))) for leg in range(4)]
        outputs = split(legs, [list(states[leg]) for leg in range(4)], roles, robot.m, robot.g)
        return jnp.stack(outputs)

    batched = jax.jit(jax.vmap(point))

    def prepare(index):
        return jnp.asarray(work.states[index]), jnp.asarray(work.roles[index])

    def solve(prepared):
        return batched(*prepared).block_until_ready()

    return prepare, solve


def casadi_function(work: Work):
    """The per-point function as a CasADi SX Function of (states 24, roles 12)."""
    import casadi

    modules = [{"sqrt": casadi.sqrt, "sin": casadi.sin, "cos": casadi.cos, "Abs": casadi.fabs}, "math"]
    leg_function = work.leg_function(modules)
    states = casadi.SX.sym("states", 24)
    roles = casadi.SX.sym("roles", 12)
    robot = work.robot
    leg_states = [[states[6 * leg + j] for j in range(6)] for leg in range(4)]
    legs = [
        dict(zip(work.names, leg_function(*leg_states[leg], *[float(c) for c in work.constants[leg]])))
        for leg in range(4)
    ]
    role_rows = [[roles[4 * r + leg] for leg in range(4)] for r in range(ROLES)]
    outputs = split(legs, leg_states, role_rows, robot.m, robot.g)
    return casadi.Function("quadsym_point", [states, roles], [casadi.vertcat(*outputs)])


def casadi_inputs(work: Work, index):
    return work.states[index].reshape(index.size, 24).T.copy(), work.roles[index].reshape(index.size, 12).T.copy()


def casadi_map_peer(function, points: int):
    """Function.map over the points (CasADi's own evaluator)."""
    mapped = function.map(points, "serial")

    def solve(inputs):
        return np.asarray(mapped(*inputs))

    return solve


DRIVER = r"""
#include <stdlib.h>
#include "quadsym_point.h"
int run(int n, const double *states, const double *roles, double *out) {
    casadi_int n_arg, n_res, n_iw, n_w;
    quadsym_point_work(&n_arg, &n_res, &n_iw, &n_w);
    const double **arg = malloc(sizeof(double *) * (n_arg > 2 ? n_arg : 2));
    double **res = malloc(sizeof(double *) * (n_res > 1 ? n_res : 1));
    casadi_int *iw = malloc(sizeof(casadi_int) * (n_iw > 1 ? n_iw : 1));
    double *w = malloc(sizeof(double) * (n_w > 1 ? n_w : 1));
    for (int i = 0; i < n; i++) {
        arg[0] = states + 24 * i;
        arg[1] = roles + 12 * i;
        res[0] = out + 16 * i;
        quadsym_point(arg, res, iw, w, 0);
    }
    free(arg); free(res); free(iw); free(w);
    return 0;
}
"""


def casadi_c_peer(function, scratch: Path):
    """CasADi's generated C, compiled with gcc -O3 -march=native, called through ctypes
    in a C loop over the points; None when no compiler is found."""
    compiler = shutil.which("gcc") or shutil.which("cc")
    if compiler is None:
        return None
    function.generate("quadsym_point.c", {"with_header": True})
    for name in ("quadsym_point.c", "quadsym_point.h"):
        shutil.move(name, scratch / name)
    (scratch / "driver.c").write_text(DRIVER)
    library = scratch / "quadsym_point.so"
    subprocess.run(
        [compiler, "-O3", "-march=native", "-fPIC", "-shared", "-o", str(library), "quadsym_point.c", "driver.c"],
        cwd=scratch,
        check=True,
        capture_output=True,
    )
    run = ctypes.CDLL(str(library)).run
    pointer = ctypes.POINTER(ctypes.c_double)
    run.argtypes = [ctypes.c_int, pointer, pointer, pointer]

    def solve(inputs):
        states, roles = inputs
        out = np.empty((states.shape[0], 16))
        run(states.shape[0], states.ctypes.data_as(pointer), roles.ctypes.data_as(pointer), out.ctypes.data_as(pointer))
        return out.T

    return solve


def measure(robot, gait, t: np.ndarray, quadsym_ns: float, best_time, quadsym_solve, rounds: int):
    """ns/point of every peer that runs here, its difference from quadsym and its
    ratio to quadsym; notes for those skipped.  ``best_time(function, repeats)``:
    the bench's timer (the best of the repeats, in seconds).

    The fast peers (JAX, the compiled C) are timed in alternation with
    ``quadsym_solve`` (the same points, one thread), ``rounds`` times each, and
    compared with quadsym's best of those rounds: this machine drifts by 10-30 %
    over a minute, which would otherwise land on one side of the ratio.  The slow
    peers are compared with ``quadsym_ns``."""
    work = Work(robot, gait, t)
    check = np.arange(2000)
    everything = np.arange(t.size)
    results, notes = {}, []

    def record(name, ns, difference, reference_ns=quadsym_ns):
        results[f"peer_{name}_ns_per_point"] = ns
        results[f"peer_{name}_max_relative_difference"] = difference
        results[f"peer_{name}_over_quadsym"] = ns / reference_ns
        results[f"peer_{name}_quadsym_ns_per_point"] = reference_ns

    def alternating(peer_solve) -> tuple[float, float]:
        """(peer, quadsym) ns per point: the best of ``rounds`` alternating runs each."""
        peer = quadsym = float("inf")
        for _ in range(rounds):
            quadsym = min(quadsym, best_time(quadsym_solve, 1))
            peer = min(peer, best_time(peer_solve, 1))
        return peer / t.size * 1e9, quadsym / t.size * 1e9

    solve = numpy_peer(work, t)
    subset = everything[: min(t.size, 200_000)]
    record("lambdify_numpy", best_time(lambda: solve(subset), 2) / subset.size * 1e9, work.difference(solve(check)))
    try:
        prepare, solve = jax_peer(work)
    except ImportError as exc:
        notes.append(f"JAX skipped: {exc}")
    else:
        prepared = prepare(everything)
        solve(prepare(check))
        solve(prepared)
        ns, reference = alternating(lambda: solve(prepared))
        record("jax_jit_vmap", ns, work.difference(np.asarray(solve(prepare(check))).T), reference)
    try:
        function = casadi_function(work)
    except ImportError as exc:
        notes.append(f"CasADi skipped: {exc}")
        return results, notes
    subset = everything[: min(t.size, 100_000)]
    inputs = casadi_inputs(work, subset)
    solve = casadi_map_peer(function, subset.size)
    ns = best_time(lambda: solve(inputs), 1) / subset.size * 1e9
    record("casadi_map", ns, work.difference(solve(inputs)[:, : check.size]))
    with tempfile.TemporaryDirectory() as scratch:
        try:
            solve = casadi_c_peer(function, Path(scratch))
        except subprocess.CalledProcessError as exc:
            notes.append(f"CasADi C skipped: the compiler failed ({exc.stderr.decode()[:200]})")
            solve = None
        if solve is None:
            notes.append("CasADi C skipped: no C compiler")
        else:
            inputs = tuple(np.ascontiguousarray(a.T) for a in casadi_inputs(work, everything))
            solve(inputs)
            ns, reference = alternating(lambda: solve(inputs))
            record("casadi_c_O3", ns, work.difference(solve(tuple(a[: check.size] for a in inputs))), reference)
    return results, notes
