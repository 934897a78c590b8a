"""A loopback Dask cluster for the tests of ``--scheduler``: a scheduler and two worker processes, one of them killed mid-run."""

from __future__ import annotations

import os
import signal
import threading
from collections.abc import Iterator
from contextlib import contextmanager


def _finished(dask_scheduler) -> tuple[int, int]:  # runs on the scheduler
    states = [ts.state for ts in dask_scheduler.tasks.values()]
    return sum(s == "memory" for s in states), len(states)


@contextmanager
def cluster_losing_a_worker() -> Iterator[tuple[str, list[bool]]]:
    """A scheduler and two single-threaded worker processes started here; one worker is killed
    (SIGKILL) as soon as the scheduler holds a first finished task.

    Yields the scheduler's address and a list that holds, once the block is left, whether the
    kill came while some task was still unfinished (``[True]``: mid-run).
    """
    from distributed import Client, LocalCluster

    killed: list[bool] = []
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0") as cluster, \
            Client(cluster) as client:
        pids = list(client.run(os.getpid).values())

        def kill_after_the_first_task() -> None:
            for _ in range(600):
                done, total = client.run_on_scheduler(_finished)
                if done >= 1:
                    killed.append(done < total)
                    os.kill(pids[0], signal.SIGKILL)
                    return
                threading.Event().wait(0.05)

        killer = threading.Thread(target=kill_after_the_first_task)
        killer.start()
        try:
            yield cluster.scheduler_address, killed
        finally:
            killer.join()
