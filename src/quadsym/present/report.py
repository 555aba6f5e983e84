"""The paper-reproduction report: the paper's statements against quadsym's numbers."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from quadsym.generated.leg_dynamics import STATE_X, STATE_XD, STATE_ZD
from quadsym.model.gait import Gait
from quadsym.model.gait_laws import PAPER_DUTY, phase_step, stride_change
from quadsym.model.robot import Robot
from quadsym.model.swing import SWING_X_LAWS, SWING_Z_LAWS, swing_z_label
from quadsym.present.curves import QUANTITIES, PeriodCurves
from quadsym.studies.limit import limit_speed

PAPER_LIMIT_SPEED = 0.128
CLEARANCES = (0.0, 0.01, 0.02, 0.03, 0.05, 0.075, 0.1, 0.15, 0.2)
BOUNDARY_LABELS = ("0", "τ/4", "τ/2", "3τ/4")
# Thresholds behind the verdicts, relative to the robot's weight W.
CLEAN_JUMP = 1e-6  # a jump smaller than this counts as none
FRICTION_SMALL = 0.05  # "small" friction: below 5 % of W
THRUST_RATIO = 0.1  # "much smaller": below a tenth


@dataclass(frozen=True)
class Statement:
    number: int
    paper: str
    quadsym: str
    verdict: str  # PASS or DIFFERS
    why: str = ""
    table: tuple = ()  # markdown lines of a detail table


def limit_speed_table(robot: Robot, gait: Gait, clearances=CLEARANCES, lateral: bool = False) -> dict:
    """named swing z-law -> (clearances, limit speeds, limiting results), with the gait's swing x-law."""
    table = {}
    for law in SWING_Z_LAWS:
        results = [limit_speed(robot, dataclasses.replace(gait, clearance=h, swing_z=law), lateral) for h in clearances]
        table[law] = (np.array(clearances), np.array([r.v for r in results]), results)
    return table


def clearance_for_speed(
    robot: Robot, gait: Gait, target: float, law: str = "septic", high: float = 0.3, lateral: bool = False
):
    """The clearance at which the limit speed drops to ``target`` (bisection; it falls with H).

    None when even zero clearance is slower, or ``high`` is still faster or out of reach.
    """
    speed = lambda h: limit_speed(robot, dataclasses.replace(gait, clearance=h, swing_z=law), lateral).v  # noqa: E731
    lo, hi = 0.0, high
    try:
        if speed(lo) < target or speed(hi) > target:
            return None
    except ValueError:
        return None
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        if speed(mid) > target:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def criteria_table(robot: Robot, gait: Gait, points: int = 8001, lateral: bool = False) -> list[dict]:
    """Per criterion: peak |F|, peak |F_D|, peak motor power and the friction coefficient needed;
    a criterion the table does not offer for this gait (friction-ratio with lateral friction
    and four feet down) gets a row that says so instead."""
    from quadsym.dynamics.api import solve
    from quadsym.dynamics.criteria import CRITERION_TABLE
    from quadsym.dynamics.kinematics import slider_states
    from quadsym.model.gait import schedule

    plan = schedule(robot, gait)
    t = np.linspace(0.0, plan.tau, points)
    states, _, _ = slider_states(plan, t)
    xd, zd = states[:, :, STATE_XD].T, states[:, :, STATE_ZD].T
    rows = []
    for row in CRITERION_TABLE:
        criterion = row.name
        if gait.four_feet and not (row.four_feet and (row.four_feet_lateral or not lateral)):
            rows.append({"criterion": criterion, "offered": False})
            continue
        result = solve(robot, gait, t, criterion=criterion, lateral=lateral)
        power = np.abs(result.F_D * xd) + np.abs(result.F_A * zd)
        mu = result.mu_required[result.support]
        rows.append(
            {
                "criterion": criterion,
                "offered": True,
                "peak_F": float(np.max(np.abs(result.F))),
                "peak_F_D": float(np.max(np.abs(result.F_D))),
                "peak_power": float(np.max(power)),
                "mu_required": float(np.max(mu)),
            }
        )
    return rows


