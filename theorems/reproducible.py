"""Searches that draw the same instances in every process.

Hypothesis (6.131 and later) mixes into its draws the numeric and string literals of
every *local* module loaded in the process (a module outside the standard library and
site-packages, tests excepted): :func:`hypothesis.internal.conjecture.providers._get_local_constants`.
For a campaign that makes the instances a seed draws depend on things that have nothing to
do with the claim: which modules the process happened to import (``check`` against
``report``, a worker process against the parent), whether dmas-verify is an editable
install (local) or a wheel (site-packages), a user's unrelated edit that adds a literal.
A verdict must not depend on luck, so every search runs inside :func:`fixed_constant_pool`:
the local pool is empty, and hypothesis draws only its own fixed global constants (0, 1,
boundaries, special floats), the same everywhere.

Hypothesis also stops generating ten seconds of wall clock after the first failing example
when it may report several (``ConjectureRunner.should_generate_more``): how many examples a
search tries, and so which failure kinds it finds, would then depend on the machine's speed
and load. Inside :func:`fixed_constant_pool` the engine's monotonic clock stands still, so
that cut never fires and only its call-count rule (and the example budget) stops the search.
The shrinker's own limit (300 s of shrinking, ``MAX_SHRINKING_SECONDS``) is left as it is: a
search that reaches it says so in hypothesis's output and may differ between machines.

This reaches into private hooks of hypothesis; :data:`HOOKED` says whether they were found,
and ``tests/theorems/test_reproducible.py`` fails when a hypothesis release moves them.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager

import time
from types import ModuleType

from hypothesis.internal.conjecture import engine, providers

#: Whether this hypothesis has the local-constant pool that :func:`fixed_constant_pool` empties
#: (older releases draw no local constants at all, so there is nothing to fix) and the engine's clock.
HOOKED = (hasattr(providers, "_get_local_constants") and hasattr(providers, "CONSTANTS_CACHE")
          and getattr(engine, "time", None) is time)

#: The engine's ``time`` module with a monotonic clock that stands still (every other function as it is).
_STILL_CLOCK = ModuleType("time")
_STILL_CLOCK.__dict__.update({name: getattr(time, name) for name in dir(time) if not name.startswith("_")})
_STILL_CLOCK.__dict__["monotonic"] = lambda: 0.0


def _empty_pool() -> "providers.Constants":
    return providers.Constants()


@contextmanager
def fixed_constant_pool() -> Iterator[None]:
    """Run hypothesis with no local constants and no wall-clock cut after a first failure:
    what a search draws and tries depends on the seed and the strategy alone.

    The cache of permitted constants is cleared on entry and on exit, so no entry computed
    with another pool is read inside, and none computed inside is read after.
    """
    if not HOOKED:
        yield
        return
    saved = providers._get_local_constants
    providers.CONSTANTS_CACHE.cache.clear()
    providers._get_local_constants = _empty_pool
    engine.time = _STILL_CLOCK
    try:
        yield
    finally:
        engine.time = time
        providers._get_local_constants = saved
        providers.CONSTANTS_CACHE.cache.clear()
