"""quadsym: exact dynamics of a pantograph quadruped walking a crawl gait.

>>> import numpy as np, quadsym
>>> res = quadsym.solve(quadsym.Robot.paper(), quadsym.Gait(v=0.12), np.linspace(0, 8, 801))
>>> res.N.shape
(4, 801)
"""

from .api import Result, solve
from .gait import Gait
from .limit import LimitSpeed, limit_speed
from .robot import LEGS, Robot
from .sweep import SweepResult, sweep

__all__ = ["Gait", "LEGS", "LimitSpeed", "Result", "Robot", "SweepResult", "limit_speed", "solve", "sweep"]
__version__ = "0.1.0"
