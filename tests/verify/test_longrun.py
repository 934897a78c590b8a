"""Long-run behaviour from the exact linear structure, against known cases."""

from __future__ import annotations

from fractions import Fraction
from math import comb

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from flint import arb, fmpq, fmpq_mat

from verify.longrun import (
    BOUNDED,
    CONVERGES,
    UNBOUNDED,
    UNDECIDED,
    Behaviour,
    Location,
    Sinusoid,
    response,
    sinusoid_response,
    _chain_peak,
    superposed_response,
)

ROT = np.array([[0.0, -1.0], [1.0, 0.0]])


@pytest.mark.parametrize(
    ("M", "E", "W", "w0", "expected"),
    [
        (0.5 * np.eye(2), np.eye(2), np.eye(2), [1, 1], BOUNDED),  # stable loop, constant input: a nonzero limit
        (0.5 * np.eye(2), np.eye(2), 0.5 * np.eye(2), [1, 1], CONVERGES),
        (np.eye(1), np.eye(1), np.eye(1), [1], UNBOUNDED),  # integrator + constant: resonance at 1
        (np.eye(1), np.eye(1), -np.eye(1), [1], BOUNDED),  # integrator + alternating sign: no resonance
        (ROT, np.zeros((2, 2)), ROT, [1, 0], BOUNDED),  # marginal, unforced
        (ROT, np.eye(2), ROT, [1, 0], UNBOUNDED),  # rotation driven at its own frequency
        (np.array([[1.0, 1.0], [0.0, 1.0]]), np.zeros((2, 1)), np.eye(1), [0], UNBOUNDED),  # Jordan block at 1
        (1.01 * np.eye(1), np.zeros((1, 1)), np.eye(1), [0], UNBOUNDED),
    ],
)
def test_known_behaviours(M, E, W, w0, expected) -> None:
    assert response(M, E, W, w0, np.eye(M.shape[0])).behaviour == expected


def test_unobserved_and_unreached_modes_do_not_count() -> None:
    M = np.diag([2.0, 0.5])  # an unstable mode ...
    assert response(M, np.array([[0.0], [1.0]]), np.eye(1), [1], np.array([[0.0, 1.0]]), x0=[0, 1]).behaviour == BOUNDED
    # ... that neither the initial state nor the attack reaches, and the output does not see


def test_sinusoid_never_resonates_with_a_rational_loop() -> None:
    assert sinusoid_response(ROT, np.eye(2), np.eye(2), 1.0).behaviour == BOUNDED
    assert sinusoid_response(np.eye(1), np.eye(1), np.eye(1), 0.5).behaviour == BOUNDED
    assert sinusoid_response(np.array([[1.0, 1.0], [0.0, 1.0]]), np.eye(2), np.eye(2), 1.0).behaviour == UNBOUNDED


# ------------------------------------------------------------------ superposed_response

HALF = 0.5 * np.eye(1)
ONE = np.eye(1)


def test_superposition_of_one_part_is_the_single_part_decision() -> None:
    for M, E, W, w0 in [(HALF, ONE, ONE, [1]), (ONE, ONE, ONE, [1]), (ROT, np.eye(2), ROT, [1, 0])]:
        assert superposed_response(M, np.eye(M.shape[0]), np.zeros(M.shape[0]), E, W, w0).behaviour == \
            response(M, E, W, w0, np.eye(M.shape[0]), x0=np.zeros(M.shape[0])).behaviour
    assert superposed_response(ROT, np.eye(2), None, sinusoids=[Sinusoid([1.0, 0.0], 1.0)]).behaviour == \
        sinusoid_response(ROT, np.array([[1.0], [0.0]]), np.eye(2), 1.0).behaviour == BOUNDED


