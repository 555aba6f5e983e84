"""The option groups the commands share (robot, gait, friction split, output and
threads, cluster), each defined once, and how their values become a robot, a gait
and solver options."""

from __future__ import annotations

import argparse
import inspect
import math
import os
import sys

from quadsym.model.gait import Gait
from quadsym.model.gait_fields import GAIT_FIELD_TABLE, GAIT_FIELDS, NUMBER_FIELDS
from quadsym.model.ground import Ground
from quadsym.model.inputs import short
from quadsym.model.robotfile import load_design, parse_assignment
from quadsym.model.swing import SWING_X_LAWS, SWING_Z_LAWS

# Upper limits on counts a user types, tied to memory and time.
MAX_TIME_POINTS = 1_000_000  # quadsym solve --n: about 80 columns a point, 1.6 GB of CSV at the limit
MAX_SPEEDS = 1000  # quadsym energy --v: four pairs of swing laws, a few ms each
MAX_GENERATIONS = 100_000  # quadsym optimize --generations
MAX_WORKERS_PER_CORE = 4  # quadsym sweep/optimize --workers: one process each, ~0.2 GB


class CommandLineError(ValueError):
    """A malformed command line: reported in one line, like every other error."""


class Parser(argparse.ArgumentParser):
    """Errors as one line; no abbreviated options (``--a`` must not mean ``--at``)."""

    def __init__(self, *args, **kwargs):
        kwargs.setdefault("allow_abbrev", False)
        super().__init__(*args, **kwargs)

    def error(self, message):
        raise CommandLineError(f"{message} (see '{self.prog} --help')")


def add_robot_options(parser: argparse.ArgumentParser) -> None:
    robot = parser.add_argument_group("robot")
    robot.add_argument(
        "--robot",
        metavar="FILE",
        help="robot TOML file, optionally with [gait] and [gait.ground] tables "
        "(default: the paper's robot, robots/paper.toml)",
    )
    robot.add_argument(
        "--set",
        metavar="NAME=VALUE",
        action="append",
        default=[],
        help='override a robot field; per-leg fields take a 4-item list, e.g. "y_D=[-0.3, 0.3, -0.3, 0.3]"',
    )
    robot.add_argument(
        "--scale-masses",
        action="store_true",
        help="the bar masses m1..m4 follow L1 and L2 (set, swept or bounded), each bar's mass per metre kept",
    )


# The names each swing law field takes, for its help and placeholder.
FIELD_LAWS = {"swing_z": SWING_Z_LAWS, "swing_x": SWING_X_LAWS}
# --v of a command that takes a range of speeds.
DEFAULT_SPEEDS = "0.02:0.24:23"


def gait_help(name: str) -> str:
    """A gait option's help, from the gait-field table and Gait's default (a degree
    field's default in degrees, as the option takes it)."""
    field = GAIT_FIELDS[name]
    if field.degrees:
        unit = " in degrees (the field is in rad)"
        default = f"{math.degrees(getattr(Gait(), name)):g}"
    else:
        unit = f" [{field.shown_unit}]" if field.shown_unit else ""
        default = Gait().value_text(name)
    detail = field.detail.format(laws=", ".join(FIELD_LAWS.get(name, ())))
    detail = f": {detail}" if detail else ""
    bounds = f", {field.bounds}" if field.bounds else ""
    return f"{field.description}{unit}{detail}{bounds} (default {default})"


def gait_metavar(field) -> str | None:
    """The table's placeholder; a law without one shows its names, like a choice."""
    if field.metavar is None and field.law:
        return "{" + ",".join(FIELD_LAWS[field.name]) + "}"
    return field.metavar


def add_at_option(parser: argparse.ArgumentParser, default: str) -> None:
    """--at: the speed at which the scalars other than v_max hold."""
    parser.add_argument(
        "--at",
        metavar="gait|v_max|FRACTION",
        default=None,
        help="where the scalars other than v_max hold: the gait's speed (gait), each design's own limit "
        f"speed (v_max) or a fraction of it, e.g. 0.9 (default {default})",
    )


def at_option(text: str | None):
    """--at as optimize and sweep take it: None (their default), 'gait', 'v_max' or a number."""
    if text is None or text in ("gait", "v_max"):
        return text
    try:
        return float(text)
    except ValueError:
        raise ValueError(f"--at expects gait, v_max or a fraction of v_max in (0, 1], got {short(text)}") from None


