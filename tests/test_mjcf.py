"""The exported MJCF model (quadsym.sim.mjcf, sim/tree.py, sim/plan.py) against the
independent numpy model of tests/reference.py: masses, centres and inertias of every
link at the keyframes' poses, the kinetic energy of the planned motion, the loop's
closure, the ground and the names; and the one-line failures."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

import quadsym
from quadsym.model.gait import gravity_parts, schedule
from quadsym.sim.mjcf import mjcf_text
from quadsym.sim.plan import ACTUATORS, JOINTS
from quadsym.sim.tree import INERTIA_FLOOR, body_box, box_inertia
from tests import reference
from tests.conftest import interior_times

mujoco = pytest.importorskip("mujoco")

SEPTIC = quadsym.Gait(v=0.12, swing_z="septic")
CHANGED = quadsym.Robot.paper().replace(m=70.0, L2=0.5, h=0.16, m1=1.4, d9=(0.1, -0.1, 0.1, -0.1))


def loaded(robot, gait, times, **options):
    model = mujoco.MjModel.from_xml_string(mjcf_text(robot, gait, times, **options))
    return model, mujoco.MjData(model)


def keyframe(model, data, k: int) -> None:
    mujoco.mj_resetDataKeyframe(model, data, k)
    mujoco.mj_forward(model, data)


def test_names_masses_and_friction_are_the_issues(robot):
    model, _ = loaded(robot, SEPTIC, [0.5], friction=0.65)
    joints = [mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, j) for j in range(model.njnt)]
    assert joints == ["body", *JOINTS] and model.jnt_type[0] == mujoco.mjtJoint.mjJNT_FREE
    for leg in quadsym.LEGS:
        assert model.jnt_type[model.joint(f"x_D_{leg}").id] == mujoco.mjtJoint.mjJNT_SLIDE
        assert model.jnt_type[model.joint(f"z_A_{leg}").id] == mujoco.mjtJoint.mjJNT_SLIDE
        assert model.geom_friction[model.geom(f"foot_{leg}").id][0] == 0.65
    actuators = [mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_ACTUATOR, a) for a in range(model.nu)]
    assert actuators == list(ACTUATORS) and actuators[:2] == ["F_D_B1", "F_A_B1"]
    assert mujoco.mj_getTotalmass(model) == pytest.approx(robot.total_mass, rel=1e-14)
    leg_mass = sum(getattr(robot, f"m{i}") for i in range(1, 11))
    for leg in quadsym.LEGS:  # each leg's six links carry its ten elements
        links = [b for b in range(model.nbody) if model.body(b).name.endswith(f"_{leg}")]
        assert len(links) == 6 and sum(model.body_mass[b] for b in links) == pytest.approx(leg_mass, rel=1e-14)


@pytest.mark.parametrize("robot_case", ["paper", "changed"])
def test_every_link_is_where_the_reference_puts_its_elements(robot_case):
    """The whole robot's centre and inertia about C, in MuJoCo at each keyframe's pose,
    against the reference model's ten elements per leg and the body box."""
    robot = quadsym.Robot.paper() if robot_case == "paper" else CHANGED
    T = schedule(robot, SEPTIC).T
    times = interior_times(T, 3, margin=0.05)
    model, data = loaded(robot, SEPTIC, times)
    result = quadsym.solve(robot, SEPTIC, times, lateral=True)
    half = body_box(robot)
    for k in range(times.size):
        keyframe(model, data, k)
        centre = data.xpos[model.body("body").id]
        attitude = data.xmat[model.body("body").id].reshape(3, 3)
        mass, moment, inertia = 0.0, np.zeros(3), np.zeros((3, 3))
        for b in range(1, model.nbody):
            r = attitude.T @ (data.xipos[b] - centre)
            frame = attitude.T @ data.ximat[b].reshape(3, 3)
            own = frame @ np.diag(model.body_inertia[b]) @ frame.T
            mass += model.body_mass[b]
            moment += model.body_mass[b] * r
            inertia += own + model.body_mass[b] * (r @ r * np.eye(3) - np.outer(r, r))
        expected_moment, expected = np.zeros(3), np.diag(box_inertia(robot.m, half)) + 24 * INERTIA_FLOOR * np.eye(3)
        for leg in range(4):
            x_D, z_A = result.sliders[leg, 0, k : k + 1], result.sliders[leg, 3, k : k + 1]
            for position, m, axis, length in reference.leg_points(robot, leg, x_D, z_A)["elements"]:
                p = position[0]
                expected_moment += m * p
                expected += m * (p @ p * np.eye(3) - np.outer(p, p))
                if axis is not None:
                    expected += m * length**2 / 12 * (np.eye(3) - np.outer(axis[0], axis[0]))
        assert mass == pytest.approx(robot.total_mass, rel=1e-14)
        np.testing.assert_allclose(moment, expected_moment, rtol=0, atol=1e-12)
        # the floor sits about each link's own centre, not C: within 24 floors of the sum
        np.testing.assert_allclose(inertia, expected, rtol=0, atol=1e-8)


