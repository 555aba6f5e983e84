"""The generated per-leg terms against a leg modelled with sympy.physics.mechanics.

Every output of the leg kernel (``generated/leg_dynamics.py``) is recomputed from a
model of one pantograph leg built here with the library's own kinematics and
dynamics, at random slider states on random robots, with gravity a full 3-vector
(a random slope and bank) and a random body acceleration:

- the resultant and the moment about C of the leg's d'Alembert forces, sum of
  m (g - a) and the bars' inertia couples -dH/dt, from ``Point.acc`` and
  ``RigidBody.angular_momentum``;
- the Jourdain generalized forces Q_x, Q_z as Kane's Fr + Fr* for the slider rates,
  from ``KanesMethod`` with the loop closure as a holonomic constraint;
- the foot position, its velocity per unit slider rate, and the mass moment sum m r.

Why it is independent of derive/: nothing is taken from it.  The model takes the
mechanism of docs/model.md ("Mechanism") as joints and bars: the leg-plane angle phi
and the bar angles alpha and beta are coordinates of their own, tied to the sliders
by the loop closure (joint C8 reached from A and from D coincides), and their rates
and accelerations follow from that constraint, never from a closed-form angle
formula.  Gravity is -g along the vertical of a Newtonian frame, in which the body
frame is tilted by the slope and the bank; the body walks along its own x axis.
The closed form enters at the position level only, to place the dependent angles,
and a test checks that it closes the library's loop.  The generated kernel is
called through quadsym's own path (``engine.leg_terms``: the robot on the slope).

The kernel's conventions, as confirmed here: force_* and moment_* are the leg's
gravity-plus-inertia (d'Alembert) resultant sum m (g - a) and its moment about C,
not their negatives; Q_x and Q_z are the generalized forces of the same, Kane's
Fr + Fr* (so the motor forces are F_D = -Q_x - k F and F_A = -Q_z + (k - 1) N); all in
the body frame.  The foot moves k times the horizontal slider and -(k - 1) times the
vertical one.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest
import sympy as sp
from sympy.physics import mechanics as me

import quadsym
from quadsym.dynamics.engine import leg_terms
from quadsym.generated import leg_dynamics as dyn

# |kernel - library model| below these, per kind of output.
FORCE_TOLERANCE = 1e-9  # [N] and [N m]: force_*, moment_*, Q_x, Q_z
GEOMETRY_TOLERANCE = 1e-12  # [m], [1] and [kg m]: foot_*, foot_v*_per_*, mass_moment_*
STATES_PER_LEG = 20
# A fault of this relative size in any one mass must be seen by the comparison.
FAULT = 1e-6

DYNAMIC_OUTPUTS = ("force_x", "force_y", "force_z", "moment_x", "moment_y", "moment_z", "Q_x", "Q_z")
GEOMETRIC_OUTPUTS = tuple(name for name in dyn.OUTPUTS if name not in DYNAMIC_OUTPUTS)
# The outputs the model gives as expressions; the foot's rates per slider (``_per_``)
# follow from its partial velocities and the constraint at each sample.
EXPRESSED_OUTPUTS = tuple(name for name in dyn.OUTPUTS if "_per_" not in name)
PARAMETERS = ("x_A", "y_A", "y_D", "z_D", "L1", "L2", "d9", "d10", *(f"m{j}" for j in range(1, 11)))
# Gravity, the ground's tilt, and the body's acceleration and speed along its x axis.
MOTION = ("g", "slope", "bank", "a_C", "v_C")


@dataclass
class LegModel:
    """The library model of one leg, lambdified.  Its coordinates are
    q = (x_D, z_A, phi, alpha, beta), its speeds u = q' and u' = q''; ``parameters``
    are the leg's PARAMETERS and ``motion`` the values of MOTION."""

    loop: object  # (q, parameters) -> (3,): C8 reached from A minus C8 reached from D, body frame
    speed_matrices: object  # (q, parameters) -> (V_ind (3, 2), V_dep (3, 3)): the loop's velocity is V u
    acceleration_remainder: object  # (q, u, parameters, motion) -> (3,): the loop's acceleration at u' = 0
    outputs: object  # (q, u, u', parameters, motion) -> the EXPRESSED_OUTPUTS, in order
    foot_partials: object  # (q, parameters) -> (3, 5): the foot's partial velocities per u, body frame