def criteria_markdown(rows: list[dict]) -> list[str]:
    lines = [
        "## The friction split under each criterion",
        "",
        "Same robot and gait; the normal forces do not depend on the criterion. Peak motor power is the "
        "largest |F_D x'| + |F_A z'| of a leg. mu_required is the largest |F|/N of a support foot "
        "(unbounded where a just-landed, unloaded foot is given friction).",
        "",
        "| criterion | peak abs F [N] | peak abs F_D [N] | peak motor power [W] | mu_required |",
        "|---|---|---|---|---|",
    ]
    for row in rows:
        if not row["offered"]:
            lines.append(f"| {row['criterion']} | not offered with four feet down and lateral friction | | | |")
            continue
        mu = "unbounded" if not np.isfinite(row["mu_required"]) else f"{row['mu_required']:.4f}"
        lines.append(
            f"| {row['criterion']} | {row['peak_F']:.3f} | {row['peak_F_D']:.2f} | {row['peak_power']:.2f} | {mu} |"
        )
    return lines + [""]


def startup_gait(robot: Robot, gait: Gait, speed: float = 0.12) -> Gait:
    """From rest to ``speed`` over one gait cycle (four phases of k l / 3 each), at the
    paper's duty factor whatever the gait's: with four feet down the phases of an
    accelerating body are not fixed by its displacement alone (``Gait`` refuses it)."""
    step = phase_step(robot)
    return dataclasses.replace(gait, v=0.0, a=speed**2 / (2.0 * 4.0 * step), duty=PAPER_DUTY)


def statements(
    robot: Robot, gait: Gait, curves: PeriodCurves, table: dict, clearance_0128, lateral: bool = False
) -> list[Statement]:
    """The paper's five statements (docs/model.md, "Findings") against what quadsym computes."""
    weight = robot.total_mass * robot.g
    peak = {q: float(np.max(np.abs(np.concatenate(curves.values[q], axis=1)))) for q in QUANTITIES}
    return [
        _period_statement(gait, curves),
        _jump_statement(gait, curves, weight),
        _friction_statement(peak, weight, curves),
        _thrust_statement(peak),
        _limit_statement(robot, gait, table, clearance_0128, lateral),
    ]


def _period_statement(gait: Gait, curves: PeriodCurves) -> Statement:
    ok = abs(curves.T - 2.0) < 1e-9 and gait.v == 0.12
    return Statement(
        1,
        "t1 - t0 = 2 s and tau = 8 s at v = 0.12 m/s",
        f"T = {curves.T:.4f} s, tau = {curves.tau:.4f} s",
        "PASS" if ok else "DIFFERS",
        "" if ok else "the gait speed is not the paper's 0.12 m/s",
    )


def _jump_statement(gait: Gait, curves: PeriodCurves, weight: float) -> Statement:
    jumps = {q: [float(np.max(np.abs(curves.jump(q, k)))) for k in range(4)] for q in QUANTITIES}
    main = {"N": (1, 3), "F_A": (1, 3), "F": (0, 2), "F_D": (0, 2)}
    clean = True
    worst_other = 0.0
    for q, where in main.items():
        others = [k for k in range(4) if k not in where]
        clean &= min(jumps[q][k] for k in where) > 100 * CLEAN_JUMP * weight
        worst_other = max(worst_other, max(jumps[q][k] for k in others))
    clean &= worst_other < CLEAN_JUMP * weight
    # The largest jump over the legs, per boundary and quantity; bold where the paper says a jump.
    jump_table = (
        "| boundary | " + " | ".join(f"{q} [N]" for q in QUANTITIES) + " |",
        "|---|" + "---|" * len(QUANTITIES),
        *(
            f"| {label} | "
            + " | ".join(f"**{jumps[q][k]:.3g}**" if k in main[q] else f"{jumps[q][k]:.3g}" for q in QUANTITIES)
            + " |"
            for k, label in enumerate(BOUNDARY_LABELS)
        ),
    )
    why = ""
    if not clean:
        why = (
            f"Besides the paper's jumps there are small ones (up to {worst_other:.3g} N) at the other boundaries: "
            f"the {swing_z_label(gait.swing_z)} swing z-law lifts the foot off with a nonzero vertical acceleration. "
            "With the septic law the jumps sit exactly where the paper says."
        )
    return Statement(
        2,
        "N and F_A jump at tau/4 and 3tau/4; F and F_D jump at 0 and tau/2",
        "the largest jumps per boundary are in the table below (bold: where the paper puts them)",
        "PASS" if clean else "DIFFERS",
        why,
        jump_table,
    )


