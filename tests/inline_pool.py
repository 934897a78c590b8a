"""An executor for the tests of code that submits tasks: it runs each task at once and records its name."""

from __future__ import annotations

from concurrent.futures import Future
from typing import Any, Callable


class InlineExecutor:
    """``submit`` runs the task here and now; ``ran`` lists the tasks' function names in the order submitted."""

    def __init__(self) -> None:
        self.ran: list[str] = []

    def submit(self, fn: Callable[..., Any], *args: Any) -> Future:
        self.ran.append(fn.__name__)
        future: Future = Future()
        future.set_result(fn(*args))
        return future
