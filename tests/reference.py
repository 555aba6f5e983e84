"""An independent numpy model of the robot, for checks that do not trust the derivation.

It recomputes the closed-form pantograph geometry of docs/model.md ("Mechanism") from
scratch and takes every velocity and acceleration by finite differences of
positions.  It shares nothing with derive/ or the generated kernels; only the
slider laws (the gait) come from quadsym.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

import quadsym
from quadsym.dynamics.kinematics import slider_states
from quadsym.model.gait import schedule

# Five-point central-difference stencil: offsets and weights for d/dt and d2/dt2.
STENCIL = np.array([-2.0, -1.0, 0.0, 1.0, 2.0])
FIRST = np.array([1.0, -8.0, 0.0, 8.0, -1.0]) / 12.0
SECOND = np.array([-1.0, 16.0, -30.0, 16.0, -1.0]) / 12.0


def leg_points(robot: quadsym.Robot, leg: int, x_D: np.ndarray, z_A: np.ndarray) -> dict:
    """Positions (..., 3) of the joints and mass centroids of one leg, body frame."""
    x_A, y_A, y_D, z_D = robot.x_A[leg], robot.y_A[leg], robot.y_D[leg], robot.z_D
    L1, L2 = robot.L1, robot.L2
    planar_x = x_D - x_A
    planar_y = np.full_like(x_D, y_D - y_A)
    rho = np.hypot(planar_x, planar_y)
    ad = np.hypot(rho, z_A - z_D)
    sigma1 = np.arcsin(ad / (2 * L1))
    sigma2 = np.arctan((z_A - z_D) / rho)
    alpha, beta = sigma2 - sigma1, sigma2 + sigma1
    phi = np.arctan2(planar_y, planar_x)
    u = np.stack([np.cos(phi), np.sin(phi), np.zeros_like(phi)], axis=-1)
    k = np.array([0.0, 0.0, 1.0])

    def e(delta):
        return np.sin(delta)[..., None] * u + np.cos(delta)[..., None] * k

    A = np.stack([np.full_like(z_A, x_A), np.full_like(z_A, y_A), z_A], axis=-1)
    D = np.stack([x_D, np.full_like(x_D, y_D), np.full_like(x_D, z_D)], axis=-1)
    C8 = A + L1 * e(beta)
    C7 = A + (L1 + L2) * e(beta)
    C6 = D + L2 * e(beta)
    C5 = C7 - (L1 + L2) * e(alpha)
    j = np.array([0.0, 1.0, 0.0])
    return {
        "A": A,
        "D": D,
        "C5": C5,
        "C6": C6,
        "C7": C7,
        "C8": C8,
        "C8_from_alpha": D + L1 * e(alpha),
        "phi": phi,
        "alpha": alpha,
        "beta": beta,
        "e_alpha": e(alpha),
        "e_beta": e(beta),
        # The ten mass elements (position, mass, rod axis or None, rod length).
        "elements": [
            ((C7 + C5) / 2, robot.m1, e(alpha), L1 + L2),
            ((A + C7) / 2, robot.m2, e(beta), L1 + L2),
            ((C8 + D) / 2, robot.m3, e(alpha), L1),
            ((D + C6) / 2, robot.m4, e(beta), L2),
            (C5, robot.m5, None, None),
            (C6, robot.m6, None, None),
            (C7, robot.m7, None, None),
            (C8, robot.m8, None, None),
            (D + robot.d9[leg] * j, robot.m9, None, None),
            (A + robot.d10[leg] * j, robot.m10, None, None),
        ],
    }


@dataclass
class ElementMotion:
    """Motion of one mass element at the centre times, from finite differences."""

    mass: float
    position: np.ndarray  # (n, 3)
    velocity: np.ndarray
    acceleration: np.ndarray
    # Rods only: axis e, its first and second derivatives, transverse inertia J.
    axis: np.ndarray | None = None
    axis_rate: np.ndarray | None = None
    axis_acceleration: np.ndarray | None = None
    inertia: float = 0.0


def finite_difference_motion(robot: quadsym.Robot, gait: quadsym.Gait, t: np.ndarray, step: float = 3e-4):
    """Per leg, the element motions and foot motion at the times t (no phase boundary within 2 steps).

    The step balances truncation (~step^4) against rounding (~eps / step^2): below
    about 1e-4 s rounding of the slider laws dominates the second differences, above
    about 1e-3 s truncation does for fast gaits.
    """
    stencil_times = (t[:, None] + step * STENCIL[None, :]).ravel()
    plan = schedule(robot, gait, horizon=float(stencil_times.max()))
    states, support, _ = slider_states(plan, stencil_times)
    states = states.reshape(t.size, 5, 4, 6)
    support = support.reshape(t.size, 5, 4)[:, 2, :]
    legs = []
    for leg in range(4):
        points = leg_points(robot, leg, states[:, :, leg, 0], states[:, :, leg, 3])

        def d1(values):
            return np.einsum("s,ns...->n...", FIRST, values) / step

        def d2(values):
            return np.einsum("s,ns...->n...", SECOND, values) / step**2

        elements = []
        for position, mass, axis, length in points["elements"]:
            motion = ElementMotion(mass, position[:, 2], d1(position), d2(position))
            if axis is not None:
                motion.axis = axis[:, 2]
                motion.axis_rate = d1(axis)
                motion.axis_acceleration = d2(axis)
                motion.inertia = mass * length**2 / 12.0
            elements.append(motion)
        legs.append(
            {
                "elements": elements,
                "foot": points["C5"][:, 2],
                "foot_velocity": d1(points["C5"]),
                "slider": states[:, 2, leg, :],
                "slider_rate_fd": d1(states[:, :, leg, 0]),
                "points": points,
            }
        )
    return legs, support


def kinetic_energy_rate(elements) -> np.ndarray:
    """dT/dt of a leg relative to the body: translation plus rod rotation (slender rods)."""
    rate = 0.0
    for element in elements:
        rate = rate + element.mass * np.sum(element.velocity * element.acceleration, axis=-1)
        if element.axis is not None:
            # omega_perp = e x e', d/dt omega_perp = e x e''.
            omega = np.cross(element.axis, element.axis_rate)
            omega_rate = np.cross(element.axis, element.axis_acceleration)
            rate = rate + element.inertia * np.sum(omega * omega_rate, axis=-1)
    return rate


def static_normal_forces(robot: quadsym.Robot, gait: quadsym.Gait, t: np.ndarray) -> np.ndarray:
    """Statics of the support triangle with the whole robot's centre of mass: (4, n)."""
    plan = schedule(robot, gait, horizon=float(t.max()))
    states, support, _ = slider_states(plan, t)
    total = robot.total_mass
    centre = np.zeros((t.size, 3))  # body C at the origin
    feet = np.zeros((t.size, 4, 3))
    for leg in range(4):
        points = leg_points(robot, leg, states[:, leg, 0], states[:, leg, 3])
        for position, mass, _, _ in points["elements"]:
            centre += mass * position
        feet[:, leg] = points["C5"]
    centre /= total
    weight = total * robot.g
    normal = np.zeros((4, t.size))
    for i in range(t.size):
        legs = np.flatnonzero(support[i])
        matrix = np.array([np.ones(3), feet[i, legs, 0], feet[i, legs, 1]])
        rhs = weight * np.array([1.0, centre[i, 0], centre[i, 1]])
        normal[legs, i] = np.linalg.solve(matrix, rhs)
    return normal


