"""The engine's check: MuJoCo, given quadsym's planned state and thrusts at an instant,
reproduces quadsym's dynamics there.

Two measurements at every keyframe of an exported model:

- **MuJoCo's forward dynamics** (``mj_forward``, soft contacts and constraints): the
  body's acceleration against the plan's, each foot's contact normal force against
  quadsym's N, the feet against ``Result.foot``, the model's mass against the robot's.
  Given the thrusts each leg's two equations fix its foot's N and F, so the engine's
  split of the load has to be quadsym's.
- **MuJoCo's equations of motion, rigid**: quadsym's planned accelerations and ground
  forces, put into the engine's own mass matrix, bias forces and Jacobians, balance the
  thrusts with some set of loop forces.  The residual is what is left (least squares
  over the loop forces); it measures the model, free of the engine's contact softness.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from quadsym.dynamics.split import DEFAULT_CRITERION, DEFAULT_STIFFNESS, Split
from quadsym.model.gait import Gait
from quadsym.model.robot import LEGS, Robot
from quadsym.sim import require_mujoco
from quadsym.sim.mjcf import DEFAULT_FOOT_RADIUS, feet_friction, mjcf_text
from quadsym.sim.plan import JOINTS, plan

# The feet's friction in the engine for a split without mu (unbounded friction).
CHECK_FRICTION = 10.0


@dataclass(frozen=True)
class EngineCheck:
    """The engine's answers at the times t, against quadsym's (arrays over t)."""

    t: np.ndarray
    weight: float  # the robot's weight M g [N]
    total_mass: float  # MuJoCo's total mass [kg]
    robot_mass: float  # quadsym's [kg]
    body_acceleration: np.ndarray  # (3, n) MuJoCo's, world frame [m/s^2]
    planned_acceleration: np.ndarray  # (3, n) the plan's [m/s^2]
    body_angular_acceleration: np.ndarray  # (3, n) MuJoCo's, body frame [rad/s^2] (the plan's is zero)
    slider_acceleration_error: np.ndarray  # (n,) largest |MuJoCo's - plan's| over the eight sliders [m/s^2]
    normal: np.ndarray  # (4, n) MuJoCo's contact normal force per foot [N]
    planned_normal: np.ndarray  # (4, n) quadsym's N [N]
    lateral: np.ndarray  # (4, n) MuJoCo's friction across the walking direction [N]
    friction: np.ndarray  # (4, n) MuJoCo's friction along it [N]
    planned_friction: np.ndarray  # (4, n) quadsym's F [N]
    foot_error: np.ndarray  # (n,) largest |foot - Result.foot| over the feet [m]
    support: np.ndarray  # (4, n) quadsym's support feet
    contacts: np.ndarray  # (4, n) feet that touch the ground in MuJoCo
    equation_residual: np.ndarray  # (n,) MuJoCo's rigid equations at quadsym's plan [N or N m]

    @property
    def acceleration_error(self) -> np.ndarray:
        """(n,) |MuJoCo's body acceleration - the plan's| / g."""
        return np.linalg.norm(self.body_acceleration - self.planned_acceleration, axis=0) / (
            self.weight / self.robot_mass
        )

    @property
    def normal_error(self) -> np.ndarray:
        """(n,) the largest |MuJoCo's N - quadsym's| over the feet, as a fraction of the weight."""
        return np.abs(self.normal - self.planned_normal).max(axis=0) / self.weight

    def lines(self) -> list[str]:
        """The check in a few lines of text."""
        return [
            f"total mass: MuJoCo {self.total_mass:.6f} kg, quadsym {self.robot_mass:.6f} kg",
            f"body acceleration: at most {self.acceleration_error.max():.2e} g from the plan's",
            f"contact normal forces: at most {self.normal_error.max():.3%} of the weight from quadsym's N",
            f"feet: at most {self.foot_error.max():.1e} m from quadsym's foot points",
            f"MuJoCo's rigid equations at quadsym's plan: residual at most {self.equation_residual.max():.1e} N",
            "feet down agree with quadsym's support at every keyframe"
            if np.array_equal(self.support, self.contacts)
            else "feet down DIFFER from quadsym's support at some keyframes",
        ]


def engine_check(
    robot: Robot,
    gait: Gait,
    times,
    criterion: str = DEFAULT_CRITERION,
    stiffness: tuple = DEFAULT_STIFFNESS,
    lateral: bool = True,
    mu: float | None = None,
    friction: float | None = None,
    foot_radius: float = DEFAULT_FOOT_RADIUS,
    split: Split | None = None,
) -> EngineCheck:
    """MuJoCo's forward dynamics at the planned states of ``times`` [s] (see the module).

    ``friction`` is the feet's coefficient in the engine; None takes the split's mu, and
    without one 10, since quadsym's split then takes whatever friction it needs."""
    mujoco = require_mujoco("the engine's check")
    split = split if split is not None else Split(criterion, stiffness, lateral, mu)
    friction = feet_friction(friction, split, CHECK_FRICTION)
    times = np.atleast_1d(np.asarray(times, dtype=np.float64)).ravel()
    if times.size == 0:
        raise ValueError("times: give at least one time to check")
    text = mjcf_text(robot, gait, times, friction=friction, foot_radius=foot_radius, split=split)
    model = mujoco.MjModel.from_xml_string(text)
    data = mujoco.MjData(model)
    planned = plan(robot, gait, times, split, foot_radius)
    result = planned.result
    n = times.size
    body = model.body("body").id
    feet = [model.geom(f"foot_{leg}").id for leg in LEGS]
    joint_dofs = np.array([model.jnt_dofadr[model.joint(name).id] for name in JOINTS])
    sliders = [i for i, name in enumerate(JOINTS) if name.startswith(("x_D", "z_A"))]
    fields = {
        name: np.zeros(shape)
        for name, shape in (
            ("body_acceleration", (3, n)),
            ("body_angular_acceleration", (3, n)),
            ("slider_acceleration_error", (n,)),
            ("normal", (4, n)),
            ("lateral", (4, n)),
            ("friction", (4, n)),
            ("foot_error", (n,)),
            ("equation_residual", (n,)),
        )
    }
    contacts = np.zeros((4, n), dtype=bool)
    for k in range(n):
        mujoco.mj_resetDataKeyframe(model, data, k)
        mujoco.mj_forward(model, data)
        fields["body_acceleration"][:, k] = data.qacc[:3]
        fields["body_angular_acceleration"][:, k] = data.qacc[3:6]
        planned_joints = np.array([planned.joint_acceleration[name][k] for name in JOINTS])
        fields["slider_acceleration_error"][k] = np.abs(data.qacc[joint_dofs] - planned_joints)[sliders].max()
        attitude = data.xmat[body].reshape(3, 3)
        for leg, geom in enumerate(feet):
            foot = attitude.T @ (data.geom_xpos[geom] - data.xpos[body])
            fields["foot_error"][k] = max(fields["foot_error"][k], np.abs(foot - result.foot[:, leg, k]).max())
        for c in range(data.ncon):
            contact = data.contact[c]
            leg = feet.index(contact.geom1) if contact.geom1 in feet else feet.index(contact.geom2)
            if contact.exclude != 0 or contact.efc_address < 0:
                continue  # counted but not acting
            wrench = np.zeros(6)
            mujoco.mj_contactForce(model, data, c, wrench)
            frame = contact.frame.reshape(3, 3)  # rows: normal, two tangents, in the world
            force = frame.T @ wrench[:3]  # on geom2 ... from geom1: the ground pushes the foot
            if contact.geom1 in feet:
                force = -force
            local = planned.rotation.T @ force  # in the ground frame: (F, F_y, N)
            fields["friction"][leg, k] += local[0]
            fields["lateral"][leg, k] += local[1]
            fields["normal"][leg, k] += local[2]
            contacts[leg, k] = True
        fields["equation_residual"][k] = rigid_residual(mujoco, model, data, planned, k, feet, joint_dofs)
    return EngineCheck(
        t=times,
        weight=robot.total_mass * robot.g,
        total_mass=float(mujoco.mj_getTotalmass(model)),
        robot_mass=robot.total_mass,
        planned_acceleration=planned.body_acceleration,
        planned_normal=np.where(result.support, result.N, 0.0),
        planned_friction=np.where(result.support, result.F, 0.0),
        support=np.array(result.support),
        contacts=contacts,
        **fields,
    )


