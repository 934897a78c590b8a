"""Designs: DARE weights and gains, coupling gains inside or outside Theorem 1's set, whole designs."""

from __future__ import annotations

from functools import lru_cache
from typing import Any

import numpy as np
from hypothesis import assume
from hypothesis import strategies as st
from hypothesis.errors import InvalidArgument

from sim import AgentModel, Compensator, DareGain, Design, Digraph, dare_gain
from verify.region import admissible_c, spectral_radius_grid
from verify.spectrum import nonzero_eigenvalues

from .graphs import digraphs
from .models import agent_models

__all__ = ["COUPLING_MARGIN", "coupling_gains", "dare_gains", "design_table", "designs", "weight_matrices"]

#: ``coupling_gains`` keeps the largest spectral radius of ``A - c lambda_i BK`` below
#: ``1 - COUPLING_MARGIN`` (inside) or above ``1 + COUPLING_MARGIN`` (outside).
COUPLING_MARGIN = 1e-6

_THETAS = (0.5, 0.25, 0.75, 0.125, 0.875)


@lru_cache(maxsize=16)  # one strategy per size: building it anew for every DARE gain drawn is most of the cost
def weight_matrices(size: int) -> st.SearchStrategy[np.ndarray]:
    """Symmetric, strictly diagonally dominant (so positive definite) dyadic matrices.

    Parameters
    ----------
    size : int
        The matrices are ``size x size``.

    Returns
    -------
    SearchStrategy[numpy.ndarray]
        Off-diagonal entries in {0, +-1/4, +-1/2}; each diagonal entry is its row's
        off-diagonal absolute sum plus one of {1, 2, 1/2, 4}. Shrinks to the identity.
    """
    if size < 1:
        raise InvalidArgument(f"Cannot have size={size!r} < 1")
    pairs = [(i, j) for i in range(size) for j in range(i + 1, size)]
    off = st.lists(st.sampled_from((0.0, 0.25, -0.25, 0.5, -0.5)), min_size=len(pairs), max_size=len(pairs))
    margin = st.lists(st.sampled_from((1.0, 2.0, 0.5, 4.0)), min_size=size, max_size=size)

    def build(values: list[float], margins: list[float]) -> np.ndarray:
        M = np.zeros((size, size))
        for (i, j), v in zip(pairs, values):
            M[i, j] = M[j, i] = v
        M[np.diag_indices(size)] = np.abs(M).sum(axis=1) + np.array(margins)
        return M

    return st.builds(build, off, margin)


def dare_gains(model: AgentModel) -> st.SearchStrategy[DareGain]:
    """DARE gains (d7)-(d8) of ``model`` for drawn weights ``Q1 > 0``, ``R1 > 0``.

    Parameters
    ----------
    model : AgentModel
        A stabilizable ``(A, B)`` (as :func:`agent_models` draws).

    Returns
    -------
    SearchStrategy[DareGain]
        :func:`sim.dare_gain` with ``Q1`` and ``R1`` from :func:`weight_matrices`;
        its ``Q`` and ``R`` are what a ``[gain]`` table needs.
    """
    return st.builds(lambda Q, R: dare_gain(model, Q, R), weight_matrices(model.n), weight_matrices(model.m))


def coupling_gains(
    model: AgentModel, K: np.ndarray, graph: Digraph, *, inside: bool | None = True
) -> st.SearchStrategy[float]:
    """Coupling gains ``c`` inside or outside the admissible set of Theorem 1.

    The admissible set is :func:`verify.region.admissible_c` for the nonzero
    eigenvalues ``lambda_i`` of ``Lhat`` (:func:`verify.spectrum.nonzero_eigenvalues`: the
    zero removed by exact deflation), capped at its scan limit
    ``c_max = 4 / min |lambda_i|``. ``c`` is a short decimal in the middle part of one
    of its intervals (or of a gap between them, or of ``(0, 2 c_max)`` when it is
    empty), checked numerically with margin :data:`COUPLING_MARGIN`.

    Parameters
    ----------
    model : AgentModel
    K : numpy.ndarray
        ``m x n`` feedback gain.
    graph : Digraph
        With a spanning tree (Assumption 1), unless ``inside`` is None.
    inside : bool or None
        ``True``: every ``A - c lambda_i BK`` Schur. ``False``: some mode not Schur.
        ``None``: no condition, ``c`` from {1, 0.5, 2, 0.25, 1.5}.

    Returns
    -------
    SearchStrategy[float]
        Empty (``st.nothing()``, so a draw inside another strategy is rejected) when
        no such ``c`` exists: ``inside=True`` with an empty admissible set,
        ``inside=False`` with one that covers ``(0, 2 c_max)``. A drawn ``c`` missing
        the margin (a hole between scan points) is rejected with ``assume``.

    Raises
    ------
    InvalidArgument
        When ``inside`` is not None and the graph has no spanning tree.

    Examples
    --------
    >>> from sim import AgentModel, Digraph, dare_gain
    >>> model = AgentModel.named("oscillator")
    >>> K = dare_gain(model).K
    >>> c = coupling_gains(model, K, Digraph.named("path:3")).example()
    """
    if inside is None:
        return st.sampled_from((1.0, 0.5, 2.0, 0.25, 1.5))
    if not graph.has_spanning_tree:
        raise InvalidArgument("Cannot have a graph without a spanning tree (Assumption 1) unless inside=None")
    A, BK = model.A, model.B @ np.asarray(K, dtype=float)
    lambdas = nonzero_eigenvalues(graph)
    c_max = 4.0 / float(np.min(np.abs(lambdas))) if lambdas.size else 4.0
    ok = [(iv.low, min(iv.high, c_max)) for iv in admissible_c(A, BK, list(lambdas), samples=400)]
    if inside:
        spans = ok
    else:
        ends = [0.0] + [e for span in ok for e in span] + [2 * c_max]
        spans = [(a, b) for a, b in zip(ends[::2], ends[1::2]) if b > a]

    if not spans:
        return st.nothing()
    return _gain_in(spans, A, BK, lambdas, inside)


