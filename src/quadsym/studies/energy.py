"""Motor work, power and cost of transport over one gait period at constant speed.

Power jumps at phase boundaries, so every phase is integrated on its own, by
composite Gauss-Legendre quadrature (no node on a boundary).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from quadsym.dynamics.api import solve
from quadsym.dynamics.engine import check_robot_and_gait, public_entry
from quadsym.dynamics.split import Split, chosen_split
from quadsym.model.gait import Gait, schedule
from quadsym.model.inputs import real
from quadsym.model.quadrature import quadrature
from quadsym.model.robot import LEGS, Robot

MOTORS = ("D", "A")  # columns: the horizontal motor (on S_ix), the vertical motor (on S_iz)


@dataclass(frozen=True, repr=False)
class Energy:
    """Motor figures over one period.  Arrays are (4, 2): rows B1..B4, columns the
    horizontal motor D and the vertical motor A.

    period [s], distance [m] walked in it; positive_work and net_work [J per period];
    peak_force and rms_force [N]; peak_speed [m/s] of the slider; peak_power [W];
    cost_of_transport: electrical energy per period without regeneration (positive
    work / efficiency) over (total mass g distance); cost_of_transport_regen: with
    regeneration (positive work / efficiency - efficiency x absorbed work);
    lifted_work [J per period]: the potential energy the robot gains in a period,
    total mass g sin(slope) distance, which is what the motors' net work must be (at
    constant speed the rest of the robot's energy returns each period).

    Over stepped ground the figures cover the whole periods that span the crossing
    (``period`` is their duration, ``crossing`` True): lifted_work is total mass g times
    the ground's total rise, and the motors' net work equals it whatever the split.
    """

    period: float
    distance: float
    efficiency: float
    positive_work: np.ndarray
    net_work: np.ndarray
    peak_force: np.ndarray
    rms_force: np.ndarray
    peak_speed: np.ndarray
    peak_power: np.ndarray
    cost_of_transport: float
    cost_of_transport_regen: float
    lifted_work: float
    crossing: bool = False

    def __repr__(self) -> str:
        return (
            f"Energy(period {self.period:.4g} s, {self.distance:.4g} m, "
            f"positive work {self.positive_work.sum():.4g} J, cost of transport {self.cost_of_transport:.4g}, "
            f"peak power {self.peak_power.max():.4g} W)"
        )

    @property
    def absorbed_work(self) -> np.ndarray:
        """Work the motors absorb (brake) per period, >= 0 [J]."""
        return self.positive_work - self.net_work

    @property
    def energy_per_metre(self) -> float:
        """Electrical energy per metre walked, without regeneration [J/m]."""
        return float(self.positive_work.sum() / self.efficiency / self.distance)


@public_entry
def energy(
    robot: Robot,
    gait: Gait,
    efficiency: float = 1.0,
    criterion: str = "motor-power",
    stiffness: tuple = (1.0, 1.0),
    lateral: bool = False,
    mu: float | None = None,
    split: Split | None = None,
) -> Energy:
    """Work, power and cost of transport of the eight slider motors over one period,
    under the friction split of ``solve`` (the same keywords, or ``split=``)."""
    check_robot_and_gait(robot, gait)
    chosen = chosen_split(split, criterion, stiffness, lateral, mu)
    efficiency = real("efficiency", efficiency)
    if not 0.0 < efficiency <= 1.0:
        raise ValueError(f"efficiency must be in (0, 1], got {efficiency!r}")
    if not gait.periodic:
        raise ValueError(f"energy needs a constant speed (Gait.a = 0), got a = {gait.a:g} m/s^2")
    plan = schedule(robot, gait)
    if gait.stepped:  # the whole periods that cover the crossing
        from quadsym.studies.crossing import crossing_grid

        t, w, tau = crossing_grid(robot, gait)
    else:
        t, w = quadrature(plan)
        tau = plan.tau
    result = solve(robot, gait, t, split=chosen)
    force = np.stack([result.F_D, result.F_A], axis=-1)  # (4, n, 2)
    speed = np.stack([result.xd, result.zd], axis=-1)
    power = force * speed
    positive = np.einsum("lnm,n->lm", np.maximum(power, 0.0), w)
    net = np.einsum("lnm,n->lm", power, w)
    distance = gait.v * tau
    weight = robot.total_mass * robot.g
    weight_distance = weight * distance
    climbed = gait.ground.total_rise if gait.stepped else 0.0
    absorbed = positive - net
    return Energy(
        period=tau,
        distance=distance,
        efficiency=efficiency,
        positive_work=positive,
        net_work=net,
        peak_force=np.max(np.abs(force), axis=1),
        rms_force=np.sqrt(np.einsum("lnm,n->lm", force**2, w) / tau),
        peak_speed=np.max(np.abs(speed), axis=1),
        peak_power=np.max(np.abs(power), axis=1),
        cost_of_transport=float(positive.sum() / efficiency / weight_distance),
        cost_of_transport_regen=float((positive.sum() / efficiency - efficiency * absorbed.sum()) / weight_distance),
        lifted_work=float(weight_distance * np.sin(gait.slope) + weight * climbed),
        crossing=gait.stepped,
    )


MOTOR_NAMES = {"D": "horizontal (S_ix)", "A": "vertical (S_iz)"}


def motor_rows(result: Energy, screw_lead: float | None = None) -> list[dict]:
    """One row per leg and motor: the sizing figures at the slider, the motor's peak
    power |F v| / efficiency, and with a lead screw of lead ``screw_lead`` [m] the
    torque F lead / (2 pi efficiency) [N m] and speed v / lead [rpm]: the motor drives
    the slider through a drive of that efficiency (``MOTOR_FORMULAS``)."""
    if screw_lead is not None:
        screw_lead = real("screw lead", screw_lead)
        if not screw_lead > 0:
            raise ValueError(f"the screw lead must be > 0, got {screw_lead!r} m")
    rows = []
    for leg, name in enumerate(LEGS):
        for column, motor in enumerate(MOTORS):
            row = {
                "leg": name,
                "motor": motor,
                "peak_force_N": float(result.peak_force[leg, column]),
                "rms_force_N": float(result.rms_force[leg, column]),
                "peak_speed_m_per_s": float(result.peak_speed[leg, column]),
                "peak_power_W": float(result.peak_power[leg, column]),
                "peak_motor_power_W": float(result.peak_power[leg, column]) / result.efficiency,
                "positive_work_J": float(result.positive_work[leg, column]),
                "net_work_J": float(result.net_work[leg, column]),
            }
            if screw_lead is not None:
                row["peak_torque_N_m"] = row["peak_force_N"] * screw_lead / (2.0 * np.pi * result.efficiency)
                row["rms_torque_N_m"] = row["rms_force_N"] * screw_lead / (2.0 * np.pi * result.efficiency)
                row["peak_speed_rpm"] = row["peak_speed_m_per_s"] / screw_lead * 60.0
            rows.append(row)
    return rows


MOTOR_COLUMNS = {
    "peak_force_N": ("peak force [N]", "{:.1f}"),
    "rms_force_N": ("RMS force [N]", "{:.1f}"),
    "peak_speed_m_per_s": ("peak speed [m/s]", "{:.4f}"),
    "peak_power_W": ("peak power at the slider [W]", "{:.2f}"),
    "peak_motor_power_W": ("peak motor power [W]", "{:.2f}"),
    "positive_work_J": ("positive work [J/period]", "{:.3f}"),
    "net_work_J": ("net work [J/period]", "{:.3f}"),
    "peak_torque_N_m": ("peak torque [N m]", "{:.3f}"),
    "rms_torque_N_m": ("RMS torque [N m]", "{:.3f}"),
    "peak_speed_rpm": ("peak shaft speed [rpm]", "{:.0f}"),
}


# How the motor columns follow from the slider's force F and speed v, with the
# drive's efficiency eta (the motor drives the slider through it).
MOTOR_FORMULAS = (
    "peak motor power = peak |F v| / eta",
    "torque = F lead / (2 pi eta)",
)


def net_work_text(result: Energy) -> str:
    """What the motors' net work per period is, in words, beside the number."""
    total = float(result.net_work.sum())
    scale = float(result.positive_work.sum()) + abs(result.lifted_work) + 1e-300
    if abs(result.lifted_work) <= 1e-12 * scale:
        return f"{total:.2e} J (zero up to rounding: on level ground each period ends with the energy it began with)"
    rest = total - result.lifted_work
    gained = (
        "over the steps, total mass g times their total rise"
        if result.crossing
        else "on the slope, total mass g sin(slope) distance"
    )
    return (
        f"{total:.6g} J: the potential energy gained {gained} = "
        f"{result.lifted_work:.6g} J (the difference, {rest:.1e} J, is rounding)"
    )


