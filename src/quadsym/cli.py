"""The ``quadsym`` command line: paper, solve, limit-speed, sweep."""

from __future__ import annotations

import argparse
import csv
import dataclasses
import datetime
import io
import json
import math
import os
import shutil
import sys
import tempfile
import warnings
from pathlib import Path

import numpy as np

from . import __version__
from .gait import Gait, schedule
from .inputs import short
from .quantities import PLOTTABLE_SCALARS, SWEEP_SCALARS, with_unit
from .robot import FIELD_UNITS, LEGS, PHI_RANGE, Robot, phi_in_range
from .robotfile import apply_assignments, load_setup
from .solver import CRITERIA
from .swing import SWING_X_LAWS, SWING_Z_LAWS, swing_z_label

EXAMPLES = {
    "animate": """examples:
  quadsym animate                                one period of the paper's robot, out/walk.gif
  quadsym animate --swing-z septic --periods 2 --fps 8""",
    "motors": """examples:
  quadsym motors                                 the paper's robot: motors.md, motors.csv in out/
  quadsym motors --screw-lead 5 --efficiency 0.8 with a 5 mm lead screw, 80 % efficient drives""",
    "energy": """examples:
  quadsym energy                                 cost of transport and peak power, 0.02 to 0.24 m/s
  quadsym energy --v 0.02:0.22:41 --clearance 0.08""",
    "paper": """examples:
  quadsym paper                                  the paper's case: figures, curves, report.md in out/
  quadsym paper --swing-z septic --out septic/   the same with the smooth swing law
  quadsym paper --swing-x quintic --swing-z 0,0,0,64,-192,192,-64
                                                 minimum-jerk x, a custom height law 64 u^3 (1-u)^3
  quadsym paper --set m=60 --clearance 0.08      a heavier body, a higher step""",
    "solve": """examples:
  quadsym solve                                  one period of the paper's robot, CSV in out/solve.csv
  quadsym solve --t0 0 --t1 16 --n 3201 --format npz
  quadsym solve --robot my_robot.toml --v 0.1 --format json""",
    "limit-speed": """examples:
  quadsym limit-speed                            exact limit speed, printed and in out/limit_speed.json
  quadsym limit-speed --swing-z septic --clearance 0.03
  quadsym limit-speed --set "x_A=[0.07, 0.07, -0.07, -0.07]\"""",
    "sweep": """examples:
  quadsym sweep --grid clearance=0.0:0.15:31 --swing-z septic
  quadsym sweep --grid clearance=0.0:0.15:31 --grid h=0.12:0.2:5 --plot peak_F_A
  quadsym sweep --grid L2=0.35,0.4,0.45 --v 0.1
  quadsym sweep --grid clearance=0.0:0.15:16 --grid swing_z=quartic,septic
  quadsym sweep --grid L2=0.3:0.6:301 --grid h=0.1:0.22:241 --workers 2
                                                 on a local Dask cluster of 2 worker processes
  quadsym sweep --grid L2=0.3:0.6:1001 --grid h=0.1:0.22:1001 --scheduler tcp://HOST:8786""",
    "optimize": """examples:
  quadsym optimize --bound L2=0.30:0.60 --bound h=0.10:0.22 --maximize v_max --subject-to peak_F_A=1100 \\
                   --swing-z septic               the fastest robot whose vertical motors stay under 1100 N
  quadsym optimize --bound v=0.05:0.2 --minimize cost_of_transport --subject-to peak_power=40
  quadsym paper --robot out/optimum.toml         the optimum, as any command takes it""",
}

SWEEP_LABELS = {name: with_unit(q) for name, q in PLOTTABLE_SCALARS.items()}


class Outputs:
    """Files to write, kept in memory until everything succeeded: no partial output."""

    def __init__(self):
        self.files: dict[str, bytes] = {}

    def add(self, name: str, content) -> None:
        self.files[name] = content.encode() if isinstance(content, str) else content

    def commit(self, directory: Path) -> list[Path]:
        """Write every file, or none: stage them all, then move them into place,
        putting back what was there should a move fail."""
        try:
            directory.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise ValueError(f"cannot create the output directory {directory}: {exc.strerror or exc}") from None
        for name in self.files:
            if (directory / name).is_dir():
                raise ValueError(f"cannot write {directory / name}: a directory of that name is in the way")
        try:
            staging = Path(tempfile.mkdtemp(prefix=".quadsym-", dir=directory))
        except OSError as exc:
            raise ValueError(f"cannot write to the output directory {directory}: {exc.strerror or exc}") from None
        placed = []  # (target, backup or None)
        try:
            for name, content in self.files.items():
                (staging / name).write_bytes(content)
            for name in self.files:
                target, backup = directory / name, staging / f"{name}.previous"
                had = target.exists()
                if had:
                    os.replace(target, backup)
                placed.append((target, backup if had else None))
                os.replace(staging / name, target)
            return [target for target, _ in placed]
        except OSError as exc:
            for target, backup in reversed(placed):
                target.unlink(missing_ok=True)
                if backup is not None and backup.exists():
                    os.replace(backup, target)
            raise ValueError(f"cannot write to the output directory {directory}: {exc.strerror or exc}") from None
        finally:
            shutil.rmtree(staging, ignore_errors=True)