def test_exact_initial_state_and_generator_state() -> None:
    third = fmpq(1, 3)
    M = fmpq_mat([[1, 1], [0, third]])  # eigenvalues 1 and 1/3; (1, -2/3) spans the 1/3 eigenvector
    on_eigenvector = fmpq_mat([[1], [-2 * third]])
    assert superposed_response(M, np.eye(2), on_eigenvector).behaviour == CONVERGES
    assert superposed_response(M, np.eye(2), [1.0, -2 / 3]).behaviour == BOUNDED  # the float is off it
    # an integrator driven by 3 w1 + w2 with w = (1/3, -1) constant: exactly no input
    E, W = np.array([[3.0, 1.0]]), np.eye(2)
    assert superposed_response(ONE, ONE, [0], E, W, fmpq_mat([[third], [-1]])).behaviour == CONVERGES
    assert superposed_response(ONE, ONE, [0], E, W, [1 / 3, -1.0]).behaviour == UNBOUNDED


def test_sinusoids_cancel_only_when_they_are_the_same_signal() -> None:
    b, minus = [1.0], [-1.0]
    assert superposed_response(ONE, ONE, [0], sinusoids=[Sinusoid(b, 0.5), Sinusoid(minus, 0.5)]).behaviour == CONVERGES
    # sin(-w k) = -sin(w k): a negative frequency is the same sinusoid
    assert superposed_response(ONE, ONE, [0], sinusoids=[Sinusoid(b, 0.5), Sinusoid(b, -0.5)]).behaviour == CONVERGES
    # other phases or frequencies never cancel the steady state (Lindemann-Weierstrass)
    for other in (Sinusoid(minus, 0.5, phase=0.25), Sinusoid(minus, 0.25)):
        assert superposed_response(HALF, ONE, [0], sinusoids=[Sinusoid(b, 0.5), other]).behaviour == BOUNDED
    # the same signal from a later start: a finite pulse into a stable loop
    assert superposed_response(HALF, ONE, [0], sinusoids=[Sinusoid(b, 0.5), Sinusoid(minus, 0.5, start=4)]).behaviour == CONVERGES


def test_a_resonance_is_not_cancelled_by_a_sinusoid_or_noise() -> None:
    exo = (ONE, ONE, [1])  # a constant into an integrator: k grows
    assert superposed_response(ONE, ONE, [0], *exo, sinusoids=[Sinusoid([1.0], 1.0)]).behaviour == UNBOUNDED
    assert superposed_response(ONE, ONE, [0], *exo, noise=ONE).behaviour == UNBOUNDED
    assert superposed_response(HALF, ONE, [0], *exo, sinusoids=[Sinusoid([1.0], 1.0)], noise=ONE).behaviour == BOUNDED


def test_shared_roots_whose_coefficients_might_cancel_are_undecided() -> None:
    # two sinusoids kick the same unstable mode 2 from different starts: their free responses might cancel
    M = 2.0 * np.eye(1)
    two = [Sinusoid([1.0], 0.5), Sinusoid([1.0], 0.5, start=1)]
    assert superposed_response(M, ONE, [0], sinusoids=two).behaviour == UNDECIDED
    # one alone is exactly unbounded: its free response has the loop's roots
    assert superposed_response(M, ONE, [0], sinusoids=two[:1]).behaviour == UNBOUNDED
    # ... except at -1 when theta = w s + phi is w / 2 (an exact zero of the kick's coefficient)
    jordan = np.array([[-1.0, 1.0], [0.0, -1.0]])
    col = [0.0, 1.0]
    assert superposed_response(jordan, np.eye(2), [0, 0], sinusoids=[Sinusoid(col, 1.0, phase=0.5)]).behaviour == UNDECIDED
    assert superposed_response(jordan, np.eye(2), [0, 0], sinusoids=[Sinusoid(col, 1.0, phase=0.25)]).behaviour == UNBOUNDED


def test_noise_is_unbounded_on_the_circle_and_bounded_inside() -> None:
    assert superposed_response(ROT, np.eye(2), [0, 0], noise=np.array([[1.0], [0.0]])).behaviour == UNBOUNDED
    assert superposed_response(HALF, ONE, [0], noise=ONE).behaviour == BOUNDED
    assert superposed_response(HALF, ONE, [0], noise=np.zeros((1, 1))).behaviour == CONVERGES
    # every initial state: the marginal free loop is bounded, and the noise does not reach it
    M = np.diag([1.0, 0.5])
    assert superposed_response(M, np.eye(2), None, noise=np.array([[0.0], [1.0]])).behaviour == BOUNDED
    assert superposed_response(M, np.eye(2), None, noise=np.array([[1.0], [0.0]])).behaviour == UNBOUNDED


