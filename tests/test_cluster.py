"""Sweeps on a Dask cluster: the same bits as a local sweep, and a lost worker survived."""

import os
import signal
import threading
import time

import numpy as np
import pytest

import quadsym
from quadsym.studies import cluster
from quadsym.studies.sweep import SCALARS

distributed = pytest.importorskip("distributed")

GAIT = quadsym.Gait(swing_z="septic")
# 8000 cases: eight tasks of 1000 cases on a 2-worker cluster.
GRID = {"clearance": np.linspace(0.0, 0.1, 40), "h": np.linspace(0.14, 0.17, 50), "v": [0.1, 0.12, 0.15, 0.2]}


@pytest.fixture(scope="module")
def local_cluster():
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as two_workers:
        yield two_workers
    cluster.collect_closed_sockets()


@pytest.fixture(scope="module")
def serial(robot):
    return quadsym.sweep(robot, GAIT, GRID)


def assert_identical(result, expected):
    for name in ("valid", "error", *SCALARS):
        np.testing.assert_array_equal(getattr(result, name), getattr(expected, name), err_msg=name)


def test_a_cluster_sweep_equals_the_local_one_bit_for_bit(robot, local_cluster, serial):
    with distributed.Client(local_cluster) as client:
        assert_identical(quadsym.sweep(robot, GAIT, GRID, client=client), serial)


def test_impossible_cases_on_the_cluster_carry_their_reason(robot, local_cluster):
    grid = {"L1": [0.15, 0.11], "h": [0.15, -0.1]}
    with distributed.Client(local_cluster) as client:
        remote = quadsym.sweep(robot, GAIT, grid, client=client)
    assert_identical(remote, quadsym.sweep(robot, GAIT, grid))
    assert remote.valid.tolist() == [[True, False], [False, False]]


def test_a_worker_lost_mid_sweep_is_survived(robot, local_cluster, serial):
    with distributed.Client(local_cluster) as client:
        client.wait_for_workers(2)
        outcome = {}
        thread = threading.Thread(target=lambda: outcome.update(result=quadsym.sweep(robot, GAIT, GRID, client=client)))
        thread.start()
        deadline = time.monotonic() + 60.0
        while not any(client.processing().values()) and time.monotonic() < deadline:
            time.sleep(0.005)
        running = [address for address, tasks in client.processing().items() if tasks]
        assert running, "no task started within a minute"
        nanny = next(n for n in local_cluster.workers.values() if n.worker_address == running[0])
        os.kill(nanny.process.pid, signal.SIGKILL)  # the worker process dies with its task
        thread.join(300.0)
        assert not thread.is_alive()
        assert running[0] not in client.scheduler_info()["workers"]  # it was lost, not idle
    assert_identical(outcome["result"], serial)


def test_clients_are_checked_and_chunks_hold_thousands_of_cases(robot):
    with pytest.raises(ValueError, match="client must be a dask.distributed.Client"):
        quadsym.sweep(robot, GAIT, {"h": [0.15]}, client="tcp://localhost:8786")
    assert cluster.cases_per_task(10_000, 2) == 1250
    assert cluster.cases_per_task(100, 2) == cluster.MIN_CASES_PER_TASK
    assert cluster.cases_per_task(10**7, 8) == cluster.MAX_CASES_PER_TASK


def test_an_optimisation_on_the_cluster_finds_the_same_design(robot, local_cluster):
    problem = dict(bounds={"L2": (0.30, 0.60)}, maximize="v_max", subject_to={"peak_F_A": 1100.0}, generations=30)
    here = quadsym.optimize(robot, GAIT, **problem)
    with distributed.Client(local_cluster) as client:
        there = quadsym.optimize(robot, GAIT, **problem, client=client)
    assert there.x == here.x and there.value == here.value and there.evaluations == here.evaluations
