"""quadsym solve: forces, foot positions and leg angles over a time grid, as CSV, NPZ or JSON."""

from __future__ import annotations

import io
import math

import numpy as np

from quadsym.cli import options
from quadsym.cli.output import Outputs, cell, csv_text, json_text, metadata_lines
from quadsym.dynamics.split import mu_text
from quadsym.model.gait import schedule
from quadsym.model.ground import edge_distance
from quadsym.model.robot import LEGS, phi_beyond_range

NAME = "solve"
HELP = "forces, foot positions and leg angles over a time grid"
EXAMPLES = """examples:
  quadsym solve                                  one period of the paper's robot, CSV in out/solve.csv
  quadsym solve --t0 0 --t1 16 --n 3201 --format npz
  quadsym solve --robot my_robot.toml --v 0.1 --format json
  quadsym solve --stairs 0.02,0.3,5,1.55 --swing-z septic --clearance 0.08 --t1 48 --n 9601
                                                 over five stairs; also footholds.csv and swing_clearance.csv"""
ACCELERATING = True  # the one command that takes --a
STEPS = True  # takes stepped ground: forces, footholds and swing clearances over a crossing

# Units of the columns, by column name without the leg.
UNITS = {
    "t": "s",
    "stability_margin": "m",
    "min_normal": "N",
    "N": "N",
    "F": "N",
    "F_y": "N",
    "F_D": "N",
    "F_A": "N",
    "foot_x": "m",
    "foot_y": "m",
    "foot_z": "m",
    "xd": "m/s",
    "zd": "m/s",
    "P_D": "W",
    "P_A": "W",
    "phi": "deg",
    "alpha": "deg",
    "beta": "deg",
    "body_height": "m",
}
# Stepped ground: the files beside solve.* with every stance and every swing.
FOOTHOLD_COLUMNS = ("leg", "t [s]", "X [m]", "Z [m]", "edge_distance [m]")
SWING_COLUMNS = ("leg", "t_lift [s]", "t_land [s]", "clearance [m]", "t_lowest [s]", "X_lowest [m]")


def add_arguments(parser) -> None:
    parser.add_argument("--t0", type=float, default=0.0, help="first time [s] (default 0)")
    parser.add_argument("--t1", type=float, default=None, help="last time [s] (default: one period)")
    parser.add_argument(
        "--n", type=int, default=801, help=f"number of time points, at most {options.MAX_TIME_POINTS} (default 801)"
    )
    parser.add_argument("--format", choices=("csv", "npz", "json"), default="csv", help="output format (default csv)")


def with_unit(name: str) -> str:
    """'N_B1' -> 'N_B1 [N]' (columns without a unit keep their name)."""
    base = name.rsplit("_B", 1)[0] if name[-3:-1] == "_B" else name
    unit = UNITS.get(base, "")
    return f"{name} [{unit}]" if unit else name


def time_grid(args, tau: float) -> tuple[np.ndarray, float]:
    """(the times of --t0, --t1 and --n, the last time asked for: one period by default), checked."""
    t1 = tau if args.t1 is None else args.t1
    if args.n < 1:
        raise ValueError(f"--n must be at least 1 time point, got {args.n}")
    options.at_most("--n", args.n, options.MAX_TIME_POINTS, "time points; split a longer grid into several runs")
    if not (math.isfinite(args.t0) and math.isfinite(t1)):
        raise ValueError("--t0 and --t1 must be finite")
    if t1 < args.t0:
        raise ValueError(f"--t1 ({t1:g} s) must not be before --t0 ({args.t0:g} s)")
    return np.linspace(args.t0, t1, args.n), t1


def run(args):
    from quadsym.dynamics.api import solve

    robot, gait, _ = options.robot_and_gait(args)
    plan = schedule(robot, gait)
    t, t1 = time_grid(args, plan.tau)
    result = solve(robot, gait, t, **options.solve_options(args))
    columns = result_columns(result)
    metadata = metadata_lines(robot, gait, criterion=args.criterion, lateral=args.lateral, mu=mu_text(result.mu))
    outputs = Outputs()
    outputs.add(f"solve.{args.format}", encode(args.format, columns, metadata, plan))
    summary = f"solved {t.size} time points from {args.t0:g} s to {t1:g} s (T = {plan.T:.4g} s, tau = {plan.tau:.4g} s)"
    return outputs, [summary, *(ground_outputs(result, outputs, metadata) if gait.stepped else ())]