def test_several_phase_classes_are_compared_by_balls() -> None:
    # sin(k/2) and sin(k/2 + 1/4) into a stable loop: the steady state is proved nonzero
    run = superposed_response(HALF, ONE, [0], sinusoids=[Sinusoid([1.0], 0.5), Sinusoid([-1.0], 0.5, phase=0.25)])
    assert run.behaviour == BOUNDED and "steady state at frequency 0.5: bounded" in run.detail
    with pytest.raises(ValueError, match="frequency 0"):
        superposed_response(HALF, ONE, [0], sinusoids=[Sinusoid([1.0], 0.0)])


def test_behaviours_are_an_enum_with_the_json_strings() -> None:
    assert [b.value for b in Behaviour] == ["converges to 0", "bounded", "unbounded", "undecided"]
    assert (CONVERGES, BOUNDED, UNBOUNDED, UNDECIDED) == tuple(Behaviour)
    assert UNBOUNDED == "unbounded" and f"x is {BOUNDED}" == "x is bounded"
    run = response(np.eye(1), np.eye(1), np.eye(1), [1], np.eye(1))
    assert run.behaviour is Behaviour.UNBOUNDED
    assert [r.location for r in run.roots] == [Location.ON] and "(on, x2)" in run.detail


def test_root_locations() -> None:
    M = np.diag([0.5, 2.0, -1.0])
    roots = {round(r.value.real, 6): r.location for r in response(M, np.zeros((3, 1)), np.eye(1), [0], np.eye(3)).roots}
    assert roots == {0.5: Location.INSIDE, 2.0: Location.OUTSIDE, -1.0: Location.ON}


def test_the_modes_cache_answers_as_the_computation_and_stays_bounded(monkeypatch: pytest.MonkeyPatch) -> None:
    """A remembered answer is the computed one, for equal entries only; the cache keeps its size."""
    import verify.longrun as lr

    monkeypatch.setattr(lr, "MODES_CACHE_SIZE", 3)
    monkeypatch.setattr(lr, "_MODES_CACHE", lr.OrderedDict())
    calls = []
    real = lr._decide_modes
    monkeypatch.setattr(lr, "_decide_modes", lambda *a: calls.append(a) or real(*a))
    M = fmpq_mat([[fmpq(1, 2), 1], [0, fmpq(-1, 3)]])
    z, c = fmpq_mat([[0], [1]]), fmpq_mat([[1, 0]])
    first = lr._modes(M, z, c)
    again = lr._modes(fmpq_mat([[fmpq(2, 4), 1], [0, fmpq(-1, 3)]]), fmpq_mat([[0], [1]]), fmpq_mat([[1, 0]]))
    assert again == first == real(M, z, c, 200, calls[0][4]) and len(calls) == 1  # equal entries: remembered
    other = lr._modes(M, fmpq_mat([[1], [0]]), c)
    assert other != first and len(calls) == 2  # a different start: computed
    for k in range(3, 7):
        lr._modes(fmpq_mat([[fmpq(1, k)]]), fmpq_mat([[1]]), fmpq_mat([[1]]))
    assert len(lr._MODES_CACHE) == 3


_ENTRIES = st.sampled_from([0, 0, 1, -1, 2, Fraction(1, 2), Fraction(-1, 3), Fraction(7, 5)])


