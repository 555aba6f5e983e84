"""Text tables of a solution: ``python -m quadsym.present.table`` prints the paper's case."""

from __future__ import annotations

import warnings

import numpy as np

from quadsym.dynamics.api import GaitWarning, Result, solve
from quadsym.model.gait import Gait
from quadsym.model.quantities import FORCES, with_unit
from quadsym.model.robot import LEGS, Robot

QUANTITIES = {q.name: with_unit(q) for q in FORCES}
# What does walk, for the quick start's last line: the paper's robot with the septic
# swing height law at duty 3/4 [m/s] (limit_speed; tests/test_readme.py keeps it so,
# and computing it here would compile the limit kernels into the first run).
SEPTIC_V_MAX = 0.2463


def format_table(result: Result, quantities=("N", "F", "F_D", "F_A")) -> str:
    """Rows per time point, a column per leg for each quantity; swing feet show '-'."""
    blocks = []
    for pair in (quantities[i : i + 2] for i in range(0, len(quantities), 2)):
        titles = "".join(f" | {QUANTITIES[q]:^38}" for q in pair)
        legs = "".join(" | " + "".join(f"{leg:>9}" for leg in LEGS)[1:] + "   " for _ in pair)
        lines = [f"{'':>7}{titles}", f"{'t [s]':>7}{legs}".rstrip()]
        lines.append("-" * len(lines[0]))
        for i, t in enumerate(result.t):
            cells = []
            for q in pair:
                values = getattr(result, q)[:, i]
                swing = ~result.support[:, i]
                row = "".join(
                    f"{'-':>9}" if (swing[leg] and q in ("N", "F")) else f"{values[leg]:9.2f}" for leg in range(4)
                )
                cells.append(" | " + row[1:] + "   ")
            lines.append((f"{t:7.2f}" + "".join(cells)).rstrip())
        blocks.append("\n".join(lines))
    return "\n\n".join(blocks)


def main() -> None:
    robot = Robot.paper()
    gait = Gait(v=0.12, clearance=0.05, swing_z="quartic")
    with warnings.catch_warnings():  # said once below, in one line, not as a Python warning
        warnings.simplefilter("ignore", GaitWarning)
        result = solve(robot, gait, np.arange(0.0, 9.0))
    print("quadsym: the paper's robot at v_C = 0.12 m/s, h = 0.15 m")
    print(f"{gait.laws_label}, clearance {gait.clearance} m; '-' marks a swing leg")
    print(f"phase duration T = t1 - t0 = {result.T:.4f} s, period tau = 4T = {result.tau:.4f} s")
    print(f"robot weight {robot.total_mass * robot.g:.2f} N (mass {robot.total_mass:.2f} kg)\n")
    print(format_table(result))
    for note in result.notes:
        print(f"\nnote: {note}")
    if result.notes:
        print(
            f"\nwhat walks: the septic swing height law (--swing-z septic) has v_max = {SEPTIC_V_MAX} m/s; "
            'why the quartic law has none: README, "Reproducing the paper" (statement 5)'
        )


if __name__ == "__main__":
    main()