def ground_outputs(result, outputs: Outputs, metadata: list[str]) -> list[str]:
    """Stepped ground: footholds.csv and swing_clearance.csv, and a line on each."""
    ground = result.gait.ground
    distances = [float(edge_distance(ground, stance.X)) for stance in result.footholds]
    rows = [
        [stance.leg, *(cell(float(v)) for v in stance[1:]), cell(d)] for stance, d in zip(result.footholds, distances)
    ]
    outputs.add("footholds.csv", csv_text(FOOTHOLD_COLUMNS, rows, metadata))
    swings = result.swing_clearance
    outputs.add(
        "swing_clearance.csv",
        csv_text(SWING_COLUMNS, [[s.leg, *(cell(float(v)) for v in s[1:])] for s in swings], metadata),
    )
    lines = [f"ground: {ground.text} (total rise {ground.total_rise:+.4g} m)"]
    if distances:
        nearest = min(range(len(distances)), key=distances.__getitem__)
        stance = result.footholds[nearest]
        lines.append(
            f"footholds: {len(distances)} stances; nearest an edge {stance.leg} at X = {stance.X:.4g} m "
            f"(t = {stance.t:.4g} s), {distances[nearest]:.3g} m from it"
        )
    crossing = [swing for swing in swings if math.isfinite(swing.clearance)]  # inf: passes no edge
    if crossing:
        lowest = min(crossing, key=lambda swing: swing.clearance)
        lines.append(
            f"swings: {len(swings)}, {len(crossing)} over an edge; the lowest clearance {lowest.clearance:.3g} m, "
            f"{lowest.leg} lifting off at t = {lowest.t_lift:.4g} s, lowest at X = {lowest.X_lowest:.4g} m"
        )
    elif swings:
        lines.append(f"swings: {len(swings)}, none over an edge")
    return lines


def result_columns(result) -> dict:
    """The output columns by name (phi in degrees, and whether it lies in the robot's range)."""
    columns = {
        "t": np.asarray(result.t),
        "phase": result.phase.astype(np.int64),
        "stability_margin": result.stability_margin,
        "min_normal": result.min_normal,
    }
    if result.gait.stepped:  # the body's climb over the treads
        columns["body_height"] = result.body_height
    robot = result.robot
    for leg, name in enumerate(LEGS):
        phi = np.degrees(result.phi[leg]) % 360.0
        inside = phi_beyond_range(result.phi[leg], robot.phi_min[leg], robot.phi_max[leg]) <= 1e-9
        columns.update(
            {
                f"support_{name}": result.support[leg],
                f"N_{name}": result.N[leg],
                f"F_{name}": result.F[leg],
                f"F_y_{name}": result.F_y[leg],
                f"F_D_{name}": result.F_D[leg],
                f"F_A_{name}": result.F_A[leg],
                f"foot_x_{name}": result.foot[0, leg],
                f"foot_y_{name}": result.foot[1, leg],
                f"foot_z_{name}": result.foot[2, leg],
                f"xd_{name}": result.xd[leg],
                f"zd_{name}": result.zd[leg],
                f"P_D_{name}": result.P_D[leg],
                f"P_A_{name}": result.P_A[leg],
                f"phi_{name}": phi,
                f"alpha_{name}": np.degrees(result.alpha[leg]),
                f"beta_{name}": np.degrees(result.beta[leg]),
                f"phi_in_range_{name}": inside,
                f"mu_required_{name}": result.mu_required[leg],
            }
        )
        if result.mu is not None:  # where no split keeps the foot inside its cone
            columns[f"slipping_{name}"] = result.slipping[leg]
    return columns


def encode(format: str, columns: dict, metadata: list[str], plan) -> bytes | str:
    """The columns as CSV, NPZ or JSON, with units and metadata."""
    units = {name: with_unit(name)[len(name) + 2 : -1] for name in columns}
    if format == "csv":
        names = list(columns)
        rows = zip(*[[cell(v) for v in columns[n]] for n in names])
        return csv_text([with_unit(n) for n in names], rows, metadata)
    if format == "npz":
        buffer = io.BytesIO()
        np.savez(
            buffer,
            metadata=np.array("\n".join(line[2:] for line in metadata)),
            units=np.array([f"{k}={v}" for k, v in units.items()]),
            **columns,
        )
        return buffer.getvalue()
    payload = {
        "units": units,
        "T": plan.T,
        "tau": plan.tau,
        "metadata": [line[2:] for line in metadata],
        "columns": {k: np.asarray(v).tolist() for k, v in columns.items()},
    }
    return json_text(payload)
