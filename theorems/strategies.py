"""Hypothesis strategies for the paper's objects: graphs, agents, designs, attacks, cases.

Public for anyone writing property-based tests of their own theorems about discrete-time
multi-agent systems under attack. Every strategy draws small integers, booleans and
choices from short lists and builds validated project objects from them, so examples
shrink toward fewer agents, fewer edges, weight 1, the oscillator / single integrator,
no attack vector and step 0. Numbers are dyadic rationals (denominators dividing 64)
wherever the construction allows it: exact as floats, as decimals and as rationals, so a
case printed as JSON or TOML and pasted into ``dmas-verify simulate`` / ``certify`` is the
same case, exactly. (Only coupling gains are short decimals such as 0.3, whose float is
not exactly 3/10; they sit well inside or outside the admissible set, see
:data:`COUPLING_MARGIN`.)

>>> from hypothesis import given
>>> from sim import Case
>>> @given(cases(max_steps=5))
... def test_every_case_loads(spec):
...     Case.from_dict(spec)
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

import numpy as np
from hypothesis import assume
from hypothesis import strategies as st
from hypothesis.errors import InvalidArgument

from sim import AgentModel, Compensator, DareGain, Design, Digraph, dare_gain
from sim.attack import CHANNELS, SIGNALS
from verify.kernel import to_fmpq_mat
from verify.region import admissible_c, spectral_radius_grid

__all__ = [
    "COUPLING_MARGIN",
    "WEIGHTS",
    "agent_models",
    "attacks",
    "cases",
    "coupling_gains",
    "dare_gains",
    "design_table",
    "designs",
    "digraphs",
    "imp_generators",
    "weight_matrices",
]

#: Edge weights, the first one (1) being the one examples shrink to.
WEIGHTS = (1.0, 0.5, 2.0, 1.5, 3.0)

#: ``coupling_gains`` keeps the largest spectral radius of ``A - c lambda_i BK`` below
#: ``1 - COUPLING_MARGIN`` (inside) or above ``1 + COUPLING_MARGIN`` (outside).
COUPLING_MARGIN = 1e-6

# cosines of the rotation angles: pi/2, pi/3, 2pi/3, acos(1/4), ... (dyadic on purpose)
_COSINES = tuple(Fraction(c) for c in ("0", "1/2", "-1/2", "1/4", "-1/4", "3/4", "-3/4"))
_ENTRIES = (0.0, 1.0, -1.0, 0.5)
_NONZERO = (1.0, -1.0, 0.5, 2.0)
_AMPLITUDES = (1.0, 0.5, 2.0, -1.0)
_FREQUENCIES = (1.0, 0.5, 2.0, 0.25)
_THETAS = (0.5, 0.25, 0.75, 0.125, 0.875)
_DEFAULT_IMP = ([[1.0]], [[-1.0]], [[0.0, -1.0], [1.0, 0.0]])


def _bounds(value: int | tuple[int, int], name: str, minimum: int) -> tuple[int, int]:
    lo, hi = (value, value) if isinstance(value, int) else value
    if lo < minimum or hi < lo:
        raise InvalidArgument(f"Cannot have {name}={value!r}; expected {minimum} <= low <= high")
    return lo, hi


# ---------------------------------------------------------------------------- digraphs


def digraphs(
    min_agents: int = 2,
    max_agents: int = 30,
    roots: int | tuple[int, int] | None = None,
    weighted: bool = True,
    spanning_tree: bool = True,
) -> st.SearchStrategy[Digraph]:
    """Weighted digraphs in the paper's convention, built from explicit edge lists.

    With ``spanning_tree`` the root set (Lemma 1) is a strongly connected group of
    agents that nobody outside feeds: a directed cycle through them plus chords among
    them. Every other agent receives from one agent placed before it (a spanning tree)
    and possibly from further agents, never sending into the root set. Agent numbers are
    a drawn permutation of these positions, so roots are not always agents 1..k.

    Parameters
    ----------
    min_agents, max_agents : int
        Bounds on the number of agents N (``1 <= min_agents <= max_agents``).
    roots : int or (int, int), optional
        Exact number, or bounds, of root nodes (clipped to N); default any 1..N. Only
        with ``spanning_tree``.
    weighted : bool
        Draw weights from :data:`WEIGHTS`; otherwise every weight is 1.
    spanning_tree : bool
        Only graphs with a spanning tree (Assumption 1). With ``False``: graphs with one
        to three such source groups, so with or without a spanning tree.

    Returns
    -------
    SearchStrategy[Digraph]
        Shrinks toward fewer agents, one root, a star from agent 1, weight 1.

    Examples
    --------
    >>> from hypothesis import find
    >>> find(digraphs(), lambda g: g.n >= 3).edges()
    [[1, 2], [1, 3]]
    >>> g = digraphs(roots=2).example()
    >>> len(g.root_set)
    2
    """
    lo, hi = _bounds((min_agents, max_agents), "(min_agents, max_agents)", 1)
    if roots is not None and not spanning_tree:
        raise InvalidArgument(f"Cannot have roots={roots!r} with spanning_tree=False; the roots are drawn")
    roots_lo, roots_hi = _bounds(roots, "roots", 1) if roots is not None else (1, hi)
    if roots_lo > hi:
        raise InvalidArgument(f"Cannot have roots={roots!r} > max_agents={max_agents}")
    return _digraphs(max(lo, roots_lo), hi, roots_lo, roots_hi, weighted, spanning_tree)


@st.composite
def _digraphs(draw: st.DrawFn, lo: int, hi: int, roots_lo: int, roots_hi: int, weighted: bool, spanning_tree: bool) -> Digraph:
    n = draw(st.integers(lo, hi))
    if spanning_tree:
        groups = [draw(st.integers(roots_lo, min(roots_hi, n)))]
    else:
        groups = [draw(st.integers(1, n))]
        while len(groups) < 3 and sum(groups) < n and draw(st.booleans()):
            groups.append(draw(st.integers(1, n - sum(groups))))
    order = draw(st.permutations(range(n)))
    edges: dict[tuple[int, int], float] = {}

    def add(sender: int, receiver: int) -> None:
        if sender != receiver and (sender, receiver) not in edges:
            edges[sender, receiver] = draw(st.sampled_from(WEIGHTS)) if weighted else 1.0

    start = 0
    for size in groups:
        if size > 1:
            for p in range(size):
                add(start + p, start + (p + 1) % size)
            members = st.integers(start, start + size - 1)
            for a, b in draw(st.lists(st.tuples(members, members), max_size=size)):
                add(a, b)
        start += size
    for p in range(start, n):
        add(draw(st.integers(0, p - 1)), p)
    if start < n:
        for a, b in draw(st.lists(st.tuples(st.integers(0, n - 1), st.integers(start, n - 1)), max_size=n)):
            add(a, b)
    if not edges:
        return Digraph.from_adjacency(np.zeros((n, n)))
    table = [
        [order[a] + 1, order[b] + 1] if w == 1.0 else [order[a] + 1, order[b] + 1, w]
        for (a, b), w in edges.items()
    ]
    return Digraph.from_edges(table, n_agents=n)


# ------------------------------------------------------------------------ agent models


@dataclass(frozen=True)
class _Block:
    """A real Jordan-like block of ``J``: its entries, and its eigenvalue class."""

    rows: tuple[tuple[Fraction, ...], ...]
    key: tuple[Fraction, ...]
    stable: bool


def _single(value: Fraction) -> _Block:
    return _Block(((value,),), (value,), abs(value) < 1)


def _turn(cos: Fraction, radius: Fraction = Fraction(1)) -> _Block:
    """``radius * [[c, -1], [1 - c^2, c]]``: eigenvalues ``radius * exp(+-i acos c)``."""
    rows = ((radius * cos, -radius), (radius * (1 - cos * cos), radius * cos))
    return _Block(rows, (cos, radius), radius < 1)


def _families(*radii: str) -> tuple[tuple[_Block, ...], tuple[_Block, ...]]:
    """1 x 1 and 2 x 2 blocks with eigenvalues of the given moduli."""
    singles = tuple(_single(Fraction(sign) * Fraction(r)) for r in radii for sign in (1, -1))
    turns = tuple(_turn(c, Fraction(r)) for r in radii for c in _COSINES)
    return singles, turns


_FAMILIES = {
    "marginal": _families("1"),
    "stable": _families("1/2", "3/4"),
    "unstable": _families("2", "3/2", "5/4"),
}
_FAMILIES["any"] = tuple(sum((_FAMILIES[k][size] for k in ("marginal", "stable", "unstable")), ()) for size in (0, 1))
_MODEL_KINDS = ("marginal", "unstable", "stable", "any")


def agent_models(
    n: int | tuple[int, int] = (1, 4),
    m: int | tuple[int, int] = (1, 2),
    kind: str = "marginal",
) -> st.SearchStrategy[AgentModel]:
    """Stabilizable agent models ``(A, B)`` with exact dyadic entries.

    ``A = T J T^-1`` with ``J`` block diagonal: 1 x 1 blocks (real eigenvalues) and
    2 x 2 blocks ``r [[c, -1], [1 - c^2, c]]`` (eigenvalues ``r exp(+-i acos c)``, ``c``
    in {0, +-1/2, +-1/4, +-3/4}; ``c = 0, r = 1`` is the paper's oscillator), and ``T``
    a product of unit lower and upper bidiagonal matrices with entries in {0, 1, -1}
    (integer, determinant 1, well conditioned; ``T = I`` leaves ``J`` block diagonal).
    ``B = T B_J`` is controllable on every eigenvalue with ``|lambda| >= 1`` by
    construction: each such block is fed through its first row by its own input column
    (the k-th block with the same eigenvalue by column k); a drawn perturbation of
    ``B_J`` is kept only when the PBH test still passes.

    Parameters
    ----------
    n, m : int or (int, int)
        State and input dimensions, exact or bounds.
    kind : {"marginal", "unstable", "stable", "any"}
        ``marginal``: every eigenvalue of A on the unit circle and semisimple (the
        paper's assumption, Sec. IV); ``unstable``: at least one eigenvalue outside it;
        ``stable``: all inside; ``any``: a mix (shrinking toward marginal blocks).

    Returns
    -------
    SearchStrategy[AgentModel]
        Models built with :meth:`AgentModel.from_matrices` from Fractions, so
        ``A_exact``/``B_exact`` hold the exact values (equal to the floats).

    Examples
    --------
    >>> from hypothesis import find
    >>> find(agent_models(n=2), lambda model: True).A.tolist()
    [[0.0, -1.0], [1.0, 0.0]]
    """
    if kind not in _MODEL_KINDS:
        raise InvalidArgument(f"Cannot have kind={kind!r}; expected one of {', '.join(_MODEL_KINDS)}")
    n_lo, n_hi = _bounds(n, "n", 1)
    m_lo, m_hi = _bounds(m, "m", 1)
    if kind == "marginal" and n_hi > 2 * m_lo * (1 + len(_COSINES)):
        raise InvalidArgument(
            f"Cannot have n={n!r} with m={m!r} for kind='marginal'; expected n <= {2 * (1 + len(_COSINES))} m "
            "(each unit-circle eigenvalue needs its own input per repetition)"
        )
    return _agent_models(n_lo, n_hi, m_lo, m_hi, kind)


@st.composite
def _agent_models(draw: st.DrawFn, n_lo: int, n_hi: int, m_lo: int, m_hi: int, kind: str) -> AgentModel:
    n = draw(st.integers(n_lo, n_hi))
    m = draw(st.integers(m_lo, m_hi))
    if kind == "marginal":
        singles, turns = _FAMILIES[kind]
        cap1, cap2 = len(singles) * m, len(turns) * m
        least, most = max(n % 2, n - 2 * cap2), min(n, cap1)
        most -= (most - n) % 2
    else:
        least, most = n % 2, n
    n_singles = least + 2 * draw(st.integers(0, (most - least) // 2))
    uses: Counter[tuple[Fraction, ...]] = Counter()
    J = [[Fraction(0)] * n for _ in range(n)]
    BJ = [[Fraction(0)] * m for _ in range(n)]
    row = 0
    for slot in range(n_singles + (n - n_singles) // 2):
        family = _FAMILIES["any" if kind == "unstable" and slot else kind][0 if slot < n_singles else 1]
        block = draw(st.sampled_from([b for b in family if b.stable or uses[b.key] < m]))
        size = len(block.rows)
        for i in range(size):
            J[row + i][row : row + size] = block.rows[i]
        BJ[row][0 if block.stable else uses[block.key]] = Fraction(1)
        uses[block.key] += 1
        row += size
    bump = draw(st.lists(st.sampled_from(_ENTRIES), min_size=n * m, max_size=n * m))
    bumped = [[BJ[i][j] + Fraction(bump[i * m + j]) for j in range(m)] for i in range(n)]
    if _pbh_controllable(J, bumped):
        BJ = bumped
    band = st.lists(st.sampled_from((0, 1, -1)), min_size=n - 1, max_size=n - 1)
    lower, upper = draw(band), draw(band)
    L = [[int(i == j) + (lower[j] if i == j + 1 else 0) for j in range(n)] for i in range(n)]
    U = [[int(i == j) + (upper[i] if j == i + 1 else 0) for j in range(n)] for i in range(n)]
    T = to_fmpq_mat(L) * to_fmpq_mat(U)
    A = T * to_fmpq_mat(J) * T.inv()
    B = T * to_fmpq_mat(BJ)
    return AgentModel.from_matrices(_fractions(A), _fractions(B))


def _fractions(M: Any) -> list[list[Fraction]]:
    return [[Fraction(int(M[i, j].p), int(M[i, j].q)) for j in range(M.ncols())] for i in range(M.nrows())]


def _pbh_controllable(A: list[list[Fraction]], B: list[list[Fraction]]) -> bool:
    """PBH on every eigenvalue with ``|lambda| >= 1``: ``[A - lambda I, B]`` full row rank."""
    a, b = np.array(A, dtype=float), np.array(B, dtype=float)
    n = a.shape[0]
    for lam in np.linalg.eigvals(a):
        if abs(lam) >= 1 - 1e-9:
            sigma = np.linalg.svd(np.hstack([a - lam * np.eye(n), b]), compute_uv=False)
            if sigma[-1] <= 1e-8 * max(1.0, sigma[0]):
                return False
    return True


# ---------------------------------------------------------------------- gains, designs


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
    model: AgentModel, K: np.ndarray, graph: Digraph, inside: bool | None = True
) -> st.SearchStrategy[float]:
    """Coupling gains ``c`` inside or outside the admissible set of Theorem 1.

    The admissible set is :func:`verify.region.admissible_c` for the nonzero
    eigenvalues ``lambda_i`` of ``Lhat``, capped at its scan limit
    ``c_max = 4 / min |lambda_i|``. ``c`` is a short decimal in the middle part of one
    of its intervals (or of a gap between them, or of ``(0, 2 c_max)`` when it is
    empty), checked numerically with margin :data:`COUPLING_MARGIN`.

    Parameters
    ----------
    model : AgentModel
    K : numpy.ndarray
        ``m x n`` feedback gain.
    graph : Digraph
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

    Examples
    --------
    >>> from sim import AgentModel, Digraph, dare_gain
    >>> model = AgentModel.named("oscillator")
    >>> K = dare_gain(model).K
    >>> c = coupling_gains(model, K, Digraph.named("path:3")).example()
    """
    if inside is None:
        return st.sampled_from((1.0, 0.5, 2.0, 0.25, 1.5))
    A, BK = model.A, model.B @ np.asarray(K, dtype=float)
    eig = np.linalg.eigvals(graph.normalized_laplacian(sparse=False))
    lambdas = eig[np.abs(eig) > 1e-9]
    c_max = 4.0 / float(np.min(np.abs(lambdas))) if lambdas.size else 4.0
    ok = [(iv.low, min(iv.high, c_max)) for iv in admissible_c(A, BK, list(lambdas), samples=400)]
    if inside:
        spans = ok
    else:
        ends = [0.0] + [e for span in ok for e in span] + [2 * c_max]
        spans = [(a, b) for a, b in zip(ends[::2], ends[1::2]) if b > a]

    if not spans:
        return st.nothing()

    @st.composite
    def draw_gain(draw: st.DrawFn) -> float:
        low, high = draw(st.sampled_from(spans))
        t = draw(st.sampled_from((0.5, 0.25, 0.75, 0.125, 0.875)))
        c = _short(low + t * (high - low), (high - low) / 16)
        rho = float(np.max(spectral_radius_grid(A, BK, c * lambdas))) if lambdas.size else 0.0
        assume(rho < 1 - COUPLING_MARGIN if inside else rho > 1 + COUPLING_MARGIN)
        return c

    return draw_gain()


def _short(x: float, slack: float) -> float:
    """The decimal with fewest significant digits within ``slack`` of ``x`` (17 give ``x``)."""
    return next(y for y in (float(f"{x:.{d}g}") for d in range(1, 18)) if abs(y - x) <= slack)


def designs(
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
        Default ``digraphs(max_agents=8)``.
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
    c = draw(coupling_gains(model, gain.K, graph, inside))
    with_theta = draw(st.booleans()) if compensator is None else compensator
    theta = Compensator(draw(st.sampled_from(_THETAS))) if with_theta else None
    # every part is validated where it was built; Design.build would only solve the DARE again
    gain.K.setflags(write=False)
    return Design(model, graph, gain.K, c, theta, gain)


def design_table(design: Design) -> dict[str, Any]:
    """The ``[agents]``, ``[graph]``, ``[gain]`` (and ``[compensator]``) tables of a design.

    ``A`` and ``B`` are written as floats: exact for the dyadic models of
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


# ----------------------------------------------------------------------------- attacks


def imp_generators(A: Any) -> list[list[list[float]]]:
    """Generators ``W`` of IMP attacks (Def. 3) whose eigenvalues are among A's.

    One ``W`` per irreducible factor of ``det(zI - A)`` over the rationals whose
    realization has float-exact entries (``[[lambda]]`` for a rational eigenvalue, a
    2 x 2 block with the factor's trace and determinant, a companion matrix beyond),
    factors with every root on the unit circle first; then ``A`` itself.

    Parameters
    ----------
    A : array_like
        The system matrix: floats (their binary values) or exact entries (Fractions,
        Decimals, as :func:`verify.kernel.to_fmpq_mat` reads them).

    Returns
    -------
    list of matrices (nested lists of floats)
        Each is IMP for ``A`` exactly, as :func:`verify.imp.classify_signal` decides it,
        for the values given (``A`` itself as floats: exact when ``A`` was given as
        floats or has float-exact entries, as the models of :func:`agent_models` do).
    """
    Ax = to_fmpq_mat(A, "A")
    found: list[tuple[int, int, list[list[Fraction]]]] = []
    for factor, _ in Ax.charpoly().factor()[1]:
        coeffs = [Fraction(int(c.p), int(c.q)) for c in factor.coeffs()]
        monic = [c / coeffs[-1] for c in coeffs[:-1]]  # z^d + monic[d-1] z^(d-1) + ... + monic[0]
        d = len(monic)
        if d == 1:
            W = [[-monic[0]]]
        elif d == 2:
            half = -monic[1] / 2
            W = [[half, Fraction(-1)], [monic[0] - half * half, half]]
        else:
            W = [[Fraction(int(i == j + 1)) for j in range(d - 1)] + [-monic[i]] for i in range(d)]
        if all(Fraction(float(v)) == v for row in W for v in row):
            roots = np.roots([1.0] + [float(c) for c in reversed(monic)])
            off_circle = int(not np.all(np.abs(np.abs(roots) - 1) < 1e-9))
            found.append((off_circle, d, W))
    out = [[[float(v) for v in row] for row in W] for _, _, W in sorted(found, key=lambda f: f[:2])]
    whole = [[float(v) for v in row] for row in _fractions(Ax)]
    return out + ([whole] if whole not in out else [])


#: Which part of A's spectrum an attack generator's eigenvalues cover (Def. 3).
SPECTRA = ("inside", "disjoint", "partial")

#: Float-exact generators with every eigenvalue in the closed unit disk (bounded attacks):
#: the rational eigenvalues 1, -1, 1/2, 0 and the rotations of det 1 with trace 0, +-1, +-1/2
#: (quarter, sixth and third turns, and cos(theta) = 1/4, not a root of unity).
_BOUNDED_GENERATORS = tuple([[v]] for v in (1.0, -1.0, 0.5)) + tuple(
    [[0.0, -1.0], [1.0, t]] for t in (0.0, 1.0, -1.0, 0.5, -0.5))


def generators_by_spectrum(A: Any) -> dict[str, list[list[list[float]]]]:
    """Attack generators ``W`` sorted by how their spectrum meets A's (Def. 3), decided exactly.

    ``inside``: :func:`imp_generators` (every eigenvalue of W is one of A's: IMP-based);
    ``disjoint``: bounded generators sharing no eigenvalue with A; ``partial``: a block of
    each, so W has some of A's eigenvalues and some not (non-IMP-based; empty when no
    eigenvalue of A in the closed unit disk has a float-exact block). Generators with
    an eigenvalue outside the unit disk (a growing attack, which grows the states
    trivially) are not drawn.
    """
    Ax = to_fmpq_mat(A, "A")
    pa = Ax.charpoly()
    inside = imp_generators(A)
    disjoint = [W for W in _BOUNDED_GENERATORS if to_fmpq_mat(W, "W").charpoly().gcd(pa).degree() == 0]

    def block(X: list[list[float]], Y: list[list[float]]) -> list[list[float]]:
        p, q = len(X), len(Y)
        return [row + [0.0] * q for row in X] + [[0.0] * p + row for row in Y]

    small = [W for W in inside if len(W) <= 2 and np.max(np.abs(np.linalg.eigvals(np.array(W)))) <= 1 + 1e-12]
    partial = [block(X, Y) for X in small[:2] for Y in disjoint[:2]]
    return {"inside": inside, "disjoint": disjoint, "partial": partial}


def attacks(
    n_agents: int,
    n: int,
    m: int,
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
    :func:`imp_generators` of ``A`` when ``A`` is given (so its eigenvalues are among
    A's: an IMP-based attack), else from ``[[1]]``, ``[[-1]]`` and the quarter turn.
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
        With ``A``, which ``imp`` generators are drawn (:func:`generators_by_spectrum`):
        eigenvalues among A's (IMP-based), none of A's, or some of each (non-IMP-based,
        overlapping A's spectrum as the proof of Theorem 3 discusses).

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
    _bounds((min_tables, max_tables), "(min_tables, max_tables)", 0)
    _bounds(max_attacked, "max_attacked", 1)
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
    return st.lists(st.sampled_from(_ENTRIES), min_size=dim, max_size=dim).map(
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
    generators: list[list[list[float]]],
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
        table["f0"] = draw(_vectors(q))
        if q != dim or draw(st.booleans()):
            entries = draw(st.lists(st.sampled_from(_NONZERO), min_size=dim * q, max_size=dim * q))
            table["C"] = [entries[i * q : (i + 1) * q] for i in range(dim)]
    return table


# ------------------------------------------------------------------------------- cases


def cases(
    models: st.SearchStrategy[AgentModel] | None = None,
    graphs: st.SearchStrategy[Digraph] | None = None,
    inside: bool | None = True,
    compensator: bool | None = None,
    kinds: Sequence[str] = SIGNALS,
    channels: Sequence[str] = CHANNELS,
    targets: str = "any",
    max_attacked: int = 3,
    max_attacks: int = 2,
    max_steps: int = 20,
) -> st.SearchStrategy[dict[str, Any]]:
    """Whole case dicts in the schema of DESIGN.md, accepted by :meth:`sim.Case.from_dict`.

    A design from :func:`designs` (written by :func:`design_table`), 0..``max_attacks``
    attack tables from :func:`attacks` (IMP generators from the drawn A) and
    ``[run]`` with 1..``max_steps`` steps and a drawn seed. Plain ints, floats, strings
    and lists only: ``json.dumps`` prints it, ``dmas-verify simulate`` reads it back.

    Parameters
    ----------
    models, graphs, inside, compensator
        As for :func:`designs`.
    kinds, channels, targets, max_attacked
        As for :func:`attacks`; drawn graphs without an eligible agent are rejected.
    max_attacks : int
        Most ``[[attack]]`` tables (0 allowed: the attack-free case).
    max_steps : int
        Most simulation steps.

    Returns
    -------
    SearchStrategy[dict]

    Examples
    --------
    >>> import json
    >>> from sim import Case, simulate
    >>> spec = cases(max_steps=5).example()
    >>> trajectory = simulate(Case.from_dict(json.loads(json.dumps(spec))))
    """
    _bounds(max_steps, "max_steps", 1)
    _bounds(max_attacks, "max_attacks", 0)
    return _cases(
        designs(models, graphs, inside, compensator), tuple(kinds), tuple(channels), targets, max_attacked, max_attacks, max_steps
    )


@st.composite
def _cases(
    draw: st.DrawFn,
    design_strategy: st.SearchStrategy[Design],
    kinds: tuple[str, ...],
    channels: tuple[str, ...],
    targets: str,
    max_attacked: int,
    max_attacks: int,
    max_steps: int,
) -> dict[str, Any]:
    design = draw(design_strategy)
    model, graph = design.model, design.graph
    spec = design_table(design)
    # W from the floats the case carries, so that W is IMP for the A that Case.from_dict reads
    tables = draw(attacks(graph.n, model.n, model.m, graph, kinds, channels, targets, max_attacked, model.A, 0, max_attacks))
    if tables:
        spec["attack"] = tables
    spec["run"] = {"steps": draw(st.integers(1, max_steps)), "seed": draw(st.integers(0, 2**16 - 1))}
    return spec
