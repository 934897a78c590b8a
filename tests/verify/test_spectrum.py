"""Rigorous enclosures of the nonzero eigenvalues of Lhat; the exact Laplacians L and Lhat."""

from __future__ import annotations

from decimal import Decimal
from fractions import Fraction

import mpmath
import numpy as np
from flint import fmpq
from hypothesis import given
from hypothesis import strategies as st

from sim import Digraph
from verify.exact import to_float
from verify.spectrum import exact_laplacian, exact_normalized_laplacian, laplacian_modes, nonzero_eigenvalues


def _mp(q: Fraction) -> mpmath.mpf:
    return mpmath.mpf(q.numerator) / q.denominator


def _covers(modes, z: mpmath.mpc, slack: float = 1e-40) -> bool:
    return any(
        _mp(m.re_lo) - slack <= z.real <= _mp(m.re_hi) + slack and _mp(m.im_lo) - slack <= z.imag <= _mp(m.im_hi) + slack
        for m in modes
    )


def test_example_1_modes_are_exact() -> None:
    lm = laplacian_modes(Digraph.named("example-1"))
    assert lm.zero_simple and lm.count == 3
    values = sorted((m.center.real, m.count) for m in lm.modes)
    assert values == [(0.5, 2), (1.0, 1)]
    assert any(m.exact == Fraction(1, 2) and m.count == 2 for m in lm.modes)


@given(st.integers(2, 14), st.integers(1, 5), st.integers(0, 10**6), st.booleans())
def test_enclosures_hold_every_eigenvalue_at_50_digits(n: int, roots: int, seed: int, weighted: bool) -> None:
    g = Digraph.random(n, seed, roots=min(roots, n), weighted=weighted)
    lm = laplacian_modes(g)
    assert lm.count == n - 1
    assert lm.zero_simple  # Assumption 1 holds, so 0 is simple (Sec. II-B)
    mpmath.mp.dps = 50
    adj = [[Fraction(float(x)) for x in row] for row in g.adjacency.toarray()]
    h = [sum(row) for row in adj]
    exact = [[_mp((h[i] if i == j else -adj[i][j]) / (1 + h[i])) for j in range(n)] for i in range(n)]
    eig = mpmath.eig(mpmath.matrix(exact), left=False, right=False)
    eig = sorted(eig, key=lambda z: abs(z))[1:]  # drop the zero
    for z in eig:
        assert _covers(lm.modes, mpmath.mpc(z)), complex(z)


def test_large_non_root_block_excludes_zero() -> None:
    g = Digraph.random(800, seed=4)  # one root, a giant non-root strongly connected block
    lm = laplacian_modes(g)
    assert "Perron interval and disc" in lm.method
    assert lm.zero_simple
    assert lm.count == 799
    (disc,) = [m for m in lm.modes if m.shape is not None]
    (perron,) = [m for m in lm.modes if m.agents == disc.agents and m.shape is None]
    assert perron.count == 1 and disc.count == len(disc.agents) - 1
    assert perron.re_hi - perron.re_lo < Fraction(1, 10**10) and perron.re_lo > 0
    block = np.array(disc.agents)
    eig = np.linalg.eigvals(g.normalized_laplacian(sparse=False)[np.ix_(block, block)])
    assert perron.re_lo - Fraction(1, 10**9) <= Fraction(float(np.min(eig.real))) <= perron.re_hi + Fraction(1, 10**9)
    assert all(abs(z - float(disc.shape.centre)) <= float(disc.shape.radius) + 1e-9 for z in eig)


def test_uniform_cycles_and_complete_graphs_get_their_closed_forms() -> None:
    lm = laplacian_modes(Digraph.named("cycle:200"))
    assert lm.zero_simple and lm.count == 199 and "uniform cycle" in lm.method
    assert [m.shape.first for m in lm.modes] == [1, 101] and sum(m.count for m in lm.modes) == 199
    expected = 0.5 * (1 - np.exp(2j * np.pi * np.arange(1, 200) / 200))
    assert all(_covers(lm.modes, mpmath.mpc(z.real, z.imag), slack=1e-15) for z in expected)
    complete = laplacian_modes(Digraph.named("complete:300"))  # Lhat = I - J / N: deflated, exactly I
    assert [(m.exact, m.count) for m in complete.modes] == [(Fraction(1), 299)] and complete.zero_simple


def test_a_non_root_uniform_cycle_keeps_all_its_eigenvalues() -> None:
    """Agent 1 feeds every agent of the cycle 2 -> 3 -> ... -> 81 -> 2 (weight 1): each cycle
    agent has in-degree 2, so Lhat on the cycle is (2 I - P) / 3, eigenvalues (2 - w^j) / 3."""
    edges = [[1, i] for i in range(2, 82)] + [[i, i + 1] for i in range(2, 81)] + [[81, 2]]
    g = Digraph.from_edges(edges)
    lm = laplacian_modes(g)
    assert lm.count == 80 and lm.zero_simple
    values = nonzero_eigenvalues(g)
    assert np.allclose(np.sort_complex(values), np.sort_complex((2 - np.exp(2j * np.pi * np.arange(80) / 80)) / 3))
    assert all(_covers(lm.modes, mpmath.mpc(z.real, z.imag), slack=1e-15) for z in values)


