"""quadsym optimize: the best design within bounds, under upper limits on sweep scalars."""

from __future__ import annotations

import math
from pathlib import Path

from quadsym import __version__
from quadsym.cli import options
from quadsym.cli.output import FIELD_AND_SCALAR_UNITS, SWEEP_LABELS, Outputs, json_text
from quadsym.model.inputs import short

NAME = "optimize"
STEPS = True  # over stepped ground case by case; the stairs' rise and tread as fields
HELP = "the best design within bounds: maximise or minimise a sweep scalar under upper limits"
EXAMPLES = """examples:
  quadsym optimize --bound L2=0.30:0.60 --bound h=0.10:0.22 --maximize v_max --subject-to peak_F_A=1100 \\
                   --swing-z septic               the fastest robot whose vertical motors stay under 1100 N
  quadsym optimize --bound v=0.05:0.2 --minimize cost_of_transport --subject-to peak_power=40
  quadsym optimize --bound clearance=0.08:0.16 --maximize v_max --stairs 0.03,0.3,3,1.6 --duty 0.85 \
                   --swing-z septic --generations 5   the swing height that climbs 3 cm stairs fastest
  quadsym paper --robot out/optimum.toml         the optimum, as any command takes it"""


def add_arguments(parser) -> None:
    options.add_cluster_options(parser)
    parser.add_argument(
        "--bound",
        metavar="NAME=LOW:HIGH",
        action="append",
        default=[],
        required=True,
        help="a scalar robot field, v or clearance, and its range; repeat for more fields",
    )
    goal = parser.add_mutually_exclusive_group(required=True)
    goal.add_argument("--maximize", metavar="SCALAR", help="a sweep scalar to maximise (e.g. v_max)")
    goal.add_argument("--minimize", metavar="SCALAR", help="a sweep scalar to minimise (e.g. cost_of_transport)")
    parser.add_argument(
        "--subject-to",
        metavar="SCALAR=LIMIT",
        action="append",
        default=[],
        help="an upper limit on a sweep scalar, e.g. peak_F_A=1100; repeat for more",
    )
    parser.add_argument("--seed", type=int, default=0, help="seed of the search (default 0): same seed, same result")
    parser.add_argument(
        "--generations",
        type=int,
        default=300,
        help=f"generations at most, up to {options.MAX_GENERATIONS} (default 300)",
    )
    parser.add_argument("--no-polish", action="store_true", help="no local polish after the evolution")
    options.add_at_option(parser, "v_max when maximising v_max, else gait")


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


def with_units(name: str, value: float) -> str:
    unit = FIELD_AND_SCALAR_UNITS.get(name)
    return f"{name} = {value:.6g}" + (f" {unit}" if unit else "")


def run(args):
    from quadsym.studies.optimize import optimize

    robot, gait, _ = options.robot_and_gait(args)
    bounds = options.pairs(args.bound, "--bound", _bound)
    limits = options.pairs(args.subject_to, "--subject-to", _limit)
    if args.generations < 1:
        raise ValueError(f"--generations must be at least 1, got {args.generations}")
    options.at_most("--generations", args.generations, options.MAX_GENERATIONS, "hours of search at the limit")
    with options.cluster(args) as client:
        best = optimize(
            robot,
            gait,
            bounds,
            maximize=args.maximize,
            minimize=args.minimize,
            subject_to=limits,
            seed=args.seed,
            generations=args.generations,
            polish=not args.no_polish,
            progress=options.progress_wanted(args),
            client=client,
            at=options.at_option(args.at),
            scale_masses=args.scale_masses,
            **options.solve_options(args),
        )
    return _write(args, best, bounds, limits)


def _write(args, best, bounds: dict, limits: dict):
    """optimum.toml, optimum.json and the convergence figure; the summary lines."""
    from quadsym.model.robotfile import setup_to_toml
    from quadsym.present import plots

    where = ", ".join(with_units(name, value) for name, value in best.x.items())
    problem = f"{best.sense} {best.objective}" + (
        " subject to " + ", ".join(f"{n} <= {v:g}" for n, v in limits.items()) if limits else ""
    )
    header = "\n".join(
        [
            f"The optimum of quadsym {__version__} optimize: {problem}",
            f"over {', '.join(f'{n} in [{lo:g}, {hi:g}]' for n, (lo, hi) in bounds.items())}, seed {args.seed}.",
            f"{with_units(best.objective, best.value)} at {where}; the figures hold {best.at}.",
            *[
                f"{name} lies on its {end} bound: the best design may lie beyond it."
                for name, end in best.on_bound.items()
            ],
        ]
    )
    outputs = Outputs()
    outputs.add("optimum.toml", setup_to_toml(best.robot, best.gait, header, split=options.split_value(args)))
    record = {
        "objective": best.objective,
        "sense": best.sense,
        "value": best.value,
        "x": best.x,
        "subject_to": limits,
        "bounds": {name: list(pair) for name, pair in bounds.items()},
        "scalars": best.scalars,
        # JSON has no infinity: these scalars are null above because they are unbounded
        "scalars_unbounded": [name for name, value in best.scalars.items() if value == math.inf],
        "speed": best.speed,
        "at": best.at,
        "on_bound": best.on_bound,
        "evaluations": best.evaluations,
        "seed": args.seed,
        "history": best.history.tolist(),
    }
    outputs.add("optimum.json", json_text(record))
    label = SWEEP_LABELS.get(best.objective, best.objective)
    figure = plots.convergence_figure(best.history, label, best.sense, problem, polished=not args.no_polish)
    outputs.add_figure(figure, "convergence")
    summary = [f"{with_units(best.objective, best.value)} at {where} ({best.evaluations} evaluations)"]
    summary += [f"  {with_units(name, best.scalars[name])} (limit {limit:g})" for name, limit in limits.items()]
    summary.append(f"  the figures hold {best.at}")
    summary += [
        f"  {name} is on its {end} bound: the best design may lie beyond it" for name, end in best.on_bound.items()
    ]
    command = "steps" if best.gait.stepped else "paper"  # quadsym paper takes flat ground only
    summary.append(f"use it: quadsym {command} --robot {Path(args.out) / 'optimum.toml'}")
    return outputs, summary