def derive_leg_model() -> LegModel:
    """One leg of docs/model.md ("Mechanism") in sympy.physics.mechanics, lambdified."""
    t = me.dynamicsymbols._t
    x_D, z_A, phi, alpha, beta = coordinates = me.dynamicsymbols("x_D z_A phi alpha beta")
    speeds = me.dynamicsymbols("u_x u_z w_phi w_alpha w_beta")
    s = me.dynamicsymbols("s")  # the body's travel along its x axis, prescribed
    u_x, u_z = speeds[:2]
    x_A, y_A, y_D, z_D, L1, L2, d9, d10, *masses = parameters = sp.symbols(PARAMETERS, real=True)
    g, slope, bank, a_C, v_C = motion = sp.symbols(MOTION, real=True)
    qdot_to_u = {q.diff(t): u for q, u in zip(coordinates, speeds)}

    # A level Newtonian frame; the ground tilted by the slope (x uphill) and then the
    # bank (left side up); the body frame parallel to the ground, translating along x.
    newtonian = me.ReferenceFrame("N")
    ground = newtonian.orientnew("S", "Axis", (-slope, newtonian.y))
    body = ground.orientnew("B", "Axis", (bank, ground.x))
    origin = me.Point("O")
    origin.set_vel(newtonian, 0)
    centre = origin.locatenew("C", s * body.x)
    centre.set_vel(newtonian, s.diff(t) * body.x)

    # The leg plane turns by phi about the body's z; a bar at angle delta from +z turns
    # about the plane's normal (its y axis), so the bar's own z axis is e(delta).
    plane = body.orientnew("P", "Axis", (phi, body.z))
    alpha_bars = plane.orientnew("E_alpha", "Axis", (alpha, plane.y))
    beta_bars = plane.orientnew("E_beta", "Axis", (beta, plane.y))
    for frame in (plane, alpha_bars, beta_bars):
        frame.set_ang_vel(newtonian, me.msubs(frame.ang_vel_in(newtonian), qdot_to_u))

    # The sliders: A moves along the body's z, D along its x.
    hinge_A = centre.locatenew("A", x_A * body.x + y_A * body.y + z_A * body.z)
    hinge_A.set_vel(body, u_z * body.z)
    hinge_A.v1pt_theory(centre, newtonian, body)
    hinge_D = centre.locatenew("D", x_D * body.x + y_D * body.y + z_D * body.z)
    hinge_D.set_vel(body, u_x * body.x)
    hinge_D.v1pt_theory(centre, newtonian, body)

    def fixed_in(frame, base, offset, name):
        point = base.locatenew(name, offset)
        point.v2pt_theory(base, newtonian, frame)
        return point

    joint_C8 = fixed_in(beta_bars, hinge_A, L1 * beta_bars.z, "C8")
    joint_C7 = fixed_in(beta_bars, hinge_A, (L1 + L2) * beta_bars.z, "C7")
    joint_C6 = fixed_in(beta_bars, hinge_D, L2 * beta_bars.z, "C6")
    foot_C5 = fixed_in(alpha_bars, joint_C7, -(L1 + L2) * alpha_bars.z, "C5")
    joint_C8_from_D = fixed_in(alpha_bars, hinge_D, L1 * alpha_bars.z, "C8_from_D")
    centroids = [
        fixed_in(alpha_bars, joint_C7, -(L1 + L2) / 2 * alpha_bars.z, "G1"),  # bar 1, C7 - C5
        fixed_in(beta_bars, hinge_A, (L1 + L2) / 2 * beta_bars.z, "G2"),  # bar 2, A - C7
        fixed_in(alpha_bars, hinge_D, L1 / 2 * alpha_bars.z, "G3"),  # bar 3, C8 - D
        fixed_in(beta_bars, hinge_D, L2 / 2 * beta_bars.z, "G4"),  # bar 4, D - C6
    ]
    slider_C9 = fixed_in(body, hinge_D, d9 * body.y, "C9")
    slider_C10 = fixed_in(body, hinge_A, d10 * body.y, "C10")

    def slender_rod(name, centroid, frame, mass, length):
        transverse = mass * length**2 / 12
        return me.RigidBody(name, centroid, frame, mass, (me.inertia(frame, transverse, transverse, 0), centroid))

    m1, m2, m3, m4, m5, m6, m7, m8, m9, m10 = masses
    bodies = [
        slender_rod("bar1", centroids[0], alpha_bars, m1, L1 + L2),
        slender_rod("bar2", centroids[1], beta_bars, m2, L1 + L2),
        slender_rod("bar3", centroids[2], alpha_bars, m3, L1),
        slender_rod("bar4", centroids[3], beta_bars, m4, L2),
        me.Particle("foot", foot_C5, m5),
        me.Particle("joint6", joint_C6, m6),
        me.Particle("joint7", joint_C7, m7),
        me.Particle("joint8", joint_C8, m8),
        me.Particle("slider9", slider_C9, m9),
        me.Particle("slider10", slider_C10, m10),
    ]
    gravity = -g * newtonian.z
    loads = [(item.masscenter, item.mass * gravity) for item in bodies]

    # The loop closure as a holonomic constraint: phi, alpha, beta depend on x_D, z_A.
    loop = joint_C8.pos_from(joint_C8_from_D)
    loop_velocity = joint_C8.vel(newtonian) - joint_C8_from_D.vel(newtonian)
    loop_acceleration = joint_C8.acc(newtonian) - joint_C8_from_D.acc(newtonian)
    kane = me.KanesMethod(
        newtonian,
        q_ind=coordinates[:2],
        u_ind=speeds[:2],
        kd_eqs=[q.diff(t) - u for q, u in zip(coordinates, speeds)],
        q_dependent=coordinates[2:],
        configuration_constraints=[loop & axis for axis in body],
        u_dependent=speeds[2:],
        velocity_constraints=[loop_velocity & axis for axis in body],
    )
    active, inertial = kane.kanes_equations(bodies, loads)
    generalized = active + inertial  # the generalized force of gravity plus inertia, per slider rate

    # d'Alembert: each element's m (g - a), and each bar's inertia couple -dH/dt about its centroid.
    resultant, moment = me.Vector(0), me.Vector(0)
    for item in bodies:
        force = item.mass * (gravity - item.masscenter.acc(newtonian))
        resultant += force
        moment += item.masscenter.pos_from(centre) ^ force
        if isinstance(item, me.RigidBody):
            moment -= item.angular_momentum(item.masscenter, newtonian).dt(newtonian)
    mass_moment = sum((item.mass * item.masscenter.pos_from(centre) for item in bodies), me.Vector(0))
    foot = foot_C5.pos_from(centre)
    outputs = {
        **{f"force_{c}": resultant & axis for c, axis in zip("xyz", body)},
        **{f"moment_{c}": moment & axis for c, axis in zip("xyz", body)},
        "Q_x": generalized[0],
        "Q_z": generalized[1],
        **{f"foot_{c}": foot & axis for c, axis in zip("xyz", body)},
        "mass_moment_x": mass_moment & body.x,
        "mass_moment_y": mass_moment & body.y,
    }
    # The body frame does not turn in N, so the foot's velocity relative to it is the difference.
    foot_velocity = foot_C5.vel(newtonian) - centre.vel(newtonian)
    foot_partials = me.partial_velocity([foot_velocity], speeds, body)[0]

    # Plain symbols for lambdify, highest derivatives first.
    q_symbols = sp.symbols("q_x q_z q_phi q_alpha q_beta", real=True)
    u_symbols = sp.symbols("u_x u_z u_phi u_alpha u_beta", real=True)
    udot_symbols = sp.symbols("ud_x ud_z ud_phi ud_alpha ud_beta", real=True)
    plain = {
        **{u.diff(t): symbol for u, symbol in zip(speeds, udot_symbols)},
        **{u: symbol for u, symbol in zip(speeds, u_symbols)},
        **{q: symbol for q, symbol in zip(coordinates, q_symbols)},
        s.diff(t, 2): a_C,
        s.diff(t): v_C,
        s: 0,
    }

    def to_plain(expression):
        return me.msubs(me.msubs(expression, qdot_to_u), plain)

    velocity = sp.Matrix([to_plain(loop_velocity & axis) for axis in body])
    remainder = sp.Matrix([to_plain(loop_acceleration & axis) for axis in body]).subs(dict.fromkeys(udot_symbols, 0))
    return LegModel(
        loop=sp.lambdify([q_symbols, parameters], [to_plain(loop & axis) for axis in body]),
        speed_matrices=sp.lambdify(
            [q_symbols, parameters], [velocity.jacobian(u_symbols[:2]), velocity.jacobian(u_symbols[2:])]
        ),
        acceleration_remainder=sp.lambdify([q_symbols, u_symbols, parameters, motion], list(remainder), cse=True),
        outputs=sp.lambdify(
            [q_symbols, u_symbols, udot_symbols, parameters, motion],
            [to_plain(outputs[name]) for name in EXPRESSED_OUTPUTS],
            cse=True,
        ),
        foot_partials=sp.lambdify(
            [q_symbols, parameters], [[to_plain(partial & axis) for partial in foot_partials] for axis in body]
        ),
    )


