"""An animation of the walking machine: side and top views, ground forces, the
support polygon (three or four feet) with the centre of mass, and a time cursor over N(t).

``frames`` computes what is drawn (from the model, nothing else); ``animate``
draws it with matplotlib and writes a GIF (Pillow, which matplotlib brings).

Over stepped ground (``Gait.ground`` with steps) the side view is the world's, X
along the walk and Z up from the flat ground before the first edge, and follows the
body: the treads and risers as a ground profile, every stance's foothold, the body
at its height h + z_b and the legs from the stepped sliders.  The frames then start
at the crossing (``crossing_window``).
"""

from __future__ import annotations

import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from quadsym.dynamics.api import Result, solve
from quadsym.dynamics.kinematics import leg_kinematics_grid, slider_states
from quadsym.generated.leg_dynamics import STATE_X, STATE_Z
from quadsym.model.gait import Gait, schedule
from quadsym.model.ground import Ground
from quadsym.model.robot import LEGS, MASS_FIELDS, Robot, phi_beyond_range

# The ten mass elements in the order of MASS_FIELDS (m1..m10).
ELEMENTS = (
    "bar1_C7_C5",
    "bar2_A_C7",
    "bar3_C8_D",
    "bar4_D_C6",
    "foot_C5",
    "joint_C6",
    "joint_C7",
    "joint_C8",
    "slider_xy_C9",
    "slider_z_C10",
)


@dataclass(frozen=True)
class Frames:
    """Everything drawn, per frame (n frames), body frame, SI units.

    points: joint name -> (3, 4, n) positions of A, D, C5 (the foot), C6, C7, C8;
    centre: (3, n) the whole robot's centre of mass; outside: (4, n) True where a
    leg's phi is outside its mechanical range; result: the forces at the frame times.
    body_height: (n,) the body's height above its flat-ground height z_b [m] (zeros
    on flat ground).  ``world`` places body-frame (x, z) in the world.
    """

    t: np.ndarray
    points: dict
    centre: np.ndarray
    outside: np.ndarray
    result: Result
    body_height: np.ndarray | None = None

    @property
    def stepped(self) -> bool:
        """Over stepped ground: the side view is drawn in the world frame."""
        return self.result.gait.stepped

    @property
    def ground(self) -> Ground | None:
        return self.result.gait.ground

    def world(self, x, z, i) -> tuple:
        """Body-frame (x, z) [m] at frame(s) i in the world: (v t + x, h + z_b + z)."""
        travel = self.result.gait.v * self.t[i]
        lift = self.result.robot.h + self.body_height[i]
        return travel + x, lift + z


# The most frames an animation takes (fps x periods x the gait period tau): about
# 0.1 s and 30 kB of GIF each; 60 fps over 20 periods of a 4 s gait is 4800.
MAX_FRAMES = 10_000


def crossing_window(robot: Robot, gait: Gait) -> tuple[float, int]:
    """(start [s], periods) of a stepped gait's crossing, in whole gait periods: from
    the last period start before a foothold or the body's height blend reaches the
    first edge to the first after the rear feet and the blend have left the last."""
    plan = schedule(robot, gait)
    tau, k, v = plan.tau, plan.laws.ratio, gait.v
    reach = max(
        abs(robot.x_A[leg] + k * (end - robot.x_A[leg]))
        for leg in range(4)
        for end in (plan.laws.rear_end[leg], plan.laws.rear_end[leg] + plan.laws.l)
    )
    reach = max(reach, 0.5 * gait.ground.ramp_length(robot))
    edges = [x for x, rise in gait.ground.steps if rise != 0.0]
    first = np.floor((min(edges) - reach) / v / tau)
    last = np.ceil((max(edges) + reach) / v / tau)
    return float(first * tau), int(max(1, last - first))


