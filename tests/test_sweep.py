"""Vectorised sweeps match case-by-case solve and limit_speed."""

import dataclasses
import warnings

import numpy as np
import pytest

import quadsym
from quadsym.model.gait_fields import GAIT_FIELD_TABLE
from quadsym.studies.sweep import MAX_AXIS_VALUES, linspace_axis


@pytest.fixture(scope="module")
def swept(robot):
    gait = quadsym.Gait(v=0.12, swing_z="septic")
    grid = {"clearance": np.array([0.0, 0.05, 0.1]), "h": np.array([0.14, 0.16])}
    return gait, grid, quadsym.sweep(robot, gait, grid)


def test_shape_and_axes(swept):
    _, grid, result = swept
    assert result.shape == (3, 2)
    assert list(result.axes) == ["clearance", "h"]
    assert result.valid.all() and (result.error == "").all()


def test_sweep_matches_case_by_case(robot, swept):
    gait, grid, result = swept
    for i, clearance in enumerate(grid["clearance"]):
        for j, h in enumerate(grid["h"]):
            case_robot = robot.replace(h=float(h))
            case_gait = quadsym.Gait(v=gait.v, clearance=float(clearance), swing_z=gait.swing_z)
            limit = quadsym.limit_speed(case_robot, case_gait)
            assert result.v_max[i, j] == limit.v and result.limit_leg[i, j] == limit.leg
            assert result.limit_t[i, j] == pytest.approx(limit.t)
            # a dense grid through solve gives the same peaks (to its resolution)
            T = quadsym.solve(case_robot, case_gait, [0.0]).T
            t = np.linspace(0, 4 * T, 40001)
            res = quadsym.solve(case_robot, case_gait, t)
            assert result.peak_F_D[i, j] == pytest.approx(np.max(np.abs(res.F_D)), rel=1e-3)
            assert result.peak_F_A[i, j] == pytest.approx(np.max(res.F_A), rel=1e-4)
            # settled feet: down for 5 % of T after touch-down and before lift-off
            fraction = (t / T) % 1.0
            down = np.array(
                [((res.phase - quadsym.model.gait.SWING_PHASE[leg] - 1) % 4 + fraction) for leg in range(4)]
            )
            settled = res.support & (down >= 0.05) & (down <= 2.95)
            assert result.min_N_settled[i, j] == pytest.approx(np.min(res.N[settled]), abs=1e-3)
            work = quadsym.energy(case_robot, case_gait)
            assert result.cost_of_transport[i, j] == pytest.approx(work.cost_of_transport, rel=1e-12)
            assert result.energy_per_metre[i, j] == pytest.approx(work.energy_per_metre, rel=1e-12)
            assert result.peak_power[i, j] == pytest.approx(np.max(np.abs([res.P_D, res.P_A])), rel=1e-3)


def test_sweeping_speed_shows_the_limit(robot):
    gait = quadsym.Gait(clearance=0.05, swing_z="septic")
    result = quadsym.sweep(robot, gait, {"v": [0.1, 0.2, 0.3]})
    v_max = result.v_max[0]
    assert np.all(result.v_max == v_max)
    # the settled normal force falls with speed; v = 0.3 > v_max pulls a foot off
    assert result.min_N_settled[0] > result.min_N_settled[1] > result.min_N_settled[2]
    res = quadsym.solve(robot, quadsym.Gait(v=0.3, clearance=0.05, swing_z="septic"), np.linspace(0, 3.2, 3201))
    assert np.min(np.where(res.support, res.N, np.inf)) < -1.0


