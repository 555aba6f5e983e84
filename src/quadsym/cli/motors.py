"""quadsym motors: peak and RMS force, speed, power and work of the eight slider motors."""

from __future__ import annotations

from quadsym.cli import options
from quadsym.cli.output import Outputs, csv_text, metadata_lines, number
from quadsym.dynamics.split import mu_text

NAME = "motors"
STEPS = True  # over stepped ground: the whole periods that cover the crossing
HELP = "motor sizing: peak and RMS force, speed, power and work of the eight slider motors"
EXAMPLES = """examples:
  quadsym motors                                 the paper's robot: motors.md, motors.csv in out/
  quadsym motors --screw-lead 5 --efficiency 0.8 with a 5 mm lead screw, 80 % efficient drives
  quadsym motors --stairs 0.02,0.3,5 --duty 0.85 --v 0.1
                                                 the motors that climb five 2 cm stairs at 0.1 m/s"""


def add_arguments(parser) -> None:
    options.add_efficiency_option(parser)
    parser.add_argument(
        "--screw-lead",
        type=float,
        default=None,
        metavar="MM",
        help="lead of a lead screw per slider [mm]: adds torque [N m] and speed [rpm]",
    )
    parser.add_argument(
        "--at-limit",
        action="store_true",
        help="size the motors at the design's own limit speed v_max (default: at the gait's speed --v)",
    )


def run(args):
    from quadsym.studies.energy import (
        MOTOR_COLUMNS,
        MOTOR_NAMES,
        energy,
        motor_column_label,
        motor_markdown,
        motor_rows,
    )

    robot, gait, source = options.robot_and_gait(args)
    split = options.split_value(args)
    gait, speed_text = sizing_speed(robot, gait, args.at_limit, split)
    lead = None if args.screw_lead is None else args.screw_lead / 1000.0
    result = energy(robot, gait, args.efficiency, split=split)
    rows = motor_rows(result, lead)
    metadata = metadata_lines(
        robot,
        gait,
        criterion=args.criterion,
        lateral=args.lateral,
        mu=mu_text(split.mu),
        efficiency=args.efficiency,
        sized=speed_text,
    )
    table = motor_markdown(result, rows)
    text = [f"# Motor sizing: {source}", "", *[f"- {line[2:]}" for line in metadata], "", *table, ""]
    outputs = Outputs()
    outputs.add("motors.md", "\n".join(text))
    keys = [k for k in MOTOR_COLUMNS if k in rows[0]]
    header = ["leg", "motor"] + [motor_column_label(k, result) for k in keys]
    body = [[row["leg"], MOTOR_NAMES[row["motor"]]] + [number(row[k]) for k in keys] for row in rows]
    outputs.add("motors.csv", csv_text(header, body, metadata))
    return outputs, [f"motors sized {speed_text}", *table]


def sizing_speed(robot, gait, at_limit: bool, split):
    """(the gait to size at, where that is in words): the gait's own speed, or with
    --at-limit the design's limit speed, with the split's mu (refused where there is
    none to walk at)."""
    import dataclasses

    from quadsym.studies.limit import limit_speed

    if not at_limit:
        return gait, f"at the gait's speed v = {gait.v:.4g} m/s"
    if not gait.periodic:
        raise ValueError(f"--at-limit needs a constant speed (--a 0), got a = {gait.a:g} m/s^2")
    limit = limit_speed(robot, gait, lateral=split.lateral, mu=split.mu)
    if not (0.0 < limit.v < float("inf")):
        raise ValueError(f"--at-limit: the design has no finite limit speed to size at ({limit.reason})")
    return dataclasses.replace(gait, v=limit.v), f"at the limit speed v_max = {limit.v:.4g} m/s"
