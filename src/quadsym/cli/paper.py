"""quadsym paper: the paper's case reproduced, Figs 7-10, curves, limit speeds and report.md."""

from __future__ import annotations

from quadsym.cli import options
from quadsym.cli.output import (
    Outputs,
    command_progress,
    csv_text,
    design_subtitle,
    metadata_lines,
    number,
    robot_label,
)
from quadsym.model.robot import LEGS

NAME = "paper"
HELP = "reproduce the paper: Figs 7-10, curves, limit speeds and report.md"
EXAMPLES = """examples:
  quadsym paper                                  the paper's case: figures, curves, report.md in out/
  quadsym paper --swing-z septic --out septic/   the same with the smooth swing law
  quadsym paper --swing-x quintic --swing-z 0,0,0,64,-192,192,-64
                                                 minimum-jerk x, a custom height law 64 u^3 (1-u)^3
  quadsym paper --set m=60 --clearance 0.08      a heavier body, a higher step"""


# What a progress bar of the command counts: the studies, the figures, the report's tables.
PAPER_STEPS = 13


def add_arguments(parser) -> None:
    options.add_title_option(parser)
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")


def run(args):
    from quadsym.present import plots
    from quadsym.present.curves import QUANTITIES, period_curves
    from quadsym.present.report import clearance_for_speed, limit_speed_table, startup_gait, statements

    robot, gait, source = options.robot_and_gait(args)
    if not gait.periodic:
        raise ValueError("quadsym paper reproduces the constant-speed case; leave out --a")
    # The figures follow the criterion asked for; the normal forces, and so the
    # limit speeds, depend on lateral friction only.
    split, lateral, title = options.split_options(args), args.lateral, not args.no_title
    bar = command_progress(PAPER_STEPS, options.progress_wanted(args), "paper", "step")
    curves = period_curves(robot, gait, split=split)
    bar.update()
    table = limit_speed_table(robot, gait, lateral=lateral)
    bar.update()
    clearance_0128 = clearance_for_speed(robot, gait, 0.128, lateral=lateral)
    found = statements(robot, gait, curves, table, clearance_0128, lateral=lateral)
    bar.update()
    start = startup_gait(robot, gait)
    start_curves = period_curves(robot, start, points_per_phase=401, split=split)
    outputs = Outputs()
    outputs.add_figure(plots.startup_figure(start_curves, 0.12, start.a), "startup", title)
    bar.update()
    for quantity in QUANTITIES:
        figure = plots.force_figure(curves, quantity, design_subtitle(robot, gait))
        outputs.add_figure(figure, plots.PAPER_FIGURES[quantity][0], title)
        bar.update()
    figure = plots.limit_speed_figure(
        {law: (table[law][0], table[law][1]) for law in table},
        subtitle=f"{robot_label(robot)}, swing x-law {gait.swing_x}",
    )
    outputs.add_figure(figure, "limit_speed_vs_clearance", title)
    bar.update()
    header = ["t [s]", "phase"] + [f"{q}_{leg} [N]" for q in QUANTITIES for leg in LEGS]
    rows = []
    for k in range(4):
        for j, t in enumerate(curves.t[k]):
            rows.append([number(t), k] + [number(curves.values[q][k][leg, j]) for q in QUANTITIES for leg in range(4)])
    metadata = metadata_lines(robot, gait, criterion=args.criterion, lateral=lateral)
    outputs.add("curves.csv", csv_text(header, rows, metadata))
    studies = (found, table, clearance_0128, (start, start_curves))
    outputs.add("report.md", _report(args, robot, gait, source, studies, bar))
    bar.close()
    return outputs, [f"{s.number}. {s.verdict:7} {s.paper}" for s in found]


def _report(args, robot, gait, source, studies, bar) -> str:
    """report.md: the statements, the limit speeds, the criteria, start-up, swing laws,
    energy and the gait beyond the paper (four steps of the progress ``bar``)."""
    from quadsym.present.report import beyond_paper_table, criteria_table, report_markdown, swing_law_table
    from quadsym.studies.energy import energy

    found, table, clearance_0128, startup = studies
    lateral = args.lateral
    changed = (args.criterion, lateral) != ("motor-power", False)
    described = f"criterion {args.criterion}" + (", lateral friction" if lateral else "") if changed else ""
    criteria = criteria_table(robot, gait, lateral=lateral)
    bar.update()
    swing_laws = swing_law_table(robot, gait, lateral)
    bar.update()
    motors = energy(robot, gait, 1.0, split=options.split_value(args))
    bar.update()
    beyond = beyond_paper_table(robot, gait, lateral) if gait.bank == 0.0 else None
    bar.update()
    return report_markdown(
        robot, gait, source, found, table, clearance_0128, criteria, startup, swing_laws, described, motors, beyond
    )