@pytest.mark.parametrize(
    "gait, split, unbounded",
    [
        # at duty 3/4 the paper's criterion loads a just-landed, unloaded foot with friction
        (quadsym.Gait(v=0.12, swing_z="septic"), {}, True),
        (quadsym.Gait(v=0.12, swing_z="quartic"), {}, True),
        # four feet down after each touch-down: the new foot takes its load first
        (quadsym.Gait(v=0.12, swing_z="septic", duty=0.85), {}, False),
        # inside the friction cone of mu = 0.6, and the split that needs the least friction
        (quadsym.Gait(v=0.12, swing_z="septic"), {"mu": 0.6}, False),
        (quadsym.Gait(v=0.12, swing_z="septic"), {"criterion": "friction-ratio"}, False),
    ],
    ids=["septic", "quartic", "duty-0.85", "mu-0.6", "friction-ratio"],
)
def test_the_friction_ratio_is_unbounded_exactly_where_its_peak_is_infinite(robot, gait, split, unbounded):
    """Each row's flag says whether its peak is infinite, and a dense solve of the case
    agrees: an unloaded support foot given friction, or the same finite peak."""
    clearances = [0.03, 0.05]
    result = quadsym.sweep(robot, gait, {"clearance": clearances}, **split)
    rows = list(result.rows())
    assert [row["friction_ratio_unbounded"] for row in rows] == [unbounded] * len(clearances)
    for row, clearance in zip(rows, clearances):
        assert row["friction_ratio_unbounded"] == np.isinf(row["peak_friction_ratio"])
        case = dataclasses.replace(gait, clearance=clearance)
        period = quadsym.solve(robot, case, [0.0], **split).T
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", quadsym.GaitWarning)  # the quartic law pulls a foot off
            dense = quadsym.solve(robot, case, np.linspace(0.0, 4 * period, 40001), **split)
        needed = dense.mu_required[dense.support]
        if unbounded:
            assert np.isinf(needed).any()
        else:
            assert np.all(np.isfinite(needed))
            assert row["peak_friction_ratio"] == pytest.approx(np.max(needed), rel=1e-3)


def test_impossible_cases_are_flagged_not_fatal(robot):
    result = quadsym.sweep(robot, quadsym.Gait(), {"L1": [0.15, 0.12]})
    assert result.valid.tolist() == [True, False]
    assert "unreachable geometry" in result.error[1]
    assert np.isnan(result.v_max[1]) and np.isfinite(result.v_max[0])


@pytest.mark.parametrize(
    "grid, message",
    [
        ({"mass": [1.0]}, "unknown sweep field 'mass'"),
        ({"x_A": [0.1]}, "per-leg field x_A cannot be swept"),
        ({"h": []}, "sweep axis h has zero points"),
        ({"h": ["tall"]}, r"sweep value h\[0\] must be a real number"),
        ({"h": ["0.15"]}, r"sweep value h\[0\] must be a real number"),
        ({"h": "0.15"}, "sweep values for h must be a 1-D sequence"),
        ({"h": [[0.14, 0.15]]}, r"sweep value h\[0\] must be a real number"),
        ({"h": [10**400]}, "too large for a float"),
        ({3: [0.1]}, "sweep field names must be strings"),
        ([("h", [0.15])], "the sweep grid must be a mapping"),
        ({}, "the sweep grid is empty"),
        ({"h": [0.15] * (MAX_AXIS_VALUES + 1)}, "sweep axis h has 1,000,001 values; at most 1,000,000 per axis"),
        ({"swing_z": ["septic"] * (MAX_AXIS_VALUES + 1)}, "sweep axis swing_z has 1,000,001 values; at most"),
        (
            {"h": range(1000), "L2": range(1000), "m": range(11)},
            "the sweep grid has 11,000,000 cases; at most 10,000,000 run in one call",
        ),
        # 10^21 cases: beyond int64, counted exactly
        (
            {name: [0.1] * 1000 for name in ("h", "L1", "L2", "m", "m1", "m2", "m3")},
            "the sweep grid has 1,000,000,000,000,000,000,000 cases",
        ),
    ],
)
def test_bad_grids(robot, grid, message):
    with pytest.raises(ValueError, match=message):
        quadsym.sweep(robot, quadsym.Gait(), grid)


def test_grid_specs():
    np.testing.assert_allclose(linspace_axis("0.0:0.15:31"), np.linspace(0, 0.15, 31), rtol=1e-12)
    # the values as asked, not as the floating-point steps land: written and run alike
    assert linspace_axis("0.75:0.9:16")[6] == 0.81 and linspace_axis("0:0.02:11")[9] == 0.018
    assert str(linspace_axis("0.75:0.9:16")[6]) == "0.81"
    np.testing.assert_allclose(linspace_axis("0.1,0.2"), [0.1, 0.2])
    for bad, message in (
        ("0:1:0", "has 0 points"),
        ("0:1", "start:stop:count"),
        ("a,b", "must be numbers"),
        ("0:1:1000001", "has 1,000,001 points; at most 1,000,000"),
        ("nan:1:3", "must start and stop at finite numbers"),
        ("0:inf:3", "must start and stop at finite numbers"),
    ):
        with pytest.raises(ValueError, match=message):
            linspace_axis(bad)
    with pytest.raises(ValueError, match="hold 4 numbers; at most 3"):
        linspace_axis("0.1,0.2,0.3,0.4", most=3)
    assert linspace_axis("0.1,0.2,0.3", most=3).size == 3 and linspace_axis("0:1:3", most=3).size == 3