class CommandLineError(ValueError):
    """A malformed command line: reported in one line, like every other error."""


class Parser(argparse.ArgumentParser):
    def error(self, message):
        raise CommandLineError(f"{message} (see '{self.prog} --help')")


def _common(parser: argparse.ArgumentParser, speed_range: bool = False, accelerating: bool = False) -> None:
    """The robot, gait, friction-split and output options; --a only where a command honours it."""
    robot = parser.add_argument_group("robot")
    robot.add_argument(
        "--robot",
        metavar="FILE",
        help="robot TOML file, optionally with a [gait] table (default: the paper's robot, robots/paper.toml)",
    )
    robot.add_argument(
        "--set",
        metavar="NAME=VALUE",
        action="append",
        default=[],
        help='override a robot field; per-leg fields take a 4-item list, e.g. "y_D=[-0.3, 0.3, -0.3, 0.3]"',
    )
    gait = parser.add_argument_group("gait")
    if speed_range:
        gait.add_argument(
            "--v",
            default="0.02:0.24:23",
            metavar="START:STOP:COUNT",
            help="body speeds [m/s], inclusive range or a,b,c (default 0.02:0.24:23)",
        )
    else:
        gait.add_argument("--v", type=float, default=None, help="body speed [m/s] (default 0.12)")
    gait.add_argument("--clearance", type=float, default=None, help="peak swing-foot height H [m] (default 0.05)")
    gait.add_argument(
        "--swing-z",
        metavar="LAW",
        default=None,
        help=f"foot height law during a swing: {', '.join(SWING_Z_LAWS)}, or polynomial coefficients "
        "c0,c1,... of f(u), height = H f(u), u = s/T (default quartic, as printed)",
    )
    gait.add_argument(
        "--swing-x",
        metavar="{" + ",".join(SWING_X_LAWS) + "}",
        default=None,
        help="horizontal slider law during a swing: paper (eq 14 for x_D, the default) or quintic (minimum jerk)",
    )
    if accelerating:
        gait.add_argument(
            "--a",
            type=float,
            default=None,
            help="constant body acceleration [m/s2] from speed --v at t = 0 (default 0: constant speed)",
        )
    forces = parser.add_argument_group("friction split")
    forces.add_argument(
        "--criterion",
        choices=tuple(CRITERIA),
        default="motor-power",
        help="how the friction the equations leave free is chosen (default motor-power, the paper's)",
    )
    forces.add_argument(
        "--stiffness",
        metavar="NORMAL,TANGENTIAL",
        default="1,1",
        help="foot stiffness weights of the foot-force criterion (default 1,1)",
    )
    forces.add_argument(
        "--lateral", action="store_true", help="model lateral friction F_y at the feet and the sum F_y equation"
    )
    parser.add_argument("--out", metavar="DIR", default="out", help="output directory (default out/)")
    parser.add_argument(
        "--threads", type=int, default=None, help="threads for large solves and for sweeps (default: all cores)"
    )


