"""quadsym terrain: the steepest slope against friction for several duty factors, the
limit speed against the slope at one friction coefficient, and the limit speed against
the duty factor on flat ground."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from quadsym.cli import options
from quadsym.cli.output import Outputs, command_progress, csv_text, design_subtitle, metadata_lines, number

NAME = "terrain"
HELP = "the limit slope against friction for several duty factors, and the limit speed against the duty factor"
EXAMPLES = """examples:
  quadsym terrain                                limit slopes for duty 0.75, 0.8, 0.85, 0.9 at mu 0.1..1
  quadsym terrain --mu 0.2:0.8:7 --duties 0.8,0.9 --direction up
  quadsym terrain --swing-z septic --v 0.08       at another speed and height law"""

DEFAULT_DUTIES = "0.75,0.8,0.85,0.9"
# The limit slopes of the table and figure, to this many rad (0.006 deg); the API's
# limit_slope defaults to 1e-7.
TOLERANCE = 1e-4
# --mu here is the range of friction coefficients, not the split's one.
OWN_MU = True
# The duty factors of the limit-speed curve.
SPEED_DUTIES = np.round(np.arange(0.75, 0.96, 0.01), 2)
# The slopes of the limit speed against the slope [deg], downhill to uphill.
SPEED_SLOPES = np.arange(-20.0, 20.5, 1.0)
# At most this many friction coefficients (--mu) and duty factors (--duties): a limit
# slope takes 10 to 40 ms, each duty factor also a sweep over SPEED_SLOPES.
MAX_MUS = 1000
MAX_DUTIES = 100


def add_arguments(parser) -> None:
    parser.add_argument(
        "--mu",
        default="0.1:1.0:10",
        metavar="START:STOP:COUNT",
        help="friction coefficients, an inclusive range or a,b,c (default 0.1:1.0:10)",
    )
    parser.add_argument(
        "--duties",
        default=DEFAULT_DUTIES,
        metavar="A,B,...",
        help=f"duty factors of the limit-slope curves, each within [0.75, 1) (default {DEFAULT_DUTIES})",
    )
    parser.add_argument(
        "--speed-mu",
        type=float,
        default=0.6,
        metavar="MU",
        help="the friction coefficient of the limit speed against the slope (default 0.6, rubber on concrete)",
    )
    parser.add_argument(
        "--direction",
        choices=("up", "down", "both"),
        default="both",
        help="walking uphill, downhill or both (default both)",
    )
    parser.add_argument(
        "--no-progress", action="store_true", help="no progress bar (none either where stderr is not a terminal)"
    )
    options.add_title_option(parser)


def _numbers(text: str, name: str, most: int) -> np.ndarray:
    from quadsym.studies.sweep import linspace_axis

    try:
        values = linspace_axis(text, most)
    except ValueError as exc:
        raise ValueError(f"--{name}: {exc}") from None
    return np.asarray(values, dtype=float)


def run(args):
    from quadsym.present import plots
    from quadsym.studies.limit import limit_speed
    from quadsym.studies.terrain import limit_slopes

    robot, gait, source = options.robot_and_gait(args)
    if gait.bank != 0.0 or gait.slope != 0.0:
        raise ValueError("terrain varies the slope itself: leave --slope and --bank out")
    mus = _numbers(args.mu, "mu", MAX_MUS)
    if np.any(mus < 0):
        raise ValueError(f"--mu: friction coefficients must be >= 0, got {args.mu}")
    duties = [float(value) for value in _numbers(args.duties, "duties", MAX_DUTIES)]
    _check_speed_mu(args.speed_mu)
    directions = ("up", "down") if args.direction == "both" else (args.direction,)
    designs = [dataclasses.replace(gait, duty=duty) for duty in duties]  # checked before any work
    cases = len(designs) * (len(directions) * mus.size + 1) + SPEED_DUTIES.size
    bar = command_progress(cases, options.progress_wanted(args), "terrain", "case")
    on_slopes = {}
    slopes = {}
    rows = []
    with bar:
        for design in designs:
            for direction in directions:
                limits = limit_slopes(robot, design, mus, direction=direction, tolerance=TOLERANCE)
                for mu, limit in zip(mus, limits):
                    rows.append(
                        [number(design.duty), direction, number(mu), number(limit.degrees), limit.reason, limit.leg]
                    )
                slopes[(design.duty, direction)] = np.array([limit.degrees for limit in limits])
                bar.update(mus.size)
            on_slopes[design.duty] = _speeds_on_slopes(robot, design, args.speed_mu)
            bar.update()
        speeds = []
        for duty in SPEED_DUTIES:
            speeds.append(limit_speed(robot, dataclasses.replace(gait, duty=float(duty)), lateral=args.lateral).v)
            bar.update()
    metadata = metadata_lines(robot, gait)
    outputs = Outputs()
    outputs.add(
        "terrain_slope.csv",
        csv_text(["duty", "direction", "mu", "limit_slope [deg]", "reason", "leg"], rows, metadata),
    )
    slope_rows = [
        [number(duty), number(slope), number(v)]
        for duty, curve in on_slopes.items()
        for slope, v in zip(SPEED_SLOPES, curve)
    ]
    outputs.add(
        "terrain_speed_slope.csv",
        csv_text(["duty", "slope [deg]", "v_max [m/s]"], slope_rows, metadata_lines(robot, gait, mu=args.speed_mu)),
    )
    outputs.add(
        "terrain_speed.csv",
        csv_text(["duty", "v_max [m/s]"], [[number(d), number(v)] for d, v in zip(SPEED_DUTIES, speeds)], metadata),
    )
    subtitle = design_subtitle(robot, gait, ("duty",))
    figure = plots.terrain_figure(
        mus, slopes, SPEED_DUTIES, np.array(speeds), subtitle, (SPEED_SLOPES, on_slopes, args.speed_mu)
    )
    outputs.add_figure(figure, "terrain", not args.no_title)
    return outputs, [f"limit slopes of {source} at v = {gait.v} m/s [deg]:", *_table(mus, slopes)] + _speed_lines(
        SPEED_DUTIES, speeds
    )


def _speeds_on_slopes(robot, gait, mu: float) -> np.ndarray:
    """The limit speed with feet of friction coefficient mu at each of SPEED_SLOPES (one sweep)."""
    from quadsym.studies.sweep import sweep

    _check_speed_mu(mu)
    return sweep(robot, gait, {"slope": np.radians(SPEED_SLOPES)}, mu=mu).v_max


def _check_speed_mu(mu: float) -> None:
    if not (mu > 0.0 and math.isfinite(mu)):
        raise ValueError(f"--speed-mu must be a finite number > 0 (a friction coefficient), got {mu!r}")


def _table(mus, slopes) -> list[str]:
    """One line per duty factor and direction, one column per mu."""
    header = "duty  dir   " + " ".join(f"mu={mu:<5.3g}" for mu in mus)
    lines = [header]
    for (duty, direction), curve in slopes.items():
        lines.append(f"{duty:<5.3g} {direction:<5} " + " ".join(f"{value:8.3f}" for value in curve))
    return lines


def _speed_lines(duties, speeds) -> list[str]:
    best = int(np.argmax(speeds))
    return [
        "limit speed on flat ground: "
        + ", ".join(f"{d:.2f}: {v:.4g}" for d, v in zip(duties[::5], speeds[::5]))
        + f" m/s; fastest at duty {duties[best]:.2f} ({speeds[best]:.4g} m/s)"
        if math.isfinite(speeds[best])
        else "limit speed on flat ground: unbounded"
    ]
