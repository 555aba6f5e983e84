"""quadsym simulate: MuJoCo walks the exported robot over whole gait periods, driven by
quadsym's thrusts (feed-forward) plus a PD on the sliders, against the plan."""

from __future__ import annotations

from quadsym.cli import options
from quadsym.cli.output import Outputs, command_progress, csv_text, design_subtitle, metadata_lines

NAME = "simulate"
HELP = "MuJoCo walks the robot under quadsym's thrusts plus a PD: how far the body strays, what the PD adds"
EXAMPLES = """examples:
  quadsym simulate --swing-z septic                   two periods of the paper's robot at 0.12 m/s
  quadsym simulate --swing-z septic --no-feedforward  the PD alone
  quadsym simulate --slope 10 --swing-z septic --v 0.1 --periods 1 --no-animation"""
STEPS = True
LATERAL = True


def add_arguments(parser) -> None:
    from quadsym.sim.simulate import DEFAULT_KD, DEFAULT_KP

    parser.add_argument("--periods", type=float, default=2.0, help="gait periods to simulate (default 2)")
    parser.add_argument(
        "--kp", type=float, default=DEFAULT_KP, help=f"the sliders' PD stiffness [N/m] (default {DEFAULT_KP:g})"
    )
    parser.add_argument(
        "--kd", type=float, default=DEFAULT_KD, help=f"the sliders' PD damping [N s/m] (default {DEFAULT_KD:g})"
    )
    parser.add_argument(
        "--no-feedforward", action="store_true", help="drive the sliders by the PD alone, without quadsym's thrusts"
    )
    parser.add_argument(
        "--friction",
        type=float,
        default=None,
        help="the feet's friction coefficient in MuJoCo (default: --mu, the split's, else 10)",
    )
    parser.add_argument(
        "--no-lateral",
        dest="lateral",
        action="store_false",
        default=None,
        help="thrusts from the split without lateral friction (default: with it)",
    )
    parser.add_argument("--no-animation", action="store_true", help="no GIF from MuJoCo's renderer")
    parser.add_argument("--fps", type=float, default=8.0, help="animation frames per second of gait time (default 8)")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")


def run(args):
    from quadsym.present.simulation import render_gif, simulation_figure, simulation_table
    from quadsym.sim.simulate import simulate

    robot, gait, _ = options.robot_and_gait(args)
    split = options.split_value(args)
    wanted, bar = options.progress_wanted(args), None

    def progress(done: int, total: int) -> None:
        nonlocal bar
        if bar is None:
            bar = command_progress(total, wanted, "simulate", "step")
        bar.n = done
        bar.refresh()

    run_ = simulate(
        robot,
        gait,
        periods=args.periods,
        kp=args.kp,
        kd=args.kd,
        feedforward=not args.no_feedforward,
        friction=args.friction,
        split=split,
        progress=progress,
    )
    if bar is not None:
        bar.close()
    outputs = Outputs()
    subtitle = design_subtitle(robot, gait)
    outputs.add_figure(simulation_figure(run_, subtitle), "simulation")
    header, rows = simulation_table(run_)
    meta = metadata_lines(robot, gait, kp=args.kp, kd=args.kd, feedforward=not args.no_feedforward)
    outputs.add("simulation.csv", csv_text(header, rows, meta))
    outputs.add("simulation.xml", run_.mjcf)
    lines = run_.lines()
    if not args.no_animation:
        try:
            outputs.add("simulation.gif", render_gif(run_, fps=args.fps))
        except RuntimeError as error:
            lines.append(f"no animation: {error}")
    return outputs, lines
