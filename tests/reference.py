"""An independent numpy model of the robot, for checks that do not trust the derivation.

It recomputes the closed-form pantograph geometry of docs/model.md ("Mechanism") from
scratch and takes every velocity and acceleration by finite differences of
positions.  It shares nothing with derive/ or the generated kernels; only the
slider laws (the gait) come from quadsym.  On stepped ground ("Steps and stairs")
only x_D and the support flags do: the vertical sliders, the footholds and the
body's height ramp are written here from the specification's text.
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


def finite_difference_motion(robot: quadsym.Robot, gait: quadsym.Gait, t: np.ndarray, step: float = 3e-4, ground=None):
    """Per leg, the element motions and foot motion at the times t (no phase boundary within 2 steps).

    The step balances truncation (~step^4) against rounding (~eps / step^2): below
    about 1e-4 s rounding of the slider laws dominates the second differences, above
    about 1e-3 s truncation does for fast gaits.

    On stepped ground (``gait.ground`` or ``ground``) the slider states are
    ``stepped_sliders``' (no ramp end within 2 steps either), and each leg's entry also
    holds ``vertical``, the body frame's vertical acceleration a_z at the times t,
    which the residuals below add to every element's acceleration.
    """
    stencil_times = (t[:, None] + step * STENCIL[None, :]).ravel()
    steps = ground_steps(robot, gait, ground)
    if steps is None:
        plan = schedule(robot, gait, horizon=float(stencil_times.max()))
        states, support, _ = slider_states(plan, stencil_times)
    else:
        states, support = stepped_sliders(robot, gait, stencil_times, ground)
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
        if steps is not None:
            legs[-1]["vertical"] = body_vertical_acceleration(robot, gait, t, ground)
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
    vertical = motion[0].get("vertical")  # stepped ground: the body frame's a_z
    force[:, 0] -= robot.m * a_C  # the body's inertia force
    if vertical is not None:
        force[:, 2] -= robot.m * vertical
    force += robot.m * gravity
    for leg in range(4):
        for e in motion[leg]["elements"]:
            f = -e.mass * e.acceleration
            f[:, 0] -= e.mass * a_C
            if vertical is not None:
                f[:, 2] -= e.mass * vertical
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
    the fictitious force -m a_C i - dT_rel/dt (all from the finite-differenced motion).
    On stepped ground the fictitious force is -m (a_C i + a_z k)."""
    m = motion[leg]
    xd, zd = m["slider"][:, 1], m["slider"][:, 4]
    gravity = gravity_vector(robot, result.gait)
    body_forces = sum(e.mass * (e.velocity @ gravity - a_C * e.velocity[:, 0]) for e in m["elements"])
    if m.get("vertical") is not None:
        body_forces = body_forces - sum(e.mass * m["vertical"] * e.velocity[:, 2] for e in m["elements"])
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


def virtual_power_terms(
    robot: quadsym.Robot, a_C: float, result, slider: np.ndarray, leg: int, coordinate: str, vertical=None
):
    """Per unit virtual rate of one slider coordinate of one leg (``"x"``: x_D, ``"z"``:
    z_A), the virtual power of every force on the leg but its motor, term by term:

    - ``inertia j``: -m_j (a_j + a_C i) . dr_j/dq of element j (1..10), and for a rod
      also -J (e x e'') . (e x de/dq): a slender rod's rate of angular momentum about
      its centroid against its partial angular velocity;
    - ``gravity j``: m_j g . dr_j/dq;
    - ``ground``: (F i + F_y j + N k) . dr_foot/dq.

    ``slider``: the leg's slider states (n, 6).  The motor force along q is minus
    the sum of the terms (its own point of application has partial velocity 1).
    ``vertical``: on stepped ground, the body frame's vertical acceleration a_z (n,),
    which joins a_C i in every element's inertia force.
    """
    jets, elements = jet_elements(robot, leg, slider)
    partial = jets.per_x if coordinate == "x" else jets.per_z
    gravity = gravity_vector(robot, result.gait)
    frame = np.array([a_C, 0.0, 0.0])  # the body frame's acceleration
    if vertical is not None:
        frame = np.stack(np.broadcast_arrays(a_C, 0.0, np.asarray(vertical, dtype=np.float64)), axis=-1)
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


