"""verify.modes: ``A - s BK``, and any affine pencil ``M0 + lambda M1``, Schur over a whole box, certified or refuted rigorously."""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest
from flint import fmpq_mat
from hypothesis import given, settings
from hypothesis import strategies as st

from verify.enclosure import CircleArc, Disc
from verify.exact import to_float, to_fmpq, to_fmpq_mat
from verify.modes import Pencil, _schur_cohn, mode_schur, pencil_schur
from verify.spectrum import Mode

ONE = fmpq_mat([[1]])


def _box(re: Fraction, im: Fraction, half: Fraction) -> Mode:
    return Mode(re - half, re + half, im - half, im + half, 1, None, (0,))


def _radius(A: np.ndarray, BK: np.ndarray, s: complex) -> float:
    return float(np.max(np.abs(np.linalg.eigvals(A - s * BK))))


@pytest.mark.parametrize(
    ("re", "im", "certified", "refuted"),
    [
        (Fraction(1, 2), Fraction(0), True, False),  # |1 - s| <= 0.5 + 0.01 on the box
        (Fraction(1), Fraction(9, 10), True, False),  # |1 - s| <= 0.92
        (Fraction(5, 2), Fraction(0), False, True),  # |1 - s| >= 1.49
        (Fraction(2), Fraction(0), False, False),  # the box straddles |1 - s| = 1
    ],
)
def test_integrator_known_answers(re: Fraction, im: Fraction, certified: bool, refuted: bool) -> None:
    """``A = B K = 1``: ``A - s BK = 1 - s`` is Schur iff ``|1 - s| < 1`` (c = 1)."""
    check = mode_schur(ONE, ONE, Fraction(1), _box(re, im, Fraction(1, 100)))
    assert (check.certified, check.refuted) == (certified, refuted), check.method
    if certified or refuted:
        assert check.radius_lower <= abs(1 - complex(re, im)) <= check.radius_upper


def test_exact_mode_goes_to_the_kernel() -> None:
    mode = Mode(Fraction(1, 2), Fraction(1, 2), Fraction(0), Fraction(0), 2, Fraction(1, 2), (1, 2))
    A = fmpq_mat([[1, 1], [0, 1]])
    BK = fmpq_mat([[1, 0], [0, 1]])
    check = mode_schur(A, BK, Fraction(3, 2), mode)  # A - 3/4 I: a Jordan block at 1/4
    assert check.certified and not check.refuted and check.method.startswith("exact mode")
    assert check.radius_lower <= 0.25 <= check.radius_upper
    assert mode_schur(A, BK, Fraction(-1), mode).refuted  # A + 1/2 I: radius 3/2


def test_coupling_gain_scales_the_box() -> None:
    box = _box(Fraction(1, 2), Fraction(0), Fraction(1, 100))
    assert mode_schur(ONE, ONE, Fraction(2), box).certified  # s near 1
    assert mode_schur(ONE, ONE, Fraction(5), box).refuted  # s near 5/2


def test_repeated_eigenvalues_are_certified_by_the_vertex_certificate() -> None:
    """A Jordan block on every ``s``: the balls of ``acb_mat.eig`` cannot isolate it."""
    A = to_fmpq_mat([[Fraction(1, 2), 1], [0, Fraction(1, 2)]])
    BK = fmpq_mat([[1, 0], [0, 1]])
    check = mode_schur(A, BK, Fraction(1), _box(Fraction(1, 10), Fraction(1, 20), Fraction(1, 100)))
    assert check.certified and check.method == "vertex Lyapunov certificate (exact)"
    assert check.radius_upper == 1.0 - 1e-12


def test_a_near_unit_radius_is_never_certified() -> None:
    """Within the kernel's margin of the circle: ``|1 - s| = 1 - 2**-50`` at a one-point box."""
    s = 2 ** -50
    check = mode_schur(ONE, ONE, Fraction(1), Mode(Fraction(s), Fraction(s), Fraction(0), Fraction(0), 1, None, (0,)))
    assert not check.certified and not check.refuted


entries = st.fractions(min_value=-2, max_value=2, max_denominator=8)


@given(a=st.lists(entries, min_size=4, max_size=4), k=st.lists(entries, min_size=4, max_size=4),
       re=st.fractions(0, 2, max_denominator=16), im=st.fractions(-1, 1, max_denominator=16))
