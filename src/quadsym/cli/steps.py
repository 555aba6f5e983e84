"""quadsym steps: a crossing of stepped ground (--step, --stairs or a robot file's
[gait.ground]): the forces over it with the treads drawn, its limit speed, the motors'
work, and the highest single step the gait takes against speed."""

from __future__ import annotations

import dataclasses
import math
import warnings

import numpy as np

from quadsym.cli import options
from quadsym.cli.output import Outputs, command_progress, csv_text, design_subtitle, metadata_lines, number

NAME = "steps"
HELP = "a crossing of steps or stairs: forces over it, its limit speed and work, the highest step against speed"
EXAMPLES = """examples:
  quadsym steps --step 1.55:0.03 --duty 0.85 --swing-z septic --clearance 0.08
  quadsym steps --stairs 0.02,0.3,5 --duty 0.85 --swing-z septic --clearance 0.08 --speeds 0.05:0.2:4"""
STEPS = True
# Points of the crossing's force curves, and at most this many speeds (--speeds): the
# limit step at one speed takes a few seconds.
CROSSING_POINTS = 8001
MAX_SPEEDS = 50


def add_arguments(parser) -> None:
    parser.add_argument(
        "--speeds",
        default="",
        metavar="START:STOP:COUNT",
        help="speeds of the limit step against speed [m/s], an inclusive range or a,b,c "
        "(default: 5 speeds from a fifth of the crossing's limit speed to it)",
    )
    parser.add_argument(
        "--no-progress", action="store_true", help="no progress bar (none either where stderr is not a terminal)"
    )
    options.add_title_option(parser)


def run(args):
    import quadsym
    from quadsym.present import plots
    from quadsym.studies.crossing import crossing_span

    robot, gait, source = options.robot_and_gait(args)
    if not gait.stepped:
        raise ValueError("quadsym steps needs stepped ground: --step X:RISE, --stairs RISE,TREAD,COUNT[,START]")
    split = options.split_value(args)
    X_start, X_end = crossing_span(robot, gait)
    t = np.linspace(X_start / gait.v, X_end / gait.v, CROSSING_POINTS)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", quadsym.GaitWarning)
        result = quadsym.solve(robot, gait, t, split=split)
    notes = [str(warning.message) for warning in caught if issubclass(warning.category, quadsym.GaitWarning)]
    limit = quadsym.limit_speed(robot, gait, mu=split.mu, criterion=split.criterion, stiffness=split.stiffness)
    best = quadsym.limit_speed(robot, gait, mu=split.mu, any_split=True)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", quadsym.GaitWarning)  # the same gait's warnings, given above
        work = quadsym.energy(robot, gait, split=split)
    speeds = _speeds(args.speeds, limit.v, gait.v)
    directions = ("up", "down")
    bar = command_progress(speeds.size * len(directions), options.progress_wanted(args), "steps", "limit step")
    heights = {direction: [] for direction in directions}
    rows = []
    with bar:
        for speed in speeds:
            at_speed = dataclasses.replace(gait, v=float(speed))
            for direction in directions:
                step = quadsym.limit_step(robot, at_speed, direction=direction, mu=split.mu)
                heights[direction].append(step.rise)
                rows.append([number(speed), direction, number(step.rise), step.reason, step.leg, number(step.t)])
                bar.update()
    metadata = metadata_lines(robot, gait)
    outputs = Outputs()
    outputs.add(
        "steps_limit_step.csv", csv_text(["v [m/s]", "direction", "rise [m]", "reason", "leg", "t [s]"], rows, metadata)
    )
    outputs.add(
        "steps_footholds.csv",
        csv_text(
            ["leg", "t [s]", "X [m]", "Z [m]"],
            [[s.leg, number(s.t), number(s.X), number(s.Z)] for s in result.footholds],
            metadata,
        ),
    )
    subtitle = design_subtitle(robot, gait)
    outputs.add_figure(plots.crossing_figure(result, subtitle), "steps_crossing", not args.no_title)
    outputs.add_figure(plots.limit_step_figure(speeds, heights, subtitle), "steps_limit_step", not args.no_title)
    lowest = min((swing.clearance for swing in result.swing_clearance), default=math.inf)
    summary = [
        f"crossing of {source}: {gait.ground.text}, {len(result.footholds)} footholds, "
        f"body from X = {X_start:.3g} to {X_end:.3g} m",
        f"limit speed over it: {limit.v:.4g} m/s ({limit.reason}); under any split {best.v:.4g} m/s",
        f"motors over the whole periods that cover it ({work.period:.4g} s): net work {work.net_work.sum():.4g} J "
        f"= M g rise {work.lifted_work:.4g} J; positive work {work.positive_work.sum():.4g} J",
        f"peak F_A {np.max(result.F_A):.4g} N, peak |F_D| {np.max(np.abs(result.F_D)):.4g} N, "
        f"lowest swing clearance over a riser {lowest:.3g} m",
        "highest single step at v = "
        + ", ".join(f"{v:.3g}" for v in speeds)
        + " m/s: up "
        + ", ".join(f"{h * 100:.3g}" for h in heights["up"])
        + " cm; down "
        + ", ".join(f"{h * 100:.3g}" for h in heights["down"])
        + " cm",
        *notes,
    ]
    return outputs, summary


def _speeds(text: str, limit: float, speed: float) -> np.ndarray:
    from quadsym.studies.sweep import linspace_axis

    if not text:
        top = limit if 0.0 < limit < math.inf else speed
        return np.linspace(top / 5.0, top * 0.999, 5)
    try:
        values = np.asarray(linspace_axis(text, MAX_SPEEDS), dtype=float)
    except ValueError as exc:
        raise ValueError(f"--speeds: {exc}") from None
    if not np.all(values > 0.0) or not np.all(np.isfinite(values)):
        raise ValueError(f"--speeds must be finite speeds > 0 [m/s], got {text}")
    return values