def test_progress_bar_on_request(robot, capsys):
    quadsym.sweep(robot, quadsym.Gait(swing_z="septic"), {"h": [0.14, 0.15, 0.16]}, progress=True)
    err = capsys.readouterr().err
    assert "sweep" in err and "3/3" in err and "100%" in err
    quadsym.sweep(robot, quadsym.Gait(swing_z="septic"), {"h": [0.14, 0.15, 0.16]})
    assert "sweep" not in capsys.readouterr().err  # off by default in the API


def test_sweep_grids_over_swing_laws(robot):
    sextic = (0, 0, 0, 64, -192, 192, -64)
    grid = {"swing_z": ["quartic", "septic", sextic], "swing_x": ["paper", "quintic"], "clearance": [0.03]}
    result = quadsym.sweep(robot, quadsym.Gait(), grid)
    assert result.shape == (3, 2, 1) and result.valid.all()
    for i, swing_z in enumerate(grid["swing_z"]):
        for j, swing_x in enumerate(grid["swing_x"]):
            gait = quadsym.Gait(clearance=0.03, swing_z=swing_z, swing_x=swing_x)
            assert result.v_max[i, j, 0] == quadsym.limit_speed(robot, gait).v
    rows = list(result.rows())
    assert rows[4]["swing_z"] == "0,0,0,64,-192,192,-64" and rows[4]["swing_x"] == "paper"
    with pytest.raises(ValueError, match="Gait.swing_x must be one of"):
        quadsym.sweep(robot, quadsym.Gait(), {"swing_x": ["paper", "cubic"]})


def test_no_design_scalar_is_constant_over_a_grid(robot):
    """Every design scalar of a sweep carries information (descriptors aside)."""
    from quadsym.model.quantities import DESCRIPTORS, SWEEP_SCALARS

    # four feet down: a bounded friction ratio (at duty 3/4 it is infinite in every case)
    gait = quadsym.Gait(swing_z="septic", duty=0.85)
    result = quadsym.sweep(robot, gait, {"h": [0.14, 0.16], "L2": [0.42, 0.45]})
    for quantity in SWEEP_SCALARS:
        if quantity.name in DESCRIPTORS:
            continue
        values = getattr(result, quantity.name)
        assert np.ptp(values) > 1e-6 * np.max(np.abs(values)), quantity.name


def test_the_scalar_table_drives_sweeps_and_optimize():
    """One table lists the sweep scalars: the sweep's fields, the figures computed
    from the batch table and what optimize accepts all follow it."""
    from quadsym.model.quantities import DESCRIPTORS, OBJECTIVES, SWEEP_SCALARS
    from quadsym.studies import optimize, sweep
    from quadsym.studies.cases import named_scalars

    names = tuple(q.name for q in SWEEP_SCALARS)
    assert sweep.SCALARS == names
    assert set(OBJECTIVES) | set(DESCRIPTORS) == set(names) and not set(OBJECTIVES) & set(DESCRIPTORS)
    table = np.ones((3, 8))
    computed = named_scalars(np.full(3, 0.2), table, np.full(3, 100.0))
    assert tuple(computed) == OBJECTIVES
    assert optimize.OBJECTIVES == OBJECTIVES
    with pytest.raises(ValueError, match="choose one of v_max, peak_F_D"):
        quadsym.optimize(
            quadsym.Robot.paper(), quadsym.Gait(), {"h": (0.12, 0.18)}, maximize="limit_leg", generations=1
        )


def test_figures_at_each_designs_own_limit_speed(robot):
    """at="v_max" (or a fraction) takes each case's figures at its own limit speed: the
    same numbers, bit for bit, as a sweep of that one case at that gait speed."""
    gait = quadsym.Gait()
    grid = {"L2": [0.42, 0.45, 0.48], "swing_z": ["quartic", "septic"]}  # quartic at 5 cm cannot walk
    at_limit = quadsym.sweep(robot, gait, grid, at="v_max")
    at_half = quadsym.sweep(robot, gait, grid, at=0.5)
    assert at_limit.at == "at v_max" and at_half.at == "at 0.5 v_max"
    walks = at_limit.valid[:, 1]
    assert walks.all() and not at_limit.valid[:, 0].any()
    assert all("cannot walk (v_max = 0)" in e for e in at_limit.error[:, 0])
    np.testing.assert_array_equal(at_limit.speed[:, 1], at_limit.v_max[:, 1])
    np.testing.assert_array_equal(at_half.speed[:, 1], 0.5 * at_limit.v_max[:, 1])
    for i, L2 in enumerate(grid["L2"]):
        case = robot.replace(L2=L2)
        for result in (at_limit, at_half):
            alone = quadsym.sweep(case, quadsym.Gait(v=result.speed[i, 1], swing_z="septic"), {"h": [case.h]})
            assert alone.peak_F_A[0] == result.peak_F_A[i, 1]
            assert alone.cost_of_transport[0] == result.cost_of_transport[i, 1]
    # faster is harder on the vertical motors
    assert np.all(at_limit.peak_F_A[:, 1] > at_half.peak_F_A[:, 1])
    at_gait = quadsym.sweep(robot, gait, grid)
    assert at_gait.at == "at the gait's speed" and np.all(at_gait.speed[at_gait.valid] == gait.v)


