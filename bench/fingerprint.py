"""Hashes of quadsym's outputs over a spread of cases: a refactoring that claims to keep
the bits runs this before and after and compares the lines (``python bench/fingerprint.py``).

Each line is a case and the SHA-256 of every array it returns, so a changed line
names the case whose numbers moved."""

from __future__ import annotations

import hashlib
import math
import warnings

import numpy as np

import quadsym

PAPER = quadsym.Robot.paper()
CHANGED = PAPER.replace(m=60.0, L2=0.42, x_A=(0.07, 0.05, -0.04, -0.08), h=0.16, z_D=-0.04)
CRITERIA = ("motor-power", "all-motor-power", "actuator-force", "foot-force", "friction-ratio")


def digest(*arrays) -> str:
    sha = hashlib.sha256()
    for array in arrays:
        sha.update(np.ascontiguousarray(np.asarray(array, dtype=np.float64)).tobytes())
    return sha.hexdigest()[:16]


def solve_cases():
    gaits = {
        "paper": quadsym.Gait(),
        "septic": quadsym.Gait(swing_z="septic"),
        "quintic": quadsym.Gait(swing_x="quintic", swing_z="septic", clearance=0.04),
        "slope": quadsym.Gait(swing_z="septic", slope=math.radians(5), bank=math.radians(2)),
        "duty085": quadsym.Gait(swing_z="septic", duty=0.85),
        "order": quadsym.Gait(swing_z="septic", order=("B4", "B3", "B2", "B1")),
        "accelerating": quadsym.Gait(v=0.05, a=0.01, swing_z="septic"),
    }
    for robot_name, robot in (("paper", PAPER), ("changed", CHANGED)):
        for gait_name, gait in gaits.items():
            t = np.linspace(0.0, 9.0, 2001)
            for criterion in CRITERIA:
                for lateral in (False, True):
                    if lateral and (gait_name == "duty085" and criterion == "friction-ratio"):
                        continue
                    if gait_name == "slope" and not lateral:
                        continue  # a bank needs lateral friction
                    try:
                        result = quadsym.solve(robot, gait, t, criterion=criterion, lateral=lateral)
                    except ValueError as exc:
                        yield f"solve {robot_name} {gait_name} {criterion} lateral={lateral}", f"error {exc}"
                        continue
                    arrays = (
                        result.N,
                        result.F,
                        result.F_y,
                        result.F_D,
                        result.F_A,
                        result.stability_margin,
                        result.support,
                        result.sliders,
                        result.foot,
                    )
                    yield f"solve {robot_name} {gait_name} {criterion} lateral={lateral}", digest(*arrays)


def study_cases():
    for robot_name, robot in (("paper", PAPER), ("changed", CHANGED)):
        for gait in (
            quadsym.Gait(swing_z="septic"),
            quadsym.Gait(swing_z="septic", duty=0.85),
            quadsym.Gait(swing_z="septic", slope=math.radians(4)),
        ):
            for lateral in (False, True):
                limit = quadsym.limit_speed(robot, gait, lateral=lateral)
                yield (
                    f"limit {robot_name} {gait.metadata_text} lateral={lateral}",
                    f"{limit.v!r} {limit.leg} {limit.t!r}",
                )
            if gait.duty == 0.75:
                work = quadsym.energy(robot, gait)
                arrays = (work.positive_work, work.net_work, work.peak_force, work.rms_force, work.peak_power)
                yield f"energy {robot_name} {gait.metadata_text}", digest(*arrays, [work.cost_of_transport])
    grid = {"clearance": np.linspace(0.0, 0.1, 6), "h": [0.14, 0.15, 0.16], "duty": [0.75, 0.8]}
    for at in ("gait", "v_max"):
        result = quadsym.sweep(PAPER, quadsym.Gait(swing_z="septic"), grid, at=at, progress=False)
        names = ("v_max", "limit_t", "peak_F_D", "peak_F_A", "peak_friction_ratio", "peak_power", "min_N_settled")
        yield f"sweep at={at}", digest(*[getattr(result, name) for name in (*names, "cost_of_transport", "valid")])


def main() -> None:
    warnings.simplefilter("ignore")
    for name, value in (*solve_cases(), *study_cases()):
        print(f"{value}  {name}", flush=True)


if __name__ == "__main__":
    main()