def frames(robot: Robot, gait: Gait, fps: float = 12.0, periods: float = 1.0) -> Frames:
    """The animation's frames at ``fps`` frames per second of gait time over ``periods``
    periods: from t = 0, or over stepped ground from the crossing's start
    (``crossing_window``, which gives the periods the whole crossing takes)."""
    if not (isinstance(fps, (int, float)) and 1.0 <= fps <= 60.0):
        raise ValueError(f"fps must be a number from 1 to 60, got {fps!r}")
    if not (isinstance(periods, (int, float)) and 0.0 < periods <= 20.0):
        raise ValueError(f"periods must be a number in (0, 20], got {periods!r}")
    tau = schedule(robot, gait).tau
    count = max(2, int(round(fps * periods * tau)))
    if count > MAX_FRAMES:
        raise ValueError(
            f"fps {fps:g} x periods {periods:g} x the gait period {tau:.4g} s gives {count:,} frames; "
            f"at most {MAX_FRAMES:,}: lower fps or periods"
        )
    start = crossing_window(robot, gait)[0] if gait.stepped else 0.0
    return frames_at(robot, gait, start + np.arange(count) / fps)


def frames_at(robot: Robot, gait: Gait, t: np.ndarray, split: dict | None = None) -> Frames:
    """The frames at the times ``t`` [s], the forces with solve's friction-split options
    ``split``; over stepped ground every joint from the stepped sliders (Result.sliders)."""
    result = solve(robot, gait, t, **(split or {}))
    if gait.stepped:
        states = np.ascontiguousarray(result.sliders.transpose(2, 0, 1))
    else:
        plan = schedule(robot, gait, horizon=float(t.max()))
        states, _, _ = slider_states(plan, t)
    kinematics = leg_kinematics_grid(robot, states)
    hinge_a = np.stack(
        [
            np.repeat(np.array(robot.x_A)[:, None], t.size, 1),
            np.repeat(np.array(robot.y_A)[:, None], t.size, 1),
            states[:, :, STATE_Z].T,
        ]
    )
    hinge_d = np.stack(
        [states[:, :, STATE_X].T, np.repeat(np.array(robot.y_D)[:, None], t.size, 1), np.full((4, t.size), robot.z_D)]
    )
    points = {"A": hinge_a, "D": hinge_d}
    for name, output in (("C5", "foot_C5"), ("C6", "joint_C6"), ("C7", "joint_C7"), ("C8", "joint_C8")):
        points[name] = np.stack([kinematics[f"{output}_p{axis}"] for axis in "xyz"])
    masses = [getattr(robot, name) for name in MASS_FIELDS]
    moment = sum(
        m * np.stack([kinematics[f"{e}_p{axis}"] for axis in "xyz"]).sum(axis=1) for m, e in zip(masses, ELEMENTS)
    )
    centre = moment / robot.total_mass  # the body's centre C is the origin
    # as a solve warns: beyond the robot's range by more than its slack
    beyond = [phi_beyond_range(result.phi[leg], robot.phi_min[leg], robot.phi_max[leg]) for leg in range(4)]
    outside = np.array(beyond) > robot.phi_slack
    body = np.array(result.body_height)
    return Frames(t=t, points=points, centre=centre, outside=outside, result=result, body_height=body)


LEG_COLOURS = ("#1f77b4", "#d62728", "#2ca02c", "#ff7f0e")
# A leg whose phi leaves its range: magenta, far from every leg's colour.
OUT_OF_RANGE = "#ff00ff"
FIGURE_SIZE = (12.0, 7.0)  # inches; the GIF is written at GIF_DPI
GIF_DPI = 80


