"""Slopes and banks (docs/model.md, "Slopes"): gravity as a vector in the body frame."""

import math

import numpy as np
import pytest

import quadsym

SEPTIC = dict(swing_z="septic")


def test_flat_ground_is_todays_model(robot):
    """slope = bank = 0 gives today's forces: the gravity parts are exactly (0, g, 0)."""
    from quadsym.model.gait import gravity_parts

    assert gravity_parts(9.81, 0.0, 0.0) == (0.0, 9.81, 0.0)
    assert math.copysign(1.0, gravity_parts(9.81, 0.0, 0.0)[2]) == 1.0  # +0, not -0
    t = np.linspace(0.0, 8.0, 801)
    flat = quadsym.solve(robot, quadsym.Gait(**SEPTIC), t, lateral=True)
    explicit = quadsym.solve(robot, quadsym.Gait(slope=0.0, bank=0.0, **SEPTIC), t, lateral=True)
    for name in ("N", "F", "F_y", "F_D", "F_A"):
        np.testing.assert_array_equal(getattr(flat, name), getattr(explicit, name))


@pytest.mark.parametrize("slope, bank", [(0.1, 0.0), (-0.15, 0.0), (0.08, 0.06), (0.0, -0.1)])
def test_a_robot_on_a_slope_balances_gravity_as_a_vector(robot, slope, bank):
    """The ground forces carry the whole robot's weight and inertia with gravity
    g (-sin t, -cos t sin b, -cos t cos b): at every point, sum N, F and F_y against
    M g's components plus the mass-weighted accelerations from finite differences."""
    gait = quadsym.Gait(v=0.06, slope=slope, bank=bank, **SEPTIC)
    t = np.linspace(0.05, 7.95, 397)
    res = quadsym.solve(robot, gait, t, lateral=True)
    weight = robot.total_mass * robot.g
    gravity = robot.g * np.array(
        [-math.sin(slope), -math.cos(slope) * math.sin(bank), -math.cos(slope) * math.cos(bank)]
    )
    # the legs' mass moment from the independent positions (tests/reference.py), differenced twice
    from quadsym.dynamics.kinematics import slider_states
    from quadsym.model.gait import schedule
    from tests.reference import leg_points

    step = 1e-4
    plan = schedule(robot, gait)

    def moment(times):
        states = slider_states(plan, times)[0]
        total = np.zeros((times.size, 3))
        for leg in range(4):
            for position, mass, _, _ in leg_points(robot, leg, states[:, leg, 0], states[:, leg, 3])["elements"]:
                total += mass * position
        return total.T

    acceleration = (moment(t + step) - 2.0 * moment(t) + moment(t - step)) / step**2  # legs' mass moment, body frame
    ground = np.stack([np.sum(np.where(res.support, res.F, 0.0), axis=0), res.F_y.sum(axis=0), res.N.sum(axis=0)])
    # sum of external forces = d2/dt2 (sum m r) in the body frame (the body moves at constant v)
    expected = acceleration - robot.total_mass * gravity[:, None]
    np.testing.assert_allclose(ground, expected, rtol=0, atol=2e-5 * weight)


@pytest.mark.parametrize("slope, bank", [(0.2, 0.0), (-0.1, 0.05), (0.05, 0.1)])
def test_standing_still_on_a_slope(robot, slope, bank):
    """A start from rest at its first instant (all rates zero, only gravity and the
    first acceleration): sum N = M g cos t cos b, sum F = M g sin t, sum F_y = M g cos t sin b
    up to the body's tiny initial acceleration, which a = 1e-9 makes negligible."""
    gait = quadsym.Gait(v=0.0, a=1e-9, slope=slope, bank=bank, **SEPTIC)
    res = quadsym.solve(robot, gait, [0.0], lateral=True)
    weight = robot.total_mass * robot.g
    assert res.N.sum() == pytest.approx(weight * math.cos(slope) * math.cos(bank), rel=1e-9)
    assert res.F.sum() == pytest.approx(weight * math.sin(slope), abs=1e-6)
    assert res.F_y.sum() == pytest.approx(weight * math.cos(slope) * math.sin(bank), abs=1e-6)


def test_a_bank_needs_lateral_friction_and_angles_are_bounded(robot):
    with pytest.raises(ValueError, match="Gait.bank needs the lateral-friction model"):
        quadsym.solve(robot, quadsym.Gait(bank=0.05), [0.0])
    with pytest.raises(ValueError, match="Gait.bank needs the lateral-friction model"):
        quadsym.limit_speed(robot, quadsym.Gait(bank=0.05))
    with pytest.raises(ValueError, match="Gait.bank needs"):
        quadsym.sweep(robot, quadsym.Gait(), {"bank": [0.0, 0.1]})
    for name in ("slope", "bank"):
        with pytest.raises(ValueError, match=rf"Gait.{name} must lie within \(-pi/2, pi/2\)"):
            quadsym.Gait(**{name: 2.0})


def test_the_papers_gait_cannot_walk_on_any_slope(robot):
    """The crawl's static margin is zero at the diagonal transitions (section 8): on a
    slope the centre of mass leaves the support triangle there, so the limit speed is 0
    at any slope, the front leg B1 lifting uphill and the rear leg B3 downhill.  A sweep
    over the slope gives limit_speed's numbers case by case."""
    gait = quadsym.Gait(**SEPTIC)
    slopes = [-0.05, -1e-3, 0.0, 1e-3, 0.05]
    swept = quadsym.sweep(robot, gait, {"slope": slopes})
    for i, slope in enumerate(slopes):
        alone = quadsym.limit_speed(robot, quadsym.Gait(slope=slope, **SEPTIC))
        assert swept.v_max[i] == alone.v
        if slope:
            assert alone.v == 0.0 and alone.leg == ("B1" if slope > 0 else "B3")
            assert "negative normal force even at rest" in alone.reason
    assert swept.v_max[2] == pytest.approx(0.2463, abs=1e-4)  # flat: the paper's finding


def test_the_command_line_takes_degrees(tmp_path, capsys):
    from quadsym import cli

    code = cli.main(["solve", "--slope", "5", "--swing-z", "septic", "--n", "3", "--out", str(tmp_path)])
    assert code == 0
    metadata = (tmp_path / "solve.csv").read_text().splitlines()
    assert any(f"slope = {math.radians(5.0)!r} rad" in line for line in metadata)
    code = cli.main(["solve", "--bank", "3", "--out", str(tmp_path / "bank")])
    assert code == 2 and "needs the lateral-friction model" in capsys.readouterr().err