@pytest.fixture(scope="module")
def model():
    return derive_leg_model()


def leg_parameters(robot: quadsym.Robot, leg: int) -> tuple:
    per_leg = {name: getattr(robot, name)[leg] for name in ("x_A", "y_A", "y_D", "d9", "d10")}
    return tuple(per_leg[name] if name in per_leg else getattr(robot, name) for name in PARAMETERS)


def dependent_angles(robot: quadsym.Robot, leg: int, x_D: float, z_A: float) -> tuple:
    """phi, alpha, beta placing the bars at the sliders (docs/model.md, closed-form position)."""
    planar_x, planar_y = x_D - robot.x_A[leg], robot.y_D[leg] - robot.y_A[leg]
    rho = np.hypot(planar_x, planar_y)
    sigma1 = np.arcsin(np.hypot(rho, z_A - robot.z_D) / (2 * robot.L1))
    sigma2 = np.arctan((z_A - robot.z_D) / rho)
    return np.arctan2(planar_y, planar_x), sigma2 - sigma1, sigma2 + sigma1


@dataclass
class Sample:
    """One leg at one instant: slider state (x, x', x'', z, z', z'') and the body's motion."""

    leg: int
    slider: dict
    a_C: float
    slope: float
    bank: float
    v_C: float


def random_samples(robot: quadsym.Robot, rng: np.random.Generator) -> list[Sample]:
    """STATES_PER_LEG per leg: x_D over its stroke and a little beyond, z_A from a support
    leg's z0 to a 10 cm lift, random rates, accelerations, slope, bank and a_C; states
    that the leg cannot reach comfortably (|AD| near 2 L1) are drawn again."""
    samples = []
    for leg in range(4):
        front = leg < 2
        low, high = (robot.b, robot.b + robot.l) if front else (-(robot.b + robot.l), -robot.b)
        count = 0
        while count < STATES_PER_LEG:
            x_D = rng.uniform(low - 0.01, high + 0.01)
            z_A = robot.z0 - rng.uniform(-0.005, 0.1) / (robot.k - 1.0)
            rho = np.hypot(x_D - robot.x_A[leg], robot.y_D[leg] - robot.y_A[leg])
            if rho < 0.02 or np.hypot(rho, z_A - robot.z_D) > 0.95 * 2 * robot.L1:
                continue
            slider = {
                "x": x_D,
                "xd": rng.uniform(-0.5, 0.5),
                "xdd": rng.uniform(-5.0, 5.0),
                "z": z_A,
                "zd": rng.uniform(-0.3, 0.3),
                "zdd": rng.uniform(-5.0, 5.0),
            }
            samples.append(
                Sample(
                    leg,
                    slider,
                    a_C=rng.uniform(-2.0, 2.0),
                    slope=rng.uniform(-0.5, 0.5),
                    bank=rng.uniform(-0.5, 0.5),
                    v_C=rng.uniform(0.0, 0.5),  # the body only translates: its speed must not matter
                )
            )
            count += 1
    return samples


