"""quadsym: exact dynamics of a pantograph quadruped walking a crawl gait.

>>> import numpy as np, quadsym
>>> res = quadsym.solve(quadsym.Robot.paper(), quadsym.Gait(v=0.12), np.linspace(0, 8, 801))
>>> res.N.shape
(4, 801)
"""

from quadsym import _startup

with _startup.collector_paused():  # numba and the kernels' dispatchers: many long-lived objects
    from quadsym.dynamics.api import GaitWarning, Result, solve
    from quadsym.dynamics.engine import set_threads
    from quadsym.dynamics.split import Split
    from quadsym.model.gait import Gait
    from quadsym.model.ground import Foothold, Ground, SwingClearance
    from quadsym.model.robot import LEGS, Robot
    from quadsym.model.robotfile import load_robot, load_split
    from quadsym.sim.check import EngineCheck, engine_check
    from quadsym.sim.mjcf import export_mjcf
    from quadsym.sim.simulate import Simulation, simulate
    from quadsym.studies.crossing import LimitStep, limit_step
    from quadsym.studies.energy import Energy, energy
    from quadsym.studies.limit import LimitSpeed, limit_speed
    from quadsym.studies.optimize import Optimum, optimize
    from quadsym.studies.sweep import SweepResult, sweep
    from quadsym.studies.terrain import LimitSlope, limit_slope

__all__ = [
    "Energy",
    "EngineCheck",
    "Foothold",
    "Gait",
    "GaitWarning",
    "Ground",
    "LEGS",
    "LimitSlope",
    "LimitSpeed",
    "LimitStep",
    "Optimum",
    "Result",
    "Robot",
    "Simulation",
    "Split",
    "SweepResult",
    "SwingClearance",
    "energy",
    "engine_check",
    "export_mjcf",
    "limit_slope",
    "limit_speed",
    "limit_step",
    "load_robot",
    "load_split",
    "optimize",
    "set_threads",
    "simulate",
    "solve",
    "sweep",
]
__version__ = "0.1.0"
