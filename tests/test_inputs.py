"""Strict input checks and out-of-range parameters: a clear ValueError, never a
silent NaN, never another exception."""

import datetime
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import quadsym
import quadsym.generated

T_GRID = np.linspace(0.0, 8.0, 41)


@pytest.mark.parametrize(
    "changes, message",
    [
        (dict(m=10**400), "Robot.m must be a finite real number; 1000"),
        (dict(x_A={0.06, 0.07, -0.06, -0.07}), r"Robot.x_A must be a sequence of 4 numbers \(B1..B4\)"),
        (dict(x_A="0.06"), "Robot.x_A must be a sequence"),
        (dict(y_A=[0.1] * 100000), "Robot.y_A must hold 4 numbers"),
        (dict(m=True), "Robot.m must be a real number, got True"),
        (dict(m=1 + 2j), "Robot.m must be a real number"),
        (dict(d9=np.zeros((2, 2))), "Robot.d9 must be a 1-D sequence"),
    ],
)
def test_robot_fields_are_strict(robot, changes, message):
    with pytest.raises(ValueError, match=message) as error:
        robot.replace(**changes)
    assert len(str(error.value)) < 300  # the value is echoed, at most about 80 characters of it


def test_a_4_element_array_is_a_fine_per_leg_field(robot):
    assert robot.replace(x_A=np.array([0.06, 0.06, -0.06, -0.06])) == robot


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(v=10**400), "Gait.v must be a finite real number"),
        (dict(v="0.12"), "Gait.v must be a real number"),
        (dict(clearance=False), "Gait.clearance must be a real number, got False"),
        (dict(swing_x=["paper"]), "Gait.swing_x must be one of paper, quintic"),
        (dict(swing_z=[0.0] * 10**5), "2 to 32 coefficients"),
    ],
)
def test_gait_fields_are_strict(kwargs, message):
    with pytest.raises(ValueError, match=message) as error:
        quadsym.Gait(**kwargs)
    assert len(str(error.value)) < 300


@pytest.mark.parametrize(
    "t",
    [
        np.array([1.0 + 0j]),
        np.array(["1.0"]),
        np.array([datetime.datetime(2026, 1, 1)]),
        np.ma.masked_array([0.0, 1.0]),
        [0.0, "1"],
        {0.0, 1.0},
    ],
    ids=["complex", "string", "datetime", "masked", "mixed", "set"],
)
def test_time_arrays_must_be_real(robot, t):
    with pytest.raises(ValueError, match="t must"):
        quadsym.solve(robot, quadsym.Gait(), t)


def test_a_time_grid_beyond_its_bound_is_refused_before_any_solve(robot):
    from quadsym.dynamics.validation import MAX_TIME_POINTS

    with pytest.raises(ValueError, match=f"t holds {MAX_TIME_POINTS + 1:,} time points; at most {MAX_TIME_POINTS:,}"):
        quadsym.solve(robot, quadsym.Gait(), np.zeros(MAX_TIME_POINTS + 1))


def test_integer_times_are_fine(robot):
    np.testing.assert_array_equal(
        quadsym.solve(robot, quadsym.Gait(), [0, 1, 2]).N, quadsym.solve(robot, quadsym.Gait(), [0.0, 1.0, 2.0]).N
    )


@pytest.mark.parametrize("t", [8e6 + 1.0, -8e6 - 1.0, 1e15])
def test_times_too_far_from_the_origin_are_refused_not_misplaced(robot, t):
    with pytest.raises(ValueError, match="more than 1e\\+06 gait periods"):
        quadsym.solve(robot, quadsym.Gait(), [t])


def test_phase_stays_exact_up_to_the_time_limit(robot):
    """At the largest allowed |t| a time just after a boundary still gets the new phase."""
    T = 2.0
    k = 4_000_000 - 3  # t = k T, one period below 1e6 tau
    res = quadsym.solve(robot, quadsym.Gait(), [k * T + 1e-6, k * T - 1e-6])
    assert res.phase.tolist() == [k % 4, (k - 1) % 4]