def build_parser() -> argparse.ArgumentParser:
    parser = Parser(
        prog="quadsym",
        description="Exact dynamics of the pantograph quadruped's crawl gait (three feet always down).",
        epilog="Run 'quadsym COMMAND --help' for a command's options and examples.",
    )
    parser.add_argument("--version", action="version", version=f"quadsym {__version__}")
    commands = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    specs = {
        "paper": "reproduce the paper: Figs 7-10, curves, limit speeds and report.md",
        "solve": "forces, foot positions and leg angles over a time grid",
        "limit-speed": "the exact limit speed, the limiting leg and instant, the margin curve",
        "sweep": "scalar results over a grid of robot or gait fields",
        "motors": "motor sizing: peak and RMS force, speed, power and work of the eight slider motors",
        "energy": "cost of transport and peak motor power against speed, for each pair of swing laws",
        "animate": "an animation of the walking machine (GIF): side and top views, forces, support triangle",
        "optimize": "the best design within bounds: maximise or minimise a sweep scalar under upper limits",
    }
    sub = {}
    for name, help_text in specs.items():
        sub[name] = commands.add_parser(
            name,
            help=help_text,
            description=help_text,
            epilog=EXAMPLES[name],
            formatter_class=argparse.RawDescriptionHelpFormatter,
        )
        _common(sub[name], speed_range=name == "energy", accelerating=name == "solve")
    for name in ("paper", "limit-speed", "sweep", "energy"):
        sub[name].add_argument("--no-title", action="store_true", help="figures without titles (for a paper)")
    sub["solve"].add_argument("--t0", type=float, default=0.0, help="first time [s] (default 0)")
    sub["solve"].add_argument("--t1", type=float, default=None, help="last time [s] (default: one period)")
    sub["solve"].add_argument("--n", type=int, default=801, help="number of time points (default 801)")
    sub["solve"].add_argument(
        "--format", choices=("csv", "npz", "json"), default="csv", help="output format (default csv)"
    )
    sub["sweep"].add_argument(
        "--grid",
        metavar="NAME=SPEC",
        action="append",
        default=[],
        required=True,
        help="a swept field: start:stop:count (inclusive) or a,b,c; repeat for more axes",
    )
    sub["sweep"].add_argument(
        "--plot", choices=tuple(SWEEP_LABELS), default="v_max", help="scalar to plot (default v_max)"
    )
    for name in ("sweep", "optimize"):
        sub[name].add_argument("--no-progress", action="store_true", help="no progress bar")
        where = sub[name].add_argument_group("cluster (needs quadsym[dask])").add_mutually_exclusive_group()
        where.add_argument(
            "--scheduler", metavar="ADDRESS", help="run on the Dask cluster at ADDRESS (tcp://HOST:8786)"
        )
        where.add_argument("--workers", type=int, metavar="N", help="run on a local Dask cluster of N worker processes")
    optimize = sub["optimize"]
    optimize.add_argument(
        "--bound",
        metavar="NAME=LOW:HIGH",
        action="append",
        default=[],
        required=True,
        help="a scalar robot field, v or clearance, and its range; repeat for more fields",
    )
    goal = optimize.add_mutually_exclusive_group(required=True)
    goal.add_argument("--maximize", metavar="SCALAR", help="a sweep scalar to maximise (e.g. v_max)")
    goal.add_argument("--minimize", metavar="SCALAR", help="a sweep scalar to minimise (e.g. cost_of_transport)")
    optimize.add_argument(
        "--subject-to",
        metavar="SCALAR=LIMIT",
        action="append",
        default=[],
        help="an upper limit on a sweep scalar, e.g. peak_F_A=1100; repeat for more",
    )
    optimize.add_argument("--seed", type=int, default=0, help="seed of the search (default 0): same seed, same result")
    optimize.add_argument("--generations", type=int, default=300, help="generations at most (default 300)")
    optimize.add_argument("--no-polish", action="store_true", help="no local polish after the evolution")
    for name in ("motors", "energy"):
        sub[name].add_argument(
            "--efficiency", type=float, default=1.0, help="motor and drive efficiency, 0 < eta <= 1 (default 1)"
        )
    sub["animate"].add_argument("--fps", type=float, default=12.0, help="frames per second of gait time (default 12)")
    sub["animate"].add_argument("--periods", type=float, default=1.0, help="gait periods to show (default 1)")
    sub["motors"].add_argument(
        "--screw-lead",
        type=float,
        default=None,
        metavar="MM",
        help="lead of a lead screw per slider [mm]: adds torque [N m] and speed [rpm]",
    )
    return parser


# An error message is cut to this many characters (a huge value must not flood the terminal).
MESSAGE_LIMIT = 600


def main(argv=None) -> int:
    """Run one command; every error is one line 'quadsym: error: ...' on stderr, exit status 2
    (130 for an interrupt), and no file is written unless everything succeeded."""
    try:
        args = build_parser().parse_args(argv)
        directory = _out_directory(args.out)
        if args.threads is not None:
            from .engine import set_threads

            set_threads(args.threads)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", category=RuntimeWarning)
            outputs, summary = COMMANDS[args.command](args)
        written = outputs.commit(directory)
    except KeyboardInterrupt:
        print("quadsym: error: interrupted; no file was written", file=sys.stderr)
        return 130
    except (ValueError, OSError, ImportError, Exception) as exc:  # noqa: B014 - the command line shows no traceback
        if not isinstance(exc, (ValueError, OSError)):
            if os.environ.get("QUADSYM_DEBUG") == "1":
                raise
            exc = f"internal error ({type(exc).__name__}: {exc}); QUADSYM_DEBUG=1 shows the traceback"
        message = " ".join(str(exc).split())
        if len(message) > MESSAGE_LIMIT:
            message = message[: MESSAGE_LIMIT - 3] + "..."
        print(f"quadsym: error: {message}", file=sys.stderr)
        return 2
    for line in summary:
        print(line)
    print("wrote " + ", ".join(str(p) for p in written))
    return 0


