"""``[[attack]]`` tables: constant, sinusoidal, random and IMP attacks on chosen agents."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from hypothesis import strategies as st
from hypothesis.errors import InvalidArgument

from sim import Digraph
from sim.attack import CHANNELS, SIGNALS
from verify.imp import SPECTRA, Matrix, generators_by_spectrum, imp_generators

from ._common import ENTRIES, bounds

__all__ = ["SPECTRA", "attacks"]

_NONZERO = (1.0, -1.0, 0.5, 2.0)
_AMPLITUDES = (1.0, 0.5, 2.0, -1.0)
_FREQUENCIES = (1.0, 0.5, 2.0, 0.25)
_DEFAULT_IMP: tuple[Matrix, ...] = ([[1.0]], [[-1.0]], [[0.0, -1.0], [1.0, 0.0]])


def attacks(
    n_agents: int,
    n: int,
    m: int,
    *,
    graph: Digraph | None = None,
    kinds: Sequence[str] = SIGNALS,
    channels: Sequence[str] = CHANNELS,
    targets: str = "any",
    max_attacked: int = 3,
    A: Any = None,
    min_tables: int = 1,
    max_tables: int = 2,
    spectra: Sequence[str] = SPECTRA,
) -> st.SearchStrategy[list[dict[str, Any]]]:
    """Lists of ``[[attack]]`` tables in the case schema (1-based agent numbers).

    Each table attacks 1..``max_attacked`` distinct agents on one channel with one
    signal: ``const`` and ``sin`` (amplitude, frequency, optional ``vector``), seeded
    ``random``, or ``imp`` (``f(k+1) = W f(k)``, ``f(start) = C f0``) with ``W`` from
    :func:`verify.imp.generators_by_spectrum` of ``A`` when ``A`` is given, else from
    ``[[1]]``, ``[[-1]]`` and the quarter turn.
    ``C`` maps ``W``'s dimension to the channel's (absent when they agree and the draw
    says so); ``f0`` is nonzero and ``C`` has nonzero entries, so with a factor's block
    as ``W`` (no invariant subspace) the attack never vanishes identically. With ``A``,
    ``sin`` frequencies include the angles of A's unit-circle eigenvalues (resonant
    sinusoids, ``imp-to-tolerance`` for :func:`verify.imp.classify_signal`).

    Parameters
    ----------
    n_agents, n, m : int
        Number of agents, states, inputs.
    graph : Digraph, optional
        Needed for ``targets = "root"`` / ``"non-root"`` (its ``root_set``).
    kinds : sequence of {"const", "sin", "imp", "random"}
    channels : sequence of {"actuator", "sensor"}
    targets : {"any", "root", "non-root"}
        Which agents may be attacked. When none qualifies (``"non-root"`` on a
        strongly connected graph) the strategy is empty (``st.nothing()``).
    max_attacked : int
        Most agents one table attacks.
    A : array_like, optional
        The agents' system matrix, for IMP generators and resonant frequencies.
    min_tables, max_tables : int
        Bounds on the number of tables.
    spectra : sequence of {"inside", "disjoint", "partial"}
        With ``A``, which ``imp`` generators are drawn (:data:`SPECTRA`, the pools of
        :func:`verify.imp.generators_by_spectrum`): eigenvalues among A's (IMP-based),
        none of A's, or some of each (non-IMP-based, overlapping A's spectrum as the proof
        of Theorem 3 discusses); :func:`verify.imp.imp_generators` when those are empty.

    Returns
    -------
    SearchStrategy[list[dict]]
        Tables that :meth:`sim.Attack.from_table` accepts; shrinks toward one const
        actuator attack of amplitude 1 on the first eligible agent from step 0.

    Examples
    --------
    >>> from sim import Digraph
    >>> g = Digraph.named("path:4")
    >>> tables = attacks(4, 2, 1, graph=g, targets="root", kinds=("imp",), A=[[0, -1], [1, 0]]).example()
    >>> all(t["agent"] == 1 for t in tables)
    True
    """
    for name, values, allowed in (("kinds", kinds, SIGNALS), ("channels", channels, CHANNELS)):
        if not values or any(v not in allowed for v in values):
            raise InvalidArgument(f"Cannot have {name}={values!r}; expected a non-empty subset of {allowed}")
    if targets not in ("any", "root", "non-root"):
        raise InvalidArgument(f"Cannot have targets={targets!r}; expected 'any', 'root' or 'non-root'")
    if targets != "any" and graph is None:
        raise InvalidArgument(f"Cannot have targets={targets!r} without a graph")
    bounds((min_tables, max_tables), "(min_tables, max_tables)", 0)
    bounds(max_attacked, "max_attacked", 1)
    roots = set(graph.root_set.tolist()) if graph is not None else set()
    eligible = [a for a in range(n_agents) if targets == "any" or (a in roots) == (targets == "root")]
    if not eligible:
        return st.nothing()
    if not spectra or any(v not in SPECTRA for v in spectra):
        raise InvalidArgument(f"Cannot have spectra={spectra!r}; expected a non-empty subset of {SPECTRA}")
    if A is None:
        generators = [list(W) for W in _DEFAULT_IMP]
    else:
        pools = generators_by_spectrum(A)
        generators = [W for kind in spectra for W in pools[kind]] or imp_generators(A)
    frequencies = list(_FREQUENCIES)
    if A is not None:
        eig = np.linalg.eigvals(np.array(A, dtype=float))
        frequencies += sorted({float(np.angle(z)) for z in eig if abs(abs(z) - 1) < 1e-9 and z.imag > 1e-9})
    table = _attack_table(eligible, max_attacked, list(kinds), list(channels), n, m, generators, frequencies)
    return st.lists(table, min_size=min_tables, max_size=max_tables)


def _vectors(dim: int) -> st.SearchStrategy[list[float]]:
    """Nonzero vectors (the first entry set to 1 when every drawn entry is 0)."""
    return st.lists(st.sampled_from(ENTRIES), min_size=dim, max_size=dim).map(
        lambda v: v if any(v) else [1.0] + v[1:]
    )


@st.composite
def _attack_table(
    draw: st.DrawFn,
    eligible: list[int],
    max_attacked: int,
    kinds: list[str],
    channels: list[str],
    n: int,
    m: int,
    generators: list[Matrix],
    frequencies: list[float],
) -> dict[str, Any]:
    agents = draw(st.lists(st.sampled_from(eligible), min_size=1, max_size=min(max_attacked, len(eligible)), unique=True))
    channel = draw(st.sampled_from(channels))
    dim = m if channel == "actuator" else n
    kind = draw(st.sampled_from(kinds))
    table: dict[str, Any] = {
        "agent": agents[0] + 1 if len(agents) == 1 else [a + 1 for a in agents],
        "channel": channel,
        "signal": kind,
        "amplitude": draw(st.sampled_from(_AMPLITUDES)),
        "start": draw(st.integers(0, 5)),
    }
    if kind == "sin":
        table["frequency"] = draw(st.sampled_from(frequencies))
    if kind in ("const", "sin") and draw(st.booleans()):
        table["vector"] = draw(_vectors(dim))
    if kind == "random":
        table["seed"] = draw(st.integers(0, 2**16 - 1))
    if kind == "imp":
        W = draw(st.sampled_from(generators))
        q = len(W)
        table["W"] = W
        # no zero in f0 (nor in C): the signal shows every mode of W, so W's spectrum is the signal's (Def. 3 on values)
        table["f0"] = draw(st.lists(st.sampled_from(_NONZERO), min_size=q, max_size=q))
        if q != dim or draw(st.booleans()):
            entries = draw(st.lists(st.sampled_from(_NONZERO), min_size=dim * q, max_size=dim * q))
            table["C"] = [entries[i * q : (i + 1) * q] for i in range(dim)]
    return table
