"""Sweeps on a Dask cluster (the optional extra ``quadsym[dask]``).

A sweep's designs go out in chunks, one task per chunk of thousands of cases;
a task carries only the robot, the gait, the split options and its case
arrays, and runs ``cases.evaluate_chunk``, the function a local sweep runs:
the results are the same bit for bit.  A task lost with its worker runs again
elsewhere (Dask reschedules it; ``RETRIES`` more tries if it fails outright).
"""

from __future__ import annotations

import contextlib
import math

from quadsym.studies.cases import evaluate_chunk

# Cases per task: at least a few thousand (a task costs milliseconds to schedule),
# and about TASKS_PER_WORKER tasks per worker, so that a slow or lost worker holds
# back only a small part of the sweep.
MIN_CASES_PER_TASK = 1000
MAX_CASES_PER_TASK = 20_000
TASKS_PER_WORKER = 4
RETRIES = 3


def require_distributed(what: str):
    """The dask.distributed module, or a ValueError that says how to install it."""
    try:
        import distributed
    except ImportError:
        raise ValueError(f"{what} needs Dask: pip install 'quadsym[dask]'") from None
    return distributed


def check_client(client) -> None:
    distributed = require_distributed("a sweep on a cluster")
    if not isinstance(client, distributed.Client):
        raise ValueError(f"client must be a dask.distributed.Client, got {type(client).__name__}")


def cases_per_task(cases: int, workers: int) -> int:
    share = math.ceil(cases / (TASKS_PER_WORKER * max(workers, 1)))
    return min(max(share, MIN_CASES_PER_TASK), MAX_CASES_PER_TASK)


def evaluate_on(client, robot, gait, split, plan, update) -> list:
    """Every chunk of ``plan`` (a sweep.CasePlan) as a task on ``client``'s workers;
    the tables in chunk order.  ``update(n)`` is called as each task's n cases finish."""
    distributed = require_distributed("a sweep on a cluster")
    workers = len(client.scheduler_info().get("workers", {})) or 1
    designs = max(1, cases_per_task(plan.cases, workers) // plan.speeds.size)
    futures, sizes = [], {}
    for cases in plan.chunks(designs):
        # One numba thread per task: a worker runs as many tasks as it has threads.
        future = client.submit(
            evaluate_chunk, robot, gait, split, cases, plan.speeds, 1, plan.fraction, pure=False, retries=RETRIES
        )
        futures.append(future)
        sizes[future.key] = len(next(iter(cases.values()))) * plan.speeds.size if cases else plan.speeds.size
    tables = {}
    try:
        for future in distributed.as_completed(futures):
            tables[future.key] = future.result()
            update(sizes[future.key])
    finally:
        for future in futures:
            future.release()
    return [tables[future.key] for future in futures]


@contextlib.contextmanager
def cluster_client(scheduler: str | None = None, workers: int | None = None):
    """A Client of the scheduler at ``scheduler`` (an existing cluster), or of a new
    LocalCluster of ``workers`` single-thread worker processes; None if neither."""
    if scheduler is None and workers is None:
        yield None
        return
    distributed = require_distributed("--scheduler and --workers")
    try:
        if scheduler is not None:
            try:
                client = distributed.Client(scheduler, timeout="10s")
            except OSError as exc:
                raise ValueError(f"cannot reach the Dask scheduler at {scheduler}: {exc}") from None
            with client:
                yield client
            return
        with (
            distributed.LocalCluster(
                n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None
            ) as cluster,
            distributed.Client(cluster) as client,
        ):
            yield client
    finally:
        collect_closed_sockets()


def collect_closed_sockets() -> None:
    """A closed LocalCluster or Client leaves sockets, and on this thread an idle
    event loop, to the garbage collector, which warns (ResourceWarning) whenever it
    gets to them: close the loop and collect the rest now, quietly.  A running
    loop (a notebook's) is left alone."""
    import asyncio
    import gc
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        warnings.simplefilter("ignore", ResourceWarning)
        try:
            loop = asyncio.get_event_loop_policy().get_event_loop()
        except RuntimeError:
            loop = None
        if loop is not None and not loop.is_running():
            loop.close()
            asyncio.set_event_loop(None)
        gc.collect()