def draw(frames: Frames, robot: Robot, subtitle: str = ""):
    """The figure and an update function frame index -> artists (matplotlib).

    The side view over the top view, N(t) beside them.  Legs in their colours
    (OUT_OF_RANGE where phi leaves the range), feet in the top view filled when down
    and open while they swing; the legend below the panels and the stability margin
    in the top view's title, clear of the axes.  Over stepped ground the side view is
    the world's and follows the body: the ground profile (gid "ground"), the footholds
    ("footholds") and the body raised by z_b ("body")."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from quadsym.present.plots import fitted

    figure = plt.figure(figsize=FIGURE_SIZE, layout="constrained")
    slope = frames.result.gait.slope  # the side view is drawn with the ground at its slope
    extent = _extent(frames, robot)
    # The views stacked on the left, as tall as their equal-aspect drawings; N(t) on the right.
    heights = (extent[1][1] - extent[1][0], extent[2][1] - extent[2][0])
    grid = figure.add_gridspec(2, 2, width_ratios=(1.5, 1), height_ratios=heights)
    side, top, curve = figure.add_subplot(grid[0, 0]), figure.add_subplot(grid[1, 0]), figure.add_subplot(grid[:, 1])
    body = _views(side, top, extent, robot, slope, frames)
    stepped = frames.stepped
    p, res = frames.points, frames.result

    def place(x, z, i):
        """Body-frame (x, z) at frame(s) i as drawn in the side view."""
        return frames.world(x, z, i) if stepped else tilted(x, z, slope)

    scale = 0.1 / max(1.0, float(np.max(res.N)))  # 0.1 m per largest normal force
    legs, feet, arrows, traces = [], [], [], []
    for leg in range(4):
        colour = LEG_COLOURS[leg]
        legs.append(side.plot([], [], "-o", color=colour, markersize=3, linewidth=2)[0])
        feet.append(top.plot([], [], "o", color=colour, markersize=9, markeredgewidth=2)[0])
        arrows.append(
            side.quiver([0], [0], [0], [0], color=colour, angles="xy", scale_units="xy", scale=1, width=0.006)
        )
        traces.append(side.plot([], [], ":", color=colour, linewidth=1)[0])
    triangle = top.fill([0, 0, 0], [0, 0, 0], color="#2ca02c", alpha=0.15)[0]
    centre = top.plot([], [], "k+", markersize=12, markeredgewidth=2)[0]
    margin_text = top.set_title(" ", fontsize=10)
    for leg in range(4):
        curve.plot(res.t, np.where(res.support[leg], res.N[leg], np.nan), color=LEG_COLOURS[leg])
    curve.set(xlabel="t [s]", ylabel="$N$ [N]", xlim=(res.t[0], res.t[-1]), title="normal forces (support feet)")
    cursor = curve.axvline(res.t[0], color="k", linewidth=1)
    curve.grid(True, color="0.9")
    handles = _legend(stepped)
    figure.legend(handles=handles, loc="outside lower center", ncol=len(handles), fontsize=10, frameon=False)
    if subtitle:
        figure.suptitle(fitted(subtitle, figure, 11, share=0.95), fontsize=11)

    def update(i: int):
        for leg in range(4):
            chain = [p[name][:, leg, i] for name in ("A", "C8", "C7", "C6", "C5", "C6", "D", "C8")]
            legs[leg].set_data(*place(np.array([c[0] for c in chain]), np.array([c[2] for c in chain]), i))
            legs[leg].set_color(OUT_OF_RANGE if frames.outside[leg, i] else LEG_COLOURS[leg])
            foot = p["C5"][:, leg, i]
            down = res.support[leg, i]
            feet[leg].set_data([foot[0]], [foot[1]])
            feet[leg].set_markerfacecolor(LEG_COLOURS[leg] if down else "white")
            arrows[leg].set_offsets(place(foot[0], foot[2], i))
            arrows[leg].set_UVC(
                *tilted(res.F[leg, i] * scale if down else 0.0, res.N[leg, i] * scale if down else 0.0, slope)
            )
            start = i
            while start > 0 and not res.support[leg, start - 1] and not down:
                start -= 1
            trace = slice(start, i + 1) if not down else slice(i, i)
            traces[leg].set_data(*place(p["C5"][0, leg, trace], p["C5"][2, leg, trace], trace))
        support = [leg for leg in POLYGON_ORDER if res.support[leg, i]]
        triangle.set_xy(np.array([[p["C5"][0, leg, i], p["C5"][1, leg, i]] for leg in support]))
        centre.set_data([frames.centre[0, i]], [frames.centre[1, i]])
        margin_text.set_text(f"top view: stability margin {100 * res.stability_margin[i]:.1f} cm, t = {res.t[i]:.2f} s")
        cursor.set_xdata([res.t[i], res.t[i]])
        moving = []
        if stepped:  # the view follows the body, at its height over the treads
            outline, _ = body_outline(robot)
            body.set_xy(np.column_stack(frames.world(outline[0], outline[1], i)))
            travel = res.gait.v * res.t[i]
            side.set_xlim(travel + extent[0][0], travel + extent[0][1])
            moving = [body]
        return [*legs, *feet, *arrows, *traces, triangle, centre, *moving, margin_text, cursor]

    update(0)
    figure.canvas.draw()
    figure.set_layout_engine("none")  # the first frame's layout holds for every frame: nothing jitters
    return figure, update


# The feet around the support polygon (B1 front right, B2 front left, B4, B3): four
# feet down fill it without crossing.
POLYGON_ORDER = (0, 1, 3, 2)


def tilted(x, z, slope: float) -> tuple:
    """Body-frame (x, z) turned by the slope into the side view's level frame: the
    ground rises along x uphill."""
    cosine, sine = np.cos(slope), np.sin(slope)
    return x * cosine - z * sine, x * sine + z * cosine


def ground_profile(ground: Ground, start: float, end: float) -> tuple:
    """(X, Z) [m] of the treads and risers from world X ``start`` to ``end``: a line
    along each tread, straight up or down at each edge with a rise."""
    X, Z = [start], [float(ground.tread_height(start))]
    for edge, rise in ground.steps:
        if rise != 0.0 and start < edge < end:
            X += [edge, edge]
            Z += [Z[-1], float(ground.tread_height(edge))]
    return np.array([*X, end]), np.array([*Z, Z[-1]])


def _extent(frames: Frames, robot: Robot) -> tuple:
    """The views' ranges [m]: x (both views), z (side view from below the ground), y (top
    view).  Over stepped ground the side view's x about the body (it follows the body)
    and its z the world's, over every frame and the treads under them."""
    p = frames.points
    slope = frames.result.gait.slope
    reach = np.abs(p["C5"][0]).max() * 1.15
    width = np.abs(p["C5"][1]).max() * 1.15
    if frames.stepped:
        lift = robot.h + frames.body_height
        top_z = max(float(np.max(p[name][2] + lift)) for name in p) + 0.03
        travel = frames.result.gait.v * frames.t
        _, treads = ground_profile(frames.ground, float(travel.min() - reach), float(travel.max() + reach))
        low = min(float(treads.min()), float(np.min(p["C5"][2] + lift))) - 0.05
        return (-reach, reach), (low, top_z), (-width, width), (-reach, reach)
    top_z = max(float(np.max(p[name][2])) for name in p) + 0.03
    corners = tilted(np.array([-reach, reach, -reach, reach]), np.array([-robot.h - 0.05] * 2 + [top_z] * 2), slope)
    side_x = (min(-reach, corners[0].min()), max(reach, corners[0].max()))
    # both views over the same x range: their heights then set the equal-aspect layout
    return side_x, (float(corners[1].min()), float(corners[1].max())), (-width, width), side_x


