"""quadsym energy: cost of transport and peak motor power against speed, for each pair of swing laws."""

from __future__ import annotations

import dataclasses

import numpy as np

from quadsym.cli import options
from quadsym.cli.output import Outputs, csv_text, design_subtitle, metadata_lines, number
from quadsym.model.gait import LAW_FIELDS
from quadsym.model.inputs import short
from quadsym.model.swing import SWING_X_LAWS, SWING_Z_LAWS

NAME = "energy"
HELP = "cost of transport and peak motor power against speed, for each pair of swing laws"
EXAMPLES = """examples:
  quadsym energy                                 cost of transport and peak power, 0.02 to 0.24 m/s
  quadsym energy --v 0.02:0.22:41 --clearance 0.08"""
SPEED_RANGE = True  # --v takes a range of speeds


def add_arguments(parser) -> None:
    options.add_title_option(parser)
    options.add_efficiency_option(parser)


def speeds_option(text: str) -> np.ndarray:
    """--v as speeds > 0, at most MAX_SPEEDS of them."""
    from quadsym.studies.sweep import linspace_axis

    speeds = linspace_axis(text)
    options.at_most("--v", speeds.size, options.MAX_SPEEDS, "speeds; each takes four energy evaluations")
    if speeds.size == 0 or not np.all(speeds > 0):
        raise ValueError(f"--v must give speeds > 0 m/s, got {short(text)}")
    return speeds


# Up to this many speeds the summary lists them all.
LISTED_SPEEDS = 8


def speeds_text(speeds: np.ndarray) -> str:
    """The speeds used, for the summary: listed when few, else their count and range."""
    if speeds.size <= LISTED_SPEEDS:
        return f"at {'speed' if speeds.size == 1 else 'speeds'} {', '.join(f'{v:g}' for v in speeds)} m/s"
    return f"at {speeds.size} speeds from {speeds.min():g} to {speeds.max():g} m/s"


def run(args):
    from quadsym.present import plots

    speeds = speeds_option(args.v)
    args.v = None
    robot, gait, _ = options.robot_and_gait(args)
    if not gait.periodic:
        raise ValueError("quadsym energy is defined at constant speed; leave out --a")
    curves, limits = _curves(args, robot, gait, speeds)
    outputs = Outputs()
    # The figure varies the speed and the swing laws; the subtitle names the rest.
    figure = plots.energy_figure(speeds, curves, limits, design_subtitle(robot, gait, ("v", *LAW_FIELDS)))
    outputs.add_figure(figure, "energy_vs_speed", not args.no_title)
    header = ["v [m/s]"]
    for label in curves:
        tag = label.replace(" x, ", "_").replace(" z", "")
        header += [f"cost_of_transport_{tag} [-]", f"peak_power_{tag} [W]"]
    rows = [[number(v)] + [number(c[j][i]) for c in curves.values() for j in range(2)] for i, v in enumerate(speeds)]
    limit_lines = [f"# limit speed, {label}: {value!r} m/s" for label, value in limits.items()]
    metadata = metadata_lines(robot, gait, criterion=args.criterion, lateral=args.lateral, efficiency=args.efficiency)
    outputs.add("energy_vs_speed.csv", csv_text(header, rows, metadata + limit_lines))
    summary = [f"cost of transport and peak motor power {speeds_text(speeds)} for {len(curves)} pairs of swing laws"]
    summary += [f"limit speed, {label}: {value:.4g} m/s" for label, value in limits.items()]
    return outputs, summary


def _curves(args, robot, gait, speeds) -> tuple[dict, dict]:
    """Per pair of swing laws: (cost of transport, peak power) at each speed, and the limit speed."""
    from quadsym.studies.energy import energy
    from quadsym.studies.limit import limit_speed

    split = options.split_value(args)
    curves, limits = {}, {}
    for swing_x in SWING_X_LAWS:
        for swing_z in SWING_Z_LAWS:
            laws = dataclasses.replace(gait, swing_x=swing_x, swing_z=swing_z)
            label = f"{swing_x} x, {swing_z} z"
            figures = [
                energy(robot, dataclasses.replace(laws, v=float(v)), args.efficiency, split=split) for v in speeds
            ]
            curves[label] = (
                np.array([f.cost_of_transport for f in figures]),
                np.array([f.peak_power.max() for f in figures]),
            )
            limits[label] = limit_speed(robot, laws, lateral=split.lateral, mu=split.mu).v
    return curves, limits