def whole_robot_residuals(robot: quadsym.Robot, a_C: float, result, motion):
    """Sum of forces and of moments about C on the whole robot, recomputed from the
    finite-differenced motion and the solved ground forces: both vanish in balance."""
    n = result.t.size
    force = np.zeros((n, 3))
    moment = np.zeros((n, 3))
    gravity = gravity_vector(robot, result.gait)
    force[:, 0] -= robot.m * a_C  # the body's inertia force
    force += robot.m * gravity
    for leg in range(4):
        for e in motion[leg]["elements"]:
            f = -e.mass * e.acceleration
            f[:, 0] -= e.mass * a_C
            f += e.mass * gravity
            force += f
            moment += np.cross(e.position, f)
            if e.axis is not None:
                moment -= e.inertia * np.cross(e.axis, e.axis_acceleration)  # -dH/dt of a slender rod
        ground = np.stack([result.F[leg], result.F_y[leg], result.N[leg]], axis=1)
        force += ground
        moment += np.cross(motion[leg]["foot"], ground)
    return force, moment


def power_balance_residual(robot: quadsym.Robot, a_C: float, result, motion, leg: int) -> np.ndarray:
    """Per leg, relative to the size of its terms, the residual of the power balance in the
    body frame: F_D x' + F_A z' + (F i + F_y j + N k).v_foot + the power of gravity and of
    the fictitious force -m a_C i - dT_rel/dt (all from the finite-differenced motion)."""
    m = motion[leg]
    xd, zd = m["slider"][:, 1], m["slider"][:, 4]
    gravity = gravity_vector(robot, result.gait)
    body_forces = sum(e.mass * (e.velocity @ gravity - a_C * e.velocity[:, 0]) for e in m["elements"])
    terms = [
        result.F_D[leg] * xd,
        result.F_A[leg] * zd,
        result.F[leg] * m["foot_velocity"][:, 0],
        result.F_y[leg] * m["foot_velocity"][:, 1],
        result.N[leg] * m["foot_velocity"][:, 2],
        body_forces,
    ]
    residual = sum(terms) - kinetic_energy_rate(m["elements"])
    return residual / (sum(np.abs(term) for term in terms) + 1e-12)


