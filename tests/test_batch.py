"""The batch kernels: many cases per call give what the single-case paths give."""

import dataclasses
import importlib

import numpy as np
import pytest

import quadsym
from quadsym.dynamics import batch
from quadsym.dynamics.validation import check_reachable
from quadsym.model.gait import schedule

sweep = importlib.import_module("quadsym.studies.sweep")  # the module (quadsym.studies.sweep is the function)
GRID = {"L2": [0.40, 0.45, 0.50], "h": [0.14, 0.16], "v": [0.1, 0.2]}


@pytest.fixture(scope="module")
def swept(robot):
    return quadsym.sweep(robot, quadsym.Gait(swing_z="septic"), GRID)


def test_results_do_not_depend_on_chunks_or_threads(robot, swept, monkeypatch):
    """Every case is computed alone: any chunking and thread count gives the same bits."""
    monkeypatch.setattr(sweep, "DESIGNS_PER_CHUNK", 1)
    monkeypatch.setattr(batch, "CASES_PER_TASK", 1)
    alone = quadsym.sweep(robot, quadsym.Gait(swing_z="septic"), GRID, threads=1)
    for name in sweep.SCALARS:
        np.testing.assert_array_equal(getattr(alone, name), getattr(swept, name), err_msg=name)


def test_speed_axis_anywhere_matches_one_speed_at_a_time(robot, swept):
    gait = quadsym.Gait(swing_z="septic")
    reordered = quadsym.sweep(robot, gait, {"v": GRID["v"], "L2": GRID["L2"], "h": GRID["h"]})
    for k, v in enumerate(GRID["v"]):
        single = quadsym.sweep(robot, dataclasses.replace(gait, v=v), {"L2": GRID["L2"], "h": GRID["h"]})
        for name in sweep.SCALARS:
            np.testing.assert_array_equal(getattr(swept, name)[:, :, k], getattr(single, name), err_msg=name)
            np.testing.assert_array_equal(getattr(reordered, name)[k], getattr(single, name), err_msg=name)


def test_every_case_equals_the_single_case_functions(robot, swept):
    """v_max is limit_speed's, bit for bit; the energy figures are energy()'s."""
    for i, L2 in enumerate(GRID["L2"]):
        for j, h in enumerate(GRID["h"]):
            for k, v in enumerate(GRID["v"]):
                case_robot = robot.replace(L2=L2, h=h)
                gait = quadsym.Gait(v=v, swing_z="septic")
                limit = quadsym.limit_speed(case_robot, gait)
                assert swept.v_max[i, j, k] == limit.v
                assert swept.limit_leg[i, j, k] == limit.leg
                assert swept.limit_t[i, j, k] == pytest.approx(limit.t, rel=1e-12)
                work = quadsym.energy(case_robot, gait)
                assert swept.cost_of_transport[i, j, k] == pytest.approx(work.cost_of_transport, rel=1e-12)
                assert swept.peak_power[i, j, k] == pytest.approx(work.peak_power.max(), rel=1e-9)


def test_reachability_agrees_with_the_dense_check(robot):
    """The kernels test support legs at their phase ends only (|AD| is convex in x_D
    there); across the reach boundary they must flag exactly the cases that the
    dense check of every leg at every sample flags."""
    lengths = np.linspace(0.118, 0.135, 35)
    result = quadsym.sweep(robot, quadsym.Gait(clearance=0.1, swing_z="septic"), {"L1": lengths})
    expected = []
    for L1 in lengths:
        case = robot.replace(L1=float(L1))
        try:
            check_reachable(case, schedule(case, quadsym.Gait(v=0.5, clearance=0.1, swing_z="septic")))
        except ValueError:
            expected.append(False)
        else:
            expected.append(True)
    assert 0 < sum(expected) < len(expected)  # the grid straddles the boundary
    assert result.valid.tolist() == expected
    assert all("unreachable geometry" in e for e in result.error[~result.valid])