@given(data=st.data())
def test_the_integer_krylov_basis_spans_the_krylov_space_and_restricts_exactly(data: st.DataObject) -> None:
    """_krylov against the definition: the span of start, M start, ..., M^(n-1) start; _restrict solves M B = B R."""
    from verify.exact import hstack, to_fmpq
    from verify.longrun import _krylov, _restrict

    n = data.draw(st.integers(1, 5))
    k = data.draw(st.integers(1, 3))
    M = fmpq_mat([[to_fmpq(data.draw(_ENTRIES)) for _ in range(n)] for _ in range(n)])
    start = fmpq_mat([[to_fmpq(data.draw(_ENTRIES)) for _ in range(k)] for _ in range(n)])
    powers, V = [], start
    for _ in range(n):
        powers.append(V)
        V = M * V
    reference = hstack(powers)
    basis = _krylov(M, start)
    assert basis.ncols() == reference.rank()
    if basis.ncols():
        assert basis.rank() == basis.ncols() and hstack([reference, basis]).rank() == basis.ncols()
        assert M * basis == basis * _restrict(M, basis)


# ------------------------------------------------------------------ modular proposal, exact check


def _fresh_caches(mp: pytest.MonkeyPatch) -> None:
    import verify.longrun as lr

    for name in ("_MODES_CACHE", "_KRYLOV_CACHE", "_ROOTS_CACHE", "_POLY_CACHE"):
        mp.setattr(lr, name, lr.OrderedDict())


def _decided(Ma: fmpq_mat, Z0: fmpq_mat, Ca: fmpq_mat, primes: tuple[int, ...]) -> tuple[object, int]:
    """``_modes`` with the given primes (none: exact elimination alone), every cache empty."""
    import verify.longrun as lr

    with pytest.MonkeyPatch.context() as mp:
        _fresh_caches(mp)
        mp.setattr(lr, "KRYLOV_PRIMES", primes)
        return lr._modes(Ma, Z0, Ca, 200)


def _rational_matrix(data: st.DataObject, rows: int, cols: int) -> fmpq_mat:
    from verify.exact import to_fmpq

    return fmpq_mat([[to_fmpq(data.draw(_ENTRIES)) for _ in range(cols)] for _ in range(rows)])


@settings(max_examples=60, deadline=None)
@given(data=st.data())
def test_the_modular_path_decides_as_exact_elimination(data: st.DataObject) -> None:
    """Modes and dimension through the modular proposal equal those of exact rational elimination alone."""
    import verify.longrun as lr

    n = data.draw(st.integers(1, 6))
    M = _rational_matrix(data, n, n)
    Z0 = _rational_matrix(data, n, data.draw(st.integers(1, 3)))
    Ca = _rational_matrix(data, data.draw(st.integers(1, 3)), n)
    exact = _decided(M, Z0, Ca, ())
    assert _decided(M, Z0, Ca, lr.KRYLOV_PRIMES) == exact
    assert _decided(M, Z0, Ca, (3, 5, 7)) == exact  # small primes divide minors often: the checks decide



def _annihilates(p: list[fmpq], markov: list[fmpq_mat], n: int) -> bool:
    """Whether ``sum_i p_i Y_(k+i) = 0`` for k < n (then for every k: the Markov parameters
    ``Y_k = C M^k Z0`` of an n x n ``M`` satisfy a recurrence of order n)."""
    for k in range(n):
        total = markov[k] * p[0]
        for i in range(1, len(p)):
            total += markov[k + i] * p[i]
        if any(x != 0 for x in total.entries()):
            return False
    return True


@settings(max_examples=60, deadline=None)
@given(data=st.data())
def test_the_modes_are_the_output_sequence_s_minimal_polynomial_and_hankel_rank(data: st.DataObject) -> None:
    """``_modes`` against the definition, with no Krylov basis: the dimension is the rank of the block
    Hankel matrix of the Markov parameters ``C M^k Z0``, and the roots with their multiplicities are
    those of the monic divisor of least degree of ``minpoly(M)`` that annihilates the sequence."""
    import itertools

    from flint import fmpq_poly

    import verify.longrun as lr
    from verify.exact import block

    n = data.draw(st.integers(1, 5))
    M = _rational_matrix(data, n, n)
    Z0 = _rational_matrix(data, n, data.draw(st.integers(1, 3)))
    Ca = _rational_matrix(data, data.draw(st.integers(1, 3)), n)
    with pytest.MonkeyPatch.context() as mp:
        _fresh_caches(mp)
        modes, dim = lr._modes(M, Z0, Ca)
    markov, V = [], Z0
    for _ in range(2 * n + 1):
        markov.append(Ca * V)
        V = M * V
    assert dim == block([[markov[i + j] for j in range(n)] for i in range(n)]).rank()
    _, factors = M.minpoly().factor()
    monic = [(f / f.coeffs()[-1], e) for f, e in factors]
    divisors = []
    for powers in itertools.product(*(range(e + 1) for _, e in monic)):
        p = fmpq_poly([1])
        for (f, _), k in zip(monic, powers):
            p *= f ** k
        divisors.append((p.degree(), powers, p))
    least = min((d for d in divisors if _annihilates(d[2].coeffs(), markov, n)), key=lambda d: d[0])
    expected = sorted((tuple(str(c) for c in f.coeffs()), k) for (f, _), k in zip(monic, least[1])
                      for _ in range(f.degree() if k else 0))
    assert sorted((m.factor, m.root.multiplicity) for m in modes) == expected

