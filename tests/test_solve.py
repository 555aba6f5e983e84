"""The public API: shapes, time handling and errors."""

import math

import numpy as np
import pytest

import quadsym


def test_result_shapes_and_types(robot):
    t = np.linspace(0, 8, 8001)
    res = quadsym.solve(robot, quadsym.Gait(v=0.12, clearance=0.05, swing_z="quartic"), t)
    for name in ("N", "F", "F_D", "F_A"):
        values = getattr(res, name)
        assert values.shape == (4, t.size) and values.dtype == np.float64
        assert np.all(np.isfinite(values))
    assert res.support.shape == (4, t.size) and res.support.dtype == np.bool_
    assert np.all(res.support.sum(axis=0) == 3)
    assert res.phase.shape == (t.size,) and set(np.unique(res.phase)) == {0, 1, 2, 3}


def test_normal_forces_carry_the_weight_on_average(robot, weight):
    """Over a period the mean of sum N equals the weight (momentum is periodic)."""
    t = np.linspace(0, 8, 80000, endpoint=False)
    res = quadsym.solve(robot, quadsym.Gait(), t)
    assert res.N.sum(axis=0).mean() == pytest.approx(weight, rel=1e-6)


def test_unsorted_and_multi_period_times_give_the_same_values(robot):
    gait = quadsym.Gait(swing_z="septic")
    t = np.linspace(0.1, 7.9, 40)
    reference = quadsym.solve(robot, gait, t)
    rng = np.random.default_rng(3)
    order = rng.permutation(t.size)
    shifted = t[order] + 8.0 * rng.integers(-5, 50, t.size)
    res = quadsym.solve(robot, gait, shifted)
    for name in ("N", "F", "F_D", "F_A"):
        np.testing.assert_allclose(getattr(res, name), getattr(reference, name)[:, order], rtol=1e-9, atol=1e-8)


def test_boundary_times_belong_to_the_new_phase(robot):
    res = quadsym.solve(robot, quadsym.Gait(), [0.0, 2.0, 4.0, 6.0, 8.0, -2.0])
    assert res.phase.tolist() == [0, 1, 2, 3, 0, 3]
    assert res.support[:, 1].tolist() == [True, False, True, True]  # B2 lifts at t1


def test_paper_robot_speed_and_geometry_variants(robot):
    res = quadsym.solve(robot.replace(m=60.0, L2=0.40), quadsym.Gait(v=0.1), np.linspace(0, 8, 101))
    assert res.T == pytest.approx((0.55 / 0.15) * 0.18 / (3 * 0.1))


@pytest.mark.parametrize(
    "t, message",
    [
        ([0.0, math.nan], "t must be finite"),
        ([0.0, math.inf], "t must be finite"),
        ([], "at least one time point"),
        (np.zeros((2, 2)), "t must be 1-D"),
        ("soon", "t must hold real numbers"),
        (np.array([1 + 2j]), "t must hold real numbers"),
        (np.array([True, False]), "t must hold real numbers"),
        (np.array(["2026-01-01"], dtype="datetime64[D]"), "t must hold real numbers"),
        ([0.0, None], "t must hold real numbers"),
        ([10**400], "t must hold real numbers"),
        (np.ma.masked_array([0.0, 1.0], mask=[0, 1]), "not a masked array"),
        ([0.0, 1e7], "more than 1e\\+06 gait periods"),
        ([-1e7], "more than 1e\\+06 gait periods"),
    ],
)
def test_bad_times(robot, t, message):
    with pytest.raises(ValueError, match=message):
        quadsym.solve(robot, quadsym.Gait(), t)


@pytest.mark.parametrize(
    "changes, message",
    [
        (dict(L1=0.12), r"unreachable geometry: leg B\d needs \|AD\| = .* at most 2\*L1 = 0.24 m"),
        (dict(l=0.7), r"unreachable geometry"),
        (dict(y_D=(-0.25, 0.25, -0.25, 0.25), b=0.0, x_A=(0.06, 0.12, -0.06, -0.06)), "rho = 0"),
    ],
)
def test_bad_geometry(robot, changes, message):
    with pytest.raises(ValueError, match=message):
        quadsym.solve(robot.replace(**changes), quadsym.Gait(), [0.0])