def _views(side, top, extent: tuple, robot: Robot, slope: float = 0.0, frames: Frames | None = None):
    """The side and top views' ranges, titles, labels, ground line and body; the side
    view's body patch (which moves over stepped ground)."""
    import matplotlib.pyplot as plt

    if frames is not None and frames.stepped:
        return _stepped_views(side, top, extent, robot, frames)
    x_range, z_range, y_range, top_x = extent
    side.set(xlim=x_range, ylim=z_range, aspect="equal", xlabel="x [m]", ylabel="z [m]")
    frame = "body frame" if slope == 0.0 else f"the ground at {np.degrees(slope):.3g} deg"
    side.set_title(f"side view ({frame}); arrows: ground forces, dotted: the swing foot's path", fontsize=10)
    top.set(xlim=top_x, ylim=y_range, aspect="equal", xlabel="x [m]", ylabel="y [m]")
    ground = tilted(np.array([-10.0, 10.0]), np.array([-robot.h, -robot.h]), slope)
    side.plot(*ground, color="0.5", linewidth=1.0)
    outline, plan = body_outline(robot, slope)
    body = side.add_patch(plt.Polygon(np.column_stack(outline), color="0.85", zorder=0))
    top.add_patch(plt.Polygon(np.column_stack(plan), color="0.85", zorder=0))
    return body


def _stepped_views(side, top, extent: tuple, robot: Robot, frames: Frames):
    """The views over stepped ground: the side view in the world frame (x range about
    the body, moved each frame), the treads and risers under every frame, each stance's
    foothold as a cross in its leg's colour, and the body patch (placed each frame)."""
    import matplotlib.pyplot as plt

    x_range, z_range, y_range, top_x = extent
    side.set(xlim=x_range, ylim=z_range, aspect="equal", xlabel="X [m] (world)", ylabel="Z [m]")
    side.set_title(
        "side view (world, following the body): treads, x footholds, arrows: ground forces, dotted: swing path",
        fontsize=10,
    )
    top.set(xlim=top_x, ylim=y_range, aspect="equal", xlabel="x [m]", ylabel="y [m]")
    travel = frames.result.gait.v * frames.t
    reach = max(abs(x_range[0]), abs(x_range[1]))
    profile = ground_profile(frames.ground, float(travel.min() - reach), float(travel.max() + reach))
    side.plot(*profile, color="0.4", linewidth=1.5, gid="ground")
    stances = frames.result.footholds
    side.scatter(
        [stance.X for stance in stances],
        [stance.Z for stance in stances],
        marker="x",
        s=30,
        c=[LEG_COLOURS[LEGS.index(stance.leg)] for stance in stances],
        linewidths=1.5,
        zorder=3,
        gid="footholds",
    )
    outline, plan = body_outline(robot)
    body = side.add_patch(plt.Polygon(np.column_stack(frames.world(*outline, 0)), color="0.85", zorder=0, gid="body"))
    top.add_patch(plt.Polygon(np.column_stack(plan), color="0.85", zorder=0))
    return body