def jet_motion(robot: quadsym.Robot, gait: quadsym.Gait, t: np.ndarray, ground=None):
    """``finite_difference_motion``'s per-leg motions from the position jets instead of
    time differences: good to about 1e-12 of the forces, and valid at any time,
    phase boundaries included (the new phase applies there, as in quadsym).  On
    stepped ground the slider states are ``stepped_sliders``' and each leg's entry
    holds ``vertical`` (a_z), as in ``finite_difference_motion``."""
    steps = ground_steps(robot, gait, ground)
    if steps is None:
        plan = schedule(robot, gait, horizon=float(np.max(t)))
        states, support, _ = slider_states(plan, t)
    else:
        states, support = stepped_sliders(robot, gait, t, ground)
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
        if steps is not None:
            legs[-1]["vertical"] = body_vertical_acceleration(robot, gait, t, ground)
    return legs, support


# --- Stepped ground (docs/model.md, "Steps and stairs") ------------------------------
#
# Written from the specification's text alone: the tread heights, the body's height
# ramp, the footholds and the vertical sliders of support and swing legs.  Only the
# horizontal sliders x_D (unchanged by the steps) and the support flags come from
# quadsym's flat slider laws.  Rates and accelerations are analytic in the laws below.

# The named swing height laws f(u), u = s/T, by their coefficients of 1, u, u^2, ...:
# quartic (eq 17.1) 16 u^2 (1 - u)^2; septic u^3 (1 - u)^4 scaled to a peak of 1 at 3/7.
NAMED_HEIGHT_LAWS = {
    "quartic": np.polynomial.Polynomial([0.0, 0.0, 1.0]) * np.polynomial.Polynomial([1.0, -1.0]) ** 2 * 16.0,
    "septic": np.polynomial.Polynomial([0.0, 0.0, 0.0, 1.0])
    * np.polynomial.Polynomial([1.0, -1.0]) ** 4
    / ((3.0 / 7.0) ** 3 * (4.0 / 7.0) ** 4),
}
# A time within this fraction of the period before a lift-off or touch-down belongs to
# what follows it (the new phase applies at a phase start, and 1e-9 of a phase before).
EVENT_TOLERANCE = 1e-9 / 4.0


@dataclass(frozen=True)
class Steps:
    """Stepped ground: edges at world X_j [m], rises Delta_j [m] (> 0 up), ramp length R [m]."""

    edges: np.ndarray
    rises: np.ndarray
    ramp: float

    def tread(self, X) -> np.ndarray:
        """z_g(X) = sum_j Delta_j [X >= X_j]: a foot exactly on an edge stands on the upper side."""
        X = np.asarray(X, dtype=np.float64)
        return np.sum(self.rises * (X[..., None] >= self.edges), axis=-1)

    def body(self, X) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The body's height z_b(X_C) above its flat-ground height and its first and
        second derivatives in X_C: sum_j Delta_j sigma((X_C - X_j + R/2) / R)."""
        X = np.asarray(X, dtype=np.float64)
        s = (X[..., None] - self.edges + self.ramp / 2.0) / self.ramp
        value, slope, curvature = smoothstep(s)
        return (
            np.sum(self.rises * value, axis=-1),
            np.sum(self.rises * slope, axis=-1) / self.ramp,
            np.sum(self.rises * curvature, axis=-1) / self.ramp**2,
        )

    @property
    def ramp_ends(self) -> np.ndarray:
        """Where the body's ramps start and end (its third derivative jumps there) [m]."""
        return np.concatenate([self.edges - self.ramp / 2.0, self.edges + self.ramp / 2.0])


