"""Studies over stepped ground (studies/crossing.py): the limit speed over a crossing and
the limit step, each against feasibility on both sides found by other code (the solver's
split inside the cones, the stepped motion's own poses and foot paths), and the energy
identity of a crossing (SPEC section 9)."""

import dataclasses
import math
import warnings

import numpy as np
import pytest

import quadsym

ROBOT = quadsym.Robot.paper()
# Duty 0.85: four feet down after each touch-down, so no foot is left on a knife edge at
# the diagonal transitions (at duty 3/4 any step leaves one, see test_duty_three_quarters...)
GAIT = quadsym.Gait(v=0.12, swing_z="septic", clearance=0.08, duty=0.85)
STEP = quadsym.Ground(steps=((1.55, 0.03),))
# mu far beyond any need: the solver's split then keeps every foot down wherever some
# split can (its cone constraint is N >= 0 with room for any friction).
LOOSE_MU = 1e6


def quiet_solve(*args, **kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", quadsym.GaitWarning)
        return quadsym.solve(*args, **kwargs)


def lowest_normal(gait, t, **options):
    result = quiet_solve(ROBOT, gait, t, **options)
    return float(np.min(np.where(result.support, result.N, np.inf)))


def assert_feasible_only_below(gait, limit, **options):
    """0.1 % below the limit the solve under ``options`` keeps every support foot down
    over the whole crossing; 0.1 % above it not at the limiting instant (a body position)."""
    from quadsym.studies.crossing import crossing_times

    weight = ROBOT.total_mass * ROBOT.g
    below, above = dataclasses.replace(gait, v=limit.v * 0.999), dataclasses.replace(gait, v=limit.v * 1.001)
    t = crossing_times(ROBOT, below, per_phase=40)
    assert lowest_normal(below, t, **options) >= -1e-7 * weight
    at = np.array([limit.X / above.v])
    assert lowest_normal(above, at, **options) < -1e-9 * weight
    return at * above.v  # the limiting body position


def test_a_vanishing_step_has_flat_grounds_limit_speed():
    flat = quadsym.limit_speed(ROBOT, GAIT).v
    tiny = quadsym.limit_speed(ROBOT, dataclasses.replace(GAIT, ground=quadsym.Ground(steps=((1.55, 1e-9),)))).v
    assert tiny == pytest.approx(flat, rel=1e-3) and tiny <= flat


def test_the_any_split_limit_speed_is_feasibility_on_both_sides():
    gait = dataclasses.replace(GAIT, ground=STEP)
    limit = quadsym.limit_speed(ROBOT, gait, any_split=True)
    flat = quadsym.limit_speed(ROBOT, GAIT)
    assert 0.0 < limit.v < flat.v and math.isfinite(limit.X) and limit.leg in quadsym.LEGS
    # some split (the solver's inside loose cones) keeps the feet down below it, none above
    assert_feasible_only_below(gait, limit, mu=LOOSE_MU)


@pytest.mark.parametrize("criterion", ["motor-power", "actuator-force"])
def test_the_criterions_limit_speed_is_its_own_splits_feasibility_on_both_sides(criterion):
    # SPEC section 9: the criterion's split has N = N0 + v^2 N2 at each body position;
    # checked here by the public solve under that split, 0.1 % either side
    gait = dataclasses.replace(GAIT, ground=STEP)
    limit = quadsym.limit_speed(ROBOT, gait, criterion=criterion)
    best = quadsym.limit_speed(ROBOT, gait, any_split=True)
    assert 0.0 < limit.v <= best.v and limit.leg in quadsym.LEGS and criterion in limit.reason
    with pytest.raises(ValueError, match="any_split"):
        quadsym.limit_speed(ROBOT, gait, any_split="yes")
    X = assert_feasible_only_below(gait, limit, criterion=criterion)
    # N is affine in v^2 under the split at a fixed body position: three speeds agree
    weight = ROBOT.total_mass * ROBOT.g
    speeds = np.array([0.05, 0.1, 0.2])
    normals = [quiet_solve(ROBOT, dataclasses.replace(gait, v=v), X / v, criterion=criterion).N[:, 0] for v in speeds]
    slope = (normals[1] - normals[0]) / (speeds[1] ** 2 - speeds[0] ** 2)
    np.testing.assert_allclose(normals[2], normals[0] + (speeds[2] ** 2 - speeds[0] ** 2) * slope, atol=1e-8 * weight)


def test_duty_three_quarters_cannot_cross_a_step_at_any_speed():
    """At the diagonal transitions of duty 3/4 the landed foot carries no load on flat
    ground; over a step the swing leg leaves from another tread, its pose shifts the
    centre of mass off the diagonal, and the landed foot would need a negative N."""
    gait = quadsym.Gait(v=0.12, swing_z="septic", clearance=0.08, ground=STEP)
    own = quadsym.limit_speed(ROBOT, gait)  # the criterion's split cannot either
    assert own.v == 0.0 and "even at rest" in own.reason and "use duty > 0.75" in own.reason
    limit = quadsym.limit_speed(ROBOT, gait, any_split=True)
    assert limit.v == 0.0 and "even at rest" in limit.reason
    # the foot named is the one the loose-cone split pulls off there (B2 lands at t = 20 s)
    result = quiet_solve(ROBOT, gait, [limit.t], mu=LOOSE_MU)
    lowest = int(np.argmin(np.where(result.support[:, 0], result.N[:, 0], np.inf)))
    assert limit.leg == quadsym.LEGS[lowest] and result.N[lowest, 0] < 0.0
    at = np.array([limit.t])
    assert lowest_normal(dataclasses.replace(gait, v=1e-4), at * gait.v / 1e-4, mu=LOOSE_MU) < 0.0


@pytest.mark.parametrize("direction", ["up", "down"])
def test_the_limit_step_crosses_below_and_fails_above_for_its_reason(direction):
    from quadsym.studies.crossing import crossing_times, step_gait

    gait = dataclasses.replace(GAIT, ground=STEP)
    step = quadsym.limit_step(ROBOT, gait, direction=direction)
    assert 0.0 < step.rise < 0.5 and step.reason in ("pulled-off", "riser", "stroke", "reach")
    assert step.leg in quadsym.LEGS and "\n" not in step.text
    sign = 1.0 if direction == "up" else -1.0
    weight = ROBOT.total_mass * ROBOT.g
    for rise, crosses in ((step.rise, True), (step.rise + 2e-5, False)):
        trial = step_gait(gait, step.at, sign * rise)
        t = crossing_times(ROBOT, trial, per_phase=400)
        result = quiet_solve(ROBOT, trial, t, mu=LOOSE_MU)
        # the foot paths from the solve's own motion, against the treads
        X = trial.v * t + result.foot[0]
        Z = ROBOT.h + result.body_height + result.foot[2]
        swinging = ~result.support
        edge, top = step.at, max(0.0, sign * rise)
        crossing = swinging & (np.abs(X - edge) < 2e-3)
        riser_hit = bool(np.any(Z[crossing] < top - 1e-4)) if crossing.any() else False
        pulled = float(np.min(np.where(result.support, result.N, np.inf))) < -1e-7 * weight
        if crosses:
            assert not pulled and not riser_hit or step.reason == "riser"
        elif step.reason == "pulled-off":
            assert pulled
    # the bisection's own verdicts on both sides
    from quadsym.studies.crossing import crossing_failure

    assert crossing_failure(ROBOT, step_gait(gait, step.at, sign * step.rise), math.inf) is None
    failure = crossing_failure(ROBOT, step_gait(gait, step.at, sign * (step.rise + 1e-5)), math.inf)
    assert failure is not None and failure[0] == step.reason


def test_a_riser_limit_is_where_the_swing_foot_meets_the_riser_top():
    """The riser limit, recomputed from the solve's foot path: at the rise found the
    lowest foot passing over the edge clears its top; 1e-4 m higher it does not."""
    from quadsym.studies.crossing import crossing_times, step_gait

    gait = dataclasses.replace(GAIT, ground=STEP)
    step = quadsym.limit_step(ROBOT, gait, direction="up")
    assert step.reason == "riser"
    leg = quadsym.LEGS.index(step.leg)
    for rise, clears in ((step.rise - 1e-4, True), (step.rise + 1e-4, False)):
        trial = step_gait(gait, step.at, rise)
        t = np.linspace(step.t - 0.2, step.t + 0.2, 40001)
        result = quiet_solve(ROBOT, trial, t)
        X = trial.v * t + result.foot[0, leg]
        Z = ROBOT.h + result.body_height + result.foot[2, leg]
        height_at_edge = np.interp(step.at, X, Z)
        assert (height_at_edge > rise) == clears
    assert crossing_times(ROBOT, gait).size > 0


def test_the_crossings_energy_is_the_climb():
    for rise in (0.03, -0.03):
        gait = dataclasses.replace(GAIT, ground=quadsym.Ground(steps=((1.55, rise),)))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", quadsym.GaitWarning)
            energy = quadsym.energy(ROBOT, gait)
        climb = ROBOT.total_mass * ROBOT.g * rise
        assert energy.lifted_work == pytest.approx(climb, rel=1e-12)
        assert energy.net_work.sum() == pytest.approx(climb, rel=1e-6)
        period = quadsym.solve(ROBOT, GAIT, [0.0]).tau
        assert energy.period / period == pytest.approx(round(energy.period / period)) and energy.period > 2 * period


def test_the_steps_command_reports_the_apis_numbers(tmp_path, capsys):
    from quadsym.cli import main

    out = tmp_path / "out"
    argv = ["steps", "--step", "1.55:0.03", "--duty", "0.85", "--swing-z", "septic", "--clearance", "0.08"]
    code = main([*argv, "--speeds", "0.12", "--out", str(out)])
    text = capsys.readouterr().out
    assert code == 0, text
    gait = dataclasses.replace(GAIT, ground=STEP)
    limit = quadsym.limit_speed(ROBOT, gait)
    up = quadsym.limit_step(ROBOT, gait, direction="up")
    down = quadsym.limit_step(ROBOT, gait, direction="down")
    assert f"limit speed over it: {limit.v:.4g} m/s" in text
    assert f"up {up.rise * 100:.3g} cm; down {down.rise * 100:.3g} cm" in text
    assert f"= M g rise {ROBOT.total_mass * ROBOT.g * 0.03:.4g} J" in text
    for name in ("steps_limit_step.csv", "steps_footholds.csv", "steps_crossing.png", "steps_limit_step.png"):
        assert (out / name).stat().st_size > 0
    rows = (out / "steps_limit_step.csv").read_text().splitlines()
    assert any(row.startswith("0.12,up,") and row.split(",")[3] == up.reason for row in rows)


def test_the_readme_crossing_example_prints_what_it_says():
    import re
    from pathlib import Path

    text = (Path(__file__).resolve().parent.parent / "README.md").read_text()
    block = next(b for b in re.findall(r"```python\n(.*?)```", text, flags=re.S) if "limit_step(" in b)
    namespace = {"quadsym": quadsym}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", quadsym.GaitWarning)
        exec(compile(block, "README.md", "exec"), namespace)
        walk = namespace["walk"]
        shown = [float(value) for value in re.findall(r"# ([\d.]+) (?:m/s|J|m)\b", block)]
        values = [
            quadsym.limit_speed(ROBOT, walk).v,
            quadsym.limit_speed(ROBOT, walk, any_split=True).v,
            quadsym.energy(ROBOT, walk).net_work.sum(),
            quadsym.limit_step(ROBOT, walk, direction="up").rise,
        ]
    assert len(shown) == 4
    for value, printed in zip(values, shown):
        assert f"{value:.4g}" == f"{printed:.4g}" or round(value, 4) == printed
    assert "0.2435 on flat ground" in block and f"{quadsym.limit_speed(ROBOT, GAIT).v:.4f}" == "0.2435"
