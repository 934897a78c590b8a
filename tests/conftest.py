"""Test configuration: the hypothesis profiles and the campaign flag.

CI runs the ``ci`` profile: derandomized (the same examples every run) with bounded
examples. ``HYPOTHESIS_PROFILE=dev`` gives random exploration; long campaigns are marked
``campaign`` and run only with ``--campaign``.
"""

from __future__ import annotations

import os

# Small dense matrices everywhere: threaded BLAS only adds contention on 2 cores.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import pytest
from hypothesis import HealthCheck, settings

settings.register_profile(
    "ci",
    derandomize=True,
    max_examples=40,
    deadline=None,
    print_blob=True,
    # one example is often an exact decision or a simulation: seconds, not the microseconds hypothesis expects
    suppress_health_check=[HealthCheck.too_slow],
)
settings.register_profile("dev", max_examples=200, deadline=None, print_blob=True)
settings.register_profile("campaign", max_examples=5000, deadline=None, print_blob=True)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))


def pytest_addoption(parser: pytest.Parser) -> None:
    parser.addoption("--campaign", action="store_true", help="run the long hypothesis campaigns")


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    if config.getoption("--campaign"):
        return
    skip = pytest.mark.skip(reason="long campaign: run with --campaign")
    for item in items:
        if "campaign" in item.keywords:
            item.add_marker(skip)