def test_invalid_values_and_impossible_cases_carry_their_reason(robot):
    result = quadsym.sweep(robot, quadsym.Gait(), {"h": [0.15, -0.1], "v": [0.1, -1.0], "L1": [0.15, 0.11]})
    assert result.valid.tolist() == [[[True, False], [False, False]], [[False, False], [False, False]]]
    assert "Robot.h must be > 0" in result.error[1, 0, 0]
    assert "Gait.v must be > 0" in result.error[0, 1, 0]
    assert "unreachable geometry: leg B1" in result.error[0, 0, 1]
    assert np.isnan(result.peak_F_A[~result.valid]).all() and np.isfinite(result.peak_F_A[0, 0, 0])


def test_non_finite_forces_are_a_reason_not_a_number(robot):
    result = quadsym.sweep(robot, quadsym.Gait(swing_z="septic"), {"m": [51.0, 1e308]})
    assert result.valid.tolist() == [True, False]
    assert "not finite" in result.error[1] and "Robot.m = 1e+308" in result.error[1]


def test_limit_speed_is_finer_than_its_sampling(robot):
    """At an interior limit (H = 0) the refined speed beats every sample of a fine grid."""
    gait = quadsym.Gait(clearance=0.0, swing_z="septic")
    limit = quadsym.limit_speed(robot, gait)
    fractions = np.linspace(0.0, 1.0, 20001)
    T = robot.k * robot.l / 3.0 / limit.v
    t = (limit.phase + fractions) * T
    res = quadsym.solve(robot, dataclasses.replace(gait, v=limit.v), t[(t > 0.0) & (t < 4 * T)])
    leg = quadsym.LEGS.index(limit.leg)
    normal = np.where(res.support[leg], res.N[leg], np.inf)
    # At the limit speed the limiting foot's normal force touches zero from above.
    assert np.min(normal) == pytest.approx(0.0, abs=1e-6 * robot.total_mass * robot.g)
    assert np.min(normal) > -1e-7 * robot.total_mass * robot.g


def test_one_compiled_solver_for_every_path(robot):
    """solve, limit_speed and sweeps of any size pass the kernels the same types: one
    specialisation each, so a case's bits cannot depend on the path that asked for it."""
    from quadsym.dynamics.kernels import limit_search, loops, sweep_scalars

    gait = quadsym.Gait(swing_z="septic")
    quadsym.solve(robot, gait, np.linspace(0.0, 2.0, 50))
    quadsym.limit_speed(robot, gait)
    for grid in ({"h": [0.15]}, {"h": np.linspace(0.14, 0.16, 9)}, {"swing_z": ["septic"], "v": [0.1, 0.2]}):
        quadsym.sweep(robot, gait, grid)
    assert len(loops.resolve_points.signatures) == 1, loops.resolve_points.signatures
    # the batch kernels' last argument is four_feet: None (three feet down only) or True,
    # the one deliberate second specialisation (a gait with four feet down, which another
    # test in this process may have swept); every other argument has one type
    for kernel in (limit_search.limit_cases, sweep_scalars.scalar_cases):
        assert len({signature[:-1] for signature in kernel.signatures}) == 1, kernel.signatures
        assert {str(signature[-1]) for signature in kernel.signatures} <= {"none", "bool"}, kernel.signatures


def test_every_status_code_has_its_own_message():
    """The status vocabulary: codes unique, and every failure a batch case can record is
    told in words of its own (not the collinear-support text, not a bare code)."""
    from quadsym.dynamics import failures, status, tables

    codes = [row.code for row in status.STATUS_TABLE]
    assert len(set(codes)) == len(codes) and status.OK == 0
    robot, gait = quadsym.Robot.paper(), quadsym.Gait(swing_z="septic")
    collinear = failures.failure_message(np.array([status.DEGENERATE_SUPPORT, -1, 5, 1.0, 0, 0]), robot, gait)
    assert "B1" in collinear and "B3" in collinear
    texts = set()
    for row in status.STATUS_TABLE[2:]:  # every failure but the collinear support
        record = np.zeros(tables.FAILURE_WIDTH)
        record[tables.F_STATUS], record[tables.F_LEG], record[tables.F_T] = row.code, 1, 2.0
        text = failures.failure_message(record, robot, gait)
        assert text and text != collinear and "unknown status" not in text, row
        texts.add(text)
    assert len(texts) == len(status.STATUS_TABLE) - 2
    assert "unknown status code 42" in failures.failure_message(np.array([42, 0, 0, 0, 0, 0.0]), robot, gait)