def add_gait_options(parser: argparse.ArgumentParser, speed_range: bool = False, accelerating: bool = False) -> None:
    """One option per field of the gait-field table (a field of an accelerating body
    only where the command honours one); --v is a range of speeds where the command
    takes one.  Every default is None (not given): the robot file's or Gait's holds."""
    gait = parser.add_argument_group("gait")
    for field in GAIT_FIELD_TABLE:
        if field.accelerating_only and not accelerating:
            continue
        if field.name == "v" and speed_range:
            gait.add_argument(
                field.flag,
                dest=field.name,
                default=DEFAULT_SPEEDS,
                metavar="START:STOP:COUNT",
                help=f"body speeds [{field.shown_unit}], inclusive range or a,b,c (default {DEFAULT_SPEEDS})",
            )
            continue
        gait.add_argument(
            field.flag,
            dest=field.name,
            type=float if field.name in NUMBER_FIELDS else None,  # laws and the order stay text
            default=None,
            metavar=gait_metavar(field),
            help=gait_help(field.name),
        )
    add_ground_options(gait)


# Ground.stairs' first edge [m] when --stairs gives no START.
STAIRS_START = inspect.signature(Ground.stairs).parameters["start"].default
STEP_FORM = "X:RISE (two numbers in metres, e.g. 1.55:0.03)"
STAIRS_FORM = "RISE,TREAD,COUNT[,START] (metres, metres, a whole number, metres; e.g. 0.02,0.3,5)"
# What a command that does not take stepped ground says it was given.
GROUND_SOURCES = "--step, --stairs or a robot file's [gait.ground]"


def add_ground_options(gait) -> None:
    """--step, --stairs, --ramp and --edge-margin: stepped ground (quadsym.Ground), which
    a command without STEPS = True refuses.  Defaults None: the robot file's holds."""
    gait.add_argument(
        "--step",
        metavar="X:RISE",
        action="append",
        default=None,
        help="stepped ground (steps, solve, animate, explore, sweep, optimize, motors; others refuse it): "
        "an edge at world X [m] with RISE [m] "
        "(> 0 up, < 0 down), repeatable, "
        "e.g. --step 1.55:0.03 --step 2.0:-0.03; with --stairs the ground has the edges of both (two at one X "
        "are refused); replaces the robot file's edges; a value starting with '-' after '=': --step=-1:0.03",
    )
    gait.add_argument(
        "--stairs",
        metavar="RISE,TREAD,COUNT[,START]",
        default=None,
        help="stepped ground (steps, solve, animate, explore, sweep, optimize, motors; others refuse it): "
        f"COUNT steps of RISE [m] (< 0 down) "
        f"every TREAD [m], the first edge at "
        f"world X = START [m] (default {STAIRS_START:g}); down: --stairs=-0.02,0.3,5",
    )
    gait.add_argument(
        "--ramp",
        metavar="R",
        type=float,
        default=None,
        help="stepped ground: the length [m] over which the body's height blends across an edge (default 2 b + l)",
    )
    gait.add_argument(
        "--edge-margin",
        metavar="M",
        type=float,
        default=None,
        help=f"stepped ground: a foothold nearer an edge than M [m] is warned about (default {Ground().edge_margin:g})",
    )


def add_split_options(parser: argparse.ArgumentParser, mu: bool = True) -> None:
    from quadsym.dynamics.criteria import CRITERIA

    forces = parser.add_argument_group("friction split")
    # Defaults None: an option not given leaves the robot file's [split] table in force.
    forces.add_argument(
        "--criterion",
        choices=tuple(CRITERIA),
        default=None,
        help="how the friction the equations leave free is chosen (default: the robot file's, else motor-power, "
        "the paper's)",
    )
    forces.add_argument(
        "--stiffness",
        metavar="NORMAL,TANGENTIAL",
        default=None,
        help="foot stiffness weights of the foot-force criterion (default: the robot file's, else 1,1)",
    )
    forces.add_argument(
        "--lateral",
        action="store_true",
        default=None,
        help="model lateral friction F_y at the feet and the sum F_y equation",
    )
    if not mu:  # the command's own --mu
        return
    forces.add_argument(
        "--mu",
        dest="split_mu",
        type=mu_option,
        default=None,
        metavar="MU",
        help="the feet's friction coefficient: keep the split inside every support foot's friction cone "
        "|F| <= MU N (about 0.6 for rubber on concrete; 'none': unbounded; default: the robot file's, else "
        "unbounded, the paper's model)",
    )


UNBOUNDED = "none"  # --mu none: friction unbounded, whatever the robot file says


