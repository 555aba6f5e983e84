"""MuJoCo forward in time: the exported robot walked by quadsym's thrusts (feed-forward)
plus a PD on each slider's position and rate, against the plan.

    F = F_plan + kp (q_plan - q) + kd (q'_plan - q')     for each of the eight sliders

The engine starts at the planned state and is never reset: the body is held only by its
feet, so its deviation from the planned path measures how well the plan's thrusts walk
the machine.  Without the feed-forward the PD alone must supply every thrust.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from quadsym.dynamics.split import DEFAULT_CRITERION, DEFAULT_STIFFNESS, Split
from quadsym.model.gait import Gait, schedule
from quadsym.model.robot import LEGS, Robot
from quadsym.sim import require_mujoco
from quadsym.sim.check import CHECK_FRICTION
from quadsym.sim.mjcf import DEFAULT_FOOT_RADIUS, TIMESTEP, feet_friction, mjcf_text
from quadsym.sim.plan import ACTUATORS, plan

# Default gains of the slider PD.  About the load a support slider carries (a third of
# the robot's mass, 31 kg), kp puts the loop at 98 rad/s (16 Hz), a twentieth of the
# time step's 2000 /s, and kd damps it at 0.82 of critical.  A 1 mm error asks 300 N, a
# third of the weight; the pantograph turns a slider's error into k = 4 times as much
# at the foot, so the body's own error is what the gains bound.
DEFAULT_KP = 3e5  # [N/m]
DEFAULT_KD = 5e3  # [N s/m]
MAX_STEPS = 2_000_000
RECORD_EVERY = 10  # record every 10th step (200 per second)
# A jump of quadsym's N: a change of 2 % of the weight between records.  The soft
# contacts take the new load in a few time constants (2 ms); the comparison of N skips
# SETTLING either side of a jump.
JUMP = 0.02
SETTLING = 0.05  # [s]
FORCE_WINDOW = 0.05  # [s] the span a recorded contact force is the mean over


@dataclass(frozen=True)
class Simulation:
    """A MuJoCo run against the plan, recorded at the times t (arrays over t).

    position_error: (3, n) the body's C minus the plan's, world frame [m];
    attitude_error: (3, n) the body's rotation from the plan's attitude, as a rotation
    vector in the body frame (roll, pitch, yaw) [rad]; normal, friction, lateral: (4, n)
    MuJoCo's contact forces per foot in the ground frame [N]; planned_normal,
    planned_friction: quadsym's N and F (zero for a swing foot); thrust: (8, n) the
    actuator forces applied, actuators ACTUATORS order [N]; planned_thrust: (8, n) the
    plan's thrusts; feedforward: the part of them fed forward (all, or none without the
    feed-forward); feedback = thrust - feedforward, the PD's.
    """

    t: np.ndarray
    robot: Robot
    gait: Gait
    split: Split
    kp: float
    kd: float
    use_feedforward: bool
    position_error: np.ndarray
    attitude_error: np.ndarray
    normal: np.ndarray
    friction: np.ndarray
    lateral: np.ndarray
    planned_normal: np.ndarray
    planned_friction: np.ndarray
    thrust: np.ndarray
    planned_thrust: np.ndarray
    foot_position: np.ndarray  # (3, 4, n) the feet's centres in the ground frame [m]
    support: np.ndarray  # (4, n) quadsym's support feet
    fell: bool  # the body dropped below half its height, or the engine went unstable
    mjcf: str  # the model simulated
    actuators: tuple  # the thrusts' names, in the order of thrust's rows
    qpos: np.ndarray  # (n, nq) its coordinates at t, for the renderer

    @property
    def feedforward(self) -> np.ndarray:
        return self.planned_thrust if self.use_feedforward else np.zeros_like(self.planned_thrust)

    @property
    def feedback(self) -> np.ndarray:
        return self.thrust - self.feedforward

    @property
    def largest_deviation(self) -> float:
        """The body's largest distance from its planned path [m]."""
        return float(np.linalg.norm(self.position_error, axis=0).max())

    @property
    def largest_turn(self) -> float:
        """The body's largest rotation from its planned attitude [rad]."""
        return float(np.linalg.norm(self.attitude_error, axis=0).max())

    @property
    def foot_slip(self) -> float:
        """The largest distance a support foot slides along the ground during a stance,
        from SETTLING after its touch-down to SETTLING before its lift-off [m]."""
        slip = 0.0
        for leg in range(4):
            down = self.support[leg]
            edges = np.flatnonzero(np.diff(np.concatenate([[False], down, [False]]).astype(np.int8)))
            for start, end in zip(edges[0::2], edges[1::2]):
                inside = (self.t[start:end] - self.t[start] >= SETTLING) & (
                    self.t[end - 1] - self.t[start:end] >= SETTLING
                )
                path = self.foot_position[:2, leg, start:end][:, inside]
                if path.shape[1] > 1:
                    slip = max(slip, float(np.linalg.norm(path - path[:, :1], axis=0).max()))
        return slip

    @property
    def feedback_share(self) -> float:
        """The PD's largest force as a fraction of the largest planned thrust."""
        return float(np.abs(self.feedback).max() / np.abs(self.planned_thrust).max())

    @property
    def settled(self) -> np.ndarray:
        """(n,) the times at least SETTLING [s] from every jump of quadsym's N (a touch-down,
        a lift-off, the load passing between diagonals), where a soft contact has taken up
        the new load, and half a FORCE_WINDOW inside the run."""
        weight = self.robot.total_mass * self.robot.g
        jumps = self.t[1:][np.any(np.abs(np.diff(self.planned_normal, axis=1)) > JUMP * weight, axis=0)]
        near = np.zeros(self.t.size, dtype=bool)
        for t in jumps:
            near |= np.abs(self.t - t) < SETTLING
        # a record's mean force needs the whole window inside the run
        near |= (self.t - self.t[0] < FORCE_WINDOW / 2) | (self.t[-1] - self.t < FORCE_WINDOW / 2)
        return ~near

    @property
    def normal_error(self) -> float:
        """The largest |MuJoCo's N - quadsym's| over the feet at the settled times, as a
        fraction of the weight."""
        weight = self.robot.total_mass * self.robot.g
        error = np.abs(self.normal - self.planned_normal).max(axis=0)[self.settled]
        return float(error.max() / weight) if error.size else math.nan

    @property
    def friction_error(self) -> float:
        """The same for the friction along the walk, |MuJoCo's F - quadsym's|."""
        weight = self.robot.total_mass * self.robot.g
        error = np.abs(self.friction - self.planned_friction).max(axis=0)[self.settled]
        return float(error.max() / weight) if error.size else math.nan

    @property
    def pulled_off(self) -> tuple:
        """The legs whose planned support N goes below zero (beyond 1e-9 of the weight): the
        plan itself cannot be walked there, and no engine's foot can pull."""
        floor = -1e-9 * self.robot.total_mass * self.robot.g
        lowest = np.min(np.where(self.support, self.planned_normal, np.inf), axis=1)
        return tuple(LEGS[leg] for leg in range(4) if lowest[leg] < floor)

    def lines(self) -> list[str]:
        mode = "feed-forward plus PD" if self.use_feedforward else "PD alone"
        caveat = []
        if self.pulled_off:
            caveat = [
                f"  the plan itself pulls {', '.join(self.pulled_off)} off the ground (N < 0): the engine's feet "
                "cannot pull, so what follows measures a gait quadsym says cannot be walked"
            ]
        if self.fell:
            fell = f"{mode} (kp {self.kp:g} N/m, kd {self.kd:g} N s/m): the robot FELL at t = {self.t[-1]:.3g} s"
            return [fell, *caveat]
        return [
            f"{mode} (kp {self.kp:g} N/m, kd {self.kd:g} N s/m) over {self.t[-1] - self.t[0]:.3g} s:",
            *caveat,
            f"  the body stays within {1e3 * self.largest_deviation:.3g} mm and "
            f"{math.degrees(self.largest_turn):.3g} deg of its plan, and ends "
            f"{1e3 * np.linalg.norm(self.position_error[:, -1]):.3g} mm from it",
            f"  a support foot slides by at most {1e3 * self.foot_slip:.3g} mm during a stance",
            f"  the PD supplies at most {self.feedback_share:.2%} of the peak thrust "
            f"({np.abs(self.feedback).max():.4g} N of {np.abs(self.planned_thrust).max():.4g} N)",
            f"  contact normal forces within {self.normal_error:.2%} of the weight of quadsym's N, "
            f"{1e3 * SETTLING:g} ms or more from its jumps; friction along the walk within "
            f"{self.friction_error:.2%} of the weight of quadsym's F",
        ]