def _out_directory(text: str) -> Path:
    if not text.strip():
        raise ValueError("--out must name a directory, got an empty string")
    directory = Path(text)
    if directory.exists() and not directory.is_dir():
        raise ValueError(f"--out {text} exists and is not a directory")
    return directory


def _json(payload) -> str:
    """Strict JSON: NaN and infinities become null."""

    def clean(value):
        if isinstance(value, dict):
            return {k: clean(v) for k, v in value.items()}
        if isinstance(value, (list, tuple)):
            return [clean(v) for v in value]
        if isinstance(value, (float, np.floating)):
            return float(value) if math.isfinite(value) else None
        if isinstance(value, np.integer):
            return int(value)
        if isinstance(value, np.bool_):
            return bool(value)
        return value

    return json.dumps(clean(payload), indent=2, allow_nan=False)


def _swing_z_option(text: str):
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


def _robot_and_gait(args) -> tuple[Robot, Gait, str]:
    """The robot and gait of the command: paper defaults, then the robot file, then the options."""
    robot, gait_fields = load_setup(args.robot)
    robot = apply_assignments(robot, args.set)
    for name in ("v", "clearance", "swing_z", "swing_x", "a"):
        if getattr(args, name, None) is not None:
            gait_fields[name] = getattr(args, name)
    if args.swing_z is not None:
        gait_fields["swing_z"] = _swing_z_option(args.swing_z)
    source = args.robot or "the paper's robot (robots/paper.toml)"
    if args.set:
        source += " with " + ", ".join(args.set)
    return robot, Gait(**gait_fields), source


def _changed_fields(robot: Robot) -> list[str]:
    """'name=value' of the robot fields that differ from the paper's robot."""
    paper = Robot.paper()
    return [
        f"{f.name}={getattr(robot, f.name)!r}"
        for f in dataclasses.fields(Robot)
        if getattr(robot, f.name) != getattr(paper, f.name)
    ]


def robot_label(robot: Robot) -> str:
    """The robot in a few words, for figure subtitles: the paper's, or what differs from it."""
    changed = _changed_fields(robot)
    if not changed:
        return "the paper's robot"
    shown = ", ".join(changed[:3]) + (f" and {len(changed) - 3} more" if len(changed) > 3 else "")
    return f"the paper's robot with {shown}"


def metadata_lines(robot: Robot, gait: Gait, **extra) -> list[str]:
    """What made a file, as '# ' lines: version, robot fields that differ from the paper's, gait, options."""
    changed = _changed_fields(robot)
    lines = [
        f"# quadsym {__version__}",
        "# robot: the paper's" + (" with " + ", ".join(changed) if changed else ""),
        f"# gait: v = {gait.v!r} m/s, a = {gait.a!r} m/s^2, clearance = {gait.clearance!r} m, "
        f"swing_x = {gait.swing_x}, swing_z = {swing_z_label(gait.swing_z)}",
    ]
    lines += [f"# {name}: {value}" for name, value in extra.items()]
    lines.append(f"# date: {datetime.date.today().isoformat()}")
    return lines


# Units of the columns of quadsym solve, by column name without the leg.
SOLVE_UNITS = {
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
}


def _with_unit(name: str) -> str:
    """'N_B1' -> 'N_B1 [N]' (columns without a unit keep their name)."""
    base = name.rsplit("_B", 1)[0] if name[-3:-1] == "_B" else name
    unit = SOLVE_UNITS.get(base, "")
    return f"{name} [{unit}]" if unit else name


def _cell(value) -> str:
    if isinstance(value, (bool, np.bool_)):
        return str(bool(value))
    if isinstance(value, (float, np.floating)):
        return repr(float(value))
    return str(value)


def _split(args):
    from .engine import solver_options

    return solver_options(args.criterion, _stiffness_option(args), args.lateral)


def _stiffness_option(args) -> tuple[float, float]:
    parts = args.stiffness.split(",")
    try:
        values = tuple(float(p) for p in parts)
    except ValueError:
        values = ()
    if len(values) != 2:
        raise ValueError(f"--stiffness expects NORMAL,TANGENTIAL (two numbers), got {short(args.stiffness)}")
    return values


def _csv(header, rows, metadata=()) -> str:
    """CSV text; ``metadata`` lines (each starting with '# ') come first."""
    buffer = io.StringIO()
    for line in metadata:
        buffer.write(line + "\n")
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(header)
    writer.writerows(rows)
    return buffer.getvalue()


def _fmt(value) -> str:
    return repr(float(value)) if isinstance(value, (float, np.floating)) else str(value)


# --- quadsym paper -------------------------------------------------------------------


