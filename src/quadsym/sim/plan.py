"""The planned motion as the engine's coordinates: every joint's position, rate and
acceleration, the body's pose and motion in the world, and the thrusts, at given times.

The world frame has z up against gravity; quadsym's ground frame (x along the walking
direction on the ground, z along its normal) is turned into it by the gait's slope and
bank (``ground_rotation``).  The ground's surface passes through the world origin, and
the body's centre C stands h + z_b above it plus the feet's radius: the foot spheres'
centres are quadsym's foot points C5, so they touch the ground one radius below them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from quadsym.dynamics.api import Result, solve
from quadsym.dynamics.kinematics import leg_kinematics_grid
from quadsym.dynamics.split import Split
from quadsym.model.gait import Gait
from quadsym.model.ground import Ground
from quadsym.model.robot import LEGS, Robot

# Each leg's joints in the model's tree order (sim/tree.py), with how each follows from
# the sliders and angles: (name, value, rate, acceleration) from a dict of those arrays.
LEG_JOINTS = (
    ("z_A", lambda s: s["z"], lambda s: s["zd"], lambda s: s["zdd"]),
    ("phi", lambda s: s["phi"], lambda s: s["phid"], lambda s: s["phidd"]),
    ("beta", lambda s: s["beta"], lambda s: s["betad"], lambda s: s["betadd"]),
    # bar 1 and bar 3 turn by alpha - beta relative to bar 2, bar 4 back by beta - alpha
    (
        "bar1",
        lambda s: s["alpha"] - s["beta"],
        lambda s: s["alphad"] - s["betad"],
        lambda s: s["alphadd"] - s["betadd"],
    ),
    (
        "bar3",
        lambda s: s["alpha"] - s["beta"],
        lambda s: s["alphad"] - s["betad"],
        lambda s: s["alphadd"] - s["betadd"],
    ),
    (
        "bar4",
        lambda s: s["beta"] - s["alpha"],
        lambda s: s["betad"] - s["alphad"],
        lambda s: s["betadd"] - s["alphadd"],
    ),
    ("x_D", lambda s: s["x"], lambda s: s["xd"], lambda s: s["xdd"]),
)
SLIDER_ROW = {"x": 0, "xd": 1, "xdd": 2, "z": 3, "zd": 4, "zdd": 5}
ACTUATORS = tuple(f"F_{axis}_{leg}" for leg in LEGS for axis in "DA")


def joint_name(joint: str, leg: int) -> str:
    return f"{joint}_{LEGS[leg]}"


JOINTS = tuple(joint_name(joint, leg) for leg in range(4) for joint, *_ in LEG_JOINTS)


def ground_rotation(gait: Gait) -> np.ndarray:
    """(3, 3) the ground frame's axes in the world: Ry(-slope) Rx(bank), so that
    gravity (0, 0, -g) in the world is g (-sin slope, -cos slope sin bank,
    -cos slope cos bank) in the body frame, as the model has it."""
    s, b = gait.slope, gait.bank
    pitch = np.array([[np.cos(s), 0.0, -np.sin(s)], [0.0, 1.0, 0.0], [np.sin(s), 0.0, np.cos(s)]])
    roll = np.array([[1.0, 0.0, 0.0], [0.0, np.cos(b), -np.sin(b)], [0.0, np.sin(b), np.cos(b)]])
    return pitch @ roll


def rotation_quaternion(rotation: np.ndarray) -> np.ndarray:
    """(w, x, y, z) of a proper rotation matrix."""
    w = np.sqrt(max(0.0, 1.0 + np.trace(rotation))) / 2
    x = np.copysign(
        np.sqrt(max(0.0, 1.0 + rotation[0, 0] - rotation[1, 1] - rotation[2, 2])) / 2, rotation[2, 1] - rotation[1, 2]
    )
    y = np.copysign(
        np.sqrt(max(0.0, 1.0 - rotation[0, 0] + rotation[1, 1] - rotation[2, 2])) / 2, rotation[0, 2] - rotation[2, 0]
    )
    z = np.copysign(
        np.sqrt(max(0.0, 1.0 - rotation[0, 0] - rotation[1, 1] + rotation[2, 2])) / 2, rotation[1, 0] - rotation[0, 1]
    )
    return np.array([w, x, y, z])


@dataclass(frozen=True)
class Plan:
    """The planned motion at the times t, in the engine's terms (world frame)."""

    t: np.ndarray
    result: Result  # quadsym's forces and motion at t, under the split
    rotation: np.ndarray  # (3, 3) ground frame -> world
    body_position: np.ndarray  # (3, n) C in the world [m]
    body_velocity: np.ndarray  # (3, n) [m/s]
    body_acceleration: np.ndarray  # (3, n) [m/s^2]
    joint_position: dict  # joint name -> (n,) [m or rad]
    joint_rate: dict
    joint_acceleration: dict
    ctrl: dict  # actuator name -> (n,) the thrust [N]

    @property
    def quaternion(self) -> np.ndarray:
        """(w, x, y, z) of the body's attitude: the ground frame's, at every time."""
        return rotation_quaternion(self.rotation)

    def qpos(self, i: int, order=JOINTS) -> np.ndarray:
        """The free joint's 7 coordinates, then the joints in ``order``, at time index i."""
        return np.concatenate([self.body_position[:, i], self.quaternion, [self.joint_position[j][i] for j in order]])

    def qvel(self, i: int, order=JOINTS) -> np.ndarray:
        """The free joint's 6 rates (linear in the world, angular in the body: zero), then the joints'."""
        return np.concatenate([self.body_velocity[:, i], np.zeros(3), [self.joint_rate[j][i] for j in order]])

    def controls(self, i: int, order=ACTUATORS) -> np.ndarray:
        return np.array([self.ctrl[name][i] for name in order])


