"""The machine as an MJCF file that MuJoCo loads as is: ``export_mjcf`` and ``mjcf_text``.

The tree is sim/tree.py's, built at the pose of the first keyframe (t = 0 without
keyframes), and the joints' reference values are that pose's, so a joint's qpos is
quadsym's own coordinate: x_D, z_A [m], phi and beta [rad], and the bars' relative angles.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from quadsym.dynamics.split import DEFAULT_CRITERION, DEFAULT_STIFFNESS, Split
from quadsym.model.gait import Gait
from quadsym.model.inputs import real
from quadsym.model.robot import LEGS, Robot
from quadsym.sim.plan import ACTUATORS, JOINTS, Plan, ground_rotation, plan, rotation_quaternion
from quadsym.sim.tree import LegTree, body_box, box_inertia, leg_trees

DEFAULT_FRICTION = 0.8
# The feet's contact spheres [m]: a point foot, as quadsym's.  The contact acts a radius
# below the foot point, so a larger sphere turns the friction into a moment on the foot
# bar (at 5 mm the body accelerated by 1e-2 g at a planned state, at 0.1 mm by 2e-3 g), and its
# rolling gives the contact a velocity the engine damps.  A visual sphere shows the foot.
DEFAULT_FOOT_RADIUS = 1e-6
VISUAL_FOOT_RADIUS = 0.012
MAX_KEYFRAMES = 10_000
TIMESTEP = 0.0005  # [s]
# Contacts and the loop's constraints: near-rigid (impedance 0.9999 at any depth; the
# default's 0.9-0.95 lets the feet sink and shifts the static normal forces by 1.6 % of
# the weight) and critically damped with a 2 ms time constant, four time steps.
SOLIMP = (0.9999, 0.9999, 0.001)
SOLREF = (0.002, 1.0)
# The contacts are overdamped (damping ratio 4): critically damped, the stiff contacts
# chatter (a loaded foot lifts by 1e-8 m for a step now and then) and each lapse lets
# the foot slide, 0.6 mm over a stance; at 4, 0.08 mm.  The check at planned states
# does not see it (the contacts are at rest there).
CONTACT_SOLREF = (0.002, 4.0)
# A contact counts from this distance on.  The engine pulls a counted contact towards
# this distance, so it stays tiny: 1e-9 m asks 2.5e-4 m/s^2 of a foot at rest.
CONTACT_MARGIN = 1e-9
# Identical constraints on each loop joint: a soft constraint yields by R f, its
# regularisation R times its force f, and R cannot go below 1e-4 of the links' inverse
# weight (impedance at most 0.9999).  The pantograph's joints carry about four times the
# foot's load: with one constraint per joint the body accelerates by up to 2.8e-3 g at a
# planned state of the paper's gait, with 16 (which share the force) by at most 6.8e-4 g
# over tests/test_engine_check.py's cases.  They change no motion the loop allows; they
# make a step 3.8 times as long (112 against 29 us, `make bench`).
LOOP_COPIES = 16
LOOP_WHY = f"""
  Each loop joint is closed by {LOOP_COPIES} identical point constraints.  A soft constraint
  yields by its regularisation times its force, and the regularisation has a floor; the
  pantograph's joints carry about four times the foot's load, and identical copies share
  it, so {LOOP_COPIES} copies yield 1/{LOOP_COPIES} as much as one.  They change no motion.
  For speed over fidelity, delete the copies (the names ending in _copy2 .. _copy{LOOP_COPIES}).
