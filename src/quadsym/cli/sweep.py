"""quadsym sweep: scalar results over a grid of robot or gait fields, as CSV and a figure."""

from __future__ import annotations

from quadsym.cli import options
from quadsym.cli.output import (
    FIELD_AND_SCALAR_UNITS,
    SWEEP_LABELS,
    Outputs,
    cell,
    csv_text,
    design_subtitle,
    metadata_lines,
)
from quadsym.dynamics.split import mu_text
from quadsym.model.inputs import short

NAME = "sweep"
STEPS = True  # over stepped ground case by case; the stairs' rise and tread as fields
HELP = "scalar results over a grid of robot or gait fields"
EXAMPLES = """examples:
  quadsym sweep --grid clearance=0.0:0.15:31 --swing-z septic
  quadsym sweep --grid clearance=0.0:0.15:31 --grid h=0.12:0.2:5 --plot peak_F_A
  quadsym sweep --grid L2=0.35,0.4,0.45 --v 0.1
  quadsym sweep --grid clearance=0.0:0.15:16 --grid swing_z=quartic,septic
  quadsym sweep --grid rise=0:0.04:5 --grid clearance=0.08,0.12 --stairs 0.02,0.3,3,1.6 --duty 0.85 \
                --swing-z septic --v 0.1        over stairs (figures over the whole crossing)
  quadsym sweep --grid L2=0.3:0.6:301 --grid h=0.1:0.22:241 --workers 2
                                                 on a local Dask cluster of 2 worker processes
  quadsym sweep --grid L2=0.3:0.6:1001 --grid h=0.1:0.22:1001 --scheduler tcp://HOST:8786"""


def add_arguments(parser) -> None:
    options.add_title_option(parser)
    parser.add_argument(
        "--grid",
        metavar="NAME=SPEC",
        action="append",
        default=[],
        required=True,
        help="a swept field: start:stop:count (inclusive) or a,b,c; repeat for more axes",
    )
    parser.add_argument("--plot", choices=tuple(SWEEP_LABELS), default="v_max", help="scalar to plot (default v_max)")
    options.add_cluster_options(parser)
    options.add_at_option(parser, "gait")


def grid_axes(specs) -> dict:
    """--grid NAME=SPEC options into {name: values}, the grid's size checked before any work."""
    from quadsym.studies.sweep import LAW_FIELDS, check_case_count, linspace_axis

    grid = {}
    for spec in specs:
        name, sep, values = spec.partition("=")
        if not sep or not name.strip():
            raise ValueError(f"--grid expects NAME=SPEC, got {short(spec)}")
        name = name.strip()
        if name in grid:
            raise ValueError(f"--grid {name} is given twice")
        try:
            grid[name] = values.split(",") if name in LAW_FIELDS else linspace_axis(values)
        except ValueError as exc:
            raise ValueError(f"--grid {name}: {exc}") from None
    check_case_count(len(values) for values in grid.values())
    return grid


def run(args):
    from quadsym.present import plots
    from quadsym.studies.sweep import sweep

    robot, gait, _ = options.robot_and_gait(args)
    grid = grid_axes(args.grid)
    with options.cluster(args) as client:
        result = sweep(
            robot,
            gait,
            grid,
            progress=options.progress_wanted(args),
            client=client,
            at=options.at_option(args.at) or "gait",
            scale_masses=args.scale_masses,
            **options.solve_options(args),
        )
    outputs = Outputs()
    rows = list(result.rows())
    header = list(rows[0])
    units = FIELD_AND_SCALAR_UNITS
    titled = [f"{name} [{units[name]}]" if units.get(name) else name for name in header]
    swept = ", ".join(result.axes) + " (each row's own value; the robot and gait lines give the rest)"
    metadata = metadata_lines(
        robot,
        gait,
        criterion=args.criterion,
        lateral=args.lateral,
        mu=mu_text(args.split_mu),
        figures=result.at,
        swept=swept,
    )
    outputs.add("sweep.csv", csv_text(titled, [[cell(row[h]) for h in header] for row in rows], metadata))
    summary = [
        f"swept {result.valid.size} cases over {', '.join(result.axes)}; {int(result.valid.sum())} possible; "
        f"figures {result.at}"
    ]
    if not result.valid.all():
        first = next(row for row in rows if not row["valid"])
        summary.append(f"{int((~result.valid).sum())} impossible, e.g. {first['error']}")
    if len(result.axes) <= 2 and result.valid.any():
        # The subtitle names what is fixed; the axes show what the sweep varies.
        # At each design's own limit speed the gait's v is not where the figures hold.
        at_own_speed = () if options.at_option(args.at) in (None, "gait") else ("v",)
        subtitle = design_subtitle(robot, gait, (*result.axes, *at_own_speed))
        subtitle += "" if not at_own_speed else f"; figures {result.at}"
        figure = plots.sweep_figure(result, args.plot, SWEEP_LABELS[args.plot], subtitle, units)
        outputs.add_figure(figure, f"sweep_{args.plot}", not args.no_title)
    elif len(result.axes) > 2:
        summary.append("no plot for more than two grid fields")
    return outputs, summary