@settings(max_examples=60, deadline=None)
@given(data=st.data(), p=st.sampled_from([2, 3, 4611686018427387847]))
def test_a_modular_krylov_basis_that_passes_is_exact(data: st.DataObject, p: int) -> None:
    """What _krylov_modular returns (for any prime) spans the Krylov space and restricts M exactly."""
    from verify.exact import hstack
    from verify.longrun import _krylov_modular

    n = data.draw(st.integers(1, 5))
    M = _rational_matrix(data, n, n)
    start = _rational_matrix(data, n, data.draw(st.integers(1, 3)))
    powers, V = [], start
    for _ in range(n):
        powers.append(V)
        V = M * V
    reference = hstack(powers)
    found = _krylov_modular(M, start, p)
    if p > 2**32:
        assert found is not None  # a large prime divides none of these small minors
    if found is None:
        return
    basis, R = found
    assert basis.ncols() == reference.rank() == R.nrows() == R.ncols()
    if basis.ncols():
        assert basis.rank() == basis.ncols() and hstack([reference, basis]).rank() == basis.ncols()
        assert M * basis == basis * R


@pytest.mark.parametrize(
    ("M", "start"),
    [
        (fmpq_mat([[1, 0], [0, 3]]), fmpq_mat([[1], [1]])),  # M z = (1, 3) = z mod 2: the chain stops too early
        (fmpq_mat([[1, 0], [0, 1]]), fmpq_mat([[1, 1], [0, 2]])),  # the start columns are dependent mod 2 only
        (fmpq_mat([[0, 1], [1, 0]]), fmpq_mat([[2], [0]])),  # primitive (1, 0), then (0, 1): fine mod 2
    ],
)
def test_a_rank_drop_modulo_the_prime_falls_back_to_exact_elimination(M: fmpq_mat, start: fmpq_mat,
                                                                      monkeypatch: pytest.MonkeyPatch) -> None:
    import verify.longrun as lr

    _fresh_caches(monkeypatch)
    calls = []
    real = lr._krylov_exact
    monkeypatch.setattr(lr, "_krylov_exact", lambda *a: calls.append(a) or real(*a))
    drops = lr._krylov_modular(M, start, 2) is None
    assert drops == (start != fmpq_mat([[2], [0]]))
    monkeypatch.setattr(lr, "KRYLOV_PRIMES", (2,))
    basis, R = lr._krylov_restricted(M, start)
    assert basis.ncols() == 2 and M * basis == basis * R  # every start here reaches the whole plane
    assert len(calls) == (1 if drops else 0)
    if drops:  # another prime after the failing one: no exact elimination needed
        _fresh_caches(monkeypatch)
        monkeypatch.setattr(lr, "KRYLOV_PRIMES", (2, 4611686018427387847))
        basis2, _ = lr._krylov_restricted(M, start)
        assert basis2.ncols() == 2 and len(calls) == 1