def test_unreachable_anywhere_in_the_gait_even_off_the_grid(robot):
    """The swing overshoot is out of reach although the requested time point is fine."""
    tight = robot.replace(L1=0.1225)
    with pytest.raises(ValueError, match="unreachable geometry"):
        quadsym.solve(tight, quadsym.Gait(), [1.0])


def test_collinear_support_feet_are_reported(robot):
    # All feet on one line y = 0: the support triangle degenerates.
    flat = robot.replace(y_A=(0.0,) * 4, y_D=(0.0,) * 4)
    with pytest.raises(ValueError, match="collinear"):
        quadsym.solve(flat, quadsym.Gait(), [1.0])


def test_wrong_argument_types(robot):
    with pytest.raises(ValueError, match="robot must be a quadsym.Robot"):
        quadsym.solve({"m": 1}, quadsym.Gait(), [0.0])
    with pytest.raises(ValueError, match="gait must be a quadsym.Gait"):
        quadsym.solve(robot, 0.12, [0.0])


def test_result_carries_the_motion_and_the_motor_powers(robot):
    """Slider rates against finite differences of the slider positions, powers as
    F times rate, foot and angles against the independent geometry."""
    from tests.reference import leg_points

    gait = quadsym.Gait(swing_z="septic")
    t = np.linspace(0.31, 7.7, 23)
    h = 1e-3
    res = quadsym.solve(robot, gait, t)
    ahead, behind = quadsym.solve(robot, gait, t + h), quadsym.solve(robot, gait, t - h)
    # x_D from the foot (x_foot = k x_D - (k - 1) x_A), independent of the rates
    x_D = lambda r: (r.foot[0] + (robot.k - 1) * np.array(robot.x_A)[:, None]) / robot.k  # noqa: E731
    np.testing.assert_allclose(res.xd, (x_D(ahead) - x_D(behind)) / (2 * h), atol=1e-6)
    np.testing.assert_allclose(res.P_D, res.F_D * res.xd, rtol=1e-15)
    np.testing.assert_allclose(res.P_A, res.F_A * res.zd, rtol=1e-15)
    assert res.foot.shape == (3, 4, t.size) and res.phi.shape == (4, t.size)
    for leg in range(4):
        points = leg_points(robot, leg, x_D(res)[leg], robot.z0 + 0 * t)
        down = res.support[leg]
        np.testing.assert_allclose(res.foot[:, leg, down].T, points["C5"][down], atol=1e-12)
        np.testing.assert_allclose(res.phi[leg], points["phi"], atol=1e-12)
        np.testing.assert_allclose(res.alpha[leg, down], points["alpha"][down], atol=1e-12)
        np.testing.assert_allclose(res.beta[leg, down], points["beta"][down], atol=1e-12)
    # support feet do not move: their vertical slider is still
    np.testing.assert_array_equal(res.zd[res.support], 0.0)