def smoothstep(s) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """sigma(s) = 10 s^3 - 15 s^4 + 6 s^5 on [0, 1] (0 before, 1 after) and its two derivatives."""
    s = np.asarray(s, dtype=np.float64)
    inside = (s > 0.0) & (s < 1.0)
    c = np.clip(s, 0.0, 1.0)
    value = np.where(s >= 1.0, 1.0, np.where(inside, c**3 * (10.0 - 15.0 * c + 6.0 * c**2), 0.0))
    slope = np.where(inside, 30.0 * c**2 * (1.0 - c) ** 2, 0.0)
    curvature = np.where(inside, 60.0 * c * (1.0 - c) * (1.0 - 2.0 * c), 0.0)
    return value, slope, curvature


def ground_steps(robot: quadsym.Robot, gait, ground=None) -> Steps | None:
    """The stepped ground of a gait (``gait.ground``) or the one given: an object with
    ``steps`` ((X, rise), ...) and ``ramp`` (None: 2 b + l), or the pairs themselves.
    None for flat ground without edges."""
    if ground is None:
        ground = getattr(gait, "ground", None)
    if ground is None:
        return None
    pairs = tuple(ground.steps) if hasattr(ground, "steps") else tuple(ground)
    if not pairs:
        return None
    ramp = getattr(ground, "ramp", None)
    edges, rises = (np.array(column, dtype=np.float64) for column in zip(*pairs))
    return Steps(edges, rises, 2.0 * robot.b + robot.l if ramp is None else float(ramp))


def flat_gait(gait) -> quadsym.Gait:
    """The same gait on flat ground (whatever ground it was given)."""
    return quadsym.Gait(
        v=gait.v,
        clearance=gait.clearance,
        swing_z=gait.swing_z,
        a=gait.a,
        swing_x=gait.swing_x,
        slope=gait.slope,
        bank=gait.bank,
        duty=gait.duty,
        order=gait.order,
    )


def height_law(gait) -> np.polynomial.Polynomial:
    """The swing height law f(u) of the gait: a named one, or its polynomial coefficients."""
    if isinstance(gait.swing_z, str):
        return NAMED_HEIGHT_LAWS[gait.swing_z]
    return np.polynomial.Polynomial(np.array(gait.swing_z, dtype=np.float64))


@dataclass(frozen=True)
class Timing:
    """A constant-speed gait's period tau = k l / (duty v), the swing duration
    (1 - duty) tau and each leg's first lift-off (its place in the swing order times tau/4)."""

    tau: float
    swing: float
    lift_off: np.ndarray  # (4,), B1..B4


def gait_timing(robot: quadsym.Robot, gait) -> Timing:
    if gait.a != 0.0:
        raise ValueError("stepped ground needs a constant speed")
    tau = robot.k * robot.l / (gait.duty * gait.v)
    first = np.array([gait.order.index(name) * tau / 4.0 for name in ("B1", "B2", "B3", "B4")])
    return Timing(tau, (1.0 - gait.duty) * tau, first)


def stroke_front(robot: quadsym.Robot, leg: int) -> float:
    """x_D at the front end of a leg's stroke, where it touches down: b + l front, -b rear."""
    return robot.b + robot.l if leg < 2 else -robot.b


def foothold_X(robot: quadsym.Robot, gait, leg: int, touch_down) -> np.ndarray:
    """World X of the foothold taken at a touch-down: X_C + x_A + k (x_D,front - x_A)."""
    x_A = robot.x_A[leg]
    return gait.v * np.asarray(touch_down, dtype=np.float64) + x_A + robot.k * (stroke_front(robot, leg) - x_A)


def _cycle(t, first: float, tau: float) -> np.ndarray:
    """The number n of the latest event first + n tau at or before t (a time just
    before one counts as after it)."""
    return np.floor((np.asarray(t, dtype=np.float64) - first) / tau + EVENT_TOLERANCE)


def touch_down_time(timing: Timing, leg: int, n) -> np.ndarray:
    """The leg's n-th touch-down, at the end of its n-th swing: the one written
    expression for it, so that a swing and the stance it lands in use the same foothold."""
    return timing.lift_off[leg] + np.asarray(n, dtype=np.float64) * timing.tau + timing.swing


