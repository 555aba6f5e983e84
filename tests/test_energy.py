"""Motor work and cost of transport: energy conservation (zero net work of all
motors over a period at constant speed) and an independent recomputation."""

import numpy as np
import pytest

import quadsym
from quadsym.dynamics.criteria import CRITERIA
from quadsym.studies.energy import motor_markdown, motor_rows

GAIT = quadsym.Gait(v=0.12, swing_z="septic")


@pytest.mark.parametrize("criterion", list(CRITERIA))
@pytest.mark.parametrize("lateral", [False, True])
def test_net_motor_work_over_a_period_is_zero(robot, criterion, lateral):
    """The feet do not slip and the motion is periodic, so the eight motors together
    do no net work per period (energy conservation)."""
    result = quadsym.energy(robot, GAIT, criterion=criterion, lateral=lateral)
    assert abs(result.net_work.sum()) < 1e-9 * result.positive_work.sum()
    assert result.positive_work.sum() > 0.1  # the check is not vacuous
    assert result.cost_of_transport_regen == pytest.approx(0.0, abs=1e-9 * result.cost_of_transport)


@pytest.mark.parametrize("gait", [GAIT, quadsym.Gait(v=0.2, swing_x="quintic", swing_z="septic", clearance=0.08)])
def test_work_equals_a_dense_trapezoid_of_force_times_finite_difference_speed(robot, gait):
    """Independent: slider speeds from finite differences of the foot position
    (x_D = (x_foot + (k - 1) x_A) / k), a dense trapezoid rule inside each phase."""
    e = quadsym.energy(robot, gait)
    T = e.period / 4
    h = 1e-5 * T
    positive = np.zeros((4, 2))
    x_A = np.array(robot.x_A)[:, None]

    def x_D(r):
        return (r.foot[0] + (robot.k - 1) * x_A) / robot.k

    def z_A(r):
        return (robot.k * robot.z_D - r.foot[2]) / (robot.k - 1)

    for k in range(4):
        t = np.linspace(k * T + 2 * h, (k + 1) * T - 2 * h, 20001)
        res = quadsym.solve(robot, gait, t)
        ahead, behind = quadsym.solve(robot, gait, t + h), quadsym.solve(robot, gait, t - h)
        xd = (x_D(ahead) - x_D(behind)) / (2 * h)
        zd = (z_A(ahead) - z_A(behind)) / (2 * h)
        for column, power in enumerate((res.F_D * xd, res.F_A * zd)):
            positive[:, column] += np.trapezoid(np.maximum(power, 0.0), t, axis=1)
    np.testing.assert_allclose(e.positive_work, positive, rtol=2e-3, atol=1e-6 * positive.max())


def test_cost_of_transport_and_efficiency(robot):
    ideal, lossy = quadsym.energy(robot, GAIT), quadsym.energy(robot, GAIT, efficiency=0.8)
    weight_distance = robot.total_mass * robot.g * 0.12 * 8.0
    assert ideal.distance == pytest.approx(0.96) and ideal.period == pytest.approx(8.0)
    assert ideal.cost_of_transport == pytest.approx(ideal.positive_work.sum() / weight_distance)
    assert lossy.cost_of_transport == pytest.approx(ideal.cost_of_transport / 0.8)
    absorbed = ideal.absorbed_work.sum()
    expected = (ideal.positive_work.sum() / 0.8 - 0.8 * absorbed) / weight_distance
    assert lossy.cost_of_transport_regen == pytest.approx(expected) and lossy.cost_of_transport_regen > 0
    assert np.all(ideal.absorbed_work >= -1e-12) and ideal.energy_per_metre > 0
    # peaks against a dense grid
    res = quadsym.solve(robot, GAIT, np.linspace(0.0, 8.0, 40001))
    assert ideal.peak_force[:, 1] == pytest.approx(np.max(np.abs(res.F_A), axis=1), rel=1e-3)
    assert ideal.peak_speed[:, 0] == pytest.approx(np.max(np.abs(res.xd), axis=1), rel=1e-3)


@pytest.mark.parametrize(
    "kwargs, message",
    [(dict(efficiency=0.0), "efficiency must be in"), (dict(efficiency="1"), "efficiency must be a real number")],
)
def test_bad_energy_arguments(robot, kwargs, message):
    with pytest.raises(ValueError, match=message):
        quadsym.energy(robot, GAIT, **kwargs)
    with pytest.raises(ValueError, match="constant speed"):
        quadsym.energy(robot, quadsym.Gait(v=0.1, a=0.01))


@pytest.mark.parametrize("slope", [0.06, -0.1])
def test_on_a_slope_the_net_motor_work_is_the_potential_energy_gained(robot, slope):
    """Periodic motion, feet that do not slip: over a period the motors' net work is the
    robot's gain in height times its weight, M g sin(slope) v tau, computed here from
    the gait alone; and the motors' table says so in words."""
    gait = quadsym.Gait(v=0.1, swing_z="septic", duty=0.85, slope=slope)
    result = quadsym.energy(robot, gait)
    tau = robot.k * robot.l / (gait.duty * gait.v)
    gained = robot.total_mass * robot.g * np.sin(slope) * gait.v * tau
    assert result.lifted_work == pytest.approx(gained, rel=1e-12)
    assert result.net_work.sum() == pytest.approx(gained, rel=1e-7)
    text = "\n".join(motor_markdown(result, motor_rows(result)))
    assert "the potential energy gained on the slope" in text and f"{gained:.6g} J" in text
    flat = quadsym.energy(robot, GAIT)
    assert flat.lifted_work == 0.0
    assert "zero up to rounding" in "\n".join(motor_markdown(flat, motor_rows(flat)))


def test_the_drive_efficiency_raises_the_motor_torque_and_power_and_the_table_states_how(robot):
    """A drive of efficiency eta: the motor gives F lead / (2 pi eta) and |F v| / eta
    (80 % efficient: 25 % more than the slider needs)."""
    lead = 0.005
    ideal, lossy = quadsym.energy(robot, GAIT), quadsym.energy(robot, GAIT, efficiency=0.8)
    for row, loss in zip(motor_rows(ideal, lead), motor_rows(lossy, lead)):
        assert loss["peak_force_N"] == row["peak_force_N"]  # the slider's own figures do not change
        assert row["peak_torque_N_m"] == pytest.approx(row["peak_force_N"] * lead / (2 * np.pi), rel=1e-15)
        assert loss["peak_torque_N_m"] == pytest.approx(row["peak_torque_N_m"] / 0.8, rel=1e-15)
        assert loss["rms_torque_N_m"] == pytest.approx(row["rms_torque_N_m"] / 0.8, rel=1e-15)
        assert loss["peak_motor_power_W"] == pytest.approx(row["peak_power_W"] / 0.8, rel=1e-15)
        assert row["peak_motor_power_W"] == row["peak_power_W"]
    text = "\n".join(motor_markdown(lossy, motor_rows(lossy, lead)))
    assert "eta = 0.8" in text and "torque = F lead / (2 pi eta)" in text and "peak |F v| / eta" in text
