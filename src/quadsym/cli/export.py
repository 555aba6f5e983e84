"""quadsym export --mjcf FILE: the robot and gait as an MJCF file for the MuJoCo physics
engine, with keyframes at the given times holding quadsym's planned state and thrusts."""

from __future__ import annotations

from pathlib import Path

from quadsym.cli import options

NAME = "export"
HELP = "the robot as an MJCF file for MuJoCo, with keyframes of quadsym's planned states and thrusts"
EXAMPLES = """examples:
  quadsym export --mjcf walker.xml                              the paper's robot and gait
  quadsym export --mjcf walker.xml --times 0.5,1.5,2.5 --check  keyframes, and MuJoCo's check at them
  quadsym export --mjcf ramp.xml --slope 10 --swing-z septic --times 1,3"""
STEPS = True
WRITES_FILES = False  # it writes the file --mjcf names
LATERAL = True  # MuJoCo's feet have friction across the walking direction too
MAX_TIMES = 1000


def add_arguments(parser) -> None:
    parser.add_argument("--mjcf", metavar="FILE", required=True, help="the MJCF file to write (e.g. walker.xml)")
    parser.add_argument(
        "--times",
        default="",
        metavar="T1,T2,...",
        help="keyframes at these times [s], each the planned qpos, qvel and quadsym's thrusts as ctrl",
    )
    parser.add_argument(
        "--friction",
        type=float,
        default=None,
        help="the feet's friction coefficient in MuJoCo (default: --mu, the split's, else 0.8)",
    )
    parser.add_argument(
        "--no-lateral",
        dest="lateral",
        action="store_false",
        default=None,
        help="thrusts from the split without lateral friction (default: with it, as MuJoCo's feet have)",
    )
    parser.add_argument(
        "--check",
        action="store_true",
        help="run MuJoCo's forward dynamics at each keyframe and print how it compares with quadsym",
    )


def times_option(text: str) -> list[float]:
    if not text.strip():
        return []
    try:
        values = [float(part) for part in text.split(",")]
    except ValueError:
        raise ValueError(f"--times expects times in seconds separated by commas, got {text[:60]!r}") from None
    options.at_most("--times", len(values), MAX_TIMES, "keyframes in one file")
    return values


def run(args):
    from quadsym.cli.output import Outputs
    from quadsym.sim.mjcf import export_mjcf, split_text

    robot, gait, _ = options.robot_and_gait(args)
    split = options.split_value(args)
    times = times_option(args.times)
    path = Path(args.mjcf)
    if path.suffix.lower() != ".xml":
        raise ValueError(f"--mjcf names an .xml file, got {str(path)[:80]!r}")
    if not path.parent.is_dir():
        raise ValueError(f"--mjcf: the folder {str(path.parent)[:80]!r} does not exist")
    if args.check and not times:
        raise ValueError("--check needs keyframes: give --times")
    export_mjcf(robot, gait, path, times=times, split=split, friction=args.friction)
    lines = [f"wrote {path}: {len(times)} keyframe(s), {split_text(split)}"]
    if args.check:
        from quadsym.sim.check import engine_check

        check = engine_check(robot, gait, times, split=split)
        from quadsym.sim.check import CHECK_FRICTION
        from quadsym.sim.mjcf import feet_friction

        used = feet_friction(None, split, CHECK_FRICTION)
        lines += [f"MuJoCo's check at the keyframes (feet friction {used:g}):"] + [
            "  " + line for line in check.lines()
        ]
    return Outputs(), lines
