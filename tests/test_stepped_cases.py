"""Sweeps and optimize over stepped ground (studies/stepped_cases.py): the stairs' rise
and tread as fields, each case's figures over its crossing recomputed here from the
public solve, a zero rise identical to the flat sweep, and an optimum no grid point beats."""

import dataclasses
import warnings

import numpy as np
import pytest

import quadsym
from quadsym.studies.crossing import DEFAULT_STEP_AT, crossing_grid, crossing_times

ROBOT = quadsym.Robot.paper()
GAIT = quadsym.Gait(v=0.1, swing_z="septic", clearance=0.12, duty=0.85)
STAIRS = quadsym.Ground.stairs(0.02, 0.3, 3, start=1.6)
STAIRS_GAIT = dataclasses.replace(GAIT, ground=STAIRS)


def quiet_solve(*args, **kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", quadsym.GaitWarning)
        return quadsym.solve(*args, **kwargs)


def test_the_stairs_shape_is_read_back_and_rebuilt():
    assert STAIRS.stairs_shape == pytest.approx((0.02, 0.3, 3, 1.6))
    assert quadsym.Ground(steps=((1.0, 0.02),)).stairs_shape == (0.02, None, 1, 1.0)
    assert quadsym.Ground(steps=((1.0, 0.02), (1.3, 0.03))).stairs_shape is None
    assert quadsym.Ground(steps=((1.0, 0.02), (1.3, 0.02), (1.7, 0.02))).stairs_shape is None
    from quadsym.studies.stepped_cases import stairs_ground

    rebuilt = stairs_ground(STAIRS_GAIT, rise=-0.01, tread=0.25)
    assert np.array(rebuilt.steps) == pytest.approx(np.array([[1.6, -0.01], [1.85, -0.01], [2.1, -0.01]]))
    assert stairs_ground(GAIT, rise=0.03).steps == ((DEFAULT_STEP_AT, 0.03),)


def test_a_stepped_sweeps_figures_are_the_crossings_own():
    rises = [0.01, 0.025]
    found = quadsym.sweep(ROBOT, STAIRS_GAIT, {"rise": rises})
    assert found.valid.all() and found.shape == (2,)
    weight = ROBOT.total_mass * ROBOT.g
    for i, rise in enumerate(rises):
        gait = dataclasses.replace(GAIT, ground=quadsym.Ground.stairs(rise, 0.3, 3, start=1.6))
        limit = quadsym.limit_speed(ROBOT, gait)
        assert found.v_max[i] == limit.v and found.limit_leg[i] == limit.leg
        # the peaks: a finer grid over the crossing finds no larger thrust
        fine = quiet_solve(ROBOT, gait, crossing_times(ROBOT, gait, per_phase=400))
        assert found.peak_F_A[i] == pytest.approx(np.max(fine.F_A), rel=2e-3)
        assert found.peak_F_D[i] == pytest.approx(np.max(np.abs(fine.F_D)), rel=2e-3)
        # the work: the motors' positive work, integrated here by the trapezoid rule on
        # a fine grid over the same whole periods, and never below the climb M g rise
        t, _, duration = crossing_grid(ROBOT, gait)
        grid = np.linspace(t.min() - 1e-9, t.min() - 1e-9 + duration, 40001)
        dense = quiet_solve(ROBOT, gait, grid)
        power = np.maximum(dense.P_D, 0.0).sum(axis=0) + np.maximum(dense.P_A, 0.0).sum(axis=0)
        positive = np.trapezoid(power, grid)
        distance = gait.v * duration
        assert found.energy_per_metre[i] == pytest.approx(positive / distance, rel=2e-3)
        assert found.energy_per_metre[i] * distance >= weight * 3 * rise
        assert found.cost_of_transport[i] == pytest.approx(found.energy_per_metre[i] / weight, rel=1e-12)


def test_a_zero_rise_is_the_flat_sweep_bit_for_bit():
    stepped = quadsym.sweep(ROBOT, STAIRS_GAIT, {"rise": [0.0], "v": [0.08, 0.1]})
    flat = quadsym.sweep(ROBOT, GAIT, {"v": [0.08, 0.1]})
    for name in ("v_max", "peak_F_D", "peak_F_A", "peak_power", "min_N_settled", "energy_per_metre"):
        assert np.array_equal(getattr(stepped, name)[0], getattr(flat, name)), name


def test_a_tread_axis_moves_the_edges():
    found = quadsym.sweep(ROBOT, STAIRS_GAIT, {"tread": [0.25, 0.4]}, at=0.9)
    assert found.valid.all()
    for i, tread in enumerate((0.25, 0.4)):
        gait = dataclasses.replace(GAIT, ground=quadsym.Ground.stairs(0.02, tread, 3, start=1.6))
        v_max = quadsym.limit_speed(ROBOT, gait).v
        assert found.v_max[i] == v_max and found.speed[i] == pytest.approx(0.9 * v_max, rel=1e-15)


def test_stepped_sweeps_refuse_what_they_cannot_answer():
    with pytest.raises(ValueError, match="tread needs stairs"):
        quadsym.sweep(ROBOT, GAIT, {"tread": [0.3]})
    with pytest.raises(ValueError, match="tread needs stairs"):
        one_step = dataclasses.replace(GAIT, ground=quadsym.Ground(steps=((1.5, 0.02),)))
        quadsym.optimize(ROBOT, one_step, bounds={"tread": (0.2, 0.3)}, maximize="v_max")
    uneven = dataclasses.replace(GAIT, ground=quadsym.Ground(steps=((1.5, 0.02), (1.8, 0.03))))
    with pytest.raises(ValueError, match="uniform flight"):
        quadsym.sweep(ROBOT, uneven, {"rise": [0.02]})
    with pytest.raises(ValueError, match="lateral friction"):
        quadsym.sweep(ROBOT, STAIRS_GAIT, {"h": [0.15]}, lateral=True)
    found = quadsym.sweep(ROBOT, STAIRS_GAIT, {"tread": [-0.1]})
    assert not found.valid[0] and "tread must be > 0" in found.error[0] and np.isnan(found.v_max[0])


def test_a_step_too_high_is_an_invalid_case_with_its_reason():
    found = quadsym.sweep(ROBOT, STAIRS_GAIT, {"rise": [0.02, 0.3]})
    assert found.valid[0] and not found.valid[1]
    assert "reach" in found.error[1] or "z_stroke" in found.error[1], found.error[1]


def test_optimize_over_the_rise_beats_a_grid_and_reports_the_limit_speed():
    # The climb that slows the walk most (v_max falls as the stairs rise): the
    # optimum's value is limit_speed's at the optimum, and no rise of a grid that
    # stops short of the bound gives a lower one.
    best = quadsym.optimize(
        ROBOT, STAIRS_GAIT, bounds={"rise": (0.0, 0.04)}, minimize="v_max", generations=1, polish=False, seed=1
    )
    assert 0.0 <= best.x["rise"] <= 0.04 and best.gait.ground.stairs_shape[0] == pytest.approx(best.x["rise"])
    assert best.value == quadsym.limit_speed(ROBOT, best.gait).v
    grid = quadsym.sweep(ROBOT, STAIRS_GAIT, {"rise": [0.0, 0.015, 0.03]})
    assert np.all(np.diff(grid.v_max) < 0.0) and best.value < np.min(grid.v_max)


def test_the_readme_stairs_sweep_prints_what_it_says():
    import re
    from pathlib import Path

    text = (Path(__file__).resolve().parent.parent / "README.md").read_text()
    block = next(b for b in re.findall(r"```python\n(.*?)```", text, flags=re.S) if '{"rise": [' in b)
    namespace = {}
    exec(compile("import quadsym\n" + block, "README.md", "exec"), namespace)
    stairs = namespace["stairs"]
    said = [float(v) for v in re.search(r"stairs.v_max +# ([0-9., ]+) m/s", block).group(1).split(", ")]
    np.testing.assert_allclose(stairs.v_max, said, atol=5e-5)
    said = [float(v) for v in re.search(r"stairs.energy_per_metre +# ([0-9., ]+) J", block).group(1).split(", ")]
    np.testing.assert_allclose(stairs.energy_per_metre, said, atol=0.05)


def test_a_swing_that_hits_a_riser_is_an_invalid_case_as_the_solve_warns():
    # the quartic law at 5 cm: two swings of five 2 cm stairs pass below a riser's top
    low = quadsym.Gait(v=0.1, duty=0.85, ground=quadsym.Ground.stairs(0.02, 0.3, 5, start=1.5))
    found = quadsym.sweep(ROBOT, low, {"clearance": [0.05, 0.12]})
    assert not found.valid[0] and "below the riser's top" in found.error[0] and np.isnan(found.peak_F_A[0])
    assert found.valid[1]
    for clearance, hits in ((0.05, True), (0.12, False)):
        gait = dataclasses.replace(low, clearance=clearance)
        result = quiet_solve(ROBOT, gait, crossing_times(ROBOT, gait, per_phase=50))
        assert (min(swing.clearance for swing in result.swing_clearance) < 0.0) == hits