def simulate(
    robot: Robot,
    gait: Gait,
    periods: float = 2.0,
    kp: float = DEFAULT_KP,
    kd: float = DEFAULT_KD,
    feedforward: bool = True,
    criterion: str = DEFAULT_CRITERION,
    stiffness: tuple = DEFAULT_STIFFNESS,
    lateral: bool = True,
    mu: float | None = None,
    friction: float | None = None,
    split: Split | None = None,
    progress=None,
) -> Simulation:
    """Walk the exported robot in MuJoCo over ``periods`` gait periods from t = 0 (over
    stepped ground, from the start of the crossing) under feed-forward plus PD (see the
    module), and record it against the plan.  ``progress(done, total)`` is called as it
    runs.  The feet's friction coefficient is ``friction``; None takes the split's mu
    (``mu``: a split inside the feet's cones), and without one 10, since quadsym's split
    then takes the friction it needs."""
    mujoco = require_mujoco("quadsym simulate")
    split = split if split is not None else Split(criterion, stiffness, lateral, mu)
    for name, value, low, high in (("periods", periods, 0.01, 100.0), ("kp", kp, 0.0, 1e9), ("kd", kd, 0.0, 1e8)):
        if not (isinstance(value, (int, float)) and low <= value <= high):
            raise ValueError(f"{name} must be in [{low:g}, {high:g}], got {value!r}")
    period = schedule(robot, gait).tau
    start = 0.0
    if gait.stepped:
        from quadsym.present.animation import crossing_window

        start = crossing_window(robot, gait)[0]
    steps = int(round(periods * period / TIMESTEP))
    if steps > MAX_STEPS:
        raise ValueError(
            f"periods {periods:g} x the gait period {period:.4g} s is {steps:,} steps; at most {MAX_STEPS:,}"
        )
    t = start + TIMESTEP * np.arange(steps + 1)
    friction = feet_friction(friction, split, CHECK_FRICTION)
    text = mjcf_text(robot, gait, t[:1], friction=friction, foot_radius=DEFAULT_FOOT_RADIUS, split=split)
    model = mujoco.MjModel.from_xml_string(text)
    data = mujoco.MjData(model)
    planned = plan(robot, gait, t, split, DEFAULT_FOOT_RADIUS)
    result = planned.result
    slider_joints = [f"{'x_D' if axis == 'D' else 'z_A'}_{leg}" for leg in LEGS for axis in "DA"]  # ACTUATORS order
    qpos_index = np.array([model.jnt_qposadr[model.joint(name).id] for name in slider_joints])
    dof_index = np.array([model.jnt_dofadr[model.joint(name).id] for name in slider_joints])
    planned_position = np.stack([planned.joint_position[name] for name in slider_joints])
    planned_rate = np.stack([planned.joint_rate[name] for name in slider_joints])
    planned_thrust = np.stack([planned.ctrl[name] for name in ACTUATORS])
    feet = [model.geom(f"foot_{leg}").id for leg in LEGS]
    body = model.body("body").id
    recorded = np.arange(0, steps + 1, RECORD_EVERY)
    n = recorded.size
    out = {
        "position_error": np.zeros((3, n)),
        "attitude_error": np.zeros((3, n)),
        "normal": np.zeros((4, n)),
        "friction": np.zeros((4, n)),
        "lateral": np.zeros((4, n)),
        "thrust": np.zeros((8, n)),
    }
    qpos = np.zeros((n, model.nq))
    feet_position = np.zeros((3, 4, n))
    mujoco.mj_resetDataKeyframe(model, data, 0)
    mujoco.mj_forward(model, data)
    fell, last = False, n
    floor = 0.5 * robot.h
    step_forces = np.zeros((steps + 1, 3, 4))  # every step's contact forces (F, F_y, N) per foot
    for step in range(steps + 1):
        control = kp * (planned_position[:, step] - data.qpos[qpos_index]) + kd * (
            planned_rate[:, step] - data.qvel[dof_index]
        )
        if feedforward:
            control = control + planned_thrust[:, step]
        data.ctrl[:] = control
        if step % RECORD_EVERY == 0:
            i = step // RECORD_EVERY
            out["thrust"][:, i] = control
            qpos[i] = data.qpos
            feet_position[:, :, i] = planned.rotation.T @ data.geom_xpos[feet].T
            out["position_error"][:, i] = data.xpos[body] - planned.body_position[:, step]
            attitude = planned.rotation.T @ data.xmat[body].reshape(3, 3)
            out["attitude_error"][:, i] = rotation_vector(attitude)
            height = (planned.rotation.T @ (data.xpos[body] - planned.body_position[:, step]))[2]
            if not np.all(np.isfinite(data.qpos)) or height < -floor:
                fell, last = True, i + 1
                break
            if progress is not None:
                progress(step, steps)
        mujoco.mj_step(model, data)
        step_forces[step] = foot_forces(mujoco, model, data, feet, planned.rotation)
    # The stiff contacts chatter: now and then a loaded foot lifts by 1e-8 m for a step
    # and lands the harder a few steps on.  A record is the mean over FORCE_WINDOW about
    # it, which keeps the impulse.
    width = int(round(FORCE_WINDOW / TIMESTEP))
    window = np.ones(width) / width
    for axis, name in enumerate(("friction", "lateral", "normal")):
        for leg in range(4):
            smooth = np.convolve(step_forces[:, axis, leg], window, mode="same")
            out[name][leg] = smooth[recorded]
    keep = slice(0, last)
    rows = recorded[:last]
    return Simulation(
        t=t[rows],
        robot=robot,
        gait=gait,
        split=split,
        kp=float(kp),
        kd=float(kd),
        use_feedforward=bool(feedforward),
        planned_normal=np.where(result.support[:, rows], result.N[:, rows], 0.0),
        planned_friction=np.where(result.support[:, rows], result.F[:, rows], 0.0),
        planned_thrust=planned_thrust[:, rows],
        mjcf=text,
        actuators=ACTUATORS,
        foot_position=feet_position[:, :, keep],
        support=np.array(result.support[:, rows]),
        qpos=qpos[keep],
        fell=fell,
        **{name: value[:, keep] for name, value in out.items()},
    )


def foot_forces(mujoco, model, data, feet, rotation) -> np.ndarray:
    """(3, 4) each foot's contact force in the ground frame (F, F_y, N) after a step."""
    forces = np.zeros((3, 4))
    wrench = np.zeros(6)
    for c in range(data.ncon):
        contact = data.contact[c]
        if contact.efc_address < 0:
            continue
        leg = feet.index(contact.geom1) if contact.geom1 in feet else feet.index(contact.geom2)
        mujoco.mj_contactForce(model, data, c, wrench)
        force = contact.frame.reshape(3, 3).T @ wrench[:3]
        forces[:, leg] += rotation.T @ (-force if contact.geom1 in feet else force)
    return forces


def rotation_vector(rotation: np.ndarray) -> np.ndarray:
    """The axis-angle vector of a rotation matrix (small angles: its skew part)."""
    angle = math.acos(max(-1.0, min(1.0, (np.trace(rotation) - 1) / 2)))
    skew = np.array([rotation[2, 1] - rotation[1, 2], rotation[0, 2] - rotation[2, 0], rotation[1, 0] - rotation[0, 1]])
    if angle < 1e-8:
        return skew / 2
    return skew * angle / (2 * math.sin(angle))