@pytest.mark.parametrize(
    "robot_changes, gait, cause",
    [
        ({}, quadsym.Gait(v=1e-160), "Gait.v = 1e-160"),
        ({"m": 1.5e308, "m9": 1.5e308}, quadsym.Gait(), "Robot.m = 1.5e+308"),
    ],
)
def test_non_finite_forces_raise_and_name_the_likely_cause(robot, robot_changes, gait, cause):
    case = robot.replace(**robot_changes)
    with pytest.raises(ValueError, match="not finite") as error:
        quadsym.solve(case, gait, T_GRID)
    assert cause in str(error.value)
    result = quadsym.sweep(case, gait, {"h": [0.15]})
    assert not result.valid[0] and "not finite" in result.error[0] and np.isnan(result.peak_F_A[0])


def test_non_finite_normal_forces_stop_the_limit_speed(robot):
    with pytest.raises(ValueError, match="not finite.*Robot.m = 1.5e\\+308"):
        quadsym.limit_speed(robot.replace(m=1.5e308, m9=1.5e308), quadsym.Gait())


def test_result_tau_of_a_short_braking_run(robot):
    """A body that stops after two phases has a 'period' of those two phases."""
    gait = quadsym.Gait(v=0.2, a=-0.03)  # stops after 0.67 m: two whole phases of 0.24 m
    plan = quadsym.model.gait.schedule(robot, gait)
    end = float(plan.phase_start[-1])
    res = quadsym.solve(robot, gait, np.linspace(0.0, end, 11))
    assert res.tau == pytest.approx(end) and plan.phase_T.size < 4


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda r: quadsym.solve(r, quadsym.Gait(), T_GRID, criterion=["motor-power"]), "criterion must be one of"),
        (lambda r: quadsym.solve(r, quadsym.Gait(), T_GRID, stiffness="12"), "stiffness"),
        (lambda r: quadsym.solve(r, quadsym.Gait(), T_GRID, lateral="off"), "lateral must be True or False"),
        (lambda r: quadsym.limit_speed(r, quadsym.Gait(), lateral=1), "lateral must be True or False"),
        (lambda r: quadsym.sweep(r, quadsym.Gait(), {"h": [0.15]}, progress="yes"), "progress must be True or False"),
        (lambda r: quadsym.sweep(r, quadsym.Gait(), [("h", [0.15])]), "mapping"),
        (lambda r: quadsym.sweep(r, quadsym.Gait(), {"h": {0.15}}), "1-D sequence"),
        (lambda r: quadsym.solve("robot", quadsym.Gait(), T_GRID), "robot must be a quadsym.Robot"),
        (lambda r: quadsym.limit_speed(r, None), "gait must be a quadsym.Gait"),
    ],
)
def test_options_are_strict(robot, call, message):
    with pytest.raises(ValueError, match=message):
        call(robot)


def test_lateral_friction_changes_the_limit_speed(robot):
    """With F_y the moment balance about x changes, and with it N."""
    gait = quadsym.Gait(swing_z="septic")
    plain, lateral = quadsym.limit_speed(robot, gait), quadsym.limit_speed(robot, gait, lateral=True)
    t = np.linspace(0.0, 8.0, 801)
    n_plain, n_lateral = quadsym.solve(robot, gait, t).N, quadsym.solve(robot, gait, t, lateral=True).N
    assert np.max(np.abs(n_plain - n_lateral)) > 0.1
    assert lateral.v != plain.v


def test_no_writable_cache_runs_uncached_and_says_so_once(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("")
    code = (
        "import warnings, numpy as np, quadsym; warnings.simplefilter('ignore', quadsym.GaitWarning); "
        "print(quadsym.solve(quadsym.Robot.paper(), quadsym.Gait(), np.array([0.0])).N[1, 0])"
    )
    env = {"NUMBA_CACHE_DIR": str(blocker / "cache"), "PATH": "/usr/bin:/bin", "QUADSYM_COMPILE_NOTICE": "1"}
    done = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    assert float(done.stdout) == pytest.approx(456.16, abs=0.01)
    notes = [line for line in done.stderr.splitlines() if line.strip()]
    assert len(notes) == 2 and notes[0].startswith("quadsym: note: compiled kernels are not cached")
    assert (
        notes[1]
        == "quadsym: compiling the kernels solve needs (not cached: in every process; about 10 to 20 s on 2 cores) ..."
    )
    assert not list((blocker.parent).glob("**/*.nbi"))


def test_kernels_are_never_cached_inside_the_package(robot):
    quadsym.solve(robot, quadsym.Gait(), T_GRID)
    package = Path(quadsym.__file__).parent
    generated = Path(quadsym.generated.__file__).parent
    assert not [p for folder in (package, generated) for p in folder.glob("**/*.nb[ic]")]
