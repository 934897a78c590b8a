"""The in-process executor: each task runs here when its outcome is first asked for."""

from __future__ import annotations

import pytest

from theorems.executor import InlineExecutor


def test_a_task_runs_when_its_result_is_asked_for_not_when_submitted() -> None:
    ran: list[int] = []
    pool = InlineExecutor()
    first, second = pool.submit(ran.append, 1), pool.submit(ran.append, 2)
    assert ran == [] and not first.done()
    second.result()
    first.result()
    assert ran == [2, 1]
    first.result()
    assert ran == [2, 1]  # once


def test_done_callbacks_run_when_the_task_finishes() -> None:
    told: list[str] = []
    future = InlineExecutor().submit(lambda x: x * 2, 21)
    future.add_done_callback(lambda f: told.append("done"))
    assert told == []
    assert future.result() == 42 and told == ["done"]


def test_an_exception_is_the_tasks_own_and_stays_with_its_future() -> None:
    def fails() -> None:
        raise ValueError("no")

    future = InlineExecutor().submit(fails)
    assert isinstance(future.exception(), ValueError)
    with pytest.raises(ValueError, match="no"):
        future.result()


def test_ctrl_c_in_a_task_is_raised_and_leaves_its_future_done_with_it() -> None:
    def interrupted() -> None:
        raise KeyboardInterrupt

    future = InlineExecutor().submit(interrupted)
    with pytest.raises(KeyboardInterrupt):
        future.result()
    assert future.done() and isinstance(future.exception(), KeyboardInterrupt)


def test_a_cancelled_task_never_runs() -> None:
    ran: list[int] = []
    future = InlineExecutor().submit(ran.append, 1)
    assert future.cancel()
    assert future.cancelled() and ran == []


def test_map_gives_the_results_in_order() -> None:
    assert list(InlineExecutor().map(lambda x: x * x, range(4))) == [0, 1, 4, 9]