def _friction_statement(peak: dict, weight: float, curves: PeriodCurves) -> Statement:
    """Statement 3 (the force), and beside it the ratio |F|/N a foot must supply."""
    share, support = peak["F"] / weight, np.concatenate(curves.support, axis=1)
    normal, friction = (np.concatenate(curves.values[q], axis=1) for q in ("N", "F"))
    small = 1e-9 * weight  # an unloaded foot given friction needs an unbounded ratio (as Result.mu_required)
    unloaded = np.where(np.abs(friction) > small, np.inf, 0.0)
    ratio = np.where(support, np.where(normal > small, np.abs(friction) / np.maximum(normal, small), unloaded), 0.0)
    over = 100.0 * np.count_nonzero(ratio > 1.0) / max(np.count_nonzero(support), 1)
    finite = ratio[np.isfinite(ratio)]
    largest = f"{finite.max():.4g}" + (", unbounded at an unloaded foot" if np.isinf(ratio).any() else "")
    return Statement(
        3,
        "at constant speed the friction forces are small",
        f"max abs(F) = {peak['F']:.3g} N = {100 * share:.2g} % of the weight {weight:.0f} N; the friction ratio "
        f"abs(F)/N exceeds 1 for {over:.2g} % of the support time (up to {largest}, just after touch-downs): "
        "the force is small, the ratio is not (--mu keeps the split inside the friction cone)",
        "PASS" if share < FRICTION_SMALL else "DIFFERS",
        "" if share < FRICTION_SMALL else f"above {100 * FRICTION_SMALL:g} % of the weight",
    )


def _thrust_statement(peak: dict) -> Statement:
    ratio = peak["F_D"] / peak["F_A"]
    return Statement(
        4,
        "the horizontal thrusts are much smaller than the vertical thrusts",
        f"max abs(F_D) = {peak['F_D']:.3g} N, max abs(F_A) = {peak['F_A']:.4g} N (ratio {ratio:.3f})",
        "PASS" if ratio < THRUST_RATIO else "DIFFERS",
        "" if ratio < THRUST_RATIO else f"ratio above {THRUST_RATIO}",
    )


def _limit_statement(robot: Robot, gait: Gait, table: dict, clearance_0128, lateral: bool) -> Statement:
    ours = limit_speed(robot, gait, lateral)
    septic = dict(zip(table["septic"][0], table["septic"][1]))
    same = abs(ours.v - PAPER_LIMIT_SPEED) < 5e-4
    why = (
        f"The paper states neither its foot clearance nor its time grid. Under the printed quartic law the "
        f"limit is {table['quartic'][1][1]:.3g} m/s for any clearance above zero: the foot that touches down "
        "unloaded is pulled off at once, because the swing leg starts with a nonzero vertical acceleration. "
        f"Under the septic law the limit is {septic.get(0.05, float('nan')):.3f} m/s at H = 5 cm"
    )
    if clearance_0128 is not None:
        why += f" and falls to {PAPER_LIMIT_SPEED} m/s at H = {100 * clearance_0128:.1f} cm."
    else:
        why += f"; no clearance in reach gives {PAPER_LIMIT_SPEED} m/s."
    return Statement(
        5,
        f"above v_c,m = {PAPER_LIMIT_SPEED} m/s some normal force becomes negative",
        f"v_max = {ours.v:.4g} m/s ({gait.laws_label}, H = {100 * gait.clearance:g} cm): {ours.reason}"
        + (f", at t = {ours.t:.4g} s" if ours.v > 0 else ""),
        "PASS" if same else "DIFFERS",
        "" if same else why,
    )