def test_the_rank_drop_fallback_decides_the_same_modes() -> None:
    import verify.longrun as lr

    M, z, C = fmpq_mat([[1, 0], [0, 3]]), fmpq_mat([[1], [1]]), fmpq_mat([[1, 1]])
    exact = _decided(M, z, C, ())
    assert _decided(M, z, C, (2,)) == exact == _decided(M, z, C, lr.KRYLOV_PRIMES)
    assert exact[1] == 2 and sorted(round(m.root.value.real) for m in exact[0]) == [1, 3]


def test_the_stage_caches_answer_as_computed_and_cannot_be_changed_through_a_result(monkeypatch: pytest.MonkeyPatch) -> None:
    import verify.longrun as lr

    _fresh_caches(monkeypatch)
    M, z = fmpq_mat([[fmpq(1, 2), 1], [0, fmpq(-1, 3)]]), fmpq_mat([[0], [1]])
    basis = lr._krylov(M, z)
    basis[0, 0] = 99  # the caller's copy
    again = lr._krylov(M, z)
    assert again != basis and again == lr._krylov_certified(M, z)[0]
    assert len(lr._KRYLOV_CACHE) == 1
    monkeypatch.setattr(lr, "STAGE_CACHE_SIZE", 2)
    for k in range(2, 6):
        lr._krylov_restricted(fmpq_mat([[fmpq(1, k)]]), fmpq_mat([[1]]))
    assert len(lr._KRYLOV_CACHE) == 2


def test_the_exact_key_tells_equal_matrices_from_different_ones() -> None:
    from verify.longrun import _matrix_key

    assert _matrix_key(fmpq_mat([[fmpq(2, 4), 1]])) == _matrix_key(fmpq_mat([[fmpq(1, 2), 1]]))
    assert _matrix_key(fmpq_mat([[fmpq(1, 2), 1]])) != _matrix_key(fmpq_mat([[fmpq(1, 2)], [1]]))
    assert _matrix_key(fmpq_mat([[fmpq(1, 3), 1]])) != _matrix_key(fmpq_mat([[fmpq(1, 2), 1]]))
    assert _matrix_key(fmpq_mat([[1, 2]])) != _matrix_key(fmpq_mat([[2, 4]]))


def test_two_minimal_parts_with_one_minimal_polynomial_locate_its_roots_once(monkeypatch: pytest.MonkeyPatch) -> None:
    import verify.longrun as lr

    _fresh_caches(monkeypatch)
    located: list[object] = []
    real = lr._located_modes
    monkeypatch.setattr(lr, "_located_modes", lambda mu, prec: located.append(mu) or real(mu, prec))
    rotation = fmpq_mat([[0, -1], [1, 0]])
    scaled = fmpq_mat([[0, -2], [fmpq(1, 2), 0]])  # another matrix, the same minimal polynomial x^2 + 1
    first = lr._modes(rotation, fmpq_mat([[1], [0]]), fmpq_mat([[1, 0]]))
    second = lr._modes(scaled, fmpq_mat([[1], [0]]), fmpq_mat([[1, 0]]))
    assert first == second and len(located) == 1
    assert sorted(round(m.root.value.imag) for m in first[0]) == [-1, 1]


# ----------------------------------------------------------------- rigorous bounds on sup ||y||

def _float_sup(M: np.ndarray, C: np.ndarray, x0: np.ndarray, steps: int) -> float:
    x, top = x0.astype(float), 0.0
    for _ in range(steps):
        top = max(top, float(np.linalg.norm(C @ x)))
        x = M @ x
    return top


#: A rotation with rational entries (3-4-5): its eigenvalues are exactly on the unit circle.
PYTHAGOREAN = fmpq_mat([[fmpq(3, 5), fmpq(-4, 5)], [fmpq(4, 5), fmpq(3, 5)]])