def mu_option(text: str):
    """--mu's value: a number, or 'none' for unbounded friction."""
    if text.strip().lower() in (UNBOUNDED, "unbounded"):
        return UNBOUNDED
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expects a friction coefficient or 'none', got {short(text)}") from None


def resolve_split_options(args, split_fields: dict) -> None:
    """Fill the split options not given from the robot file's [split] table, then the
    defaults (in place: every command reads args.criterion and the rest)."""
    if not hasattr(args, "criterion"):
        return
    if args.criterion is None:
        args.criterion = split_fields.get("criterion", "motor-power")
    if args.stiffness is None:
        args.stiffness = ",".join(repr(float(weight)) for weight in split_fields.get("stiffness", (1.0, 1.0)))
    if args.lateral is None:  # a command's own default (LATERAL), else the robot file's, else off
        args.lateral = bool(split_fields.get("lateral", getattr(args, "lateral_default", False)))
    if hasattr(args, "split_mu"):
        if args.split_mu is None:
            args.split_mu = split_fields.get("mu")
        elif args.split_mu == UNBOUNDED:
            args.split_mu = None


def add_output_options(parser: argparse.ArgumentParser, out: bool = True) -> None:
    """--out (for a command that writes files) and --threads."""
    if out:
        parser.add_argument("--out", metavar="DIR", default="out", help="output directory (default out/)")
    parser.add_argument(
        "--threads", type=int, default=None, help="threads for large solves and for sweeps (default: all cores)"
    )


def add_title_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--no-title", action="store_true", help="figures without titles (for a paper)")


def add_efficiency_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--efficiency", type=float, default=1.0, help="motor and drive efficiency, 0 < eta <= 1 (default 1)"
    )


def add_cluster_options(parser: argparse.ArgumentParser) -> None:
    """--no-progress, and --scheduler or --workers for a Dask cluster."""
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    where = parser.add_argument_group("cluster (needs quadsym[dask])").add_mutually_exclusive_group()
    where.add_argument("--scheduler", metavar="ADDRESS", help="run on the Dask cluster at ADDRESS (tcp://HOST:8786)")
    where.add_argument("--workers", type=int, metavar="N", help="run on a local Dask cluster of N worker processes")


def swing_z_option(text: str):
    """--swing-z: a law name, or coefficients c0,c1,... (the law is checked when the gait is built)."""
    name = text.strip()
    if name in SWING_Z_LAWS:
        return name
    try:
        return tuple(float(c) for c in name.split(","))
    except ValueError:
        raise ValueError(
            f"--swing-z expects {', '.join(SWING_Z_LAWS)} or polynomial coefficients c0,c1,..., got {short(text)}"
        ) from None


def robot_and_gait(args):
    """(robot, gait, where the robot came from) of the command: paper defaults, then
    the robot file, then the options."""
    robot, gait_fields, split_fields = load_design(args.robot)
    resolve_split_options(args, split_fields)
    changes = dict(parse_assignment(assignment) for assignment in args.set)
    robot = robot.replace(scale_masses=args.scale_masses, **changes) if changes else robot
    for field in GAIT_FIELD_TABLE:
        value = getattr(args, field.name, None)  # None: not given, or not an option of the command
        if value is None:
            continue
        if field.degrees:
            value = math.radians(value)
        elif field.name == "swing_z":
            value = swing_z_option(value)
        gait_fields[field.name] = value
    ground = ground_option(args, gait_fields.get("ground"))
    if ground is not None:
        gait_fields["ground"] = ground
    source = args.robot or "the paper's robot (robots/paper.toml)"
    if args.set:
        source += " with " + ", ".join(args.set)
    gait = Gait(**gait_fields)
    if gait.stepped and not getattr(args, "stepped_ground", True):
        raise ValueError(
            f"quadsym {args.command} does not take stepped ground ({GROUND_SOURCES}) yet: "
            "quadsym steps gives a crossing's forces, limit speed, work and highest step, quadsym solve its forces"
        )
    return robot, gait, source


def step_option(text: str) -> tuple[float, float]:
    """--step X:RISE as the pair (X, rise)."""
    x, sep, rise = text.partition(":")
    try:
        if not sep:
            raise ValueError
        return float(x), float(rise)
    except ValueError:
        raise ValueError(f"--step expects {STEP_FORM}, got {short(text)}") from None