def rigid_residual(mujoco, model, data, planned, k: int, feet: list, joint_dofs: np.ndarray) -> float:
    """max |M qacc + bias - thrusts - J_feet' f - J_loops' lambda| at quadsym's planned
    accelerations qacc and ground forces f, least squares over the loop forces lambda."""
    result = planned.result
    qacc = np.zeros(model.nv)
    qacc[:3] = planned.body_acceleration[:, k]
    qacc[joint_dofs] = [planned.joint_acceleration[name][k] for name in JOINTS]
    mass_matrix = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, mass_matrix)
    imbalance = mass_matrix @ qacc + data.qfrc_bias - data.qfrc_actuator
    for leg, geom in enumerate(feet):
        if not result.support[leg, k]:
            continue
        jacobian = np.zeros((3, model.nv))
        mujoco.mj_jacGeom(model, data, jacobian, None, geom)
        ground_force = planned.rotation @ np.array([result.F[leg, k], result.F_y[leg, k], result.N[leg, k]])
        imbalance -= jacobian.T @ ground_force
    loops = data.efc_J.reshape(data.nefc, model.nv)[: data.ne] if data.nefc else np.zeros((0, model.nv))
    forces, *_ = np.linalg.lstsq(loops.T, imbalance, rcond=None)
    return float(np.abs(imbalance - loops.T @ forces).max())
