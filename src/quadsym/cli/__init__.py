"""The ``quadsym`` command line: one module per command, the shared options in
``options``, and what the commands write in ``output``.

A command module has NAME, HELP and EXAMPLES, ``add_arguments(parser)`` for its
own options and ``run(args) -> (Outputs, summary lines)``; listing it in
COMMAND_MODULES is all it takes to add one.  ``DESIGN = False`` leaves out the
robot, gait and friction-split options (a command that reads a saved file);
``WRITES_FILES = False`` leaves out --out (a command that writes nothing);
``STEPS = True`` takes stepped ground (--step, --stairs, a robot file's
[gait.ground]); every other command refuses it in one line.  ``LATERAL = True``
models lateral friction unless --no-lateral (or the robot file) says otherwise.
"""

from __future__ import annotations

import argparse
import os
import sys
import warnings

from quadsym import __version__
from quadsym.cli import (
    animate,
    energy,
    explore,
    export,
    limit_speed,
    motors,
    optimize,
    options,
    paper,
    plot,
    simulate,
    solve,
    steps,
    sweep,
    terrain,
)
from quadsym.cli.output import Outputs, out_directory

COMMAND_MODULES = (
    paper,
    solve,
    limit_speed,
    sweep,
    plot,
    motors,
    energy,
    animate,
    optimize,
    terrain,
    steps,
    explore,
    export,
    simulate,
)
COMMANDS = {module.NAME: module.run for module in COMMAND_MODULES}
# What Ctrl-C prints, for a command that runs until it is stopped.
INTERRUPTED = {module.NAME: module.INTERRUPTED for module in COMMAND_MODULES if hasattr(module, "INTERRUPTED")}
# An error message is cut to this many characters (a huge value must not flood the terminal).
MESSAGE_LIMIT = 600


def build_parser() -> argparse.ArgumentParser:
    parser = options.Parser(
        prog="quadsym",
        description="Exact dynamics of the pantograph quadruped's crawl gait (three or four feet down).",
        epilog="Run 'quadsym COMMAND --help' for a command's options and examples.",
    )
    parser.add_argument("--version", action="version", version=f"quadsym {__version__}")
    commands = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for module in COMMAND_MODULES:
        sub = commands.add_parser(
            module.NAME,
            help=module.HELP,
            description=module.HELP,
            epilog=module.EXAMPLES,
            formatter_class=argparse.RawDescriptionHelpFormatter,
        )
        if getattr(module, "DESIGN", True):  # a command that reads a saved file takes no robot or gait
            options.add_robot_options(sub)
            speed_range, accelerating = getattr(module, "SPEED_RANGE", False), getattr(module, "ACCELERATING", False)
            options.add_gait_options(sub, speed_range=speed_range, accelerating=accelerating)
            options.add_split_options(sub, mu=not getattr(module, "OWN_MU", False))
            sub.set_defaults(
                stepped_ground=getattr(module, "STEPS", False), lateral_default=getattr(module, "LATERAL", False)
            )
        options.add_output_options(sub, out=getattr(module, "WRITES_FILES", True))
        module.add_arguments(sub)
    return parser


def one_line(exc: BaseException | str) -> str:
    """An error as one line of at most MESSAGE_LIMIT characters."""
    message = " ".join(str(exc).split())
    return message if len(message) <= MESSAGE_LIMIT else message[: MESSAGE_LIMIT - 3] + "..."


def collect_gait_warnings(command: str) -> dict:
    """The GaitWarnings of the run by kind: the first message and how many solves gave
    one, to print as one line each when the run succeeds; none from ``paper``, whose
    report discusses the paper's own infeasible case.  Other warnings show as usual."""
    from quadsym.dynamics.api import GaitWarning

    collected: dict = {}
    if command == "paper":
        warnings.simplefilter("ignore", category=GaitWarning)
        return collected
    warnings.simplefilter("always", category=GaitWarning)
    shown = warnings.showwarning

    def collect(message, category, filename, lineno, file=None, line=None):
        if not issubclass(category, GaitWarning):
            shown(message, category, filename, lineno, file, line)
            return
        first, count = collected.get(message.kind, (one_line(str(message)), 0))
        collected[message.kind] = (first, count + 1)

    warnings.showwarning = collect
    return collected


def warning_lines(collected: dict) -> list[str]:
    """One line per kind of GaitWarning: its first message, and how many more solves gave one."""
    lines = []
    for first, count in collected.values():
        more = f" (and in {count - 1} more of this run's solves)" if count > 1 else ""
        lines.append(f"quadsym: warning: {first}{more}")
    return lines


def main(argv=None) -> int:
    """Run one command; every error is one line 'quadsym: error: ...' on stderr, exit status 2
    (130 for an interrupt), and no file is written unless everything succeeded."""
    args = None
    try:
        args = build_parser().parse_args(argv)
        directory = out_directory(args.out) if hasattr(args, "out") else None
        if args.threads is not None:
            from quadsym.dynamics.engine import set_threads

            set_threads(args.threads)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", category=RuntimeWarning)
            notes = collect_gait_warnings(args.command)
            outputs, summary = COMMANDS[args.command](args)
        written = outputs.commit(directory) if directory is not None else None
    except KeyboardInterrupt:
        print(
            f"quadsym: {INTERRUPTED.get(getattr(args, 'command', None), 'error: interrupted; no file was written')}",
            file=sys.stderr,
        )
        return 130
    except (ValueError, OSError, ImportError, Exception) as exc:  # noqa: B014 - the command line shows no traceback
        if not isinstance(exc, (ValueError, OSError, ImportError)):  # a missing extra says which
            if os.environ.get("QUADSYM_DEBUG") == "1":
                raise
            exc = f"internal error ({type(exc).__name__}: {exc}); QUADSYM_DEBUG=1 shows the traceback"
        print(f"quadsym: error: {one_line(exc)}", file=sys.stderr)
        return 2
    for line in warning_lines(notes):
        print(line, file=sys.stderr)
    for line in summary:
        print(line)
    if written is not None:
        print("wrote " + ", ".join(str(p) for p in written))
    return 0


__all__ = ["COMMANDS", "Outputs", "build_parser", "main"]

if __name__ == "__main__":
    sys.exit(main())
