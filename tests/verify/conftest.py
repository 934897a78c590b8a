"""Fixtures of the tests of verify/."""

from __future__ import annotations

from collections.abc import Callable

import cvxpy as cp
import pytest


@pytest.fixture
def reported_status(monkeypatch: pytest.MonkeyPatch) -> Callable[[str], None]:
    """Make every cvxpy problem report a chosen status after a real solve (values stay set)."""

    def force(status: str) -> None:
        monkeypatch.setattr(cp.Problem, "status", property(lambda self: status))

    return force