def command_paper(args):
    from . import plots
    from .curves import QUANTITIES, period_curves
    from .energy import energy
    from .report import (
        clearance_for_speed,
        criteria_table,
        limit_speed_table,
        report_markdown,
        startup_gait,
        statements,
        swing_law_table,
    )

    robot, gait, source = _robot_and_gait(args)
    if not gait.periodic:
        raise ValueError("quadsym paper reproduces the constant-speed case; leave out --a")
    # The figures follow the criterion asked for; the normal forces, and so the
    # limit speeds, depend on lateral friction only.
    split = _split(args)
    lateral = args.lateral
    curves = period_curves(robot, gait, split=split)
    table = limit_speed_table(robot, gait, lateral=lateral)
    clearance_0128 = clearance_for_speed(robot, gait, 0.128, lateral=lateral)
    found = statements(robot, gait, curves, table, clearance_0128, lateral=lateral)
    start = startup_gait(robot, gait)
    start_curves = period_curves(robot, start, points_per_phase=401, split=split)
    outputs = Outputs()
    startup = plots.startup_figure(start_curves, 0.12, start.a)
    for name, content in plots.figure_files(startup, "startup", title=not getattr(args, "no_title", False)).items():
        outputs.add(name, content)
    subtitle = f"{robot_label(robot)}, v = {gait.v} m/s, {gait.laws_label}, H = {gait.clearance} m"
    for quantity in QUANTITIES:
        stem = plots.PAPER_FIGURES[quantity][0]
        figure = plots.force_figure(curves, quantity, subtitle)
        for name, content in plots.figure_files(figure, stem, title=not getattr(args, "no_title", False)).items():
            outputs.add(name, content)
    figure = plots.limit_speed_figure(
        {law: (table[law][0], table[law][1]) for law in table},
        subtitle=f"{robot_label(robot)}, swing x-law {gait.swing_x}",
    )
    for name, content in plots.figure_files(
        figure, "limit_speed_vs_clearance", title=not getattr(args, "no_title", False)
    ).items():
        outputs.add(name, content)
    header = ["t [s]", "phase"] + [f"{q}_{leg} [N]" for q in QUANTITIES for leg in LEGS]
    rows = []
    for k in range(4):
        for j, t in enumerate(curves.t[k]):
            rows.append([_fmt(t), k] + [_fmt(curves.values[q][k][leg, j]) for q in QUANTITIES for leg in range(4)])
    outputs.add(
        "curves.csv", _csv(header, rows, metadata_lines(robot, gait, criterion=args.criterion, lateral=lateral))
    )
    options = (
        ""
        if (args.criterion, lateral) == ("motor-power", False)
        else (f"criterion {args.criterion}" + (", lateral friction" if lateral else ""))
    )
    report = report_markdown(
        robot,
        gait,
        source,
        found,
        table,
        clearance_0128,
        criteria_table(robot, gait, lateral=lateral),
        (start, start_curves),
        swing_law_table(robot, gait, lateral),
        options,
        energy(robot, gait, 1.0, args.criterion, _stiffness_option(args), lateral),
    )
    outputs.add("report.md", report)
    summary = [f"{s.number}. {s.verdict:7} {s.paper}" for s in found]
    return outputs, summary


# --- quadsym solve -------------------------------------------------------------------


def command_solve(args):
    from .api import solve

    robot, gait, _ = _robot_and_gait(args)
    plan = schedule(robot, gait)
    t1 = plan.tau if args.t1 is None else args.t1
    if args.n < 1:
        raise ValueError(f"--n must be at least 1 time point, got {args.n}")
    if not (math.isfinite(args.t0) and math.isfinite(t1)):
        raise ValueError("--t0 and --t1 must be finite")
    if t1 < args.t0:
        raise ValueError(f"--t1 ({t1:g} s) must not be before --t0 ({args.t0:g} s)")
    t = np.linspace(args.t0, t1, args.n)
    result = solve(robot, gait, t, criterion=args.criterion, stiffness=_stiffness_option(args), lateral=args.lateral)
    columns = {
        "t": t,
        "phase": result.phase.astype(np.int64),
        "stability_margin": result.stability_margin,
        "min_normal": result.min_normal,
    }
    notes = []
    for leg, name in enumerate(LEGS):
        phi = np.degrees(result.phi[leg]) % 360.0
        lo, hi = PHI_RANGE[leg]
        inside = phi_in_range(phi, lo, hi)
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
        if not inside.all():
            outside = phi[~inside]
            far = outside[np.argmax(np.minimum(np.abs(outside - lo), np.abs(outside - hi)))]
            notes.append(f"{name} reaches {far:.2f} deg (range {lo:g}-{hi:g}) at {np.count_nonzero(~inside)} points")
    if notes:
        print(
            f"quadsym: warning: phi leaves the mechanical range of {len(notes)} legs of {t.size} points: "
            + "; ".join(notes),
            file=sys.stderr,
        )
    outputs = Outputs()
    metadata = metadata_lines(robot, gait, criterion=args.criterion, lateral=args.lateral)
    units = {name: _with_unit(name)[len(name) + 2 : -1] for name in columns}
    if args.format == "csv":
        names = list(columns)
        rows = zip(*[[_cell(v) for v in columns[n]] for n in names])
        outputs.add("solve.csv", _csv([_with_unit(n) for n in names], rows, metadata))
    elif args.format == "npz":
        buffer = io.BytesIO()
        np.savez(
            buffer,
            metadata=np.array("\n".join(line[2:] for line in metadata)),
            units=np.array([f"{k}={v}" for k, v in units.items()]),
            **columns,
        )
        outputs.add("solve.npz", buffer.getvalue())
    else:
        payload = {
            "units": units,
            "T": plan.T,
            "tau": plan.tau,
            "metadata": [line[2:] for line in metadata],
            "columns": {k: np.asarray(v).tolist() for k, v in columns.items()},
        }
        outputs.add("solve.json", _json(payload))
    summary = [
        f"solved {t.size} time points from {args.t0:g} s to {t1:g} s (T = {plan.T:.4g} s, tau = {plan.tau:.4g} s)"
    ]
    return outputs, summary


