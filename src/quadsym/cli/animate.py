"""quadsym animate: the walking machine as a GIF (and MP4 with ffmpeg)."""

from __future__ import annotations

from quadsym.cli import options
from quadsym.cli.output import Outputs, command_progress, design_subtitle

NAME = "animate"
HELP = "an animation of the walking machine (GIF): side and top views, forces, support triangle"
EXAMPLES = """examples:
  quadsym animate                                one period of the paper's robot, out/walk.gif
  quadsym animate --swing-z septic --periods 2 --fps 8"""
STEPS = True  # the animation draws a crossing in the world frame


def add_arguments(parser) -> None:
    parser.add_argument("--fps", type=float, default=12.0, help="frames per second of gait time, 1 to 60 (default 12)")
    parser.add_argument(
        "--periods",
        type=float,
        default=1.0,
        help="gait periods to show, up to 20 and 10000 frames in all (default 1)",
    )
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")


def run(args):
    from quadsym.present.animation import animate

    robot, gait, _ = options.robot_and_gait(args)
    outputs = Outputs()
    wanted, bar = options.progress_wanted(args), None

    def progress(done: int, total: int) -> None:
        nonlocal bar
        if bar is None:  # the count is known once writing starts
            bar = command_progress(total, wanted, "animate", "frame")
        bar.update()

    gif, mp4 = animate(robot, gait, args.fps, args.periods, design_subtitle(robot, gait), mp4=True, progress=progress)
    if bar is not None:
        bar.close()
    outputs.add("walk.gif", gif)
    if mp4 is not None:
        outputs.add("walk.mp4", mp4)
    note = "" if mp4 is not None else " (no MP4: ffmpeg is not installed)"
    return outputs, [f"animated {args.periods:g} period(s) at {args.fps:g} frames per second{note}"]
