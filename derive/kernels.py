"""The kernels quadsym emits, assembled from the geometry, kinematics and dynamics."""

from __future__ import annotations

import functools

import sympy as sp

from .dynamics import TIME_VARYING, jet_definitions, lift_terms, structured_leg_terms
from .emit import Kernel
from .geometry import (
    L1,
    L2,
    LEG_CONSTANTS,
    LEG_MASSES,
    SLIDER_INPUTS,
    angle_definitions,
    angle_values,
    d9,
    d10,
    share_reciprocals,
    sin_alpha,
    sin_beta,
    to_trig_symbols,
    x_A,
    y_A,
    y_D,
    z,
    z_D,
)
from .hoist import split_weights
from .kinematics import ANGLE_PARTIALS, angle_partial_definitions, angle_rate_definitions, kinematics_terms

ARGUMENT_NOTES = {
    "x": "x_D, position of the horizontal slider S_ix in the body frame [m]",
    "xd": "dx_D/dt [m/s]",
    "xdd": "d2x_D/dt2 [m/s2]",
    "z": "z_A, position of the vertical slider S_iz in the body frame [m]",
    "zd": "dz_A/dt [m/s]",
    "zdd": "d2z_A/dt2 [m/s2]",
    "x_A": "hinge A, x [m]",
    "y_A": "hinge A, y [m]",
    "y_D": "hinge D, y [m]",
    "z_D": "hinge D, z [m]",
    "d9": "offset of slider S_ix+S_iy centroid C9 from D along y [m]",
    "d10": "offset of slider S_iz centroid C10 from A along y [m]",
    "L1": "short pantograph link [m]",
    "L2": "long pantograph link [m]",
    "g": "gravity along -z, the ground's normal (g cos(slope) cos(bank)) [m/s2]",
    "a_C": "body acceleration along x plus gravity's share along -x (g sin(slope)) [m/s2]",
    "g_y": "gravity along y (-g cos(slope) sin(bank)) [m/s2]",
    **{f"m{j}": f"mass element {j} [kg]" for j in range(1, 11)},
    "state": "slider positions, rates and accelerations",
    "geometry": "the leg's hinge geometry",
    "constants": "the leg's geometry and masses, g and a_C",
    "weights": "the output of leg_weights for this leg",
}

KINEMATICS_GEOMETRY = (x_A, y_A, y_D, z_D, d9, d10, L1, L2)


def _intermediates():
    """Angle sines/cosines, angle partials and angle rates, in dependency order."""
    partials = angle_partial_definitions()
    partial_map = dict(partials)
    derived = [
        (symbol, share_reciprocals(to_trig_symbols(expr)))
        for symbol, expr in partials + angle_rate_definitions(partial_map)
    ]
    return angle_definitions() + derived, partial_map


def _algebraic(terms):
    return {name: to_trig_symbols(expr) for name, expr in terms.items()}


def leg_kinematics_kernel() -> Kernel:
    intermediates, partial_map = _intermediates()
    return Kernel(
        name="leg_kinematics",
        summary="Kinematics of one pantograph leg relative to the body.",
        details=(
            "Angles phi, alpha, beta with their first and second time derivatives;\n"
            "centroid position (p), velocity (v) and acceleration (a) of the ten mass\n"
            "elements relative to the body; angular velocity (omega) and acceleration\n"
            "(eps) of the four bars."
        ),
        inputs={"state": SLIDER_INPUTS, "geometry": KINEMATICS_GEOMETRY},
        argument_notes=ARGUMENT_NOTES,
        intermediates=intermediates + angle_values(),
        outputs=_algebraic(kinematics_terms(partial_map)),
    )


# The pose: what Result reports of the motion beyond the sliders.
POSE_OUTPUTS = ("phi", "alpha", "beta", "foot_C5_px", "foot_C5_py", "foot_C5_pz")


def leg_pose_kernel() -> Kernel:
    _, partial_map = _intermediates()
    terms = _algebraic(kinematics_terms(partial_map))
    return Kernel(
        name="leg_pose",
        summary="Pose of one pantograph leg: its angles and its foot.",
        details=(
            "Angles phi, alpha, beta and the foot C5 relative to C, body frame: the\n"
            "positions of leg_kinematics alone, a few operations per point."
        ),
        inputs={"state": SLIDER_INPUTS, "geometry": KINEMATICS_GEOMETRY},
        argument_notes=ARGUMENT_NOTES,
        intermediates=angle_definitions() + angle_values(),
        outputs={name: terms[name] for name in POSE_OUTPUTS},
    )


# Geometry the per-time-point dynamics kernel needs beyond the weights.
DYNAMICS_GEOMETRY = (x_A, y_A, y_D, z_D, L1)


@functools.cache
def _split():
    """Robot-only weights and the hoisted leg outputs (shared by two kernels)."""
    return split_weights(structured_leg_terms(), TIME_VARYING)


def leg_weights_kernel() -> Kernel:
    weights, _ = _split()
    return Kernel(
        name="leg_weights",
        summary="Robot-only weights of the leg's d'Alembert and Jourdain terms.",
        details=(
            "Mass moments and inertia sums of one leg (and the gravity and body-acceleration\n"
            "terms they multiply).  Evaluate once per robot and leg; pass the result to\n"
            "leg_dynamics as its ``weights`` argument."
        ),
        inputs={"constants": LEG_CONSTANTS},
        argument_notes=ARGUMENT_NOTES,
        intermediates=[],
        outputs={str(symbol): expr for symbol, expr in weights.items()},
    )