def library_outputs(model: LegModel, robot: quadsym.Robot, sample: Sample) -> dict:
    """The kernel's OUTPUTS from the library model at one sample."""
    parameters = leg_parameters(robot, sample.leg)
    motion = (robot.g, sample.slope, sample.bank, sample.a_C, sample.v_C)
    x = sample.slider
    q = (x["x"], x["z"], *dependent_angles(robot, sample.leg, x["x"], x["z"]))
    independent_speeds = np.array([x["xd"], x["zd"]])
    independent_accelerations = np.array([x["xdd"], x["zdd"]])
    # The constraint's speeds and accelerations: V_ind u_ind + V_dep u_dep = 0, and its
    # rate V_ind u_ind' + V_dep u_dep' + remainder(q, u) = 0.
    matrix_ind, matrix_dep = (np.array(m, dtype=float) for m in model.speed_matrices(q, parameters))
    dependent_speeds = -np.linalg.solve(matrix_dep, matrix_ind @ independent_speeds)
    u = (*independent_speeds, *dependent_speeds)
    remainder = np.array(model.acceleration_remainder(q, u, parameters, motion), dtype=float)
    dependent_accelerations = -np.linalg.solve(matrix_dep, matrix_ind @ independent_accelerations + remainder)
    udot = (*independent_accelerations, *dependent_accelerations)
    values = dict(zip(EXPRESSED_OUTPUTS, model.outputs(q, u, udot, parameters, motion)))
    # The foot's velocity per unit rate of one slider, the other still, the angles following.
    partials = np.array(model.foot_partials(q, parameters), dtype=float)
    per_unit_rate = -np.linalg.solve(matrix_dep, matrix_ind)
    for column, rate in enumerate(("xd", "zd")):
        speeds = np.concatenate([np.eye(2)[column], per_unit_rate[:, column]])
        for axis, component in zip("xyz", partials @ speeds):
            values[f"foot_v{axis}_per_{rate}"] = component
    return {name: float(value) for name, value in values.items()}