def test_a_large_root_block_of_no_known_structure_says_why_zero_is_not_simple() -> None:
    ring = Digraph.from_edges([[i, i % 70 + 1] for i in range(1, 71)] + [[i % 70 + 1, i] for i in range(1, 71)])
    lm = laplacian_modes(ring)
    assert not lm.zero_simple and lm.count == 69
    assert "neither a uniform directed cycle nor a uniform complete graph" in lm.notes[0]


def test_decimal_weight_gives_its_rational_in_the_exact_laplacian() -> None:
    """edges = [[1, 2, 0.1]]: h_2 = 1/10, so Lhat_22 = (1/10) / (11/10) = 1/11 and Lhat_21 = -1/11."""
    from sim import Case, parse_spec
    from verify.spectrum import exact_rows

    spec = parse_spec('[agents]\nmodel = "single-integrator"\n[graph]\nedges = [[1, 2, 0.1]]\n'
                      '[gain]\nK = [[0.5]]\nc = 1\n', "case.toml")
    g = Case.from_dict(spec).graph
    L = exact_normalized_laplacian(g)
    assert (L[1, 1], L[1, 0], L[0, 0]) == (fmpq(1, 11), fmpq(-1, 11), 0)
    assert exact_rows(g, np.array([1]))[0] == {0: Fraction(1, 11)}
    lm = laplacian_modes(g)
    assert [m.exact for m in lm.modes] == [Fraction(1, 11)]
    float_graph = Digraph.from_edges([[1, 2, 0.1]])  # a Python float: its binary value
    assert exact_normalized_laplacian(float_graph)[1, 1] != fmpq(1, 11)


def _decimal_graph(edges: list) -> tuple[list[list[Decimal]], Digraph]:
    """The 5-agent adjacency of these ``(i, j, weight)`` edges (self-loops dropped) and its digraph."""
    adjacency = [[Decimal(0)] * 5 for _ in range(5)]
    for i, j, w in edges:
        if i != j:
            adjacency[i][j] = w
    return adjacency, Digraph.from_adjacency(adjacency)


DECIMAL_EDGES = st.lists(st.tuples(st.integers(0, 4), st.integers(0, 4), st.decimals("0.01", "5", places=2)),
                         min_size=1, max_size=12)


@given(DECIMAL_EDGES)
def test_exact_laplacians_are_d_minus_a_and_eq_5_on_decimal_weights(edges: list) -> None:
    adjacency, g = _decimal_graph(edges)
    L, Lhat = exact_laplacian(g), exact_normalized_laplacian(g)
    for i in range(5):
        h = sum(Fraction(w) for w in adjacency[i])
        for j in range(5):
            plain = h if i == j else -Fraction(adjacency[i][j])
            assert L[i, j] == fmpq(plain.numerator, plain.denominator)
            assert Lhat[i, j] == fmpq(plain.numerator, plain.denominator) / (1 + fmpq(h.numerator, h.denominator))
    assert np.allclose(to_float(L), g.laplacian(sparse=False))


@given(st.integers(2, 12), st.integers(1, 4), st.integers(0, 10**6), st.booleans())
def test_nonzero_eigenvalues_are_the_spectrum_without_one_zero(n: int, roots: int, seed: int, weighted: bool) -> None:
    g = Digraph.random(n, seed, roots=min(roots, n), weighted=weighted)
    values = nonzero_eigenvalues(g)
    assert values.shape == (n - 1,) and values.dtype == complex
    lm = laplacian_modes(g)
    assert all(_covers(lm.modes, mpmath.mpc(z.real, z.imag), slack=1e-12) for z in values)
    full = np.linalg.eigvals(g.normalized_laplacian(sparse=False))
    # the float spectrum is these values plus one eigenvalue near 0 (matched by nearest neighbour)
    rest = list(full)
    for z in values:
        rest.pop(int(np.argmin(np.abs(np.array(rest) - z))))
    assert len(rest) == 1 and abs(rest[0]) < 1e-9


def test_a_tiny_nonzero_eigenvalue_is_kept() -> None:
    """1 -> 2 with weight 1e-13: Lhat has the eigenvalues 0 and w / (1 + w), which no float
    threshold such as ``abs(lam) > 1e-12`` tells from the zero; the exact block structure does."""
    g = Digraph.from_edges([[1, 2, 1e-13]], n_agents=2)
    (value,) = nonzero_eigenvalues(g)
    w = Fraction(1e-13)
    assert value == float(w / (1 + w)) and abs(value) < 1e-12


def test_large_blocks_get_float_eigenvalues_of_their_exact_entries() -> None:
    g = Digraph.named("cycle:70")  # one strongly connected root block, past MAX_BALL_BLOCK
    values = nonzero_eigenvalues(g)
    assert values.shape == (69,)
    expected = 0.5 * (1 - np.exp(2j * np.pi * np.arange(1, 70) / 70))  # Lhat = (I - P) / 2 on a directed cycle
    assert np.allclose(np.sort_complex(values), np.sort_complex(expected), atol=1e-12)