# --- Jourdain's principle one generalized coordinate at a time ----------------------
#
# Freeze the body and move one slider: the virtual velocity of every point is the
# partial derivative of its position along that slider coordinate.  Here it is taken
# by finite differences of the closed-form positions in (x_D, z_A) at a fixed time,
# and so are the accelerations, by the chain rule
#     r'' = r_x x'' + r_z z'' + r_xx x'^2 + 2 r_xz x' z' + r_zz z'^2,
# which keeps them free of the time-step noise of the stencil above (about 1e-10 of
# a thrust instead of 1e-8).  The motor force along a coordinate is the one that
# makes the virtual power of all forces on the leg vanish.  The terms stay apart, so
# that a test can see the size of each.

# Seven-point central differences for the position jets (error ~ step^6).
JET_OFFSETS = np.arange(-3, 4)
JET_FIRST = np.array([-1.0, 9.0, -45.0, 0.0, 45.0, -9.0, 1.0]) / 60.0
JET_SECOND = np.array([2.0, -27.0, 270.0, -490.0, 270.0, -27.0, 2.0]) / 180.0
# Their step in x_D and z_A [m]: the rounding of a second difference (~eps |r| / step^2)
# and the truncation (~(step / L)^6, L ~ 0.1 m) both stay near 1e-10 of a thrust.
JET_STEP = 5e-4
ROD_ELEMENTS = (0, 1, 2, 3)  # the four bars come first in ``leg_points``'s elements


def _tracked_vectors(points: dict) -> np.ndarray:
    """(n, 15, 3): the ten centroids, the four rod axes and the foot."""
    centroids = [position for position, _, _, _ in points["elements"]]
    axes = [points["elements"][j][2] for j in ROD_ELEMENTS]
    return np.stack([*centroids, *axes, points["C5"]], axis=-2)


@dataclass
class LegJets:
    """One leg's tracked vectors (ten centroids, four rod axes, the foot: index 0..14)
    at the given slider states: value, rate, acceleration and partials per x_D and z_A."""

    value: np.ndarray  # (n, 15, 3)
    rate: np.ndarray
    acceleration: np.ndarray
    per_x: np.ndarray
    per_z: np.ndarray


def leg_jets(robot: quadsym.Robot, leg: int, slider: np.ndarray) -> LegJets:
    """LegJets of one leg at slider states (n, 6) = (x, x', x'', z, z', z'')."""
    x, xd, xdd, z, zd, zdd = (slider[:, c, None, None] for c in range(6))
    grid = {
        (a, b): _tracked_vectors(leg_points(robot, leg, slider[:, 0] + a * JET_STEP, slider[:, 3] + b * JET_STEP))
        for a in JET_OFFSETS
        for b in JET_OFFSETS
    }
    middle = len(JET_OFFSETS) // 2
    along_x = [grid[a, 0] for a in JET_OFFSETS]
    along_z = [grid[0, b] for b in JET_OFFSETS]
    per_x = sum(w * p for w, p in zip(JET_FIRST, along_x)) / JET_STEP
    per_z = sum(w * p for w, p in zip(JET_FIRST, along_z)) / JET_STEP
    per_xx = sum(w * p for w, p in zip(JET_SECOND, along_x)) / JET_STEP**2
    per_zz = sum(w * p for w, p in zip(JET_SECOND, along_z)) / JET_STEP**2
    per_xz = (
        sum(JET_FIRST[a + middle] * JET_FIRST[b + middle] * grid[a, b] for a in JET_OFFSETS for b in JET_OFFSETS)
        / JET_STEP**2
    )
    rate = per_x * xd + per_z * zd
    acceleration = per_x * xdd + per_z * zdd + per_xx * xd * xd + 2.0 * per_xz * xd * zd + per_zz * zd * zd
    return LegJets(grid[0, 0], rate, acceleration, per_x, per_z)