def kernel_outputs(robot: quadsym.Robot, sample: Sample) -> dict:
    """The generated kernel's outputs at one sample, its inputs from quadsym's own path."""
    terms = leg_terms(robot, sample.a_C, sample.slope, sample.bank)
    state = np.array([[sample.slider[name]] for name in dyn.STATE])
    out = np.empty((dyn.N_OUTPUTS, 1))
    dyn.leg_dynamics_block(state, terms.geometry[sample.leg], terms.weights[sample.leg], out)
    return dict(zip(dyn.OUTPUTS, out[:, 0]))


PAPER = quadsym.Robot.paper()


def perturbed_robot(seed: int) -> quadsym.Robot:
    """The paper's robot with every length, hinge position, mass and g within +-20 %."""
    rng = np.random.default_rng(seed)
    changes = {name: getattr(PAPER, name) * rng.uniform(0.8, 1.2) for name in ("L1", "L2", "z_D", "g")}
    changes.update({f"m{j}": getattr(PAPER, f"m{j}") * rng.uniform(0.8, 1.2) for j in range(1, 11)})
    for name in ("x_A", "y_A", "y_D", "d9", "d10"):
        changes[name] = tuple(value * rng.uniform(0.8, 1.2) for value in getattr(PAPER, name))
    return PAPER.replace(**changes)


ROBOTS = {"paper": PAPER, **{f"random-{seed}": perturbed_robot(seed) for seed in (11, 12, 13)}}


