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


# Tests that compile kernels into fresh caches take a minute or two each.  They run
# first, so that on two processes (`make test`) they overlap the rest instead of
# finishing alone at the end.
SLOW_FIRST = (
    "test_precompile.py",
    "test_inputs.py::test_a_cold_cache",
    "test_inputs.py::test_no_writable_cache",
    "test_batch.py::test_results_do_not_depend_on_chunks_or_threads",
    "test_codegen.py::test_hoisted",
    "test_notebook.py",
)


def pytest_collection_modifyitems(items):
    items.sort(key=lambda item: not any(name in item.nodeid for name in SLOW_FIRST))