def geometry_note(robot: Robot, gait: Gait) -> list[str]:
    """A line when the robot's geometry or the duty factor changed the stride (4 k l / 3
    in the paper, k l / duty in general) and so the period."""
    change = stride_change(robot, gait)
    if change is None:
        return []
    stride, paper_stride = change
    paper = Robot.paper()
    causes = (("geometry", robot.k * robot.l != paper.k * paper.l), ("duty factor", gait.duty != PAPER_DUTY))
    cause = " and the ".join(name for name, changed in causes if changed)
    return [
        f"- stride {stride:.4g} m and period {stride / gait.v:.4g} s at v = {gait.v} m/s, changed with the "
        f"{cause} (the paper's robot: {paper_stride:.4g} m, {paper_stride / gait.v:.4g} s); the paper's "
        "statements below are about its own robot"
    ]


def report_markdown(
    robot: Robot,
    gait: Gait,
    robot_source: str,
    found: list,
    table: dict,
    clearance_0128,
    criteria_rows=(),
    startup=None,
    law_rows=(),
    options: str = "",
    motors=None,
    beyond=None,
) -> str:
    lines = [
        "# quadsym: the paper reproduced",
        "",
        "Yang Haixing and Le Hanfeng, *Dynamic analysis of the walking supported by three feet of a quadruped "
        "walking machine with pantograph legs* (1991). Its Figs 7-10 are lost; these are recomputed.",
        "",
        f"- robot: {robot_source}, weight {robot.total_mass * robot.g:.2f} N",
        *geometry_note(robot, gait),
        f"- gait: v = {gait.v} m/s, swing x-law `{gait.swing_x}`, swing z-law `{swing_z_label(gait.swing_z)}`, "
        f"clearance H = {gait.clearance} m",
        *([f"- options: {options}"] if options else []),
        "",
        "## The paper's statements",
        "",
        "| # | the paper says | quadsym computes | verdict |",
        "|---|---|---|---|",
    ]
    for s in found:
        lines.append(f"| {s.number} | {s.paper} | {s.quadsym} | **{s.verdict}** |")
    lines.append("")
    for s in found:
        if s.table:
            lines += [
                f"**Statement {s.number}: the largest jump over the legs at each phase boundary.**",
                "",
                *s.table,
                "",
            ]
        if s.why:
            lines += [f"**Statement {s.number} differs.** {s.why}", ""]
    lines += [
        "## Figures",
        "",
        "![normal forces](figure7_normal_forces.png)",
        "![friction](figure8_friction.png)",
        "![horizontal thrusts](figure9_horizontal_thrust.png)",
        "![vertical thrusts](figure10_vertical_thrust.png)",
        "",
        "The curves are in `curves.csv` (one row per time point, both one-sided ends of every phase).",
        "",
        "## Limit speed against foot clearance",
        "",
        "Exact, not on a grid: N = N0 + v^2 N2 at every instant of the gait, and the limit is the infimum of "
        "sqrt(N0 / -N2) over all support feet and instants.",
        "",
        f"With the `{gait.swing_x}` swing x-law.",
        "",
        "| H [cm] | quartic v_max [m/s] | limited by | septic v_max [m/s] | limited by |",
        "|---|---|---|---|---|",
    ]
    for i, h in enumerate(table["septic"][0]):
        q, s = table["quartic"][2][i], table["septic"][2][i]
        lines.append(f"| {100 * h:g} | {q.v:.4f} | {_instant(q)} | {s.v:.4f} | {_instant(s)} |")
    lines += ["", f"The paper reports {PAPER_LIMIT_SPEED} m/s."]
    if clearance_0128 is not None:
        lines.append(f"The septic law gives {PAPER_LIMIT_SPEED} m/s at H = {100 * clearance_0128:.2f} cm.")
    lines += ["", "![limit speed against clearance](limit_speed_vs_clearance.png)", ""]
    if law_rows:
        lines += swing_law_markdown(law_rows)
    if criteria_rows:
        lines += criteria_markdown(criteria_rows)
    lines += _motor_lines(gait, motors) + _startup_lines(startup, gait)
    if beyond:
        lines += beyond_paper_markdown(beyond, gait)
    return "\n".join(lines)