def plan(robot: Robot, gait: Gait, t, split: Split, foot_radius: float) -> Plan:
    """The planned motion at the times ``t`` [s] under the friction split ``split``."""
    t = np.atleast_1d(np.asarray(t, dtype=np.float64))
    result = solve(robot, gait, t, split=split)
    sliders = result.sliders  # (4, 6, n)
    kinematics = leg_kinematics_grid(robot, np.ascontiguousarray(sliders.transpose(2, 0, 1)))
    positions, rates, accelerations = {}, {}, {}
    for leg in range(4):
        values = {name: sliders[leg, row] for name, row in SLIDER_ROW.items()}
        values.update({name: kinematics[name][leg] for name in ("phi", "alpha", "beta")})
        values.update({name: kinematics[name][leg] for name in ("phid", "alphad", "betad")})
        values.update({name: kinematics[name][leg] for name in ("phidd", "alphadd", "betadd")})
        for joint, value, rate, acceleration in LEG_JOINTS:
            name = joint_name(joint, leg)
            positions[name], rates[name], accelerations[name] = value(values), rate(values), acceleration(values)
    travel = gait.v * t + 0.5 * gait.a * t * t
    speed = gait.v + gait.a * t
    ground = gait.ground if gait.ground is not None else Ground()
    height, height_slope, height_curvature = ground.body_height(travel, robot)
    local_position = np.stack([travel, np.zeros_like(t), robot.h + foot_radius + height])
    local_velocity = np.stack([speed, np.zeros_like(t), height_slope * speed])
    local_acceleration = np.stack(
        [np.full_like(t, gait.a), np.zeros_like(t), height_curvature * speed * speed + height_slope * gait.a]
    )
    rotation = ground_rotation(gait)
    ctrl = {}
    for leg, name in enumerate(LEGS):
        ctrl[f"F_D_{name}"] = result.F_D[leg]
        ctrl[f"F_A_{name}"] = result.F_A[leg]
    return Plan(
        t=t,
        result=result,
        rotation=rotation,
        body_position=rotation @ local_position,
        body_velocity=rotation @ local_velocity,
        body_acceleration=rotation @ local_acceleration,
        joint_position=positions,
        joint_rate=rates,
        joint_acceleration=accelerations,
        ctrl=ctrl,
    )
