"""Where the work runs: this process, a local Dask cluster, or a scheduler that must answer."""

from __future__ import annotations

import time

import pytest

from reports.workers import WorkersError, check_workers, executor, usable_cores


def _square(x: int) -> int:
    return x * x


def test_one_worker_is_this_process() -> None:
    with executor(1) as pool:
        assert pool is None


@pytest.mark.parametrize("workers, scheduler, field", [(0, None, "--workers"), (-3, None, "--workers"),
                                                       (None, "  ", "--scheduler")])
def test_bad_options_are_refused_before_any_work(workers: int | None, scheduler: str | None, field: str) -> None:
    with pytest.raises(WorkersError, match=f"^{field}: expected"):
        check_workers(workers, scheduler)


def test_an_unreachable_scheduler_is_one_line_and_quick() -> None:
    t0 = time.perf_counter()
    with pytest.raises(WorkersError) as info:
        with executor(1, "tcp://127.0.0.1:9", timeout=2):
            pass
    assert time.perf_counter() - t0 < 20
    text = str(info.value)
    assert text.startswith("--scheduler: expected a reachable Dask scheduler; found 'tcp://127.0.0.1:9'")
    assert "\n" not in text


@pytest.mark.slow
def test_a_local_cluster_runs_tasks_in_other_processes() -> None:
    import os

    with executor(2) as pool:
        assert pool is not None
        assert list(pool.map(_square, range(5))) == [0, 1, 4, 9, 16]
        pids = set(pool.map(_pid, range(4)))
    assert os.getpid() not in pids


def _pid(_: int) -> int:
    import os

    return os.getpid()


def test_usable_cores_is_positive() -> None:
    assert usable_cores() >= 1


def _profiling() -> bool:
    import dask

    return bool(dask.config.get("distributed.worker.profile.enabled"))


@pytest.mark.slow
def test_local_workers_do_not_sample_their_tasks_stacks() -> None:
    with executor(2) as pool:
        assert pool is not None
        assert set(pool.map(lambda _: _profiling(), range(2))) == {False}