def leg_dynamics_kernel() -> Kernel:
    intermediates, partial_map = _intermediates()
    weights, outputs = _split()
    jets = [(symbol, to_trig_symbols(expr)) for symbol, expr in jet_definitions(partial_map)]
    return Kernel(
        name="leg_dynamics",
        summary="D'Alembert and Jourdain terms of one pantograph leg.",
        details=(
            "force_* and moment_*: resultant of gravity and inertia forces of the leg's\n"
            "ten mass elements and the bars' inertia couples, moment about C, body frame.\n"
            "Q_x, Q_z: Jourdain generalized forces of the same for a unit virtual slider\n"
            "rate (body frozen).  Motor forces:  F_D = -Q_x - F*foot_vx_per_xd - N*foot_vz_per_xd\n"
            "and F_A = -Q_z - F*foot_vx_per_zd - N*foot_vz_per_zd.\n"
            "foot_*: foot position C5 relative to C; foot_v*_per_*: foot virtual velocity.\n"
            "mass_moment_x/y: sum of m_j r_j over the leg's mass elements (x and y).\n"
            "The robot enters through ``weights`` (from leg_weights) and the hinge geometry."
        ),
        inputs={"state": SLIDER_INPUTS, "geometry": DYNAMICS_GEOMETRY, "weights": tuple(weights)},
        argument_notes=ARGUMENT_NOTES,
        intermediates=intermediates + jets,
        outputs=outputs,
    )


# The lift kernel's robot input: the hinge geometry and the ten masses (no g, no a_C).
LIFT_CONSTANTS = (*KINEMATICS_GEOMETRY, *LEG_MASSES)


def _used(definitions, outputs) -> list:
    """The definitions the outputs depend on (directly or through other definitions), in order."""
    needed = set().union(*(expr.free_symbols for expr in outputs))
    kept = []
    for symbol, expr in reversed(definitions):
        if symbol in needed:
            kept.append((symbol, expr))
            needed |= expr.free_symbols
    return kept[::-1]


def leg_lift_kernel() -> Kernel:
    partials = angle_partial_definitions()
    definitions = angle_definitions() + [
        (symbol, share_reciprocals(to_trig_symbols(expr))) for symbol, expr in partials
    ]
    # Each sum as a few products of the robot's mass-length weights (collected in L1 and L2)
    # with the varying factors.
    varying = (z, sin_alpha, sin_beta, *ANGLE_PARTIALS)
    weights, collected = split_weights(_algebraic(lift_terms(dict(partials))), varying)
    lengths = {symbol: sp.collect(sp.expand(weight), (L1, L2)) for symbol, weight in weights.items()}
    outputs = {name: expr.xreplace(lengths) for name, expr in collected.items()}
    return Kernel(
        name="leg_lift",
        summary="Mass-weighted vertical virtual velocities of one pantograph leg.",
        details=(
            "mass_vz_per_xd, mass_vz_per_zd: sum of m_j dz_j/dx_D and of m_j dz_j/dz_A over the\n"
            "leg's ten mass elements, z_j the height of element j's centroid (body frame).\n"
            "For a vertical body acceleration a_z: Q_x and Q_z of leg_dynamics gain -a_z times them."
        ),
        inputs={"state": SLIDER_INPUTS, "constants": LIFT_CONSTANTS},
        argument_notes={**ARGUMENT_NOTES, "constants": "the leg's geometry and masses"},
        intermediates=_used(definitions, outputs.values()),
        outputs=outputs,
    )


# file name -> (module docstring, kernel factory, the input a block variant loops over)
KERNEL_MODULES = {
    "leg_kinematics.py": ("Leg kinematics kernel.", leg_kinematics_kernel, None),
    "leg_weights.py": ("Robot-only weights of the leg dynamics kernel.", leg_weights_kernel, None),
    "leg_dynamics.py": ("Leg d'Alembert and Jourdain kernel.", leg_dynamics_kernel, "state"),
    "leg_pose.py": ("Leg pose kernel: angles and foot.", leg_pose_kernel, "state"),
    "leg_lift.py": ("Leg lift kernel: mass-weighted vertical virtual velocities.", leg_lift_kernel, "state"),
}


def expand_intermediates(outputs, definitions: dict) -> list:
    """Substitute intermediate symbols until the outputs depend on arguments only."""
    outputs = list(outputs)
    for _ in range(len(definitions) + 1):
        if not any(e.free_symbols & definitions.keys() for e in outputs):
            return outputs
        outputs = [e.xreplace(definitions) for e in outputs]
    raise RuntimeError("intermediate definitions do not resolve")


def composed_leg_dynamics():
    """(arguments, expressions): leg_dynamics with its weights and intermediates written
    out, as plain functions of the slider inputs and the robot constants."""
    weights = leg_weights_kernel()
    dynamics = leg_dynamics_kernel()
    definitions = {**dict(dynamics.intermediates), **{sp.Symbol(n, real=True): e for n, e in weights.outputs.items()}}
    return (*SLIDER_INPUTS, *LEG_CONSTANTS), expand_intermediates(dynamics.outputs.values(), definitions)
