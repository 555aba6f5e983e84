"""quadsym limit-speed: the exact limit speed, the limiting leg and instant, and the margin curve."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from quadsym.cli import options
from quadsym.cli.output import Outputs, csv_text, json_text, metadata_lines, number
from quadsym.dynamics.split import mu_text
from quadsym.model.gait import schedule

NAME = "limit-speed"
HELP = "the exact limit speed, the limiting leg and instant, the margin curve"
EXAMPLES = """examples:
  quadsym limit-speed                            exact limit speed, printed and in out/limit_speed.json
  quadsym limit-speed --swing-z septic --clearance 0.03
  quadsym limit-speed --set "x_A=[0.07, 0.07, -0.07, -0.07]\""""


def add_arguments(parser) -> None:
    options.add_title_option(parser)


def run(args):
    from quadsym.studies.limit import limit_speed

    robot, gait, _ = options.robot_and_gait(args)
    split = options.split_value(args)  # checked even where the margin curve is not drawn
    limit = limit_speed(robot, gait, lateral=split.lateral, mu=split.mu)
    outputs = Outputs()
    record = {
        "v_max": limit.v,
        "v_max_unbounded": math.isinf(limit.v),
        "leg": limit.leg,
        "t": limit.t,
        "phase": limit.phase,
        "fraction_of_period": limit.fraction,
        "swing_x": gait.swing_x,
        "swing_z": gait.swing_z,
        "clearance": limit.clearance,
        "lateral": args.lateral,
        "mu": split.mu,
        "reason": limit.reason,
        "metadata": [line[2:] for line in metadata_lines(robot, gait, lateral=args.lateral, mu=mu_text(split.mu))],
    }
    summary = [
        f"limit speed v_max = {limit.v:.6g} m/s ({gait.laws_label}, clearance {gait.clearance} m)",
        conditions(robot, gait, split.mu),
    ]
    summary.append(f"limited by {limit.leg or '-'}: {limit.reason}")
    if 0.0 < limit.v < math.inf:
        summary.append(f"at t = {limit.t:.6g} s, phase {limit.phase}, {100 * limit.fraction:.4g} % into the period")
        record["margin_min_N"] = _margin_curve(args, robot, gait, limit, outputs)
    else:
        summary.append("no margin curve: the limit speed is " + ("zero" if limit.v == 0 else "unbounded"))
    outputs.add("limit_speed.json", json_text(record))
    return outputs, summary


def conditions(robot, gait, mu) -> str:
    """The gait and robot the limit is for, in one line: what a reader must know to use it
    (mu None or inf: unbounded friction)."""
    from quadsym.model.robot import Robot

    friction = "unbounded friction" if mu is None or math.isinf(mu) else f"feet of friction mu = {mu:g}"
    mass = f"total mass {robot.total_mass:.4g} kg"
    paper = Robot.paper().total_mass
    if abs(robot.total_mass - paper) > 1e-9 * paper:
        mass += f" ({robot.total_mass - paper:+.4g} kg on the paper's robot)"
    return (
        f"for duty {gait.duty:g}, slope {math.degrees(gait.slope):.4g} deg, bank {math.degrees(gait.bank):.4g} deg, "
        f"{friction}, {mass}"
    )


def _margin_curve(args, robot, gait, limit, outputs) -> float:
    """The smallest normal force over a period at the limit speed, as CSV and a figure; its minimum."""
    from quadsym.dynamics.api import solve
    from quadsym.present import plots

    at_limit = dataclasses.replace(gait, v=limit.v)
    T = schedule(robot, at_limit).T
    t = np.linspace(0.0, 4 * T, 4001)
    # the normal forces depend on lateral friction, not on the criterion
    result = solve(robot, at_limit, t, **options.solve_options(args))
    margin = np.min(np.where(result.support, result.N, np.inf), axis=0)
    rows = [[number(a), number(b)] for a, b in zip(t, margin)]
    outputs.add(
        "margin.csv", csv_text(["t [s]", "min_N [N]"], rows, metadata_lines(robot, at_limit, lateral=args.lateral))
    )
    figure = plots.margin_figure(t, margin, T, limit.v, f"{limit.leg}, {limit.reason}")
    outputs.add_figure(figure, "margin", not args.no_title)
    return float(margin.min())