# --- quadsym limit-speed -------------------------------------------------------------


def command_limit_speed(args):
    from . import plots
    from .api import solve
    from .limit import limit_speed

    robot, gait, _ = _robot_and_gait(args)
    stiffness = _stiffness_option(args)
    limit = limit_speed(robot, gait, lateral=args.lateral)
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
        "reason": limit.reason,
        "metadata": [line[2:] for line in metadata_lines(robot, gait, lateral=args.lateral)],
    }
    summary = [f"limit speed v_max = {limit.v:.6g} m/s ({gait.laws_label}, clearance {gait.clearance} m)"]
    summary.append(f"limited by {limit.leg or '-'}: {limit.reason}")
    if 0.0 < limit.v < math.inf:
        summary.append(f"at t = {limit.t:.6g} s, phase {limit.phase}, {100 * limit.fraction:.4g} % into the period")
        at_limit = dataclasses.replace(gait, v=limit.v)
        T = schedule(robot, at_limit).T
        t = np.linspace(0.0, 4 * T, 4001)
        # the normal forces depend on lateral friction, not on the criterion
        result = solve(robot, at_limit, t, criterion=args.criterion, stiffness=stiffness, lateral=args.lateral)
        margin = np.min(np.where(result.support, result.N, np.inf), axis=0)
        outputs.add(
            "margin.csv",
            _csv(
                ["t [s]", "min_N [N]"],
                [[_fmt(a), _fmt(b)] for a, b in zip(t, margin)],
                metadata_lines(robot, at_limit, lateral=args.lateral),
            ),
        )
        figure = plots.margin_figure(t, margin, T, limit.v, f"{limit.leg}, {limit.reason}")
        for name, content in plots.figure_files(figure, "margin", title=not getattr(args, "no_title", False)).items():
            outputs.add(name, content)
        record["margin_min_N"] = float(margin.min())
    else:
        summary.append("no margin curve: the limit speed is " + ("zero" if limit.v == 0 else "unbounded"))
    outputs.add("limit_speed.json", _json(record))
    return outputs, summary


# --- quadsym sweep -------------------------------------------------------------------


def command_sweep(args):
    from . import plots
    from .sweep import LAW_FIELDS, linspace_axis, sweep

    robot, gait, _ = _robot_and_gait(args)
    grid = {}
    for spec in args.grid:
        name, sep, values = spec.partition("=")
        if not sep or not name.strip():
            raise ValueError(f"--grid expects NAME=SPEC, got {short(spec)}")
        name = name.strip()
        if name in grid:
            raise ValueError(f"--grid {name} is given twice")
        grid[name] = values.split(",") if name in LAW_FIELDS else linspace_axis(values)
    progress = not args.no_progress and sys.stderr.isatty()
    with _cluster(args) as client:
        result = sweep(
            robot,
            gait,
            grid,
            progress=progress,
            criterion=args.criterion,
            stiffness=_stiffness_option(args),
            lateral=args.lateral,
            client=client,
        )
    outputs = Outputs()
    rows = list(result.rows())
    header = list(rows[0])
    units = {**FIELD_UNITS, "v": "m/s", "clearance": "m", **{q.name: q.unit for q in SWEEP_SCALARS}}
    titled = [f"{name} [{units[name]}]" if units.get(name) else name for name in header]
    metadata = metadata_lines(robot, gait, criterion=args.criterion, lateral=args.lateral)
    outputs.add("sweep.csv", _csv(titled, [[_cell(row[h]) for h in header] for row in rows], metadata))
    summary = [f"swept {result.valid.size} cases over {', '.join(result.axes)}; {int(result.valid.sum())} possible"]
    if not result.valid.all():
        first = next(row for row in rows if not row["valid"])
        summary.append(f"{int((~result.valid).sum())} impossible, e.g. {first['error']}")
    if len(result.axes) <= 2 and result.valid.any():
        laws = f"{robot_label(robot)}, v = {gait.v} m/s, {gait.laws_label}, H = {gait.clearance} m"
        figure = plots.sweep_figure(result, args.plot, SWEEP_LABELS[args.plot], laws, units)
        for name, content in plots.figure_files(
            figure, f"sweep_{args.plot}", title=not getattr(args, "no_title", False)
        ).items():
            outputs.add(name, content)
    elif len(result.axes) > 2:
        summary.append("no plot for more than two grid fields")
    return outputs, summary