@pytest.fixture(scope="module", params=list(ROBOTS), ids=str)
def comparison(request, model):
    """(robot, samples, library outputs, kernel outputs) for one robot, each a list per sample."""
    robot = ROBOTS[request.param]
    samples = random_samples(robot, np.random.default_rng(list(ROBOTS).index(request.param)))
    library = [library_outputs(model, robot, sample) for sample in samples]
    kernel = [kernel_outputs(robot, sample) for sample in samples]
    return robot, samples, library, kernel


def largest_differences(library: list[dict], kernel: list[dict], names) -> dict:
    return {name: max(abs(a[name] - b[name]) for a, b in zip(library, kernel)) for name in names}


def test_the_closed_form_closes_the_librarys_loop(model, comparison):
    """The dependent angles placed by the closed form satisfy the model's holonomic
    constraint, so the model is evaluated on its own configuration manifold."""
    robot, samples, _, _ = comparison
    for sample in samples:
        x_D, z_A = sample.slider["x"], sample.slider["z"]
        q = (x_D, z_A, *dependent_angles(robot, sample.leg, x_D, z_A))
        assert np.max(np.abs(model.loop(q, leg_parameters(robot, sample.leg)))) < 1e-14


def test_resultant_and_moment_about_C_are_the_librarys(comparison):
    """Sum of m (g - a) over the ten elements, and its moment about C with the bars'
    inertia couples, on a slope and a bank, with the body accelerating."""
    _, _, library, kernel = comparison
    names = DYNAMIC_OUTPUTS[:6]
    differences = largest_differences(library, kernel, names)
    assert max(differences.values()) < FORCE_TOLERANCE, differences
    # the comparison is not of small numbers: the forces are tens of newtons
    assert max(abs(values["force_z"]) for values in library) > 10.0


def test_generalized_forces_are_kanes_fr_plus_fr_star(comparison):
    """Q_x and Q_z: Kane's generalized active plus inertia forces for the slider rates,
    the loop closure a holonomic constraint."""
    _, _, library, kernel = comparison
    differences = largest_differences(library, kernel, ("Q_x", "Q_z"))
    assert max(differences.values()) < FORCE_TOLERANCE, differences
    assert max(abs(values["Q_z"]) for values in library) > 10.0


def test_foot_and_mass_moment_are_the_librarys(comparison):
    """The foot's position and partial velocities, and sum m r (x and y)."""
    robot, _, library, kernel = comparison
    differences = largest_differences(library, kernel, GEOMETRIC_OUTPUTS)
    assert max(differences.values()) < GEOMETRY_TOLERANCE, differences
    # the pantograph ratio, from the library's partial velocities alone
    for values in library:
        assert abs(values["foot_vx_per_xd"] - robot.k) < GEOMETRY_TOLERANCE
        assert abs(values["foot_vz_per_zd"] + (robot.k - 1.0)) < GEOMETRY_TOLERANCE


def test_the_comparison_sees_a_small_fault(model):
    """A relative error of FAULT in any one mass, or gravity's y component of the wrong
    sign, moves the library model beyond the tolerance: the check can fail."""
    robot = ROBOTS["random-11"]
    samples = random_samples(robot, np.random.default_rng(99))[:: STATES_PER_LEG // 2]
    kernel = [kernel_outputs(robot, sample) for sample in samples]
    faults = {f"m{j}": robot.replace(**{f"m{j}": getattr(robot, f"m{j}") * (1 + FAULT)}) for j in range(1, 11)}
    for name, faulty in faults.items():
        library = [library_outputs(model, faulty, sample) for sample in samples]
        differences = largest_differences(library, kernel, DYNAMIC_OUTPUTS)
        assert max(differences.values()) > 100 * FORCE_TOLERANCE, name
    # A bank of the other sign flips gravity's y component alone.
    flipped = [Sample(s.leg, s.slider, s.a_C, s.slope, -s.bank, s.v_C) for s in samples]
    library = [library_outputs(model, robot, sample) for sample in flipped]
    assert max(largest_differences(library, kernel, DYNAMIC_OUTPUTS).values()) > 100 * FORCE_TOLERANCE
