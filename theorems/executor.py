"""The executor of a run in this process: each task runs here, when its result is first asked for.

:func:`theorems.campaign.run_claims` submits a claim's parts to an executor and collects them
claim by claim; with no pool it submits them to an :class:`InlineExecutor`, so the run in this
process is the same code as the run on a pool. Because a task runs only when its result (or
its exception) is asked for, the parts run in the order the collector asks for them (what is
known of a claim, then its shards, then the next claim) whatever the order they were
submitted in, and a Ctrl-C stops the run at the task it interrupts.
"""

from __future__ import annotations

from collections.abc import Callable
from concurrent.futures import Executor, Future
from functools import partial
from typing import ParamSpec, TypeVar

P = ParamSpec("P")
T = TypeVar("T")


class _Deferred(Future[T]):
    """A future whose call runs, in the caller's thread, the first time its outcome is asked for."""

    def __init__(self, call: Callable[[], T]) -> None:
        super().__init__()
        self._call: Callable[[], T] | None = call

    def _run(self) -> None:
        call, self._call = self._call, None
        if call is None or not self.set_running_or_notify_cancel():  # already run, or cancelled
            return
        try:
            value = call()
        except BaseException as exc:  # Ctrl-C included: the future is done with it, and it is raised below
            self.set_exception(exc)
        else:
            self.set_result(value)

    def result(self, timeout: float | None = None) -> T:
        self._run()
        return super().result(timeout)

    def exception(self, timeout: float | None = None) -> BaseException | None:
        self._run()
        return super().exception(timeout)


class InlineExecutor(Executor):
    """An executor that runs each task in this thread when its result is first asked for.

    A task never asked for never runs; :meth:`Future.cancel` stops one that has not run.
    Its futures' done callbacks run in this thread, when the task finishes.
    """

    def submit(self, fn: Callable[P, T], /, *args: P.args, **kwargs: P.kwargs) -> Future[T]:
        return _Deferred(partial(fn, *args, **kwargs))