def _cluster(args):
    """The Dask client that --scheduler or --workers asks for (a context; None without them)."""
    from .cluster import cluster_client

    if args.workers is not None and args.workers < 1:
        raise ValueError(f"--workers must be at least 1, got {args.workers}")
    return cluster_client(args.scheduler, args.workers)


# --- quadsym optimize ---------------------------------------------------------------


def _pairs(specs, option: str, parse) -> dict:
    pairs = {}
    for spec in specs:
        name, sep, value = spec.partition("=")
        name = name.strip()
        if not sep or not name:
            raise ValueError(f"{option} expects NAME=VALUE, got {short(spec)}")
        if name in pairs:
            raise ValueError(f"{option} {name} is given twice")
        pairs[name] = parse(name, value.strip())
    return pairs


def _bound(name: str, text: str) -> tuple[float, float]:
    low, sep, high = text.partition(":")
    try:
        if not sep:
            raise ValueError
        return float(low), float(high)
    except ValueError:
        raise ValueError(f"--bound {name} expects LOW:HIGH, got {short(text)}") from None


def _limit(name: str, text: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise ValueError(f"--subject-to {name} expects a number, got {short(text)}") from None


def command_optimize(args):
    from . import plots
    from .optimize import optimize
    from .robotfile import setup_to_toml

    robot, gait, _ = _robot_and_gait(args)
    bounds = _pairs(args.bound, "--bound", _bound)
    limits = _pairs(args.subject_to, "--subject-to", _limit)
    if args.generations < 1:
        raise ValueError(f"--generations must be at least 1, got {args.generations}")
    progress = not args.no_progress and sys.stderr.isatty()
    with _cluster(args) as client:
        best = optimize(
            robot,
            gait,
            bounds,
            maximize=args.maximize,
            minimize=args.minimize,
            subject_to=limits,
            criterion=args.criterion,
            stiffness=_stiffness_option(args),
            lateral=args.lateral,
            seed=args.seed,
            generations=args.generations,
            polish=not args.no_polish,
            progress=progress,
            client=client,
        )
    units = {**FIELD_UNITS, "v": "m/s", "clearance": "m", **{q.name: q.unit for q in SWEEP_SCALARS}}

    def with_units(name, value):
        return f"{name} = {value:.6g}" + (f" {units[name]}" if units.get(name) else "")

    where = ", ".join(with_units(name, value) for name, value in best.x.items())
    problem = f"{best.sense} {best.objective}" + (
        " subject to " + ", ".join(f"{n} <= {v:g}" for n, v in limits.items()) if limits else ""
    )
    header = "\n".join(
        [
            f"The optimum of quadsym {__version__} optimize: {problem}",
            f"over {', '.join(f'{n} in [{lo:g}, {hi:g}]' for n, (lo, hi) in bounds.items())}, seed {args.seed}.",
            f"{with_units(best.objective, best.value)} at {where}.",
        ]
    )
    outputs = Outputs()
    outputs.add("optimum.toml", setup_to_toml(best.robot, best.gait, header))
    record = {
        "objective": best.objective,
        "sense": best.sense,
        "value": best.value,
        "x": best.x,
        "subject_to": limits,
        "bounds": {name: list(pair) for name, pair in bounds.items()},
        "scalars": best.scalars,
        "evaluations": best.evaluations,
        "seed": args.seed,
        "history": best.history.tolist(),
    }
    outputs.add("optimum.json", _json(record))
    label = SWEEP_LABELS.get(best.objective, best.objective)
    figure = plots.convergence_figure(best.history, label, best.sense, problem, polished=not args.no_polish)
    for name, content in plots.figure_files(figure, "convergence").items():
        outputs.add(name, content)
    summary = [f"{with_units(best.objective, best.value)} at {where} ({best.evaluations} evaluations)"]
    summary += [f"  {with_units(name, best.scalars[name])} (limit {limit:g})" for name, limit in limits.items()]
    summary.append(f"use it: quadsym paper --robot {Path(args.out) / 'optimum.toml'}")
    return outputs, summary


# --- quadsym animate ----------------------------------------------------------------


def command_animate(args):
    from .animation import animate

    robot, gait, _ = _robot_and_gait(args)
    subtitle = f"{robot_label(robot)}, v = {gait.v} m/s, {gait.laws_label}, H = {gait.clearance} m"
    outputs = Outputs()
    gif, mp4 = animate(robot, gait, args.fps, args.periods, subtitle, mp4=True)
    outputs.add("walk.gif", gif)
    if mp4 is not None:
        outputs.add("walk.mp4", mp4)
    note = "" if mp4 is not None else " (no MP4: ffmpeg is not installed)"
    return outputs, [f"animated {args.periods:g} period(s) at {args.fps:g} frames per second{note}"]


# --- quadsym motors and quadsym energy --------------------------------------------


def command_motors(args):
    from .energy import MOTOR_COLUMNS, MOTOR_NAMES, energy, motor_markdown, motor_rows

    robot, gait, source = _robot_and_gait(args)
    lead = None if args.screw_lead is None else args.screw_lead / 1000.0
    result = energy(robot, gait, args.efficiency, args.criterion, _stiffness_option(args), args.lateral)
    rows = motor_rows(result, lead)
    metadata = metadata_lines(robot, gait, criterion=args.criterion, lateral=args.lateral, efficiency=args.efficiency)
    table = motor_markdown(result, rows)
    text = [f"# Motor sizing: {source}", "", *[f"- {line[2:]}" for line in metadata], "", *table, ""]
    outputs = Outputs()
    outputs.add("motors.md", "\n".join(text))
    keys = [k for k in MOTOR_COLUMNS if k in rows[0]]
    header = ["leg", "motor"] + [MOTOR_COLUMNS[k][0] for k in keys]
    body = [[row["leg"], MOTOR_NAMES[row["motor"]]] + [_fmt(row[k]) for k in keys] for row in rows]
    outputs.add("motors.csv", _csv(header, body, metadata))
    return outputs, table


def command_energy(args):
    from . import plots
    from .energy import energy
    from .limit import limit_speed
    from .sweep import linspace_axis

    speeds = linspace_axis(args.v)
    if speeds.size == 0 or not np.all(speeds > 0):
        raise ValueError(f"--v must give speeds > 0 m/s, got {short(args.v)}")
    args.v = None
    robot, gait, source = _robot_and_gait(args)
    if not gait.periodic:
        raise ValueError("quadsym energy is defined at constant speed; leave out --a")
    stiffness = _stiffness_option(args)
    curves, limits = {}, {}
    for swing_x in SWING_X_LAWS:
        for swing_z in SWING_Z_LAWS:
            laws = dataclasses.replace(gait, swing_x=swing_x, swing_z=swing_z)
            label = f"{swing_x} x, {swing_z} z"
            figures = [
                energy(
                    robot,
                    dataclasses.replace(laws, v=float(v)),
                    args.efficiency,
                    args.criterion,
                    stiffness,
                    args.lateral,
                )
                for v in speeds
            ]
            curves[label] = (
                np.array([f.cost_of_transport for f in figures]),
                np.array([f.peak_power.max() for f in figures]),
            )
            limits[label] = limit_speed(robot, laws, lateral=args.lateral).v
    outputs = Outputs()
    figure = plots.energy_figure(speeds, curves, limits, f"{robot_label(robot)}, H = {gait.clearance} m")
    for name, content in plots.figure_files(
        figure, "energy_vs_speed", title=not getattr(args, "no_title", False)
    ).items():
        outputs.add(name, content)
    header = ["v [m/s]"]
    for label in curves:
        tag = label.replace(" x, ", "_").replace(" z", "")
        header += [f"cost_of_transport_{tag} [-]", f"peak_power_{tag} [W]"]
    rows = [[_fmt(v)] + [_fmt(c[j][i]) for c in curves.values() for j in range(2)] for i, v in enumerate(speeds)]
    limit_lines = [f"# limit speed, {label}: {value!r} m/s" for label, value in limits.items()]
    metadata = metadata_lines(robot, gait, criterion=args.criterion, lateral=args.lateral, efficiency=args.efficiency)
    outputs.add("energy_vs_speed.csv", _csv(header, rows, metadata + limit_lines))
    summary = [f"cost of transport and peak motor power at {speeds.size} speeds for {len(curves)} pairs of swing laws"]
    summary += [f"limit speed, {label}: {value:.4g} m/s" for label, value in limits.items()]
    return outputs, summary


COMMANDS = {
    "paper": command_paper,
    "solve": command_solve,
    "limit-speed": command_limit_speed,
    "sweep": command_sweep,
    "motors": command_motors,
    "energy": command_energy,
    "animate": command_animate,
    "optimize": command_optimize,
}

if __name__ == "__main__":
    sys.exit(main())