def _motor_lines(gait: Gait, motors) -> list[str]:
    if motors is None:
        return []
    from quadsym.studies.energy import motor_markdown, motor_rows

    return [
        "## Motor sizing",
        "",
        f"The eight slider motors over one period at v = {gait.v} m/s (`quadsym motors` writes this table "
        "as CSV, and with `--screw-lead` as torque and rpm).",
        "",
        *motor_markdown(motors, motor_rows(motors)),
        "",
    ]


def _startup_lines(startup, gait: Gait) -> list[str]:
    if startup is None:
        return []
    start_gait, start_curves = startup
    duty_note = (
        ""
        if gait.duty == start_gait.duty
        else f" It is computed at the paper's duty factor 3/4, not the gait's {gait.duty:g}: with four feet down "
        "the phases of an accelerating body are not fixed by its displacement alone, which the model leaves out."
    )
    return [
        "## Start-up from rest",
        "",
        f"From rest to 0.12 m/s over one gait cycle: a = {start_gait.a:.5g} m/s^2, the four phases last "
        + ", ".join(f"{d:.3f}" for d in np.diff([t[0] for t in start_curves.t] + [start_curves.t[-1][-1]]))
        + " s (eq 12)."
        + duty_note,
        "",
        "![start-up forces](startup.png)",
        "",
    ]


# The duty factors and friction coefficient of the report's "Beyond the paper" section.
BEYOND_DUTIES = (0.75, 0.8, 0.85, 0.9)
BEYOND_SLOPE_DUTIES = (0.8, 0.9)
BEYOND_MU = 0.5


def beyond_paper_table(robot: Robot, gait: Gait, lateral: bool = False) -> dict:
    """The gait beyond the paper: v_max of every swing order at the gait's duty factor
    and at 0.85, v_max against the duty factor, and the limit slope at mu = 0.5."""
    from quadsym.model.gait import CYCLIC_ORDERS, canonical_order
    from quadsym.studies.limit import limit_speed
    from quadsym.studies.terrain import limit_slopes

    orders = []
    for order in CYCLIC_ORDERS:
        row = [order == canonical_order(gait.order), ",".join(order)]
        for duty in (gait.duty, 0.85):
            row.append(limit_speed(robot, dataclasses.replace(gait, order=order, duty=duty), lateral=lateral))
        orders.append(row)
    duties = [
        (duty, limit_speed(robot, dataclasses.replace(gait, duty=duty), lateral=lateral)) for duty in BEYOND_DUTIES
    ]
    slopes = []
    flat = dataclasses.replace(gait, slope=0.0, bank=0.0)
    for duty in BEYOND_SLOPE_DUTIES:
        for direction in ("up", "down"):
            limit = limit_slopes(robot, dataclasses.replace(flat, duty=duty), [BEYOND_MU], direction, 1e-5)[0]
            slopes.append((duty, limit))
    return {"orders": orders, "duties": duties, "slopes": slopes}


