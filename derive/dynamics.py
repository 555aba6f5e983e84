"""D'Alembert and Jourdain terms of one leg (SPEC.md section 3, paper eqs 18-29).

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

import sympy as sp

from .geometry import a_C, g, i_hat, joint_points, k_hat
from .kinematics import bar_angular_velocity, element_kinematics, time_derivative, virtual_velocity
from .geometry import xd, zd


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
    q_x = sp.S.Zero
    q_z = sp.S.Zero
    for element, position, velocity, acceleration in element_kinematics(partial_definitions):
        f = -element.mass * (a_C * i_hat + acceleration) - element.mass * g * k_hat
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
    terms = {}
    for axis, index in (("x", 0), ("y", 1), ("z", 2)):
        terms[f"force_{axis}"] = force[index]
    for axis, index in (("x", 0), ("y", 1), ("z", 2)):
        terms[f"moment_{axis}"] = moment[index]
    terms["Q_x"] = q_x
    terms["Q_z"] = q_z
    for axis, index in (("x", 0), ("y", 1), ("z", 2)):
        terms[f"foot_{axis}"] = foot[index]
    for axis, index in (("x", 0), ("y", 1), ("z", 2)):
        terms[f"foot_v{axis}_per_xd"] = foot_per_xd[index]
    for axis, index in (("x", 0), ("y", 1), ("z", 2)):
        terms[f"foot_v{axis}_per_zd"] = foot_per_zd[index]
    return terms
