"""engine.in_threads: every task once, on the threads asked for, errors passed on."""

import threading
import time

import pytest

from quadsym.dynamics.engine import in_threads


def test_every_task_runs_once_on_the_threads_asked_for():
    seen, names = [], set()
    barrier = threading.Barrier(3)

    def task(i):
        if i < 3:
            barrier.wait(timeout=10)  # three tasks at once: three threads really run
        seen.append(i)
        names.add(threading.current_thread().name)

    in_threads(task, 1000, 3)
    assert sorted(seen) == list(range(1000))
    assert len(names) == 3 and all(name.startswith("quadsym") for name in names)


def test_no_tasks_runs_nothing():
    ran = []
    in_threads(ran.append, 0, 2)
    assert ran == []


def test_an_error_in_a_task_reaches_the_caller():
    def task(i):
        if i == 7:
            raise ValueError("case 7 failed")

    with pytest.raises(ValueError, match="case 7 failed"):
        in_threads(task, 20, 2)


def test_after_an_error_no_thread_takes_another_task():
    ran = []

    def task(i):
        ran.append(i)
        if i == 0:
            raise ValueError("the first task failed")
        time.sleep(0.001)  # 1000 tasks would take 0.5 s on 2 threads

    with pytest.raises(ValueError, match="first task"):
        in_threads(task, 1000, 2)
    assert len(ran) < 100
