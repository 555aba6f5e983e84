import numpy as np
import pytest

import quadsym


@pytest.fixture(scope="session")
def robot():
    return quadsym.Robot.paper()


@pytest.fixture(scope="session")
def weight(robot):
    return robot.total_mass * robot.g


def interior_times(T: float, per_phase: int, margin: float = 0.01) -> np.ndarray:
    """Times inside the four phases of one period, away from the boundaries."""
    inside = np.linspace(margin * T, (1.0 - margin) * T, per_phase)
    return np.concatenate([inside + k * T for k in range(4)])