def body_outline(robot: Robot, slope: float = 0.0) -> tuple:
    """The body as drawn: (x, z) corners in the side view (turned by the slope) and
    (x, y) corners in the top view; a box around the hinges A, 12 cm tall."""
    body_x = max(abs(v) for v in robot.x_A) + 0.05
    body_y = max(abs(v) for v in robot.y_A) - 0.02
    xs = np.array([-body_x, body_x, body_x, -body_x])
    side = tilted(xs, np.array([-0.06, -0.06, 0.06, 0.06]), slope)
    return side, (xs, np.array([-body_y, -body_y, body_y, body_y]))


def _legend(stepped: bool = False) -> list:
    """The figure legend: the legs, the open foot of the swinging leg, the centre of mass,
    the support polygon and the colour of phi out of range (and over stepped ground
    the footholds' cross)."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    handles = [Line2D([], [], marker="o", color=colour, label=leg) for colour, leg in zip(LEG_COLOURS, LEGS)]
    return (
        handles
        + [
            Line2D(
                [],
                [],
                marker="o",
                linestyle="none",
                markerfacecolor="white",
                markeredgecolor="0.3",
                label="open: swinging foot",
            ),
            Line2D(
                [],
                [],
                marker="+",
                linestyle="none",
                color="k",
                markersize=10,
                markeredgewidth=2,
                label="centre of mass",
            ),
            Patch(color="#2ca02c", alpha=0.15, label="support polygon"),
            Line2D([], [], color=OUT_OF_RANGE, linewidth=2, label="φ out of range"),
        ]
        + ([Line2D([], [], marker="x", linestyle="none", color="0.3", label="foothold")] if stepped else [])
    )


def animate(
    robot: Robot,
    gait: Gait,
    fps: float = 12.0,
    periods: float = 1.0,
    subtitle: str = "",
    mp4: bool = False,
    progress=None,
) -> bytes | tuple[bytes, bytes | None]:
    """GIF bytes of the walking machine; with ``mp4=True`` (GIF, MP4 or None when
    ffmpeg is not installed).  ``progress``: None, or called as progress(done, total)
    after each frame written (total: the frames of the GIF and of the MP4)."""
    import shutil

    import matplotlib.pyplot as plt
    from matplotlib.animation import FFMpegWriter, FuncAnimation, PillowWriter

    if progress is not None and not callable(progress):
        raise ValueError(f"progress must be None or a function (done, total), got {type(progress).__name__}")
    data = frames(robot, gait, fps, periods)
    figure, update = draw(data, robot, subtitle)
    animation = FuncAnimation(figure, update, frames=data.t.size, blit=False)
    movies = mp4 and shutil.which("ffmpeg") is not None
    total, written = data.t.size * (2 if movies else 1), 0

    def step(frame: int, frames_of_file: int) -> None:
        nonlocal written
        written += 1
        progress(written, total)

    step = None if progress is None else step
    video = None
    with tempfile.TemporaryDirectory() as scratch:
        path = Path(scratch) / "walk.gif"
        animation.save(path, writer=PillowWriter(fps=fps), dpi=GIF_DPI, progress_callback=step)
        content = path.read_bytes()
        if movies:
            movie = Path(scratch) / "walk.mp4"
            animation.save(movie, writer=FFMpegWriter(fps=fps), dpi=100, progress_callback=step)
            video = movie.read_bytes()
    plt.close(figure)
    return (content, video) if mp4 else content


__all__ = ["Frames", "animate", "crossing_window", "draw", "frames", "frames_at", "ground_profile"]
