"""D'Alembert and Jourdain terms of one leg (docs/model.md, "Dynamics"; paper eqs 18-29).

For every mass element the *applied-plus-inertia* force is

    f_j = -m_j (a_C i + a_rel,j) - m_j g k

and for every slender bar the inertia couple about its centroid is

    M*_j = -(I_j eps_j + omega_j x I_j omega_j),   I_j = J_j (1 - e_j e_j^T).

The leg's share of the whole-robot equations is the resultant of f_j and its
moment about C (plus the couples).  Jourdain's principle with the body frozen
gives the generalized forces Q_x, Q_z: the virtual power of f_j and M*_j per
unit virtual slider rate.  The motor forces then follow from

    F_D = -Q_x - (F dv5x/dxd + N dv5z/dxd),   F_A = -Q_z - (F dv5x/dzd + N dv5z/dzd).
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from .geometry import a_C, alpha, beta, g, g_y, i_hat, j_hat, joint_points, k_hat, mass_elements, x, xd, xdd, z, zd, zdd
from .kinematics import bar_angular_velocity, element_kinematics, time_derivative, virtual_velocity

# Outputs of ``lift_terms``, in order.
LIFT_OUTPUTS = ("mass_vz_per_xd", "mass_vz_per_zd")


def rod_inertia_couple(element, omega, epsilon) -> sp.Matrix:
    """Inertia couple of a slender rod about its centroid (Euler's equations)."""
    e = element.axis
    inertia = element.transverse_inertia * (sp.eye(3) - e * e.T)
    return -(inertia * epsilon + omega.cross(inertia * omega))


def leg_terms(partial_definitions):
    """Symbolic d'Alembert and Jourdain terms of one leg.

    Returns a dict of named scalar expressions:
    force_x/y/z and moment_x/y/z about C (inertia plus gravity of the leg),
    Q_x and Q_z (Jourdain generalized forces), foot position and the foot's
    virtual velocity components per unit slider rate.
    """
    force = sp.zeros(3, 1)
    moment = sp.zeros(3, 1)
    mass_moment = sp.zeros(3, 1)
    q_x = sp.S.Zero
    q_z = sp.S.Zero
    for element, position, velocity, acceleration in element_kinematics(partial_definitions):
        f = -element.mass * (a_C * i_hat + acceleration) - element.mass * g * k_hat + element.mass * g_y * j_hat
        mass_moment += element.mass * position
        force += f
        moment += position.cross(f)
        q_x += f.dot(virtual_velocity(velocity, xd))
        q_z += f.dot(virtual_velocity(velocity, zd))
        if element.is_bar:
            omega = bar_angular_velocity(element)
            epsilon = time_derivative(omega, partial_definitions)
            couple = rod_inertia_couple(element, omega, epsilon)
            moment += couple
            q_x += couple.dot(virtual_velocity(omega, xd))
            q_z += couple.dot(virtual_velocity(omega, zd))

    foot = joint_points()["C5"]
    foot_velocity = time_derivative(foot, partial_definitions)
    foot_per_xd = virtual_velocity(foot_velocity, xd)
    foot_per_zd = virtual_velocity(foot_velocity, zd)
    return _named_terms(force, moment, q_x, q_z, foot, foot_per_xd, foot_per_zd, mass_moment)


def lift_terms(partial_definitions) -> dict[str, sp.Expr]:
    """Mass-weighted vertical virtual velocities of the leg's ten mass elements.

    sum_j m_j dz_j/dx_D and sum_j m_j dz_j/dz_A, z_j the height of element j's centroid
    (body frame): the z components of the virtual velocities per unit slider rate.  A
    vertical body acceleration a_z adds -m_j a_z k to every element, so Q_x and Q_z change
    by -a_z times these sums; it exerts no couple about a rod's centroid, so the bars'
    rotation does not enter.
    """
    per_xd = sp.S.Zero
    per_zd = sp.S.Zero
    for element in mass_elements():
        velocity_z = time_derivative(element.centroid[2], partial_definitions)
        per_xd += element.mass * virtual_velocity(velocity_z, xd)
        per_zd += element.mass * virtual_velocity(velocity_z, zd)
    return dict(zip(LIFT_OUTPUTS, (per_xd, per_zd)))


# --- Structured form: the leg written in a few time-varying vectors ------------------
#
# Every centroid is  c_A A + c_D D + a e_alpha + b e_beta + d j  with constant
# coefficients, so accelerations and virtual velocities of all ten elements are
# the same few vectors with different weights.  Written in these vectors, each
# output is a short bilinear form whose weights depend on the robot only; see
# ``derive/hoist.py``, which moves the weights into a once-per-robot kernel.


def _vector(name: str) -> sp.Matrix:
    return sp.Matrix(sp.symbols(f"{name}_x {name}_y {name}_z", real=True))


@dataclass(frozen=True)
class BarJets:
    """Time-varying vectors of one bar direction (alpha or beta) as symbols."""

    angle: sp.Symbol
    axis: sp.Matrix  # e(delta)
    acceleration: sp.Matrix  # d2 e / dt2
    per_xd: sp.Matrix  # d(de/dt) / d xd
    per_zd: sp.Matrix  # d(de/dt) / d zd
    couple_per_inertia: sp.Matrix  # inertia couple of a rod along e, divided by J
    omega_per_xd: sp.Matrix
    omega_per_zd: sp.Matrix

    def symbols(self) -> list[sp.Symbol]:
        vectors = (
            self.axis,
            self.acceleration,
            self.per_xd,
            self.per_zd,
            self.couple_per_inertia,
            self.omega_per_xd,
            self.omega_per_zd,
        )
        return [component for vector in vectors for component in vector]


def _bar_jets(angle: sp.Symbol, label: str) -> BarJets:
    return BarJets(
        angle,
        _vector(f"e_{label}"),
        _vector(f"e_{label}_dd"),
        _vector(f"e_{label}_per_xd"),
        _vector(f"e_{label}_per_zd"),
        _vector(f"couple_{label}"),
        _vector(f"omega_{label}_per_xd"),
        _vector(f"omega_{label}_per_zd"),
    )


BAR_JETS = (_bar_jets(alpha, "alpha"), _bar_jets(beta, "beta"))
TIME_VARYING = (x, z, xdd, zdd, *BAR_JETS[0].symbols(), *BAR_JETS[1].symbols())


def jet_definitions(partial_definitions) -> list[tuple[sp.Symbol, sp.Expr]]:
    """The jet symbols in terms of the angles and their rates."""
    definitions = []
    for jets in BAR_JETS:
        element = next(e for e in mass_elements() if e.angle == jets.angle)
        e = element.axis
        e_rate = time_derivative(e, partial_definitions)
        omega = bar_angular_velocity(element)
        epsilon = time_derivative(omega, partial_definitions)
        # -(I eps + omega x I omega) / J with I = J (1 - e e^T)
        couple = -(epsilon - e.dot(epsilon) * e) + e.dot(omega) * omega.cross(e)
        values = (
            (jets.axis, e),
            (jets.acceleration, time_derivative(e_rate, partial_definitions)),
            (jets.per_xd, virtual_velocity(e_rate, xd)),
            (jets.per_zd, virtual_velocity(e_rate, zd)),
            (jets.couple_per_inertia, couple),
            (jets.omega_per_xd, virtual_velocity(omega, xd)),
            (jets.omega_per_zd, virtual_velocity(omega, zd)),
        )
        for symbols, expressions in values:
            definitions += list(zip(symbols, expressions))
    return definitions


def _linear_map(vector: sp.Matrix, images: dict) -> sp.Matrix:
    """Replace each time-varying coordinate of a linear expression by its image."""
    result = sp.zeros(*vector.shape)
    for symbol, image in images.items():
        result += vector.diff(symbol) * image
    return result


def structured_leg_terms() -> dict[str, sp.Expr]:
    """The outputs of ``leg_terms``, written in the jet symbols (bilinear forms)."""
    alpha_jets, beta_jets = BAR_JETS
    coordinates = [x, z, *alpha_jets.axis, *beta_jets.axis]
    accelerations = dict(zip(coordinates, [xdd, zdd, *alpha_jets.acceleration, *beta_jets.acceleration]))
    per_xd = dict(zip(coordinates, [1, 0, *alpha_jets.per_xd, *beta_jets.per_xd]))
    per_zd = dict(zip(coordinates, [0, 1, *alpha_jets.per_zd, *beta_jets.per_zd]))
    jets_of = {alpha: alpha_jets, beta: beta_jets}

    force = sp.zeros(3, 1)
    moment = sp.zeros(3, 1)
    mass_moment = sp.zeros(3, 1)
    q_x = sp.S.Zero
    q_z = sp.S.Zero
    for element in mass_elements(alpha_jets.axis, beta_jets.axis):
        r = element.centroid
        f = (
            -element.mass * (a_C * i_hat + _linear_map(r, accelerations))
            - element.mass * g * k_hat
            + element.mass * g_y * j_hat
        )
        mass_moment += element.mass * r
        force += f
        moment += r.cross(f)
        q_x += f.dot(_linear_map(r, per_xd))
        q_z += f.dot(_linear_map(r, per_zd))
        if element.is_bar:
            jets = jets_of[element.angle]
            couple = element.transverse_inertia * jets.couple_per_inertia
            moment += couple
            q_x += couple.dot(jets.omega_per_xd)
            q_z += couple.dot(jets.omega_per_zd)

    foot = joint_points(alpha_jets.axis, beta_jets.axis)["C5"]
    foot_per_xd = _linear_map(foot, per_xd)
    foot_per_zd = _linear_map(foot, per_zd)
    return _named_terms(force, moment, q_x, q_z, foot, foot_per_xd, foot_per_zd, mass_moment)


def _named_terms(force, moment, q_x, q_z, foot, foot_per_xd, foot_per_zd, mass_moment) -> dict[str, sp.Expr]:
    terms = {}
    for label, vector in (("force_{}", force), ("moment_{}", moment)):
        for axis, component in zip("xyz", vector):
            terms[label.format(axis)] = component
    terms["Q_x"] = q_x
    terms["Q_z"] = q_z
    for label, vector in (("foot_{}", foot), ("foot_v{}_per_xd", foot_per_xd), ("foot_v{}_per_zd", foot_per_zd)):
        for axis, component in zip("xyz", vector):
            terms[label.format(axis)] = component
    # sum of m_j r_j over the leg (x, y): the whole robot's centre of mass, for the stability margin
    terms["mass_moment_x"] = mass_moment[0]
    terms["mass_moment_y"] = mass_moment[1]
    return terms