def test_short_reprs_and_dataframes(robot):
    res = quadsym.solve(robot, quadsym.Gait(), np.linspace(0, 8, 801))
    text = repr(res)
    assert len(text) < 300 and "801 points" in text and "T = 2 s" in text
    frame = res.to_dataframe()
    assert frame.shape == (801, 3 + 4 * 7) and frame["N_B2"].to_numpy() == pytest.approx(res.N[1])
    assert frame.attrs["units"]["N_B2"] == "N" and frame.attrs["units"]["t"] == "s"
    moving = res.to_dataframe(motion=True)
    assert moving.shape == (801, 3 + 4 * 21) and set(moving.attrs["units"]) == set(moving.columns)
    np.testing.assert_array_equal(moving["xd_B3"], res.xd[2])
    np.testing.assert_array_equal(moving["foot_z_B4"], res.foot[2, 3])
    np.testing.assert_array_equal(moving["P_A_B1"], res.F_A[0] * res.zd[0])
    assert moving.attrs["units"]["phi_B1"] == "rad" and moving.attrs["units"]["zdd_B2"] == "m/s^2"
    assert all(column.isidentifier() for column in moving.columns)  # easy to type: frame.N_B1 works
    sweep = quadsym.sweep(robot, quadsym.Gait(swing_z="septic"), {"h": [0.14, 0.15]})
    assert len(repr(sweep)) < 200 and "2 valid" in repr(sweep)
    assert sweep.to_dataframe()["v_max"].to_numpy() == pytest.approx(sweep.v_max)
    assert "cost of transport" in repr(quadsym.energy(robot, quadsym.Gait()))


def test_to_dataframe_names_the_extra_without_pandas(robot, monkeypatch):
    import builtins

    real_import = builtins.__import__

    def no_pandas(name, *args, **kwargs):
        if name == "pandas":
            raise ImportError("No module named 'pandas'")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_pandas)
    with pytest.raises(ImportError, match=r"pip install 'quadsym\[pandas\]'"):
        quadsym.solve(robot, quadsym.Gait(), [0.0]).to_dataframe()


def test_set_threads_checks_its_argument():
    import numba

    for bad in (0, 10**6, 1.5, True):
        with pytest.raises(ValueError, match="threads must be a whole number"):
            quadsym.set_threads(bad)
    before = numba.get_num_threads()
    quadsym.set_threads(1)
    assert numba.get_num_threads() == 1
    quadsym.set_threads(before)


def test_small_solves_run_on_one_thread_and_agree(robot, monkeypatch):
    """Below PARALLEL_POINTS the same loop runs on the calling thread; the threads are restored."""
    import numba

    from quadsym.dynamics import engine

    t = np.linspace(0.0, 8.0, 3001)
    before = numba.get_num_threads()
    small = quadsym.solve(robot, quadsym.Gait(), t)
    monkeypatch.setattr(engine, "PARALLEL_POINTS", 1)
    large = quadsym.solve(robot, quadsym.Gait(), t)
    assert numba.get_num_threads() == before
    for name in ("N", "F", "F_D", "F_A", "stability_margin"):
        np.testing.assert_array_equal(getattr(small, name), getattr(large, name))


@pytest.mark.parametrize("criterion", ["motor-power", "all-motor-power", "actuator-force", "foot-force"])
def test_block_and_point_paths_agree(robot, criterion):
    """A block of points in one support phase is solved vectorized over the block; a
    block across a phase change point by point.  Interleaving the times puts every
    block across a change: both paths give the same forces (to an ulp or so)."""
    from quadsym.dynamics import forces

    gait = quadsym.Gait(swing_z="septic")
    t = np.linspace(0.0, 8.0, 6400)
    order = np.arange(t.size).reshape(2, -1).T.ravel()  # t[0], t[3200], t[1], t[3201], ...
    in_blocks = quadsym.solve(robot, gait, t, criterion=criterion)
    by_point = quadsym.solve(robot, gait, t[order], criterion=criterion)
    blocks = by_point.phase.reshape(-1, forces.BLOCK)  # the solver's blocks of points
    assert np.all(np.any(np.diff(blocks, axis=1) != 0, axis=1)), "every block should cross a phase change"
    assert np.all(np.diff(in_blocks.phase.reshape(-1, forces.BLOCK), axis=1) == 0, axis=1).mean() > 0.9
    back = np.argsort(order)
    for name in ("N", "F", "F_D", "F_A", "stability_margin", "mu_required", "min_normal"):
        # |F| / N, near a touch-down where N is small, magnifies an ulp of N
        rtol = 1e-12 if name == "mu_required" else 1e-14
        np.testing.assert_allclose(
            getattr(by_point, name)[..., back], getattr(in_blocks, name), rtol=rtol, atol=1e-11, err_msg=name
        )