def test_decisions_hold_at_every_corner_and_the_centre(a: list[Fraction], k: list[Fraction],
                                                       re: Fraction, im: Fraction) -> None:
    A, BK = to_fmpq_mat([a[:2], a[2:]]), to_fmpq_mat([k[:2], k[2:]])
    box = _box(re, im, Fraction(1, 64))
    check = mode_schur(A, BK, Fraction(1), box)
    assert not (check.certified and check.refuted)
    Af, BKf = to_float(A), to_float(BK)
    points = [complex(r, i) for r, i in box.vertices()] + [box.center]
    radii = [_radius(Af, BKf, complex(float(z.real), float(z.imag))) for z in points]
    if check.certified:
        assert max(radii) < 1 + 1e-9
    if check.refuted:
        assert min(radii) > 1 - 1e-9


def _disc_mode(centre: Fraction, radius: Fraction, re_max: Fraction | None = None) -> Mode:
    disc = Disc(centre, radius, re_max)
    hi = centre + radius if re_max is None else re_max
    return Mode(centre - radius, hi, -radius, radius, 5, None, (0,), disc)


def test_a_disc_is_certified_from_its_boundary_where_its_box_is_not() -> None:
    """``1 - s`` on ``|s - 1| <= 9/10``: Schur on the disc, not on its box (corners at 0.9 sqrt 2)."""
    check = mode_schur(ONE, ONE, Fraction(1), _disc_mode(Fraction(1), Fraction(9, 10)))
    assert check.certified and "boundary" in check.method and check.pieces >= 16
    assert 0.9 <= check.radius_upper < 1
    touching = mode_schur(ONE, ONE, Fraction(1), _disc_mode(Fraction(1), Fraction(1)))
    assert not touching.certified and not touching.refuted  # reaches |1 - s| = 1: never certified, never refuted


def test_a_cut_disc_is_certified_on_its_arc_and_its_cut() -> None:
    """``|s - 1.3| <= 0.8`` reaches ``|1 - s| = 1.1``; cut at ``Re s <= 1.6`` its farthest
    points from 1 are the cut's corners ``1.6 +- 0.742j``, at ``|1 - s| = 0.954``, while the
    corner ``1.6 + 0.8j`` of its box is at exactly 1."""
    assert not mode_schur(ONE, ONE, Fraction(1), _disc_mode(Fraction(13, 10), Fraction(4, 5))).certified
    cut = mode_schur(ONE, ONE, Fraction(1), _disc_mode(Fraction(13, 10), Fraction(4, 5), Fraction(8, 5)))
    assert cut.certified and "Re lambda <= 1.6" in cut.method
    assert 0.954 <= cut.radius_upper < 1


def test_arcs_are_certified_and_refuted_with_a_witness_eigenvalue() -> None:
    """The cycle's eigenvalues (1 - w^j) / 2, j = 1..99: ``1 - c lambda`` for c = 1 has
    modulus |1 + w^j| / 2 < 1; for c = 5/2 the eigenvalue 1 (j = 50) gives 3/2."""
    arc = CircleArc(Fraction(1, 2), Fraction(1, 2), 100, 1, 99)
    box = arc.box()
    mode = Mode(box.re_lo, box.re_hi, box.im_lo, box.im_hi, 99, None, (0,), arc)
    assert mode_schur(ONE, ONE, Fraction(1), mode).certified
    check = mode_schur(ONE, ONE, Fraction(5, 2), mode)
    assert check.refuted and check.witness is not None and check.witness.count >= 1
    assert check.radius_lower > 1
    w = check.witness.shape
    values = [0.5 - 0.5 * np.exp(2j * np.pi * j / 100) for j in range(w.first, w.last + 1)]
    assert all(abs(1 - 2.5 * z) > 1 for z in values)  # every eigenvalue of the witness is outside


@given(a=st.lists(entries, min_size=9, max_size=9), r=st.fractions(1, 3, max_denominator=8))
def test_schur_cohn_agrees_with_the_eigenvalues(a: list[Fraction], r: Fraction) -> None:
    from flint import acb_mat

    M = to_fmpq_mat([a[:3], a[3:6], a[6:]])
    radius = float(np.max(np.abs(np.linalg.eigvals(to_float(M)))))
    inside = _schur_cohn(acb_mat(M), r)
    if inside:
        assert radius < float(r) + 1e-9
    if radius < float(r) - 1e-6:
        assert inside  # decided whenever the balls are narrow: exact data, 53 bits


