"""What ``quadsym simulate`` shows: the MuJoCo run against the plan as a figure, and an
animation from MuJoCo's own renderer (headless OpenGL: EGL or OSMesa)."""

from __future__ import annotations

import io
import math

import numpy as np

from quadsym.model.robot import LEGS
from quadsym.present.plots import _title, plt

GIF_SIZE = (640, 400)  # width, height [px]
MAX_FRAMES = 2000


def simulation_figure(simulation, subtitle: str = ""):
    """Five panels over time: the body's deviation from its plan, its turn, each foot's
    contact normal force and friction along the walk (MuJoCo, and quadsym's N and F
    dashed), and the PD's forces."""
    t = simulation.t
    figure, (deviation, turn, normal, friction, feedback) = plt.subplots(5, 1, figsize=(9, 13), sharex=True)
    for axis, label in enumerate("xyz"):
        deviation.plot(t, 1e3 * simulation.position_error[axis], label=f"{label}", lw=1)
    deviation.set_ylabel("body - plan [mm]")
    deviation.legend(loc="upper left", ncol=3, fontsize=8)
    for axis, label in enumerate(("roll", "pitch", "yaw")):
        turn.plot(t, np.degrees(simulation.attitude_error[axis]), label=label, lw=1)
    turn.set_ylabel("body turn from plan [deg]")
    turn.legend(loc="upper left", ncol=3, fontsize=8)
    for leg, name in enumerate(LEGS):
        (line,) = normal.plot(t, simulation.normal[leg], lw=1, label=f"{name} MuJoCo")
        normal.plot(t, simulation.planned_normal[leg], lw=1, ls="--", color=line.get_color())
    normal.set_ylabel("contact normal force [N]\n(dashed: quadsym's N)")
    normal.legend(loc="upper left", ncol=4, fontsize=8)
    for leg, name in enumerate(LEGS):
        (line,) = friction.plot(t, simulation.friction[leg], lw=1, label=f"{name} MuJoCo")
        friction.plot(t, simulation.planned_friction[leg], lw=1, ls="--", color=line.get_color())
    friction.set_ylabel("friction along x [N]\n(dashed: quadsym's F)")
    for index, name in enumerate(simulation.actuators):
        feedback.plot(t, simulation.feedback[index], lw=0.8, label=name)
    feedback.set_ylabel("PD force [N]")
    feedback.set_xlabel("t [s]")
    feedback.legend(loc="upper left", ncol=4, fontsize=7)
    mode = "feed-forward + PD" if simulation.use_feedforward else "PD alone"
    heading = (
        f"MuJoCo walk, {mode}: body within {1e3 * simulation.largest_deviation:.3g} mm, "
        f"PD at most {simulation.feedback_share:.1%} of the peak thrust"
    )
    _title(deviation, heading, subtitle)
    figure.tight_layout()
    return figure


def render_gif(simulation, fps: float = 10.0) -> bytes:
    """The run as a GIF from MuJoCo's renderer, a camera following the body; raises
    RuntimeError (one line) where no headless OpenGL is available."""
    import mujoco
    from PIL import Image

    model = mujoco.MjModel.from_xml_string(simulation.mjcf)
    data = mujoco.MjData(model)
    width, height = GIF_SIZE
    model.vis.global_.offwidth, model.vis.global_.offheight = max(width, 640), max(height, 480)
    try:
        renderer = mujoco.Renderer(model, height=height, width=width)
    except Exception as error:  # no EGL/OSMesa: MuJoCo names what it could not load
        raise RuntimeError(f"no headless OpenGL for MuJoCo's renderer ({' '.join(str(error).split())[:160]})") from None
    camera = mujoco.MjvCamera()
    camera.distance, camera.azimuth, camera.elevation = 2.2, 135.0, -20.0
    step = max(1, int(round(1.0 / (fps * np.median(np.diff(simulation.t))))))
    indices = np.arange(0, simulation.t.size, step)[:MAX_FRAMES]
    images = []
    try:
        for i in indices:
            data.qpos[:] = simulation.qpos[i]
            mujoco.mj_forward(model, data)
            camera.lookat[:] = data.xpos[model.body("body").id]
            renderer.update_scene(data, camera)
            images.append(Image.fromarray(renderer.render()).convert("P", palette=Image.Palette.ADAPTIVE))
    finally:
        renderer.close()
    buffer = io.BytesIO()
    duration = int(round(1000 * step * np.median(np.diff(simulation.t))))
    images[0].save(buffer, format="GIF", save_all=True, append_images=images[1:], duration=duration, loop=0)
    return buffer.getvalue()


def simulation_table(simulation) -> tuple[list, list]:
    """(header, rows) of the run at its recorded times, for a CSV."""
    header = ["t", "dx_mm", "dy_mm", "dz_mm", "roll_deg", "pitch_deg", "yaw_deg"]
    header += [f"N_{leg}_mujoco" for leg in LEGS] + [f"N_{leg}_quadsym" for leg in LEGS]
    header += [f"F_{leg}_mujoco" for leg in LEGS] + [f"F_{leg}_quadsym" for leg in LEGS]
    header += [f"PD_{name}" for name in simulation.actuators]
    columns = [simulation.t, *(1e3 * simulation.position_error), *np.degrees(simulation.attitude_error)]
    columns += [*simulation.normal, *simulation.planned_normal, *simulation.friction, *simulation.planned_friction]
    columns += [*simulation.feedback]
    rows = np.stack(columns, axis=1)
    return header, [[f"{value:.6g}" if math.isfinite(value) else "" for value in row] for row in rows]