def motor_column_label(key: str, result: Energy) -> str:
    """A motor column's header: work per period, or over the crossing's periods."""
    label = MOTOR_COLUMNS[key][0]
    return label.replace("[J/period]", "[J over the crossing]") if result.crossing else label


def motor_markdown(result: Energy, rows: list[dict]) -> list[str]:
    """The motor sizing table and the totals, as markdown lines."""
    keys = [key for key in MOTOR_COLUMNS if key in rows[0]]
    formulas = [f for f in MOTOR_FORMULAS if "torque" not in f or "peak_torque_N_m" in keys]
    lines = [
        "| leg | motor | " + " | ".join(motor_column_label(k, result) for k in keys) + " |",
        "|---|---|" + "---|" * len(keys),
    ]
    for row in rows:
        cells = [MOTOR_COLUMNS[k][1].format(row[k]) for k in keys]
        lines.append(f"| {row['leg']} | {MOTOR_NAMES[row['motor']]} | " + " | ".join(cells) + " |")
    lines += [
        "",
        f"{'Over the whole periods that cover the crossing' if result.crossing else 'Per period'} "
        f"({result.period:.4g} s, {result.distance:.4g} m): positive work "
        f"{result.positive_work.sum():.3f} J, net work of all motors {net_work_text(result)}.",
        f"Motor columns with efficiency eta = {result.efficiency:g}: " + "; ".join(formulas) + ".",
        f"Cost of transport {result.cost_of_transport:.4f} without regeneration, "
        f"{result.cost_of_transport_regen:.4f} with it (efficiency {result.efficiency:g}); "
        f"{result.energy_per_metre:.3f} J per metre.",
    ]
    return lines
