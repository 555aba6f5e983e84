"""The best design under limits: differential evolution over robot and gait fields.

Every generation is one call of the batch kernels (a population of cases at
once, or spread over a Dask cluster), then a local polish (SLSQP) from the
best design found.  A design is feasible when it can walk at all (valid) and
every scalar in ``subject_to`` is at most its limit; infeasible designs rank
behind every feasible one, by how far they miss.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from quadsym.dynamics import failures
from quadsym.dynamics import tables as columns
from quadsym.dynamics.engine import (
    check_bank,
    check_four_feet_split,
    check_robot_and_gait,
    public_entry,
)
from quadsym.dynamics.split import Split, chosen_split
from quadsym.model.gait import Gait
from quadsym.model.inputs import flag, real, short, thread_cap
from quadsym.model.quantities import OBJECTIVES, SWEEP_SCALARS
from quadsym.model.robot import Robot
from quadsym.studies import cluster
from quadsym.studies.cases import at_text, evaluate_cases, speed_fraction, with_scaled_masses
from quadsym.studies.limit import limit_split
from quadsym.studies.stepped_cases import (
    GROUND_FIELDS,
    check_ground_fields,
    evaluate_stepped_cases,
    stairs_ground,
    stepped_design,
)
from quadsym.studies.sweep import GAIT_FIELDS, LAW_FIELDS, ROBOT_FIELDS, progress_bar

SCALAR_UNITS = {q.name: q.unit for q in SWEEP_SCALARS}
# Fields with bounds: scalar robot fields, the gait's numbers, the stairs' rise and tread.
BOUNDED_FIELDS = ROBOT_FIELDS + tuple(name for name in GAIT_FIELDS if name not in LAW_FIELDS) + GROUND_FIELDS
# An infeasible design ranks behind every feasible one: its penalty starts here.
INFEASIBLE = 1e30
# Population size per bounded field (scipy's popsize) and generations at most.
POPULATION_PER_FIELD = 15
MAX_GENERATIONS = 300
# The most generations a search may be given (quadsym optimize --generations alike).
GENERATIONS_LIMIT = 100_000


@dataclass(frozen=True, repr=False)
class Optimum:
    """The best design found.

    robot, gait: the optimum; value: the objective there; scalars: every sweep
    scalar there; evaluations: cases evaluated in all; history: the best
    feasible objective after each generation (NaN before one is found), then
    after the polish; objective, sense: what was optimised ("maximize" or
    "minimize"); subject_to: the limits; x: the bounded fields' values.
    speed: the body speed [m/s] at which the scalars other than v_max hold, and
    ``at`` where that is, in words ("at v_max", "at the gait's speed"); with a
    fraction of v_max the optimum's gait walks at that speed.  on_bound: the
    bounded fields whose optimum lies on a bound ("low" or "high"): the best
    design may lie beyond it.
    """

    robot: Robot
    gait: Gait
    value: float
    scalars: dict
    evaluations: int
    history: np.ndarray
    objective: str
    sense: str
    subject_to: dict
    x: dict = field(default_factory=dict)
    speed: float = math.nan
    at: str = "at the gait's speed"
    on_bound: dict = field(default_factory=dict)

    def __repr__(self) -> str:
        fields = ", ".join(f"{name} = {value:.6g}" for name, value in self.x.items())
        bound = "".join(f"; {name} on its {end} bound" for name, end in self.on_bound.items())
        return (
            f"Optimum({self.objective} = {self.value:.6g} at {fields}; figures {self.at}{bound}; "
            f"{self.evaluations} evaluations)"
        )


def parse_bounds(robot: Robot, gait: Gait, bounds) -> dict:
    """Check ``bounds`` (field -> (low, high)); both ends must make a valid robot or gait."""
    if not isinstance(bounds, Mapping) or not bounds:
        raise ValueError(f"bounds must be a non-empty mapping of field names to (low, high), got {short(bounds)}")
    parsed = {}
    for name, pair in bounds.items():
        if name in LAW_FIELDS:
            raise ValueError(f"{name} is a choice of law, not a number: optimise each law separately")
        if name not in BOUNDED_FIELDS:
            raise ValueError(f"unknown field {short(name)} in bounds; known: {', '.join(sorted(BOUNDED_FIELDS))}")
        if isinstance(pair, (str, bytes)) or not hasattr(pair, "__len__") or len(pair) != 2:
            raise ValueError(f"bounds[{name!r}] must be a pair (low, high), got {short(pair)}")
        low, high = real(f"bounds[{name!r}] low", pair[0]), real(f"bounds[{name!r}] high", pair[1])
        if not low < high:
            raise ValueError(f"bounds[{name!r}] needs low < high, got ({low:g}, {high:g})")
        for end in (low, high):
            try:
                if name in ROBOT_FIELDS:
                    robot.replace(**{name: end})
                elif name in GROUND_FIELDS:
                    stairs_ground(gait, **{name: end})
                else:
                    dataclasses.replace(gait, **{name: end})
            except ValueError as exc:
                raise ValueError(f"bounds[{name!r}] = ({low:g}, {high:g}) leaves the field's range: {exc}") from None
        parsed[name] = (low, high)
    return parsed


def _objective(maximize, minimize) -> tuple[str, str]:
    if (maximize is None) == (minimize is None):
        raise ValueError("give exactly one of maximize= and minimize= (a sweep scalar)")
    name = maximize if maximize is not None else minimize
    if name not in OBJECTIVES:
        raise ValueError(f"cannot optimise {short(name)}; choose one of {', '.join(OBJECTIVES)}")
    return name, "maximize" if maximize is not None else "minimize"


def _limits(subject_to) -> dict:
    if subject_to is None:
        return {}
    if not isinstance(subject_to, Mapping):
        raise ValueError(f"subject_to must map sweep scalars to upper limits, got {short(subject_to)}")
    limits = {}
    for name, limit in subject_to.items():
        if name not in OBJECTIVES:
            raise ValueError(f"cannot limit {short(name)}; choose among {', '.join(OBJECTIVES)}")
        limits[name] = real(f"subject_to[{name!r}]", limit)
    return limits


class _Problem:
    """Population evaluation with its bookkeeping (cases counted, best feasible design)."""

    def __init__(self, robot, gait, chosen, names, objective, sense, limits, client, threads, fraction):
        self.robot, self.gait, self.names, self.fraction = robot, gait, names, fraction
        self.chosen, self.split = chosen, chosen.terms
        # Over stepped ground each design runs through the public studies (stepped_cases).
        self.stepped = gait.stepped or any(name in GROUND_FIELDS for name in names)
        self.scale_masses = False
        self.objective, self.sign, self.limits = objective, -1.0 if sense == "maximize" else 1.0, limits
        self.client, self.threads = client, threads
        self.evaluations = 0
        self.best = (math.inf, None)  # (signed objective, x) of the best feasible design

    def scale_bar_masses(self, scale: bool) -> None:
        """Let the bar masses follow bounded L1 and L2 (refused with bounds on m1..m4)."""
        if scale:
            with_scaled_masses(self.robot, {name: np.zeros(1) for name in self.names})
        self.scale_masses = scale

    def scalars(self, population: np.ndarray) -> dict:
        """Every scalar of the designs in ``population`` (n, fields)."""
        cases = {name: population[:, j].copy() for j, name in enumerate(self.names)}
        if self.stepped:
            self.evaluations += population.shape[0]
            return evaluate_stepped_cases(self.robot, self.gait, self.chosen, cases, self.fraction, self.scale_masses)
        if self.scale_masses:
            cases = with_scaled_masses(self.robot, cases)
        self.evaluations += population.shape[0]
        if self.client is None:
            return evaluate_cases(self.robot, self.gait, self.split, cases, self.threads, self.fraction)
        future = self.client.submit(
            evaluate_cases,
            self.robot,
            self.gait,
            self.split,
            cases,
            1,
            self.fraction,
            pure=False,
            retries=cluster.RETRIES,
        )
        return future.result()

    def violation(self, values: dict) -> np.ndarray:
        """How far each design misses the limits (0 when feasible; inf when it cannot walk)."""
        total = np.where(values["valid"], 0.0, np.inf)
        for name, limit in self.limits.items():
            excess = (values[name] - limit) / max(abs(limit), 1e-300)
            total = total + np.where(np.isnan(excess), np.inf, np.maximum(excess, 0.0))
        return total

    def ranked(self, population: np.ndarray) -> np.ndarray:
        """What differential evolution minimises: the signed objective where feasible,
        INFEASIBLE plus the violation (capped) elsewhere."""
        values = self.scalars(population)
        signed = self.sign * values[self.objective]
        miss = self.violation(values)
        feasible = (miss == 0.0) & np.isfinite(signed)
        score = np.where(feasible, signed, INFEASIBLE * (1.0 + np.minimum(miss, 1e6)))
        if feasible.any():
            i = int(np.argmin(np.where(feasible, signed, np.inf)))
            if signed[i] < self.best[0]:
                self.best = (float(signed[i]), population[i].copy())
        return score


@public_entry
def optimize(
    robot: Robot,
    gait: Gait,
    bounds: dict,
    maximize: str | None = None,
    minimize: str | None = None,
    subject_to: dict | None = None,
    criterion: str = "motor-power",
    stiffness: tuple = (1.0, 1.0),
    lateral: bool = False,
    seed: int = 0,
    generations: int = MAX_GENERATIONS,
    polish: bool = True,
    progress: bool = False,
    client=None,
    threads: int | None = None,
    *,
    at=None,
    scale_masses: bool = False,
    mu: float | None = None,
    split: Split | None = None,
) -> Optimum:
    """The design within ``bounds`` (field -> (low, high)) that maximises or minimises
    a sweep scalar, with every scalar in ``subject_to`` at most its limit.

    Example: ``optimize(robot, gait, bounds={"L2": (0.30, 0.60), "h": (0.10, 0.22)},
    maximize="v_max", subject_to={"peak_F_A": 1100.0})``.  ``at``: where the scalars
    other than v_max hold: "gait" (the gait's speed; bound "v" to let it vary),
    "v_max" (each design's own limit speed) or a fraction of it in (0, 1]; by
    default "v_max" when maximising v_max, else "gait".  ``scale_masses``: the bar
    masses follow bounded L1 and L2, each bar's mass per metre kept (as
    ``Robot.replace(scale_masses=True)``).  ``seed`` makes the
    search reproducible; ``client`` (a dask.distributed.Client) evaluates the
    populations on its workers.  Raises ValueError if no design in the bounds is
    feasible.

    Over stepped ground (the gait's, or bounds on the stairs' ``rise`` and ``tread``,
    as in ``sweep``) every design runs through the crossing's studies, some 0.1-1 s
    each, so a search of 15 designs per field and generation wants ``generations`` in
    the tens, not the default 300.
    """
    from scipy.optimize import differential_evolution
    from scipy.optimize import minimize as local_minimize

    _check_design(robot, gait)
    chosen = chosen_split(split, criterion, stiffness, lateral, mu)
    split = chosen.terms
    objective, sense = _objective(maximize, minimize)
    limits = _limits(subject_to)
    box = parse_bounds(robot, gait, bounds)
    check_ground_fields(gait, box)
    check_bank([gait.bank, *box.get("bank", ())], split.lateral)
    check_four_feet_split([gait.duty, *box.get("duty", ())], split)
    limit_split(split.lateral, split.mu)  # refuses what the limit speed cannot honour, before the search
    fraction = _speed_of_figures(at, objective, sense, box)
    names = list(box)
    if client is not None:
        cluster.check_client(client)
    _check_search(seed, generations)
    polish, progress, threads = flag("polish", polish), flag("progress", progress), thread_cap(threads)
    problem = _Problem(robot, gait, chosen, names, objective, sense, limits, client, threads, fraction)
    if problem.stepped and client is not None:
        raise ValueError("optimize over stepped ground runs here, design by design: drop client=")
    if problem.stepped and split.lateral:
        raise ValueError("optimize over stepped ground does not take lateral friction (nor its limit): lateral=False")
    problem.scale_bar_masses(flag("scale_masses", scale_masses))
    history = []
    bar = progress_bar(generations, progress, label="optimize")
    bar.unit = "generation"

    def record(intermediate_result=None) -> None:
        history.append(problem.sign * problem.best[0] if problem.best[1] is not None else math.nan)
        bar.update(1)

    search = differential_evolution(
        lambda x: problem.ranked(np.atleast_2d(x.T)),
        bounds=[box[name] for name in names],
        popsize=POPULATION_PER_FIELD,
        maxiter=generations,
        tol=1e-10,
        atol=0.0,
        seed=seed,
        polish=False,
        init="sobol",
        vectorized=True,
        updating="deferred",
        callback=record,
    )
    bar.close()
    if problem.best[1] is None:
        _infeasible(problem, search.x, names, limits)
    if polish:
        _polish(problem, box, names, local_minimize)
        history.append(problem.sign * problem.best[0])
    return _optimum(problem, robot, gait, box, history)


def _check_design(robot: Robot, gait: Gait) -> None:
    check_robot_and_gait(robot, gait)
    if not gait.periodic:
        raise ValueError(f"optimize needs a constant speed (Gait.a = 0), got a = {gait.a:g} m/s^2")


def _speed_of_figures(at, objective: str, sense: str, box: dict) -> float | None:
    """``at`` as a fraction of v_max (None: the gait's speed); by default v_max when
    maximising v_max, so that the limits hold where the design is meant to walk."""
    if at is None:
        at = "v_max" if objective == "v_max" and sense == "maximize" else "gait"
    fraction = speed_fraction(at)
    if fraction is not None and "v" in box:
        raise ValueError(
            "a bound on v and a speed at a fraction of v_max exclude each other: give at='gait' to bound v"
        )
    return fraction


def _check_search(seed, generations) -> None:
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ValueError(f"seed must be a whole number >= 0, got {short(seed)}")
    if isinstance(generations, bool) or not isinstance(generations, int) or generations < 1:
        raise ValueError(f"generations must be a whole number >= 1, got {short(generations)}")
    if generations > GENERATIONS_LIMIT:
        raise ValueError(f"generations must be at most {GENERATIONS_LIMIT:,}, got {generations:,}")


def _infeasible(problem: _Problem, closest: np.ndarray, names: list, limits: dict) -> None:
    """Raise the ValueError of a search that found no feasible design: the closest
    design found, and by how much it misses each limit, in the limit's own unit."""
    values = problem.scalars(closest[None, :])
    where = ", ".join(f"{name} = {value:.6g}" for name, value in zip(names, closest))
    if not values["valid"][0]:
        miss = "it cannot be evaluated: " + _case_error(problem, closest, values)
    else:
        misses = [
            f"{name} = {_amount(name, values[name][0])}, {_amount(name, values[name][0] - limit)} over its limit"
            for name, limit in limits.items()
            if values[name][0] > limit
        ]
        miss = "; ".join(misses) if misses else "its objective is not finite"
    raise ValueError(
        "no design within the bounds is feasible"
        + (f" under {_limits_text(limits)}" if limits else "")
        + f" {at_text(problem.fraction)}; the closest found ({where}): {miss}"
    )


def _amount(name: str, value: float) -> str:
    """A scalar's value with its unit: '1111 N'."""
    unit = SCALAR_UNITS[name]
    return f"{value:.4g} {unit}" if unit else f"{value:.4g}"


def _case_error(problem: _Problem, x: np.ndarray, values: dict) -> str:
    """Why the design x could not be evaluated, in words."""
    if "error" in values:  # a stepped design's own message
        return str(values["error"][0])
    robot, gait = _design(problem.robot, problem.gait, dict(zip(problem.names, map(float, x))), problem.scale_masses)
    for table in ("limit_failure", "scalar_failure"):
        record = values[table][0]
        if record[columns.F_STATUS] != 0:
            return failures.failure_message(record, robot, gait)
    return "unknown"


def _design(robot: Robot, gait: Gait, values: dict, scale_masses: bool = False) -> tuple:
    """(robot, gait) with the bounded fields' values."""
    if any(name in GROUND_FIELDS for name in values) or gait.stepped:
        return stepped_design(robot, gait, values, scale_masses)
    best_robot = robot.replace(scale_masses=scale_masses, **{k: v for k, v in values.items() if k in ROBOT_FIELDS})
    return best_robot, dataclasses.replace(gait, **{k: v for k, v in values.items() if k in GAIT_FIELDS})


def _optimum(problem: _Problem, robot: Robot, gait: Gait, box: dict, history: list) -> Optimum:
    """The Optimum of a finished search: the best design, every scalar there, the
    speed they hold at and the fields on a bound."""
    objective, limits, names = problem.objective, problem.limits, list(box)
    sense = "maximize" if problem.sign < 0 else "minimize"
    x = problem.best[1]
    values = {name: float(x[j]) for j, name in enumerate(names)}
    best_robot, best_gait = _design(robot, gait, values, problem.scale_masses)
    at_best = problem.scalars(x[None, :])
    problem.evaluations -= 1  # the final read-back is not part of the search
    scalars = {name: float(at_best[name][0]) for name in OBJECTIVES}
    speed = float(at_best["speed"][0])
    if problem.fraction is not None:
        best_gait = dataclasses.replace(best_gait, v=speed)
    return Optimum(
        robot=best_robot,
        gait=best_gait,
        value=scalars[objective],
        scalars=scalars,
        evaluations=problem.evaluations,
        history=np.array(history),
        objective=objective,
        sense=sense,
        subject_to=limits,
        x=values,
        speed=speed,
        at=at_text(problem.fraction, speed),
        on_bound=on_bounds(values, box),
    )


def on_bounds(values: dict, box: dict, tolerance: float = 1e-6) -> dict:
    """The fields whose value lies within ``tolerance`` of the span from a bound: name -> "low" or "high"."""
    ends = {}
    for name, value in values.items():
        low, high = box[name]
        span = high - low
        if value - low <= tolerance * span:
            ends[name] = "low"
        elif high - value <= tolerance * span:
            ends[name] = "high"
    return ends


def _limits_text(limits: dict) -> str:
    return ", ".join(f"{name} <= {limit:g}" for name, limit in limits.items())


def _polish(problem: _Problem, box: dict, names: list, local_minimize) -> None:
    """SLSQP from the best design, in coordinates scaled to [0, 1]; kept only if it
    improves on that design and stays feasible (the problem records only feasible bests)."""
    low = np.array([box[name][0] for name in names])
    span = np.array([box[name][1] - box[name][0] for name in names])
    cache = {}

    def scalars(u):
        key = np.asarray(u, dtype=np.float64).tobytes()
        if key not in cache:
            x = np.clip(low + span * np.asarray(u), low, low + span)
            values = problem.scalars(x[None, :])
            cache[key] = values
            signed = problem.sign * values[problem.objective][0]
            if problem.violation(values)[0] == 0.0 and np.isfinite(signed) and signed < problem.best[0]:
                problem.best = (float(signed), x.copy())
        return cache[key]

    def objective(u):
        value = problem.sign * scalars(u)[problem.objective][0]
        return value if np.isfinite(value) else INFEASIBLE

    constraints = [
        {"type": "ineq", "fun": lambda u, n=name, c=limit: (c - _finite(scalars(u)[n][0])) / max(abs(c), 1e-300)}
        for name, limit in problem.limits.items()
    ]
    start = (problem.best[1] - low) / span
    local_minimize(
        objective,
        start,
        method="SLSQP",
        bounds=[(0.0, 1.0)] * len(names),
        constraints=constraints,
        options={"maxiter": 100, "ftol": 1e-12, "eps": 1e-7},
    )


def _finite(value: float) -> float:
    return value if np.isfinite(value) else INFEASIBLE