def beyond_paper_markdown(table: dict, gait: Gait) -> list[str]:
    lines = [
        "## Beyond the paper: swing order, duty factor and slopes",
        "",
        f"Swing orders (each as its rotation starting with B4; a rotation is the same gait), at v = {gait.v} m/s:",
        "",
        f"| order | v_max at duty {gait.duty:g} [m/s] | limited by | v_max at duty 0.85 [m/s] | can walk |",
        "|---|---|---|---|---|",
    ]
    for own, order, at_gait, at_085 in table["orders"]:
        walks = "yes" if at_gait.v > 0 or at_085.v > 0 else f"no: {at_085.reason}"
        name = f"**{order}** (this gait's)" if own else order
        lines.append(f"| {name} | {at_gait.v:.4f} | {at_gait.leg or '-'} | {at_085.v:.4f} | {walks} |")
    lines += ["", "Limit speed against the duty factor (all four feet down for (duty - 3/4) of the period):", ""]
    lines += ["| duty | v_max [m/s] | limited by |", "|---|---|---|"]
    for duty, limit in table["duties"]:
        lines.append(f"| {duty:g} | {limit.v:.4f} | {limit.leg or '-'}: {limit.reason} |")
    lines += ["", f"Steepest slope at mu = {BEYOND_MU} (`quadsym terrain` for the whole curve):", ""]
    lines += ["| duty | direction | slope [deg] | binds by | foot |", "|---|---|---|---|---|"]
    for duty, limit in table["slopes"]:
        lines.append(f"| {duty:g} | {limit.direction} | {limit.degrees:.3f} | {limit.reason} | {limit.leg or '-'} |")
    lines += [
        "",
        "At the paper's duty factor 3/4 the gait stands on no slope at all: at each diagonal change of "
        "support the centre of mass lies on the line between two feet, and any slope pulls one off.",
        "",
    ]
    return lines


def swing_law_table(robot: Robot, gait: Gait, lateral: bool = False) -> list[dict]:
    """Per pair of named swing laws at the gait's clearance: the limit speed and the
    leg-plane angle B1 reaches at the rear of its stroke and during its swing."""
    from quadsym.dynamics.kinematics import slider_states_at
    from quadsym.model.gait import SWING_PHASE, schedule

    rows = []
    for swing_x in SWING_X_LAWS:
        for swing_z in SWING_Z_LAWS:
            case = dataclasses.replace(gait, swing_x=swing_x, swing_z=swing_z)
            plan = schedule(robot, case)
            since = np.linspace(0.0, plan.T, 4001)
            states, _ = slider_states_at(plan, np.full(since.size, SWING_PHASE[0]), since)
            x_D = states[:, 0, STATE_X]  # B1, over its swing
            phi = np.degrees(np.arctan2(robot.y_D[0] - robot.y_A[0], x_D - robot.x_A[0])) % 360.0
            rows.append(
                {
                    "swing_x": swing_x,
                    "swing_z": swing_z,
                    "limit": limit_speed(robot, case, lateral),
                    "phi_rear": float(phi[0]),
                    "phi_swing": float(phi.min()),
                }
            )
    return rows


def swing_law_markdown(rows: list[dict]) -> list[str]:
    lines = [
        "## Swing laws side by side",
        "",
        f"The limit speed at H = {100 * rows[0]['limit'].clearance:g} cm under each pair of named swing laws, and "
        "the leg-plane angle phi of B1 (mechanical range 335-360 deg) at the rear end of its stroke and at its "
        "lowest during the swing. `paper` is eq 14 for x_D, as printed; `quintic` is the minimum-jerk polynomial "
        "through the same six conditions.",
        "",
        "| swing x-law | swing z-law | v_max [m/s] | limited by | phi of B1 at the stroke's rear end [deg] | "
        "lowest phi of B1 in its swing [deg] |",
        "|---|---|---|---|---|---|",
    ]
    for row in rows:
        lines.append(
            f"| {row['swing_x']} | {row['swing_z']} | {row['limit'].v:.4f} | {_instant(row['limit'])} | "
            f"{row['phi_rear']:.2f} | {row['phi_swing']:.2f} |"
        )
    return lines + [""]


def _instant(result) -> str:
    if result.v == 0.0:
        return result.reason
    return f"{result.reason}, t = {result.t:.3f} s ({100 * result.fraction:.1f} % of the period)"


__all__ = ["Statement", "statements", "report_markdown", "limit_speed_table", "clearance_for_speed", "swing_law_table"]