@st.composite
def _gain_in(draw: st.DrawFn, spans: list[tuple[float, float]], A: np.ndarray, BK: np.ndarray, lambdas: np.ndarray,
             inside: bool) -> float:
    """A short decimal ``c`` in the middle part of one of ``spans``, Schur (``inside``) or not with the margin.

    At module level: hypothesis inspects a composite's source once, where it is defined
    (in :func:`coupling_gains` that was once per draw).
    """
    low, high = draw(st.sampled_from(spans))
    t = draw(st.sampled_from((0.5, 0.25, 0.75, 0.125, 0.875)))
    c = _short(low + t * (high - low), (high - low) / 16)
    rho = float(np.max(spectral_radius_grid(A, BK, c * lambdas))) if lambdas.size else 0.0
    assume(rho < 1 - COUPLING_MARGIN if inside else rho > 1 + COUPLING_MARGIN)
    return c


def _short(x: float, slack: float) -> float:
    """The decimal with fewest significant digits within ``slack`` of ``x`` (17 give ``x``)."""
    return next(y for y in (float(f"{x:.{d}g}") for d in range(1, 18)) if abs(y - x) <= slack)


def designs(
    *,
    models: st.SearchStrategy[AgentModel] | None = None,
    graphs: st.SearchStrategy[Digraph] | None = None,
    inside: bool | None = True,
    compensator: bool | None = None,
) -> st.SearchStrategy[Design]:
    """Validated designs: model + graph + DARE gain + coupling ``c`` [+ ``theta``].

    Parameters
    ----------
    models : SearchStrategy[AgentModel], optional
        Default ``agent_models()`` (marginal, n <= 4, m <= 2).
    graphs : SearchStrategy[Digraph], optional
        Default ``digraphs(max_agents=8)``; graphs with a spanning tree (Assumption 1).
    inside : bool or None
        Passed to :func:`coupling_gains`.
    compensator : bool or None
        ``True``: always a compensator with ``theta`` in (0, 1); ``False``: never;
        ``None``: either.

    Returns
    -------
    SearchStrategy[Design]
        The same design that :meth:`Design.build` makes of :func:`design_table`'s tables.
    """
    models = agent_models() if models is None else models
    graphs = digraphs(max_agents=8) if graphs is None else graphs
    return _designs(models, graphs, inside, compensator)


@st.composite
def _designs(
    draw: st.DrawFn,
    models: st.SearchStrategy[AgentModel],
    graphs: st.SearchStrategy[Digraph],
    inside: bool | None,
    compensator: bool | None,
) -> Design:
    model = draw(models)
    graph = draw(graphs)
    gain = draw(dare_gains(model))
    c = draw(coupling_gains(model, gain.K, graph, inside=inside))
    with_theta = draw(st.booleans()) if compensator is None else compensator
    theta = Compensator(draw(st.sampled_from(_THETAS))) if with_theta else None
    # every part is validated where it was built; Design.build would only solve the DARE again
    gain.K.setflags(write=False)
    return Design(model, graph, gain.K, c, theta, gain)


def design_table(design: Design) -> dict[str, Any]:
    """The ``[agents]``, ``[graph]``, ``[gain]`` (and ``[compensator]``) tables of a design.

    Parameters
    ----------
    design : Design
        Any design, e.g. one drawn by :func:`designs`.

    Returns
    -------
    dict
        ``A`` and ``B`` written as floats: exact for the dyadic models of
        :func:`agent_models`. ``[gain]`` gives ``Q``/``R`` for a DARE design, else ``K``.
    """
    graph = design.graph
    edges = graph.edges()
    out: dict[str, Any] = {
        "agents": {"A": design.model.A.tolist(), "B": design.model.B.tolist()},
        "graph": {"edges": edges, "agents": graph.n} if edges else {"adjacency": np.zeros((graph.n, graph.n)).tolist()},
        "gain": (
            {"Q": design.dare.Q.tolist(), "R": design.dare.R.tolist()} if design.dare is not None else {"K": design.K.tolist()}
        )
        | {"c": design.c},
    }
    if design.compensator is not None:
        out["compensator"] = {"theta": design.compensator.theta}
    return out