def test_the_keyframes_close_every_loop_and_hold_the_planned_motion(robot):
    """At each keyframe the pantograph's constraints hold in position and rate, and
    MuJoCo's kinetic energy is the reference model's (finite differences of its own
    geometry under the gait's sliders)."""
    T = schedule(robot, SEPTIC).T
    times = interior_times(T, 3, margin=0.05)
    model, data = loaded(robot, SEPTIC, times)
    model.opt.enableflags |= mujoco.mjtEnableBit.mjENBL_ENERGY
    legs, _ = reference.finite_difference_motion(robot, SEPTIC, times)
    for k in range(times.size):
        keyframe(model, data, k)
        loops = slice(0, data.ne)
        assert data.ne == 4 * 2 * 3 * 16  # four legs, two points, 16 copies each
        assert np.abs(data.efc_pos[loops]).max() < 1e-14 and np.abs(data.efc_vel[loops]).max() < 1e-13
        body_velocity = np.array([SEPTIC.v, 0.0, 0.0])
        kinetic = 0.5 * robot.m * SEPTIC.v**2
        for leg in range(4):
            for element in legs[leg]["elements"]:
                velocity = body_velocity + element.velocity[k]
                kinetic += 0.5 * element.mass * velocity @ velocity
                if element.axis is not None:
                    spin = np.cross(element.axis[k], element.axis_rate[k])
                    kinetic += 0.5 * element.inertia * spin @ spin
        assert data.energy[1] == pytest.approx(kinetic, rel=1e-8)


def test_a_slope_and_a_bank_tilt_the_ground_not_gravity(robot):
    gait = quadsym.Gait(v=0.1, slope=np.radians(8), bank=np.radians(3), swing_z="septic")
    model, data = loaded(robot, gait, [0.4], lateral=True)
    keyframe(model, data, 0)
    assert np.array_equal(model.opt.gravity, [0.0, 0.0, -robot.g])
    attitude = data.xmat[model.body("body").id].reshape(3, 3)
    along_x, down, sideways = gravity_parts(robot.g, gait.slope, gait.bank)
    np.testing.assert_allclose(attitude.T @ model.opt.gravity, [-along_x, sideways, -down], rtol=0, atol=1e-14)
    ground = data.geom_xmat[model.geom("ground").id].reshape(3, 3)
    np.testing.assert_allclose(ground[:, 2], attitude[:, 2], rtol=0, atol=1e-15)  # the body parallel to it
    centre = data.xpos[model.body("body").id]
    assert ground[:, 2] @ centre == pytest.approx(robot.h + 1e-6, abs=1e-15)  # h plus the feet's radius