def stepped_sliders(robot: quadsym.Robot, gait, t, ground=None) -> tuple[np.ndarray, np.ndarray]:
    """(slider states (n, 4, 6) = x_D, x', x'', z_A, z', z'' in the body frame, support (n, 4))
    on stepped ground (``gait.ground`` or ``ground``).

    x_D and the support flags are quadsym's flat laws.  A support foot stands on its
    foothold's tread: z_A = z0 + (z_b(X_C) - z_g(X_f)) / (k - 1).  A swing foot follows
    Z(u) = Z_lift + (Z_land - Z_lift) sigma(u) + H f(u) in the world, so that
    z_A = z0 + (z_b(X_C) - Z(u)) / (k - 1)."""
    t = np.ascontiguousarray(t, dtype=np.float64)
    steps = ground_steps(robot, gait, ground)
    plan = schedule(robot, flat_gait(gait), horizon=float(np.max(t)))
    flat, support, _ = slider_states(plan, t)
    states = flat.copy()
    timing = gait_timing(robot, gait)
    k, v = robot.k, gait.v
    z0 = (k * robot.z_D + robot.h) / (k - 1)
    zero = np.zeros_like(t)
    if steps is None:
        tread = lambda X: np.zeros_like(np.asarray(X, dtype=np.float64))  # noqa: E731
        body = (zero, zero, zero)
    else:
        tread, body = steps.tread, steps.body(v * t)
    z_b, slope, curvature = body
    f = height_law(gait)
    df, ddf = f.deriv(1), f.deriv(2)
    for leg in range(4):
        lift0 = timing.lift_off[leg]
        down = support[:, leg]
        # support: the stance that began at the latest touch-down
        stance = _cycle(t, lift0 + timing.swing, timing.tau)
        Z_f = tread(foothold_X(robot, gait, leg, touch_down_time(timing, leg, stance)))
        support_z = z0 + (z_b - Z_f) / (k - 1)
        support_zd = slope * v / (k - 1)
        support_zdd = curvature * v**2 / (k - 1)
        # swing: since the latest lift-off, from the stance it ends to the next one
        swing = _cycle(t, lift0, timing.tau)
        u = np.clip((t - (lift0 + swing * timing.tau)) / timing.swing, 0.0, 1.0)
        Z_lift = tread(foothold_X(robot, gait, leg, touch_down_time(timing, leg, swing - 1)))
        Z_land = tread(foothold_X(robot, gait, leg, touch_down_time(timing, leg, swing)))
        rise = Z_land - Z_lift
        sigma, dsigma, ddsigma = smoothstep(u)
        H = gait.clearance
        Z = Z_lift + rise * sigma + H * f(u)
        Zd = (rise * dsigma + H * df(u)) / timing.swing
        Zdd = (rise * ddsigma + H * ddf(u)) / timing.swing**2
        swing_z = z0 + (z_b - Z) / (k - 1)
        swing_zd = (slope * v - Zd) / (k - 1)
        swing_zdd = (curvature * v**2 - Zdd) / (k - 1)
        states[:, leg, 3] = np.where(down, support_z, swing_z)
        states[:, leg, 4] = np.where(down, support_zd, swing_zd)
        states[:, leg, 5] = np.where(down, support_zdd, swing_zdd)
    return states, support


def body_vertical_acceleration(robot: quadsym.Robot, gait, t, ground=None) -> np.ndarray:
    """a_z = z_b''(X_C) v^2 [m/s^2]: the body frame's vertical acceleration (zero on flat ground)."""
    t = np.asarray(t, dtype=np.float64)
    steps = ground_steps(robot, gait, ground)
    if steps is None:
        return np.zeros_like(t)
    return steps.body(gait.v * t)[2] * gait.v**2