def test_a_foot_pulled_off_the_ground_is_a_warning_and_a_field(robot):
    """Twice the limit speed pulls feet off: N < 0 on support legs, said once, in one
    line, with the lowest value; at the limit speed itself nothing is said."""
    septic = quadsym.Gait(swing_z="septic")
    v_max = quadsym.limit_speed(robot, septic).v
    t = np.linspace(0.0, 8.0, 4001)
    with pytest.warns(quadsym.GaitWarning, match="goes below zero") as caught:
        fast = quadsym.solve(robot, quadsym.Gait(v=2.0 * v_max, swing_z="septic"), t)
    lowest = np.min(np.where(fast.support, fast.N, np.inf))
    caught = [w for w in caught if w.message.kind == "pulled-off"]
    assert lowest < -10.0 and len(caught) == 1 and "\n" not in str(caught[0].message)
    assert f"down to {lowest:.4g} N" in str(caught[0].message) and str(caught[0].message) in fast.notes
    np.testing.assert_array_equal(fast.pulled_off, np.min(np.where(fast.support, fast.N, 0.0), axis=1) < -1e-6)
    assert fast.pulled_off.any()
    import warnings

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", quadsym.GaitWarning)
        at_limit = quadsym.solve(robot, quadsym.Gait(v=v_max, swing_z="septic"), t)
    assert not at_limit.pulled_off.any() and not [w for w in caught if w.message.kind == "pulled-off"]
    assert all("goes below zero" not in note for note in at_limit.notes)


def test_leg_plane_ranges_are_robot_fields_checked_once_per_run(robot):
    """The paper's ranges (335-360 deg for B1, ...) as radians; a leg plane turning
    beyond range + slack is one warning whose worst excursion matches phi on a fine grid."""
    assert np.degrees(robot.phi_min) == pytest.approx([335.0, 0.0, 180.0, 155.0])
    assert np.degrees(robot.phi_max) == pytest.approx([360.0, 25.0, 205.0, 180.0])
    gait = quadsym.Gait(swing_z="septic")
    t = np.linspace(0.0, 8.0, 20001)
    quiet = quadsym.solve(robot, gait, t)
    assert not [note for note in quiet.notes if "leg plane" in note]
    fine = np.degrees(quiet.phi[0]) % 360.0
    assert np.degrees(quiet.phi_excursion[0]) == pytest.approx(335.0 - fine.min(), abs=2e-3)
    assert np.degrees(quiet.phi_excursion[0]) == pytest.approx(3.23, abs=0.01)  # SPEC: 331.77 deg
    strict = robot.replace(phi_slack=0.0)
    with pytest.warns(quadsym.GaitWarning, match=r"B1's leg plane turns to 331\.77 deg") as caught:
        quadsym.solve(strict, gait, t[:5])
    caught = [w for w in caught if w.message.kind == "phi-range"]
    assert len(caught) == 1 and "also B2 by 3.23 deg" in str(caught[0].message)
    wide = strict.replace(phi_min=(5.7, -0.1, 3.0, 2.6), phi_max=(6.3, 0.6, 3.7, 3.2))
    assert not [note for note in quadsym.solve(wide, gait, t[:5]).notes if "leg plane" in note]


@pytest.mark.parametrize(
    "changes, message",
    [
        ({"phi_min": (1.0, 0.0, 3.0, 2.7), "phi_max": (0.5, 0.4, 3.5, 3.1)}, "phi_min <= phi_max <= phi_min"),
        ({"phi_slack": -0.1}, "Robot.phi_slack must be >= 0"),
        ({"phi_max": (7.0, 0.4, 20.0, 3.1)}, "B3 must satisfy phi_min <= phi_max"),
    ],
)
def test_bad_phi_ranges(robot, changes, message):
    with pytest.raises(ValueError, match=message):
        robot.replace(**changes)