def test_a_bounded_response_states_a_rigorous_bound() -> None:
    # y(k) = 2 (1/2)^k + rotation: sup is attained; the bound is at least it and not far above
    M = fmpq_mat([[fmpq(1, 2), 0, 0], [0, fmpq(3, 5), fmpq(-4, 5)], [0, fmpq(4, 5), fmpq(3, 5)]])
    run = superposed_response(M, fmpq_mat([[1, 1, 0]]), fmpq_mat([[2], [1], [0]]))
    assert run.behaviour == BOUNDED and run.bound is not None
    assert 3 <= run.bound <= 3 * (1 + 1e-12)  # |2 (1/2)^k + cos(k t)| <= 3, equal at k = 0
    assert run.bound_detail.startswith("sup ||y|| <= 3") and "rigorous" in run.bound_detail
    every = superposed_response(M, fmpq_mat([[1, 1, 0]]), None)
    assert every.behaviour == BOUNDED and every.bound is None and "initial state" in every.bound_detail
    assert superposed_response(M, fmpq_mat([[1, 0, 0]]), fmpq_mat([[2], [1], [0]])).bound is None  # converges: no bound asked


def test_the_bound_covers_a_jordan_chain_inside_the_circle() -> None:
    # (0.9 I + N)^k from e_2: k 0.9^(k-1), peak about 3.9 near k = 9
    M = fmpq_mat([[fmpq(9, 10), 1, 0], [0, fmpq(9, 10), 0], [0, 0, -1]])
    x0 = fmpq_mat([[0], [1], [1]])
    run = superposed_response(M, fmpq_mat([[1, 0, 1]]), x0)
    assert run.behaviour == BOUNDED and run.bound is not None
    Mf = np.array([[0.9, 1, 0], [0, 0.9, 0], [0, 0, -1]])
    assert run.bound >= _float_sup(Mf, np.array([[1.0, 0, 1]]), np.array([0.0, 1, 1]), 400)


@st.composite
def bounded_systems(draw: st.DrawFn) -> tuple[fmpq_mat, fmpq_mat, fmpq_mat]:
    """A rotation and a triangular part inside the circle (repeated diagonals: Jordan chains), mixed by an
    integer change of basis; an integer output and start."""
    size = draw(st.integers(1, 3))
    diag = draw(st.lists(st.sampled_from([fmpq(0), fmpq(1, 2), fmpq(-4, 5), fmpq(9, 10)]), min_size=size, max_size=size))
    n = size + 2
    M = fmpq_mat(n, n)
    for i in range(2):
        for j in range(2):
            M[i, j] = PYTHAGOREAN[i, j]
    for i in range(size):
        M[2 + i, 2 + i] = diag[i]
        for j in range(i + 1, size):
            M[2 + i, 2 + j] = draw(st.integers(-2, 2))
    T = fmpq_mat(n, n)
    for i in range(n):
        T[i, i] = 1
        for j in range(i + 1, n):
            T[i, j] = draw(st.integers(-1, 1))
    ints = st.integers(-3, 3)
    C = fmpq_mat([[draw(ints) for _ in range(n)] for _ in range(draw(st.integers(1, 2)))])
    x0 = fmpq_mat([[draw(ints)] for _ in range(n)])
    return T * M * T.inv(), C, x0


@given(bounded_systems())
def test_the_bound_is_at_least_every_value_of_a_bounded_output(system: tuple[fmpq_mat, fmpq_mat, fmpq_mat]) -> None:
    M, C, x0 = system
    run = superposed_response(M, C, x0)
    if run.behaviour != BOUNDED:
        return
    assert run.bound is not None, run.bound_detail
    Mf, Cf, xf = (np.array([[float(v) for v in row] for row in X.tolist()]) for X in (M, C, x0))
    assert run.bound >= _float_sup(Mf, Cf, xf[:, 0], 600) * (1 - 1e-9)


