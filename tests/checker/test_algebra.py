"""checker.algebra against the tests' own code and numpy."""

from __future__ import annotations

from fractions import Fraction

import numpy as np
from flint import fmpq, fmpq_mat
from hypothesis import assume, given
from hypothesis import strategies as st

import independent as ind
from checker import algebra

weights = st.sampled_from(["1", "0.5", "2", "1/3", "5/2"])


@st.composite
def graphs(draw: st.DrawFn, min_agents: int = 2, max_agents: int = 5) -> tuple[int, list[tuple[int, int, str]]]:
    n = draw(st.integers(min_agents, max_agents))
    pairs = [(j, i) for j in range(1, n + 1) for i in range(1, n + 1) if i != j]
    chosen = draw(st.lists(st.sampled_from(pairs), unique=True, max_size=len(pairs))) if pairs else []
    return n, [(j, i, draw(weights)) for j, i in chosen]


def _fm(M: ind.Matrix) -> fmpq_mat:
    return fmpq_mat([[fmpq(x.numerator, x.denominator) for x in row] for row in M]) if M else fmpq_mat(0, 0)


def _fr(M: fmpq_mat) -> ind.Matrix:
    return [[Fraction(int(M[i, j].p), int(M[i, j].q)) for j in range(M.ncols())] for i in range(M.nrows())]


def _edges(edges: list[tuple[int, int, str]]) -> dict[tuple[int, int], fmpq]:
    return {(j - 1, i - 1): fmpq(Fraction(w).numerator, Fraction(w).denominator) for j, i, w in edges}


@given(graphs(1))
def test_lhat_is_the_papers_and_kills_the_ones(graph: tuple[int, list[tuple[int, int, str]]]) -> None:
    n, edges = graph
    L = algebra.normalized_laplacian(n, _edges(edges))
    assert _fr(L) == ind.lhat(n, edges)
    assert not any(algebra.row_sums(L))
    assert _fr(algebra.deflation(L)) == ind.deflate(ind.lhat(n, edges))


@given(graphs())
def test_the_deflation_keeps_lhats_spectrum_but_one_zero(graph: tuple[int, list[tuple[int, int, str]]]) -> None:
    n, edges = graph
    L = ind.lhat(n, edges)
    full = sorted(np.linalg.eigvals(ind.floats(L)), key=lambda z: (round(z.real, 6), round(z.imag, 6)))
    kept = list(np.linalg.eigvals(ind.floats(ind.deflate(L))))
    for z in kept:  # every eigenvalue of Ltilde is one of Lhat's, and Lhat has one more zero
        full.pop(int(np.argmin([abs(z - w) for w in full])))
    assert len(full) == 1 and abs(full[0]) < 1e-6


@given(st.integers(1, 3), st.integers(1, 3), st.data())
def test_kron_and_the_disagreement_matrix_are_numpys(p: int, n: int, data: st.DataObject) -> None:
    entries = st.fractions(-3, 3, max_denominator=5)
    P = [[data.draw(entries) for _ in range(p)] for _ in range(p)]
    A = [[data.draw(entries) for _ in range(n)] for _ in range(n)]
    BK = [[data.draw(entries) for _ in range(n)] for _ in range(n)]
    c = data.draw(entries)
    assert np.allclose(ind.floats(_fr(algebra.kron(_fm(P), _fm(A)))), np.kron(ind.floats(P), ind.floats(A)))
    got = algebra.disagreement(_fm(A), _fm(BK), fmpq(c.numerator, c.denominator), _fm(P))
    assert _fr(got) == ind.disagreement(A, BK, c, P)
    assert algebra.disagreement(_fm(A), _fm(BK), fmpq(1), fmpq_mat(0, 0)).nrows() == 0


@given(st.integers(1, 6), st.data())
def test_charpoly_is_faddeev_leverriers(n: int, data: st.DataObject) -> None:
    M = [[data.draw(st.fractions(-2, 2, max_denominator=4)) for _ in range(n)] for _ in range(n)]
    assert [Fraction(int(x.p), int(x.q)) for x in algebra.charpoly(_fm(M))] == ind.charpoly(M)
    assert algebra.charpoly(fmpq_mat(0, 0)) == [1]


@given(st.lists(st.complex_numbers(max_magnitude=3), min_size=1, max_size=4), st.data())
def test_schur_cohn_agrees_with_numpys_roots_away_from_the_circle(roots: list[complex], data: st.DataObject) -> None:
    # a real polynomial: each root with its conjugate, rounded to rationals
    zs = [complex(round(z.real, 2), round(z.imag, 2)) for z in roots]
    poly = np.real(np.poly(zs + [z.conjugate() for z in zs if abs(z.imag) > 0]))
    coefficients = [fmpq(Fraction(float(a)).limit_denominator(10**6).numerator,
                         Fraction(float(a)).limit_denominator(10**6).denominator) for a in poly[::-1]]
    radius = max(abs(np.roots([float(x.p) / float(x.q) for x in coefficients[::-1]])))
    assume(abs(radius - 1) > 1e-3)
    schur, reflection = algebra.schur_cohn(coefficients)
    assert schur == (radius < 1)
    own = ind.schur_cohn([Fraction(int(x.p), int(x.q)) for x in coefficients])
    assert (schur, [Fraction(int(k.p), int(k.q)) for k in reflection]) == own


def test_schur_cohn_stops_at_the_first_large_coefficient() -> None:
    assert algebra.schur_cohn([fmpq(2), fmpq(0), fmpq(1)]) == (False, [fmpq(2)])
    assert algebra.schur_cohn([fmpq(1)]) == (True, [])
    assert algebra.schur_cohn([fmpq(-1), fmpq(1)]) == (False, [fmpq(-1)])  # a root at 1: not Schur


@given(graphs(1, 6))
def test_roots_are_the_agents_that_reach_every_agent(graph: tuple[int, list[tuple[int, int, str]]]) -> None:
    n, edges = graph
    assert [a + 1 for a in algebra.roots(n, _edges(edges))] == ind.reach_roots(n, edges)


@given(graphs(1, 4), st.data())
def test_quadratic_form_and_ldl_product(graph: tuple[int, list[tuple[int, int, str]]], data: st.DataObject) -> None:
    n, edges = graph
    L = ind.lhat(n, edges)
    x = [data.draw(st.fractions(-2, 2, max_denominator=3)) for _ in range(n)]
    M = algebra.lemma2_matrix(_fm(L))
    assert _fr(M) == ind.lemma2(L)
    got = algebra.quadratic_form([fmpq(v.numerator, v.denominator) for v in x], M)
    assert Fraction(int(got.p), int(got.q)) == ind.quad(x, ind.lemma2(L))
    Lm = [[Fraction(int(i > j)) / 2 + Fraction(int(i == j)) for j in range(n)] for i in range(n)]
    D = [Fraction(k) for k in range(n)]
    expected = ind.mul(ind.mul(Lm, [[D[i] if i == j else Fraction(0) for j in range(n)] for i in range(n)]),
                       [list(r) for r in zip(*Lm)])
    assert _fr(algebra.ldl_product(_fm(Lm), [fmpq(d.numerator) for d in D])) == expected