def gravity_vector(robot: quadsym.Robot, gait=None) -> np.ndarray:
    """Gravity in the body frame, g (-sin slope, -cos slope sin bank, -cos slope cos bank):
    the body stays parallel to the ground plane (flat ground without a gait)."""
    slope, bank = (0.0, 0.0) if gait is None else (gait.slope, gait.bank)
    return robot.g * np.array([-np.sin(slope), -np.cos(slope) * np.sin(bank), -np.cos(slope) * np.cos(bank)])


def virtual_power_terms(robot: quadsym.Robot, a_C: float, result, slider: np.ndarray, leg: int, coordinate: str):
    """Per unit virtual rate of one slider coordinate of one leg (``"x"``: x_D, ``"z"``:
    z_A), the virtual power of every force on the leg but its motor, term by term:

    - ``inertia j``: -m_j (a_j + a_C i) . dr_j/dq of element j (1..10), and for a rod
      also -J (e x e'') . (e x de/dq): a slender rod's rate of angular momentum about
      its centroid against its partial angular velocity;
    - ``gravity j``: m_j g . dr_j/dq;
    - ``ground``: (F i + F_y j + N k) . dr_foot/dq.

    ``slider``: the leg's slider states (n, 6).  The motor force along q is minus
    the sum of the terms (its own point of application has partial velocity 1).
    """
    jets, elements = jet_elements(robot, leg, slider)
    partial = jets.per_x if coordinate == "x" else jets.per_z
    gravity = gravity_vector(robot, result.gait)
    frame = np.array([a_C, 0.0, 0.0])  # the body frame's acceleration
    terms = {}
    for j, element in enumerate(elements):
        inertia = -element.mass * np.sum((element.acceleration + frame) * partial[:, j], axis=-1)
        if element.axis is not None:
            spin_rate = np.cross(element.axis, element.axis_acceleration)
            partial_spin = np.cross(element.axis, partial[:, 10 + j])
            inertia = inertia - element.inertia * np.sum(spin_rate * partial_spin, axis=-1)
        terms[f"inertia {j + 1}"] = inertia
        terms[f"gravity {j + 1}"] = element.mass * partial[:, j] @ gravity
    ground = np.stack([result.F[leg], result.F_y[leg], result.N[leg]], axis=-1)
    terms["ground"] = np.sum(ground * partial[:, 14], axis=-1)
    return terms


def jet_elements(robot: quadsym.Robot, leg: int, slider: np.ndarray) -> tuple[LegJets, list]:
    """The position jets of one leg at slider states (n, 6) and the motions of its ten
    mass elements from them (``ElementMotion``, as ``finite_difference_motion`` gives)."""
    jets = leg_jets(robot, leg, slider)
    elements = []
    for j, (_, mass, _, length) in enumerate(leg_points(robot, leg, slider[:, 0], slider[:, 3])["elements"]):
        motion = ElementMotion(mass, jets.value[:, j], jets.rate[:, j], jets.acceleration[:, j])
        if j in ROD_ELEMENTS:
            motion.axis = jets.value[:, 10 + j]
            motion.axis_rate = jets.rate[:, 10 + j]
            motion.axis_acceleration = jets.acceleration[:, 10 + j]
            motion.inertia = mass * length**2 / 12.0
        elements.append(motion)
    return jets, elements


def jet_motion(robot: quadsym.Robot, gait: quadsym.Gait, t: np.ndarray):
    """``finite_difference_motion``'s per-leg motions from the position jets instead of
    time differences: good to about 1e-12 of the forces, and valid at any time,
    phase boundaries included (the new phase applies there, as in quadsym)."""
    plan = schedule(robot, gait, horizon=float(np.max(t)))
    states, support, _ = slider_states(plan, t)
    legs = []
    for leg in range(4):
        jets, elements = jet_elements(robot, leg, states[:, leg])
        legs.append(
            {
                "elements": elements,
                "foot": jets.value[:, 14],
                "foot_velocity": jets.rate[:, 14],
                "slider": states[:, leg],
            }
        )
    return legs, support