@pytest.mark.parametrize(
    "grid, at, message",
    [
        ({"v": [0.1, 0.2]}, "v_max", "drop the v axis"),
        ({"h": [0.15]}, "limit", "at must be 'gait', 'v_max' or a fraction"),
        ({"h": [0.15]}, 0.0, r"a fraction of v_max in \(0, 1\], got 0"),
        ({"h": [0.15]}, float("nan"), "at must be finite, got nan"),
    ],
)
def test_bad_at_is_refused(robot, grid, at, message):
    with pytest.raises(ValueError, match=message):
        quadsym.sweep(robot, quadsym.Gait(), grid, at=at)


def test_swept_geometry_can_carry_its_bar_masses(robot):
    """scale_masses in a sweep is Robot.replace(scale_masses=True) case by case, bit
    for bit; the heavier, longer legs change v_max and the thrusts."""
    gait = quadsym.Gait(swing_z="septic")
    grid = {"L2": [0.40, 0.50], "L1": [0.14, 0.16]}
    scaled = quadsym.sweep(robot, gait, grid, scale_masses=True)
    fixed = quadsym.sweep(robot, gait, grid)
    for i, L2 in enumerate(grid["L2"]):
        for j, L1 in enumerate(grid["L1"]):
            case = robot.replace(L1=L1, L2=L2, scale_masses=True)
            alone = quadsym.sweep(case, gait, {"h": [case.h]})
            assert alone.peak_F_A[0] == scaled.peak_F_A[i, j] and alone.v_max[0] == scaled.v_max[i, j]
    assert not np.array_equal(scaled.peak_F_A, fixed.peak_F_A)
    with pytest.raises(ValueError, match="do not also vary m2"):
        quadsym.sweep(robot, gait, {"L2": [0.4, 0.5], "m2": [1.0, 2.0]}, scale_masses=True)


# A value other than the default for every sweepable gait field, so that a field the
# batch kernels ignore changes a case's own figures but not the sweep's.
SWEPT_GAIT_VALUES = {
    "v": 0.09,
    "clearance": 0.03,
    "swing_z": "quartic",
    "swing_x": "quintic",
    "slope": 0.06,
    "bank": 0.04,
    "duty": 0.8,
}


@pytest.mark.parametrize("name", [field.name for field in GAIT_FIELD_TABLE if field.sweepable])
def test_every_sweepable_gait_field_reaches_the_batch_kernels(robot, name):
    """Each sweepable field of the gait-field table, swept alone: every case's v_max
    equals limit_speed of that case's own Gait bit for bit, and its cost of transport
    energy's.  A field that a sweep dropped would leave its cases at the base gait."""
    base = quadsym.Gait(swing_z="septic", v=0.1)
    lateral = name == "bank"  # a bank needs the lateral-friction model
    values = [getattr(base, name), SWEPT_GAIT_VALUES[name]]
    assert values[0] != values[1]
    result = quadsym.sweep(robot, base, {name: values}, lateral=lateral)
    assert result.valid.all(), result.error
    figures = set()
    for index, value in enumerate(values):
        gait = dataclasses.replace(base, **{name: value})
        limit = quadsym.limit_speed(robot, gait, lateral=lateral)
        assert result.v_max[index] == limit.v
        work = quadsym.energy(robot, gait, lateral=lateral)
        # the same quadrature but with four feet down, whose parts the two sample alike
        # only to 1e-9 (tests/test_four_feet.py)
        rel = 1e-12 if gait.duty == 0.75 else 1e-8
        assert result.cost_of_transport[index] == pytest.approx(work.cost_of_transport, rel=rel)
        figures.add((limit.v, work.cost_of_transport))
    assert len(figures) == 2  # the field changes the figures: the test would see it dropped