def stepped_footholds(robot: quadsym.Robot, gait, t0: float, t1: float, ground=None) -> list[tuple]:
    """Every foothold in use on [t0, t1] (those taken before t0 included), in time order:
    (leg name, touch-down time t_td, world X, world Z) with X = X_C(t_td) + x_A +
    k (x_D,front - x_A) and Z the tread under it.  A foothold counts from its touch-down
    until the leg's next one, a period later: a leg swinging at t0 still has the foothold
    it left there (its swing starts from that tread)."""
    steps = ground_steps(robot, gait, ground)
    timing = gait_timing(robot, gait)
    tolerance = EVENT_TOLERANCE * timing.tau
    rows = []
    for leg in range(4):
        first = timing.lift_off[leg] + timing.swing
        n = np.arange(np.floor((t0 - first) / timing.tau) - 2, np.ceil((t1 - first) / timing.tau) + 2)
        for touch in touch_down_time(timing, leg, n):
            if touch <= t1 + tolerance and touch + timing.tau > t0 + tolerance:
                X = float(foothold_X(robot, gait, leg, touch))
                Z = 0.0 if steps is None else float(steps.tread(X))
                rows.append((f"B{leg + 1}", float(touch), X, Z))
    return sorted(rows, key=lambda row: (row[1], row[0]))


def gait_events(robot: quadsym.Robot, gait, t0: float, t1: float, ground=None) -> np.ndarray:
    """The times in [t0, t1] where something stops being smooth: every lift-off and
    touch-down, and where the body's ramps start and end."""
    timing = gait_timing(robot, gait)
    times = []
    for first in (*timing.lift_off, *(timing.lift_off + timing.swing)):
        n = np.arange(np.floor((t0 - first) / timing.tau), np.ceil((t1 - first) / timing.tau) + 1)
        times.extend(first + n * timing.tau)
    steps = ground_steps(robot, gait, ground)
    if steps is not None:
        times.extend(steps.ramp_ends / gait.v)
    times = np.unique(np.array(times))
    return times[(times >= t0) & (times <= t1)]


def piecewise_gauss(robot: quadsym.Robot, gait, t0: float, t1: float, ground=None, nodes: int = 16, pieces: int = 4):
    """(times, weights) of Gauss-Legendre quadrature over [t0, t1]: ``nodes`` points on
    each of ``pieces`` equal parts of every interval between two ``gait_events``, where
    the forces and rates are smooth (they jump, or their derivatives do, only at the
    events, and no node falls on one)."""
    events = np.unique(np.concatenate([[t0, t1], gait_events(robot, gait, t0, t1, ground)]))
    bounds = np.concatenate(
        [np.linspace(a, b, pieces + 1)[:-1] for a, b in zip(events[:-1], events[1:]) if b > a] + [[t1]]
    )
    x, w = np.polynomial.legendre.leggauss(nodes)
    a, b = bounds[:-1, None], bounds[1:, None]
    return ((a + b) / 2 + (b - a) / 2 * x).ravel(), ((b - a) / 2 * w).ravel()


def total_slider_power(robot: quadsym.Robot, gait, t, ground=None) -> np.ndarray:
    """The power of all eight slider forces together, sum_i (F_D,i x'_i + F_A,i z'_i) [W],
    without any split: the sum of the legs' power balances needs the ground forces only
    through sum F and sum N (every support foot moves at (-v, 0, -z_b' v) relative to
    the body), and the whole robot's sum F_x and sum F_z fix those.  From the position
    jets, at any time."""
    motion, _ = jet_motion(robot, gait, t, ground)
    steps = ground_steps(robot, gait, ground)
    v = gait.v
    slope = np.zeros_like(t) if steps is None else steps.body(v * t)[1]
    weight = robot.g + motion[0].get("vertical", 0.0)  # g + a_z on every mass
    power = np.zeros_like(t)
    friction = np.zeros_like(t)  # sum F = sum m a_x (the body does not accelerate)
    normal = robot.total_mass * weight  # sum N = M (g + a_z) + sum m a_z
    for leg in range(4):
        elements = motion[leg]["elements"]
        power = power + kinetic_energy_rate(elements)
        for e in elements:
            power = power + e.mass * weight * e.velocity[:, 2]
            friction = friction + e.mass * e.acceleration[:, 0]
            normal = normal + e.mass * e.acceleration[:, 2]
    return power + v * friction + slope * v * normal