def stairs_option(text: str) -> Ground:
    """--stairs RISE,TREAD,COUNT[,START] as Ground.stairs builds it (checked there)."""
    parts = [part.strip() for part in text.split(",")]
    try:
        if not 3 <= len(parts) <= 4:
            raise ValueError
        rise, tread, count = float(parts[0]), float(parts[1]), int(parts[2])
        start = float(parts[3]) if len(parts) == 4 else STAIRS_START
    except ValueError:
        raise ValueError(f"--stairs expects {STAIRS_FORM}, got {short(text)}") from None
    try:
        return Ground.stairs(rise, tread, count, start)
    except ValueError as exc:
        raise ValueError(f"--stairs: {exc}") from None


def ground_option(args, ground: Ground | None) -> Ground | None:
    """The ground of --step, --stairs, --ramp and --edge-margin over the robot file's
    (``ground``, None without a [gait.ground] table): the options' edges replace the
    file's, --ramp and --edge-margin its ramp and margin.  None where neither gives one."""
    steps, stairs = getattr(args, "step", None), getattr(args, "stairs", None)
    ramp, margin = getattr(args, "ramp", None), getattr(args, "edge_margin", None)
    if steps is None and stairs is None and ramp is None and margin is None:
        return ground
    if steps is None and stairs is None and ground is None:
        given = " and ".join(name for name, value in (("--ramp", ramp), ("--edge-margin", margin)) if value is not None)
        raise ValueError(f"{given} shape stepped ground: give --step or --stairs (or a robot file's [gait.ground])")
    if steps is None and stairs is None:
        edges = ground.steps
    else:
        edges = [step_option(text) for text in steps or ()]
        if stairs is not None:
            edges += list(stairs_option(stairs).steps)
        named = " and ".join(name for name, value in (("--step", steps), ("--stairs", stairs)) if value is not None)
        try:
            edges = Ground(steps=edges).steps
        except ValueError as exc:
            raise ValueError(f"{named}: {exc}") from None
    if ramp is None:
        ramp = None if ground is None else ground.ramp
    else:
        try:
            Ground(ramp=ramp)
        except ValueError as exc:
            raise ValueError(f"--ramp: {exc}") from None
    if margin is None:
        margin = Ground().edge_margin if ground is None else ground.edge_margin
    else:
        try:
            Ground(edge_margin=margin)
        except ValueError as exc:
            raise ValueError(f"--edge-margin: {exc}") from None
    return Ground(steps=edges, ramp=ramp, edge_margin=margin)


def stiffness_option(args) -> tuple[float, float]:
    parts = args.stiffness.split(",")
    try:
        values = tuple(float(p) for p in parts)
    except ValueError:
        values = ()
    if len(values) != 2:
        raise ValueError(f"--stiffness expects NORMAL,TANGENTIAL (two numbers), got {short(args.stiffness)}")
    return values


def split_value(args):
    """The friction split (quadsym.Split) from --criterion, --stiffness, --lateral and --mu."""
    from quadsym.dynamics.split import Split

    return Split(args.criterion, stiffness_option(args), args.lateral, getattr(args, "split_mu", None))


def split_options(args):
    """The split as the solver takes it (``split_value(args).terms``)."""
    return split_value(args).terms


def solve_options(args) -> dict:
    """The keyword arguments of quadsym.solve's split from --criterion, --stiffness, --lateral and --mu."""
    return {"split": split_value(args)}


def pairs(specs, option: str, parse) -> dict:
    """NAME=VALUE options into {name: parse(name, value)}, each name once."""
    found = {}
    for spec in specs:
        name, sep, value = spec.partition("=")
        name = name.strip()
        if not sep or not name:
            raise ValueError(f"{option} expects NAME=VALUE, got {short(spec)}")
        if name in found:
            raise ValueError(f"{option} {name} is given twice")
        found[name] = parse(name, value.strip())
    return found


def at_most(option: str, value: int, limit: int, what: str) -> None:
    """Refuse a count above its limit, naming the option, the limit and why."""
    if value > limit:
        raise ValueError(f"{option} must be at most {limit} ({what}), got {value}")


def cluster(args):
    """The Dask client that --scheduler or --workers asks for (a context; None without them)."""
    from quadsym.studies.cluster import cluster_client

    if args.workers is not None:
        if args.workers < 1:
            raise ValueError(f"--workers must be at least 1, got {args.workers}")
        limit = MAX_WORKERS_PER_CORE * (os.cpu_count() or 1)
        at_most("--workers", args.workers, limit, f"{MAX_WORKERS_PER_CORE} worker processes per core")
    return cluster_client(args.scheduler, args.workers)


def progress_wanted(args) -> bool:
    return not args.no_progress and sys.stderr.isatty()
