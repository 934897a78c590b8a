"""The symbolic decisions' base (verify.symbolic): shapes against a brute force, exact Laplacians against Digraph, signs.

The paper's families (decided by its claim modules) are re-derived in the paper's tests
(``tests/theorems/papers/``); these tests check the exact ground they rest on.
"""

from __future__ import annotations

import itertools
from fractions import Fraction

import numpy as np
import sympy as sp
from flint import fmpq_mat

from sim import Digraph
from verify.symbolic import (
    GraphShape,
    exact_lhat,
    normalized_laplacian,
    pinned_shapes,
    plain_number,
    sign_for_positive,
    spanning_tree_shapes,
    sympy_matrix,
)

RNG_SEED = 20240611
SHAPES = spanning_tree_shapes(3)


def digraph(shape: GraphShape, weights: np.ndarray) -> Digraph:
    """The shape as a Digraph with the given weights (node k is agent k + 1)."""
    return Digraph.from_edges([[j + 1, i + 1, float(w)] for (j, i), w in zip(shape.edges, weights)], n_agents=shape.n)


# --- shapes and helpers ------------------------------------------------------------------


def _isomorphic(n: int, a: tuple, b: tuple, fixed: int = 0) -> bool:
    for perm in itertools.permutations(range(fixed, n)):
        p = list(range(fixed)) + list(perm)
        if sorted((p[j], p[i]) for j, i in a) == sorted(b):
            return True
    return False


def test_spanning_tree_shapes_match_a_brute_force() -> None:
    assert [s.n for s in SHAPES].count(2) == 2 and [s.n for s in SHAPES].count(3) == 12
    for n in (2, 3):
        pairs = [(j, i) for j in range(n) for i in range(n) if i != j]
        ours = [s for s in SHAPES if s.n == n]
        for r in range(1, len(pairs) + 1):
            for subset in itertools.combinations(pairs, r):
                g = Digraph.from_edges([[j + 1, i + 1] for j, i in subset], n_agents=n)
                matches = [s for s in ours if _isomorphic(n, subset, s.edges)]
                assert len(matches) == (1 if g.has_spanning_tree else 0), subset


def test_pinned_shapes_two_followers_by_hand() -> None:
    by_hand = [
        ((0, 1), (0, 2)),
        ((0, 1), (1, 2)),
        ((0, 1), (0, 2), (1, 2)),
        ((0, 1), (1, 2), (2, 1)),
        ((0, 1), (0, 2), (1, 2), (2, 1)),
    ]
    ours = [s for s in pinned_shapes(2) if s.n == 3]
    assert len(ours) == len(by_hand)
    for edges in by_hand:
        assert sum(_isomorphic(3, edges, s.edges, fixed=1) for s in ours) == 1
    assert len([s for s in pinned_shapes(3) if s.n == 4]) == 60


def test_normalized_laplacian_matches_digraph() -> None:
    rng = np.random.default_rng(RNG_SEED)
    for shape in SHAPES:
        w = [Fraction(int(k), 7) for k in rng.integers(1, 30, len(shape.edges))]
        exact = np.array(normalized_laplacian(shape, w).evalf(), dtype=float)
        assert np.allclose(exact, digraph(shape, np.array([float(x) for x in w])).normalized_laplacian(), atol=1e-14)


def test_sign_for_positive() -> None:
    a, b = sp.symbols("a b", positive=True)
    assert sign_for_positive((a + 2 * b) / (1 + a * b), [a, b]) == 1
    assert sign_for_positive(-a / (1 + b), [a, b]) == -1
    assert sign_for_positive((a - b) ** 2 - a**2 - b**2 + 2 * a * b, [a, b]) == 0
    assert sign_for_positive(a - b, [a, b]) is None


def test_exact_lhat_is_the_sympy_laplacian_and_converts_back() -> None:
    shape = GraphShape(3, ((0, 1), (1, 2), (2, 0)))
    values = [1, Fraction(1, 2), 2]
    Q = exact_lhat(shape, values)
    assert isinstance(Q, fmpq_mat) and sympy_matrix(Q) == normalized_laplacian(shape, values)
    assert [str(x) for x in sympy_matrix(Q).row(0)] == ["2/3", "0", "-2/3"]  # node 1 receives from node 3 with weight 2
    assert plain_number(sp.Rational(4, 2)) == 2 and plain_number(Fraction(2, 6)) == Fraction(1, 3)
    pinned = GraphShape(3, ((0, 1), (1, 2)), leader=True)
    assert exact_lhat(pinned, [1, 1]).nrows() == 2  # the followers' block
