"""Where the work runs: this process, a Dask cluster on this machine, or any Dask cluster.

``--workers W`` (W > 1) starts a :class:`distributed.LocalCluster` of W single-threaded
worker processes here; ``--scheduler ADDRESS`` connects to a running Dask scheduler. Both
give a :class:`concurrent.futures.Executor` (:meth:`distributed.Client.get_executor`), so
the engine (:mod:`theorems.campaign`) never sees Dask itself. ``--workers 1`` and no
scheduler run everything in this process, no Dask at all.

Dask starts its worker processes with ``spawn`` (its default): a process forked from one
that ran ``certify`` would inherit the solver's half-held threads and could hang.
"""

from __future__ import annotations

import logging
import os
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import Executor, as_completed
from contextlib import contextmanager
from typing import Any, TypeVar

#: How long ``--scheduler`` waits for the scheduler to answer, in seconds.
CONNECT_TIMEOUT_S = 10

#: A task whose worker died is run again this many times on another worker.
RETRIES = 2

#: Dask settings of the local cluster, for a dashboard nobody here looks at: no statistical profiler
#: sampling the running task's stack every 10 ms, event-loop ticks and system and memory monitors
#: seconds apart instead of milliseconds, no work stealing (queued tasks go to free workers anyway).
QUIET_WORKERS = {"distributed.worker.profile.enabled": False, "distributed.admin.tick.interval": "1s",
                 "distributed.admin.system-monitor.interval": "5s", "distributed.worker.memory.monitor-interval": "1s",
                 "distributed.scheduler.work-stealing": False}


T = TypeVar("T")


class WorkersError(Exception):
    """A worker count or a scheduler that cannot be used; the message is one line naming the option."""


def usable_cores() -> int:
    """The cores this process may run on (its CPU affinity), at least 1."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not Linux
        return max(1, os.cpu_count() or 1)


def check_workers(workers: int | None, scheduler: str | None) -> None:
    """Refuse a worker count below 1, or a worker count beside a scheduler, before any work."""
    if workers is not None and workers < 1:
        raise WorkersError(f"--workers: expected an integer >= 1; found {workers}")
    if scheduler is not None and not scheduler.strip():
        raise WorkersError("--scheduler: expected a Dask scheduler address such as tcp://host:8786; found an empty string")


def warm_up() -> None:
    """Import the engine and the registered papers' claims in a worker before its first task."""
    from theorems.registry import executable_claims, papers

    for paper in papers():
        executable_claims(paper)


@contextmanager
def executor(workers: int, scheduler: str | None = None, timeout: float = CONNECT_TIMEOUT_S) -> Iterator[Executor | None]:
    """An executor of ``workers`` local processes or of the cluster at ``scheduler``; None: this process.

    Parameters
    ----------
    workers : int
        Local worker processes when there is no scheduler (1: no Dask, this process).
    scheduler : str, optional
        The address of a running Dask scheduler (``tcp://host:8786``); its workers do the work.
    timeout : float
        Seconds to wait for the scheduler to answer.

    Raises
    ------
    WorkersError
        When the scheduler cannot be reached within ``timeout`` seconds.
    """
    check_workers(workers, scheduler)
    if scheduler is None and workers == 1:
        yield None
        return
    import dask
    from distributed import Client, LocalCluster

    if scheduler is not None:
        try:
            client = Client(scheduler, timeout=timeout)
        except (OSError, TimeoutError, ValueError) as exc:
            detail = " ".join(str(exc).split()) or type(exc).__name__
            raise WorkersError(f"--scheduler: expected a reachable Dask scheduler; found {scheduler!r} does not answer "
                               f"({detail[:200]})") from None
        try:
            yield client.get_executor(pure=False, retries=RETRIES)
        finally:
            client.close()
        return
    with dask.config.set(QUIET_WORKERS):  # the worker processes are started with this configuration
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=":0",
                               silence_logs=logging.CRITICAL, env={"OPENBLAS_NUM_THREADS": "1"})
    client = Client(cluster)
    client.run(warm_up)  # every worker imports the engine and the registered papers now, all at once
    try:
        yield client.get_executor(pure=False, retries=RETRIES)
    finally:
        client.close()
        cluster.close()


def run_in_order(pool: Executor | None, task: Callable[..., T], calls: Sequence[tuple[Any, ...]],
                 done: Callable[[int, T], None]) -> list[T]:
    """``task(*args)`` for every ``args`` of ``calls``, here or on ``pool``; the results in the order of ``calls``.

    Parameters
    ----------
    pool : concurrent.futures.Executor, optional
        Where the tasks run (:func:`executor`); None: here, one after another.
    task : callable
        A module-level function (worker processes import it by name).
    calls : sequence of tuple
        The arguments of each task.
    done : callable
        ``done(i, result)`` as each task ``i`` finishes, in the order they finish.

    The order of the results never depends on the pool or on its number of workers. On an
    exception (a task's, or Ctrl-C) the tasks not yet started are cancelled and it is raised.
    """
    if pool is None:
        results = []
        for i, args in enumerate(calls):
            results.append(task(*args))
            done(i, results[-1])
        return results
    futures = {pool.submit(task, *args): i for i, args in enumerate(calls)}
    found: dict[int, T] = {}
    try:
        for future in as_completed(futures):
            i = futures[future]
            found[i] = future.result()
            done(i, found[i])
    except BaseException:
        for future in futures:
            future.cancel()
        raise
    return [found[i] for i in range(len(calls))]