def test_sinusoid_and_bounded_input_bounds_cover_their_responses() -> None:
    # a sinusoid near the rotation's angle atan2(4, 3): a large but finite steady state
    omega = Fraction(927295218, 10**9)  # within 1e-9 of 0.9272952180016122
    M, C, b = PYTHAGOREAN, fmpq_mat([[1, 0]]), fmpq_mat([[0], [1]])
    run = superposed_response(M, C, fmpq_mat(2, 1), sinusoids=[Sinusoid(b, omega, Fraction(1, 3), start=2)])
    assert run.behaviour == BOUNDED and run.bound is not None
    Mf = np.array([[0.6, -0.8], [0.8, 0.6]])
    x, top = np.zeros(2), 0.0
    for k in range(20000):
        top = max(top, abs(x[0]))
        x = Mf @ x + (np.sin(float(omega) * k + 1 / 3) if k >= 2 else 0.0) * np.array([0.0, 1.0])
    assert run.bound >= top and run.bound > 1e8  # 1 / |exp(i omega) - lambda| is about 1e9
    stable = fmpq_mat([[fmpq(1, 2), fmpq(1, 4)], [0, fmpq(-1, 3)]])
    noisy = superposed_response(stable, fmpq_mat([[1, 1]]), fmpq_mat(2, 1), noise=fmpq_mat([[1], [2]]))
    assert noisy.behaviour == BOUNDED and noisy.bound is not None
    rng = np.random.default_rng(0)
    Sf, x, top = np.array([[0.5, 0.25], [0, -1 / 3]]), np.zeros(2), 0.0
    for _ in range(5000):
        top = max(top, abs(x.sum()))
        x = Sf @ x + rng.choice([-1.0, 1.0]) * np.array([1.0, 2.0])
    assert noisy.bound >= top


def test_modal_sup_refuses_what_it_cannot_bound() -> None:
    growing = superposed_response(fmpq_mat([[1, 1], [0, 1]]), fmpq_mat([[1, 0]]), fmpq_mat([[0], [1]]))
    assert growing.behaviour == UNBOUNDED and growing.bound is None
    on_circle = superposed_response(PYTHAGOREAN, fmpq_mat([[1, 0]]), fmpq_mat(2, 1), noise=fmpq_mat([[1], [0]]))
    assert on_circle.behaviour == UNBOUNDED and on_circle.bound is None  # a random walk on the circle


def test_a_sinusoid_is_decided_exactly_however_small_its_gain() -> None:
    tiny = sinusoid_response(fmpq_mat([[fmpq(1, 2)]]), fmpq_mat([[fmpq(1, 10**20)]]), fmpq_mat([[1]]), Fraction(1, 3))
    assert tiny.behaviour == BOUNDED  # its gain is about 1e-20: a float threshold would not tell
    unseen = sinusoid_response(fmpq_mat([[fmpq(1, 2), 0], [0, fmpq(1, 3)]]), fmpq_mat([[1], [0]]), fmpq_mat([[0, 1]]), 1.0)
    assert unseen.behaviour == CONVERGES


@pytest.mark.parametrize(("r", "j"), [(fmpq(9, 10), 1), (fmpq(99, 100), 2), (fmpq(1, 2), 3), (fmpq(0), 4), (fmpq(3, 4), 4)])
def test_the_peak_of_a_jordan_chain_term_is_bounded_tightly(r: fmpq, j: int) -> None:
    peak = max(comb(k, j) * float(r) ** (k - j) for k in range(j, 5000))
    bound = float(_chain_peak(arb(r).upper(), j).upper())
    assert peak * (1 - 1e-12) <= bound <= peak * (1 + 1e-9)


def test_a_loose_modal_bound_is_tightened_by_its_first_steps() -> None:
    # two nearby chains whose modal coefficients nearly cancel; plus a unit mode
    M = fmpq_mat([[fmpq(7, 10), 1, 0, 0], [0, fmpq(7, 10), 0, 0], [0, 0, fmpq(71, 100), 0], [0, 0, 0, -1]])
    C, x0 = fmpq_mat([[1, 0, -1, 1]]), fmpq_mat([[0], [1], [1], [fmpq(1, 10)]])
    run = superposed_response(M, C, x0)
    Mf = np.array([[0.7, 1, 0, 0], [0, 0.7, 0, 0], [0, 0, 0.71, 0], [0, 0, 0, -1]])
    sup = _float_sup(Mf, np.array([[1.0, 0, -1, 1]]), np.array([0.0, 1, 1, 0.1]), 2000)
    assert run.behaviour == BOUNDED and run.bound is not None
    assert sup * (1 - 1e-9) <= run.bound <= sup * 1.01, run.bound_detail
    assert "steps in balls" in run.bound_detail