def test_schur_cohn_certifies_a_jordan_block() -> None:
    from flint import acb_mat

    jordan = to_fmpq_mat([[Fraction(1, 2), 1], [0, Fraction(1, 2)]])
    assert _schur_cohn(acb_mat(jordan), Fraction(6, 10)) and not _schur_cohn(acb_mat(jordan), Fraction(1, 2))


def _rho(pencil: Pencil, z: complex) -> float:
    M0, M1 = pencil.floats()
    return float(np.max(np.abs(np.linalg.eigvals(M0 + z * M1))))


@settings(max_examples=30, deadline=None)
@given(a=st.lists(entries, min_size=4, max_size=4), k=st.lists(entries, min_size=4, max_size=4),
       re=st.fractions(0, 2, max_denominator=16), im=st.fractions(-1, 1, max_denominator=16))
def test_mode_schur_is_the_laplacian_pencil(a: list[Fraction], k: list[Fraction], re: Fraction, im: Fraction) -> None:
    """``mode_schur(A, BK, c)`` and ``pencil_schur`` on ``M0 = A``, ``M1 = -c BK`` decide alike."""
    A, BK, c = to_fmpq_mat([a[:2], a[2:]]), to_fmpq_mat([k[:2], k[2:]]), Fraction(3, 2)
    box = _box(re, im, Fraction(1, 64))
    one = mode_schur(A, BK, c, box)
    other = pencil_schur(Pencil(A, -to_fmpq(c) * BK, "A - c[lambda]BK", "A - c lambda B K"), box)
    assert (one.certified, one.refuted, one.method) == (other.certified, other.refuted, other.method)
    assert Pencil.laplacian_mode(A, BK, c).at(re) == A - to_fmpq(c * re) * BK


@settings(max_examples=30, deadline=None)
@given(m0=st.lists(entries, min_size=9, max_size=9), m1=st.lists(entries, min_size=9, max_size=9),
       re=st.fractions(0, 2, max_denominator=16), im=st.fractions(-1, 1, max_denominator=16), exact=st.booleans())
def test_a_general_pencil_is_decided_as_its_floats_say(m0: list[Fraction], m1: list[Fraction], re: Fraction,
                                                       im: Fraction, exact: bool) -> None:
    """3 x 3 pencils with a full ``M1`` (not of the form ``-c BK``): a certified box is Schur at its
    corners and centre in floats, a refuted one is not; an exact mode decides ``M0 + lambda M1`` itself."""
    pencil = Pencil(to_fmpq_mat([m0[:3], m0[3:6], m0[6:]]), to_fmpq(Fraction(1, 2)) * to_fmpq_mat([m1[:3], m1[3:6], m1[6:]]))
    box = Mode(re, re, Fraction(0), Fraction(0), 1, re, (0,)) if exact else _box(re, im, Fraction(1, 64))
    check = pencil_schur(pencil, box)
    assert not (check.certified and check.refuted)
    radii = [_rho(pencil, complex(float(r), float(i))) for r, i in box.vertices()] + [_rho(pencil, box.center)]
    if check.certified:
        assert max(radii) < 1 + 1e-9
    if check.refuted:
        assert min(radii) > 1 - 1e-9
    if exact and abs(radii[0] - 1) > 1e-6:
        assert check.certified == (radii[0] < 1) and check.refuted == (radii[0] > 1)  # exact data: decided


def test_a_disc_of_a_resilient_block_is_certified_by_subharmonicity() -> None:
    """``R(lambda) = [[a - lambda k, -1], [theta lambda k, theta]]`` (n = m = 1) on the disc
    ``|lambda - 1/2| <= 2/5``: certified from the boundary, and Schur at interior points in floats."""
    a, k, theta = Fraction(1), Fraction(1), Fraction(1, 5)
    pencil = Pencil(to_fmpq_mat([[a, -1], [0, theta]]), to_fmpq_mat([[-k, 0], [theta * k, 0]]))
    check = pencil_schur(pencil, _disc_mode(Fraction(1, 2), Fraction(2, 5)))
    assert check.certified and "subharmonic" in check.method, check.method
    inner = [0.5 + r * np.exp(1j * t) for r in (0, 0.1, 0.2, 0.3, 0.39) for t in np.linspace(0, 2 * np.pi, 13)]
    assert max(_rho(pencil, z) for z in inner) <= check.radius_upper
    zero = pencil_schur(pencil, Mode(Fraction(0), Fraction(0), Fraction(0), Fraction(0), 1, Fraction(0), (0,)))
    assert not zero.certified and not zero.refuted  # lambda = 0: [[1, -1], [0, 1/5]] has the eigenvalue 1