def test_the_treads_are_the_grounds(robot):
    ground = quadsym.Ground(steps=((1.5, 0.03), (1.9, -0.05), (2.4, 0.04)))
    gait = quadsym.Gait(v=0.1, duty=0.85, swing_z="septic", ground=ground)
    model, data = loaded(robot, gait, [])
    mujoco.mj_forward(model, data)
    treads = [model.geom(f"tread_{j}").id for j in range(4)]
    for j, X in enumerate((0.0, 1.7, 2.1, 3.0)):
        top = data.geom_xpos[treads[j]][2] + model.geom_size[treads[j]][2]
        assert top == pytest.approx(float(ground.tread_height(X)), abs=1e-15)
        lo = data.geom_xpos[treads[j]][0] - model.geom_size[treads[j]][0]
        hi = data.geom_xpos[treads[j]][0] + model.geom_size[treads[j]][0]
        assert lo <= X <= hi
    assert data.geom_xpos[treads[1]][0] - model.geom_size[treads[1]][0] == pytest.approx(1.5, abs=1e-14)


def test_bad_options_are_refused_by_name(robot):
    for options, words in (
        ({"friction": 0.0}, "friction must be in (0, 10]"),
        ({"foot_radius": 0.2}, "foot_radius must be in"),
        ({"times": [0.5, float("nan")]}, "times must be finite"),
    ):
        with pytest.raises(ValueError, match=words.replace("(", r"\(").replace(")", r"\)").replace("[", r"\[")):
            mjcf_text(robot, SEPTIC, **options)


def test_export_writes_a_file_mujoco_loads(robot, tmp_path):
    path = quadsym.export_mjcf(robot, SEPTIC, tmp_path / "walker.xml", times=[0.5, 2.5])
    model = mujoco.MjModel.from_xml_path(str(path))
    assert model.nkey == 2 and model.key_time[1] == 2.5
    result = quadsym.solve(robot, SEPTIC, [0.5, 2.5], lateral=True)
    np.testing.assert_array_equal(model.key_ctrl[1][0::2], result.F_D[:, 1])
    np.testing.assert_array_equal(model.key_ctrl[1][1::2], result.F_A[:, 1])
    text = path.read_text()
    assert "solimp 0.9999 0.9999 0.001" in text and "uniform box" in text  # the file says why


SCRIPT = """
import sys
sys.modules["mujoco"] = None  # as if the extra were not installed
import quadsym
from quadsym.cli import main
try:
    quadsym.export_mjcf(quadsym.Robot.paper(), quadsym.Gait(), "{path}")
except ImportError as error:
    print("API:", error)
sys.exit(main(["{command}", *{arguments}]))
"""


@pytest.mark.parametrize(
    "command, arguments", [("export", ["--mjcf", "walker.xml"]), ("simulate", ["--no-animation", "--periods", "0.1"])]
)
def test_without_the_extra_one_line_names_it(tmp_path, command, arguments):
    script = SCRIPT.format(path=tmp_path / "walker.xml", command=command, arguments=arguments)
    run = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, cwd=tmp_path, timeout=600)
    assert run.returncode == 2, run.stderr
    assert "API: quadsym.export_mjcf needs the MuJoCo physics engine, the optional extra 'sim'" in run.stdout
    errors = [line for line in run.stderr.splitlines() if line.startswith("quadsym: error")]
    assert len(errors) == 1 and "pip install 'quadsym[sim]'" in errors[0], run.stderr
    assert not (tmp_path / "walker.xml").exists()


def test_the_engines_feet_take_the_splits_mu(robot):
    """Rubber feet in one option: the split's mu is the engine's friction unless --friction says otherwise."""
    for options, expected in (({}, 0.8), ({"mu": 0.6}, 0.6), ({"mu": 0.6, "friction": 0.7}, 0.7)):
        model, _ = loaded(robot, SEPTIC, [0.5], **options)
        assert model.geom_friction[model.geom("foot_B3").id][0] == expected