"""
WHY = """
  quadsym's walking machine: {title}
  {split}; feet friction coefficient {friction:g}.

  Coordinates are quadsym's own: slide joints x_D_Bi and z_A_Bi hold x_D and z_A [m],
  hinges phi_Bi and beta_Bi the leg plane's and bar 2's angles, bar1_Bi and bar3_Bi
  alpha - beta, bar4_Bi beta - alpha [rad].  Motors F_D_Bi and F_A_Bi push the sliders
  (> 0 forward and up) [N].  Keyframes hold quadsym's planned state and thrusts.

  Fidelity over speed: contacts and the pantograph loop's constraints are near-rigid
  (solimp {solimp}); the loops are critically damped (solref {solref}), the contacts
  overdamped (solref {contact_solref}), since critically damped stiff contacts chatter
  and let a loaded foot creep; the time step is {timestep} s and the cones are elliptic.
  With MuJoCo's default impedance the feet sink and the static normal forces move by
  about 1.6 % of the weight.  The feet foot_Bi are
  contact spheres of radius {radius} m (point feet, as quadsym's) centred on quadsym's
  foot points, so the body stands h + {radius} m above the ground's surface; larger
  spheres would turn the friction into a moment on the foot bar.  Contacts count from
  {margin} m: the engine pulls a foot towards that distance.

  The body's rotational inertia is a choice, since quadsym's body never rotates: a
  uniform box of half-sizes {box} m.  Every link carries 1e-9 kg m^2 of isotropic
  inertia besides its own (a slender bar has none along itself, a particle none at all).
"""


def feet_friction(friction, split: Split, default: float) -> float:
    """The engine's friction coefficient: as given, else the split's mu (the feet quadsym's
    split was kept inside), else ``default``."""
    if friction is None:
        return split.mu if split.mu is not None else default
    return friction


def numbers(values) -> str:
    return " ".join(repr(float(value)) for value in np.atleast_1d(values))


def mjcf_text(
    robot: Robot,
    gait: Gait,
    times=(),
    criterion: str = DEFAULT_CRITERION,
    stiffness: tuple = DEFAULT_STIFFNESS,
    lateral: bool = True,
    mu: float | None = None,
    friction: float | None = None,
    foot_radius: float = DEFAULT_FOOT_RADIUS,
    split: Split | None = None,
) -> str:
    """The MJCF file's text (see ``export_mjcf``)."""
    split = split if split is not None else Split(criterion, stiffness, lateral, mu)
    friction = real("friction", feet_friction(friction, split, DEFAULT_FRICTION))
    if not 0 < friction <= 10:
        raise ValueError(f"friction must be in (0, 10], got {friction!r}")
    foot_radius = real("foot_radius", foot_radius)
    if not 1e-6 <= foot_radius <= 0.05:
        raise ValueError(f"foot_radius must be in [1e-6, 0.05] m, got {foot_radius!r}")
    times = np.atleast_1d(np.asarray(times, dtype=np.float64)).ravel()
    if times.size > MAX_KEYFRAMES:
        raise ValueError(f"times: at most {MAX_KEYFRAMES:,} keyframes, got {times.size:,}")
    if not np.all(np.isfinite(times)):
        raise ValueError("times must be finite")
    reference = times[:1] if times.size else np.zeros(1)
    planned = plan(robot, gait, np.concatenate([reference, times]), split, foot_radius)
    trees = leg_trees(robot, planned.result.sliders[:, :, 0])
    root = ET.Element("mujoco", model="quadsym")
    half_box = body_box(robot)
    root.append(
        ET.Comment(
            WHY.format(
                title=gait.title_text,
                split=split_text(split),
                friction=friction,
                solimp=numbers(SOLIMP),
                solref=numbers(SOLREF),
                contact_solref=numbers(CONTACT_SOLREF),
                timestep=TIMESTEP,
                radius=foot_radius,
                margin=CONTACT_MARGIN,
                box=numbers(half_box),
            ).rstrip()
            + "\n"
        )
    )
    ET.SubElement(root, "compiler", angle="radian", inertiafromgeom="false", autolimits="true")
    ET.SubElement(
        root,
        "option",
        timestep=repr(TIMESTEP),
        gravity=numbers((0.0, 0.0, -robot.g)),
        cone="elliptic",
        solver="Newton",
        iterations="100",
        tolerance="1e-12",
        integrator="implicitfast",
        jacobian="dense",
    )
    add_defaults(root, friction, foot_radius)
    add_assets(root)
    world = ET.SubElement(root, "worldbody")
    ET.SubElement(world, "light", pos="0 -2 3", dir="0 2 -3", directional="true")
    add_ground(world, robot, gait)
    add_body(world, robot, planned, trees, half_box)
    add_loops(root)
    actuators = ET.SubElement(root, "actuator")
    for name in ACTUATORS:
        _, axis, leg = name.split("_")
        ET.SubElement(actuators, "motor", name=name, joint=f"{'x_D' if axis == 'D' else 'z_A'}_{leg}")
    if times.size:
        keys = ET.SubElement(root, "keyframe")
        for i, t in enumerate(times, start=1):
            ET.SubElement(
                keys,
                "key",
                name=f"t={t:g}",
                time=repr(float(t)),
                qpos=numbers(planned.qpos(i)),
                qvel=numbers(planned.qvel(i)),
                ctrl=numbers(planned.controls(i)),
            )
    ET.indent(root)
    return ET.tostring(root, encoding="unicode") + "\n"


def split_text(split: Split) -> str:
    stiffness = f", stiffness {numbers(split.stiffness)}" if split.criterion == "foot-force" else ""
    lateral = ", lateral friction" if split.lateral else ", no lateral friction"
    mu = "" if split.mu is None else f", mu {split.mu:g}"
    return f"thrusts under the {split.criterion} split{stiffness}{lateral}{mu}"


def add_defaults(root, friction: float, foot_radius: float) -> None:
    contact = {
        "condim": "3",
        "friction": f"{friction!r} 0.005 0.0001",
        "solimp": numbers(SOLIMP),
        "solref": numbers(CONTACT_SOLREF),
        "margin": repr(CONTACT_MARGIN),
    }
    defaults = ET.SubElement(root, "default")
    ET.SubElement(defaults, "geom", contype="0", conaffinity="0", group="1", material="link")
    ET.SubElement(defaults, "equality", solimp=numbers(SOLIMP), solref=numbers(SOLREF))
    foot = ET.SubElement(defaults, "default", {"class": "foot"})
    ET.SubElement(foot, "geom", type="sphere", size=repr(foot_radius), contype="1", material="foot", **contact)
    ground = ET.SubElement(defaults, "default", {"class": "ground"})
    ET.SubElement(ground, "geom", conaffinity="1", group="0", material="ground", **contact)


def add_assets(root) -> None:
    assets = ET.SubElement(root, "asset")
    ET.SubElement(
        assets, "texture", name="grid", type="2d", builtin="checker", rgb1="0.85 0.85 0.8", rgb2="0.7 0.7 0.65",
        width="256", height="256",
    )  # fmt: skip
    ET.SubElement(assets, "material", name="ground", texture="grid", texrepeat="8 8", texuniform="true")
    ET.SubElement(assets, "material", name="link", rgba="0.3 0.45 0.7 1")
    ET.SubElement(assets, "material", name="slider", rgba="0.55 0.55 0.6 1")
    ET.SubElement(assets, "material", name="body", rgba="0.75 0.6 0.35 0.6")
    ET.SubElement(assets, "material", name="foot", rgba="0.8 0.2 0.2 1")


def add_ground(world, robot: Robot, gait: Gait) -> None:
    """A plane through the origin, turned by the slope and bank; or, over stepped ground,
    one box per tread, their tops at the treads' heights."""
    if not gait.stepped:
        quaternion = rotation_quaternion(ground_rotation(gait))
        ET.SubElement(world, "geom", {"class": "ground"}, name="ground", type="plane", size="0 0 0.05",
                      quat=numbers(quaternion))  # fmt: skip
        return
    edges = sorted(gait.ground.steps)
    heights = np.concatenate([[0.0], np.cumsum([rise for _, rise in edges])])
    bottom = float(heights.min()) - 0.1
    bounds = [edges[0][0] - 20.0] + [x for x, _ in edges] + [edges[-1][0] + 20.0]
    for j, top in enumerate(heights):
        start, end = bounds[j], bounds[j + 1]
        ET.SubElement(
            world, "geom", {"class": "ground"}, name=f"tread_{j}", type="box",
            pos=numbers(((start + end) / 2, 0.0, (top + bottom) / 2)),
            size=numbers(((end - start) / 2, 2.0, (top - bottom) / 2)),
        )  # fmt: skip


def inertial(parent, link) -> None:
    matrix = link.inertia
    full = (matrix[0, 0], matrix[1, 1], matrix[2, 2], matrix[0, 1], matrix[0, 2], matrix[1, 2])
    ET.SubElement(parent, "inertial", pos=numbers(link.centre), mass=repr(float(link.mass)), fullinertia=numbers(full))


def add_body(world, robot: Robot, planned: Plan, trees: tuple, half_box: np.ndarray) -> None:
    body = ET.SubElement(
        world, "body", name="body", pos=numbers(planned.body_position[:, 0]), quat=numbers(planned.quaternion)
    )
    ET.SubElement(body, "freejoint", name="body")
    ET.SubElement(
        body, "inertial", pos="0 0 0", mass=repr(robot.m), diaginertia=numbers(box_inertia(robot.m, half_box))
    )
    ET.SubElement(body, "geom", name="body", type="box", size=numbers(half_box), material="body")
    for leg, tree in enumerate(trees):
        add_leg(body, LEGS[leg], tree)


def add_leg(body, leg: str, tree: LegTree) -> None:
    p, links, n = tree.points, tree.links, numbers(tree.normal)
    bar_angle = tree.alpha - tree.beta

    def link_body(parent, name, origin_from):
        link = links[name]
        element = ET.SubElement(parent, "body", name=f"{name}_{leg}", pos=numbers(link.origin - origin_from))
        return element, link

    z_slider, link = link_body(body, "z_slider", np.zeros(3))
    ET.SubElement(z_slider, "joint", name=f"z_A_{leg}", type="slide", axis="0 0 1", ref=repr(tree.z_A))
    inertial(z_slider, link)
    ET.SubElement(z_slider, "geom", type="box", size="0.015 0.015 0.03", material="slider")
    bar2, link = link_body(z_slider, "bar2", p["A"])
    ET.SubElement(bar2, "joint", name=f"phi_{leg}", type="hinge", axis="0 0 1", ref=repr(tree.phi))
    ET.SubElement(bar2, "joint", name=f"beta_{leg}", type="hinge", axis=n, ref=repr(tree.beta))
    inertial(bar2, link)
    ET.SubElement(
        bar2, "geom", type="capsule", size="0.008", fromto=numbers(np.concatenate([np.zeros(3), p["C7"] - p["A"]]))
    )
    bar1, link = link_body(bar2, "bar1", p["A"])
    ET.SubElement(bar1, "joint", name=f"bar1_{leg}", type="hinge", axis=n, ref=repr(bar_angle))
    inertial(bar1, link)
    ET.SubElement(
        bar1, "geom", type="capsule", size="0.008", fromto=numbers(np.concatenate([np.zeros(3), p["C5"] - p["C7"]]))
    )
    ET.SubElement(bar1, "geom", {"class": "foot"}, name=f"foot_{leg}", pos=numbers(p["C5"] - p["C7"]))
    ET.SubElement(
        bar1, "geom", type="sphere", size=repr(VISUAL_FOOT_RADIUS), pos=numbers(p["C5"] - p["C7"]), material="foot"
    )
    ET.SubElement(bar1, "site", name=f"C6_on_bar1_{leg}", pos=numbers(p["C6"] - p["C7"]), size="0.004")
    bar3, link = link_body(bar2, "bar3", p["A"])
    ET.SubElement(bar3, "joint", name=f"bar3_{leg}", type="hinge", axis=n, ref=repr(bar_angle))
    inertial(bar3, link)
    ET.SubElement(
        bar3, "geom", type="capsule", size="0.006", fromto=numbers(np.concatenate([np.zeros(3), p["D"] - p["C8"]]))
    )
    ET.SubElement(bar3, "site", name=f"D_on_bar3_{leg}", pos=numbers(p["D"] - p["C8"]), size="0.004")
    bar4, link = link_body(bar3, "bar4", p["C8"])
    ET.SubElement(bar4, "joint", name=f"bar4_{leg}", type="hinge", axis=n, ref=repr(-bar_angle))
    inertial(bar4, link)
    ET.SubElement(
        bar4, "geom", type="capsule", size="0.006", fromto=numbers(np.concatenate([np.zeros(3), p["C6"] - p["D"]]))
    )
    ET.SubElement(bar4, "site", name=f"C6_on_bar4_{leg}", pos=numbers(p["C6"] - p["D"]), size="0.004")
    x_slider, link = link_body(body, "x_slider", np.zeros(3))
    ET.SubElement(x_slider, "joint", name=f"x_D_{leg}", type="slide", axis="1 0 0", ref=repr(tree.x_D))
    inertial(x_slider, link)
    ET.SubElement(x_slider, "geom", type="box", size="0.03 0.015 0.015", material="slider")
    ET.SubElement(x_slider, "site", name=f"D_{leg}", pos="0 0 0", size="0.004")


def add_loops(root) -> None:
    """Each pantograph's loop, closed at D (bar 3 on the x slider) and at C6 (bar 4 on bar 1),
    each point by LOOP_COPIES identical constraints."""
    equality = ET.SubElement(root, "equality")
    equality.append(ET.Comment(LOOP_WHY))
    for leg in LEGS:
        for copy in range(1, LOOP_COPIES + 1):
            suffix = "" if copy == 1 else f"_copy{copy}"
            ET.SubElement(equality, "connect", name=f"D_{leg}{suffix}", site1=f"D_on_bar3_{leg}", site2=f"D_{leg}")
        for copy in range(1, LOOP_COPIES + 1):
            suffix = "" if copy == 1 else f"_copy{copy}"
            ET.SubElement(
                equality, "connect", name=f"C6_{leg}{suffix}", site1=f"C6_on_bar4_{leg}", site2=f"C6_on_bar1_{leg}"
            )


def export_mjcf(
    robot: Robot,
    gait: Gait,
    path,
    times=(),
    criterion: str = DEFAULT_CRITERION,
    stiffness: tuple = DEFAULT_STIFFNESS,
    lateral: bool = True,
    mu: float | None = None,
    friction: float | None = None,
    foot_radius: float = DEFAULT_FOOT_RADIUS,
    split: Split | None = None,
) -> Path:
    """Write the robot and gait as an MJCF file MuJoCo loads as is, and return its path.

    The body rides on a free joint; each leg's six links carry the derivation's ten
    mass elements, its pantograph loop closed by two point constraints; the sliders
    are slide joints x_D_B1..x_D_B4 and z_A_B1..z_A_B4 driven by motors F_D_B1.. and
    F_A_B1..; the feet are spheres foot_B1..foot_B4 of radius ``foot_radius`` [m] with
    the friction coefficient ``friction`` (None: the split's mu, else 0.8); the ground is flat, sloped, banked or
    stepped as the gait says.  One keyframe per time in ``times`` [s] holds the planned
    qpos, qvel and, as ctrl, quadsym's F_D and F_A at that instant under the split
    (``criterion``, ``stiffness``, ``lateral``, ``mu``, or ``split``).  The file
    comments on its contact parameters; docs/model.md, "The robot in MuJoCo", says
    how the engine checks it.  The file is loaded by MuJoCo before it is returned (the
    optional extra ``sim``).
    """
    from quadsym.sim import require_mujoco

    mujoco = require_mujoco("quadsym.export_mjcf")
    text = mjcf_text(robot, gait, times, criterion, stiffness, lateral, mu, friction, foot_radius, split)
    model = mujoco.MjModel.from_xml_string(text)
    check_layout(model)
    path = Path(path)
    path.write_text(text)
    return path


def check_layout(model) -> None:
    """The loaded model's joints and actuators in the order the keyframes were written."""
    import mujoco

    names = [mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, j) for j in range(model.njnt)]
    actuators = [mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_ACTUATOR, a) for a in range(model.nu)]
    if names != ["body", *JOINTS] or actuators != list(ACTUATORS):
        raise AssertionError(f"the MJCF model's joints {names} or actuators {actuators} are out of order")
