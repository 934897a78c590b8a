"""Certified regions of c (exact intervals) and of (c, theta) (boxes): closed forms, irrational endpoints,
float spectral radii away from the boundaries."""

from __future__ import annotations

from fractions import Fraction as Fr
from typing import Any

import numpy as np
import pytest
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st

from sim import Case
from verify import Status
from verify.interval_region import (
    CRegion,
    RegionError,
    _simplest_between,
    box_region,
    c_region,
    certify_region,
    mode_factors,
)
from verify.spectrum import nonzero_eigenvalues
from verify.systems import design_values, loop_laplacian

OSCILLATOR = {"agents": {"model": "oscillator"}, "graph": {"edges": [[2, 1], [2, 3], [3, 4], [4, 5]]},
              "gain": {"Q": "identity", "R": "identity", "c": 1}}


def scalar(a: Fr, k: Fr, edges: list[list[int]] | None = None, theta: Fr | None = None) -> Case:
    spec: dict[str, Any] = {"agents": {"A": [[a]], "B": [[1]]}, "graph": {"edges": edges or [[1, 2]]},
                            "gain": {"K": [[k]], "c": 1}}
    if theta is not None:
        spec["compensator"] = {"theta": theta}
    return Case.from_dict(spec)


def oscillator(theta: Fr | None = Fr(3, 10)) -> Case:
    spec = dict(OSCILLATOR)
    if theta is not None:
        spec["compensator"] = {"theta": theta}
    return Case.from_dict(spec)


def _rho(case: Case, c: float, resilient: bool, zero: bool = False) -> float:
    """The float spectral radius of every mode block at c (the reference the exact region must agree with)."""
    v = design_values(case.design)
    A, B, K = (np.array([[float(x) for x in row] for row in M.tolist()]) for M in (v.A, v.B, v.K))
    lams = list(nonzero_eigenvalues(case.graph)) + ([0.0] if zero else [])
    worst = 0.0
    for lam in lams:
        top = A - c * lam * B @ K
        if resilient:
            th = float(v.theta)
            top = np.block([[top, -B], [th * c * lam * K, th * np.eye(B.shape[1])]])
        worst = max(worst, float(np.max(np.abs(np.linalg.eigvals(top)))))
    return worst


def _inside(region: CRegion, c: Fr) -> Status:
    for piece in region.pieces:
        if piece.is_point and piece.low.low <= c <= piece.low.high:
            return piece.status
        if not piece.is_point and piece.low.high < c < piece.high.low:
            return piece.status
    return Status.INCONCLUSIVE  # inside an isolating interval: too close to a boundary to compare


@settings(max_examples=30, deadline=None)
@given(a=st.fractions(Fr(-3, 2), Fr(3, 2), max_denominator=20), k=st.sampled_from([Fr(1, 2), Fr(1), Fr(3)]))
def test_scalar_closed_form(a: Fr, k: Fr) -> None:
    # A = a, B = 1, K = k, lambda = 1/2: Schur iff c k / 2 in (a - 1, a + 1)
    low, high = Fr(-20), Fr(20)
    region = c_region(scalar(a, k), low, high, resilient=False)
    runs = region.stable_runs()
    assert len(runs) == 1
    lo, lo_in, hi, hi_in = runs[0]
    assert (lo.exact, hi.exact) == (2 * (a - 1) / k, 2 * (a + 1) / k)
    assert not lo_in and not hi_in  # an eigenvalue exactly on the circle at both ends
    assert region.endpoints == "exact"


def test_the_window_clips_and_its_ends_are_decided_exactly() -> None:
    region = c_region(scalar(Fr(1, 2), Fr(1)), Fr(0), Fr(1), resilient=False)
    assert [p.status for p in region.pieces] == [Status.PROVED] * 3
    assert region.describe() == "c in [0, 1]"


def test_an_irrational_endpoint_is_the_quadratic_root() -> None:
    # A = 0, B = I, K = [[1, 1], [-1, 1]] (eigenvalues 1 +- i), lambda = 1/2: Schur iff |c| |1 +- i| / 2 < 1,
    # i.e. c in (-sqrt 2, sqrt 2): both ends irrational roots of c^2 - 2, never rational
    case = Case.from_dict({"agents": {"A": [[0, 0], [0, 0]], "B": [[1, 0], [0, 1]]}, "graph": {"edges": [[1, 2]]},
                           "gain": {"K": [[1, 1], [-1, 1]], "c": 1}})
    region = c_region(case, Fr(-10), Fr(10), resilient=False)
    (lo, lo_in, hi, hi_in), = region.stable_runs()
    assert lo.exact is None and hi.exact is None and not lo_in and not hi_in
    for end, root in ((lo, -sp.sqrt(2)), (hi, sp.sqrt(2))):
        assert sp.Rational(end.low.numerator, end.low.denominator) < root < sp.Rational(end.high.numerator, end.high.denominator)
        assert end.high - end.low <= Fr(20, 10**12)
        assert sp.expand(sp.sympify(end.polynomial) - (sp.Symbol("c") ** 2 - 2)) == 0
    point = next(p for p in region.pieces if p.is_point and p.low is hi)
    assert point.status is Status.REFUTED  # beside the unstable interval: rho = 1 there by continuity


def test_complex_eigenvalues_by_the_resultant() -> None:
    # a directed 3-cycle: Lhat's eigenvalues 0 and (1 - w)/2, (1 - w^2)/2 (w a cube root of unity), an
    # irreducible quadratic: |a - c k lambda| < 1 decided by Res_lambda, with algebraic endpoints
    case = scalar(Fr(1, 2), Fr(1), edges=[[1, 2], [2, 3], [3, 1]])
    assert [f.degree for f in mode_factors(loop_laplacian(case))] == [1, 2]
    region = c_region(case, Fr(-4), Fr(4), resilient=False)
    (lo, _, hi, _), = region.stable_runs()
    # |1/2 - c (3 - i sqrt 3)/4|^2 = 1: 3 c^2 / 4 - 3 c / 4 + 1/4 = 1, c = (1 +- sqrt 5) / 2
    assert float(lo) == pytest.approx((1 - 5**0.5) / 2, abs=1e-11)
    assert float(hi) == pytest.approx((1 + 5**0.5) / 2, abs=1e-11)


@pytest.mark.parametrize(("case", "resilient"), [(oscillator(None), False), (oscillator(), True),
                                                 (scalar(Fr(1, 2), Fr(1), edges=[[1, 2], [2, 3], [3, 1]]), False)])
def test_points_agree_with_float_spectral_radii_away_from_the_boundary(case: Case, resilient: bool) -> None:
    region = c_region(case, Fr(-3), Fr(9), resilient=resilient, zero_mode=False)
    checked = 0
    for c in np.linspace(-3, 9, 241):
        rho = _rho(case, float(c), resilient)
        if abs(rho - 1) < 1e-6:
            continue
        status = _inside(region, Fr(float(c)))
        if status is not Status.INCONCLUSIVE:
            assert status is (Status.PROVED if rho < 1 else Status.REFUTED), c
            checked += 1
    assert checked > 200


def test_the_zero_mode_of_a_leaderless_oscillator_refutes_every_c() -> None:
    region = c_region(oscillator(), Fr(0), Fr(10), resilient=True)
    assert [p.status for p in region.pieces] == [Status.REFUTED]
    assert "A's eigenvalues" in region.detail
    assert region.describe() == "no c in the window"


def test_the_resilient_scalar_loop_has_its_closed_form() -> None:
    # R = [[a - t, -1], [theta t, theta]], t = c k lambda: det = s^2 - (a - t + theta) s + theta a;
    # with theta a in (-1, 1): Schur iff |a - t + theta| < 1 + theta a
    a, theta = Fr(1, 2), Fr(1, 2)
    region = c_region(scalar(a, Fr(1), theta=theta), Fr(-10), Fr(10), resilient=True, zero_mode=False)
    (lo, _, hi, _), = region.stable_runs()
    t_lo, t_hi = a + theta - (1 + theta * a), a + theta + (1 + theta * a)
    assert (lo.exact, hi.exact) == (2 * t_lo, 2 * t_hi)


@settings(max_examples=30, deadline=None)
@given(st.fractions(-5, 5), st.fractions(Fr(1, 10**6), 3))
def test_a_simple_rational_lies_strictly_between(low: Fr, width: Fr) -> None:
    x = _simplest_between(low, low + width)
    assert low < x < low + width


def test_boxes_agree_with_float_spectral_radii() -> None:
    case = oscillator()
    region = box_region(case, (Fr(0), Fr(8)), (Fr(0), Fr(1)), tolerance=Fr(5, 100), zero_mode=False)
    assert region.reached and region.share(Status.INCONCLUSIVE) <= 0.05
    assert region.share(Status.PROVED) > 0.2 and region.share(Status.REFUTED) > 0.5
    total = sum(float(b.area) for b in region.boxes)
    assert total == pytest.approx(8.0)
    v = design_values(case.design)
    A, B, K = (np.array([[float(x) for x in row] for row in M.tolist()]) for M in (v.A, v.B, v.K))
    for b in region.boxes[::7]:
        for c, th in ((b.c_low, b.theta_low), (b.c_high, b.theta_high), ((b.c_low + b.c_high) / 2, b.theta_high)):
            M = np.block([[A - float(c) / 2 * B @ K, -B], [float(th) * float(c) / 2 * K, float(th) * np.eye(1)]])
            rho = float(np.max(np.abs(np.linalg.eigvals(M))))
            if b.status is Status.PROVED:
                assert rho < 1 + 1e-12
            elif b.status is Status.REFUTED:
                assert rho > 1 - 1e-12


def test_the_box_region_at_theta_agrees_with_the_exact_interval() -> None:
    case = oscillator()
    exact = c_region(case, Fr(0), Fr(8), resilient=True, zero_mode=False)
    (_, _, hi, _), = exact.stable_runs()
    boxes = box_region(case, (Fr(0), Fr(8)), (Fr(1, 4), Fr(7, 20)), tolerance=Fr(2, 100), zero_mode=False)
    for b in boxes.boxes:
        if b.theta_low <= Fr(3, 10) <= b.theta_high:
            if b.status is Status.PROVED:
                assert b.c_high <= hi.high
            elif b.status is Status.REFUTED:
                assert b.c_low >= hi.low or b.c_high <= 0


def test_a_zero_mode_on_the_circle_refutes_every_box_exactly() -> None:
    region = box_region(oscillator(), (Fr(0), Fr(8)), (Fr(0), Fr(1)))
    assert [b.status for b in region.boxes] == [Status.REFUTED] and region.reached


def test_certify_region_names_each_region_and_refuses_a_theta_window_without_a_compensator() -> None:
    report = certify_region(oscillator(), (Fr(0), Fr(8)))
    assert [r.check for r in report.regions] == ["consensus", "compensator", "compensator-disagreement"]
    doc = report.to_json()
    assert all("status" in p and "low" in p["c"] and "high" in p["c"] for r in doc["regions"] for p in r["intervals"])
    with pytest.raises(RegionError, match="compensator"):
        certify_region(oscillator(None), (Fr(0), Fr(8)), (Fr(0), Fr(1)))
    with pytest.raises(RegionError, match="low < high"):
        c_region(oscillator(), Fr(1), Fr(1), resilient=False)


@pytest.mark.parametrize("resilient", [False, True])
def test_past_the_exact_limit_balls_enclose_the_exact_endpoints(resilient: bool, monkeypatch: pytest.MonkeyPatch) -> None:
    import verify.interval_region as ir

    case = Case.from_dict({**OSCILLATOR, "graph": {"name": "cycle:5"}, "compensator": {"theta": Fr(3, 10)}})
    exact = c_region(case, Fr(0), Fr(4), resilient=resilient, zero_mode=False)
    (lo, _, hi, _), = exact.stable_runs()
    monkeypatch.setattr(ir, "MAX_REGION_AGENTS", 2)
    balls = c_region(case, Fr(0), Fr(4), resilient=resilient, zero_mode=False)
    assert balls.endpoints.startswith("enclosed") and "MAX_REGION_AGENTS" in balls.detail
    undecided = Fr(0)
    for piece in balls.pieces:
        a, b = piece.low.exact, piece.high.exact
        if piece.status is Status.PROVED:
            assert lo.high <= a and b <= hi.low
        elif piece.status is Status.REFUTED:
            assert b <= lo.low or a >= hi.high
        else:
            undecided += b - a
    assert undecided <= Fr(4, 100)  # the cycle's arcs enclose its eigenvalues in boxes ~1e-3 wide
    assert sum(p.high.exact - p.low.exact for p in balls.pieces) == 4


@settings(max_examples=20, deadline=None)
@given(A=st.lists(st.sampled_from([Fr(-1), Fr(-1, 2), Fr(0), Fr(1, 2), Fr(1)]), min_size=4, max_size=4),
       K=st.lists(st.sampled_from([Fr(-1), Fr(1, 4), Fr(1, 2), Fr(1), Fr(2)]), min_size=2, max_size=2),
       edges=st.sampled_from([[[1, 2]], [[1, 2], [2, 3]], [[1, 2], [2, 3], [3, 1]], [[1, 2], [1, 3], [2, 3]]]),
       theta=st.sampled_from([None, Fr(1, 5), Fr(3, 5)]))
def test_drawn_designs_agree_with_float_spectral_radii(A: list[Fr], K: list[Fr], edges: list[list[int]],
                                                      theta: Fr | None) -> None:
    spec: dict[str, Any] = {"agents": {"A": [A[:2], A[2:]], "B": [[0], [1]]}, "graph": {"edges": edges},
                            "gain": {"K": [K], "c": 1}}
    if theta is not None:
        spec["compensator"] = {"theta": theta}
    case = Case.from_dict(spec)
    region = c_region(case, Fr(-4), Fr(4), resilient=theta is not None, zero_mode=False)
    assert region.endpoints == "exact"
    for c in np.linspace(-4, 4, 81):
        rho = _rho(case, float(c), theta is not None)
        status = _inside(region, Fr(float(c)))
        if abs(rho - 1) > 1e-6 and status is not Status.INCONCLUSIVE:
            assert status is (Status.PROVED if rho < 1 else Status.REFUTED), (c, rho)


@settings(max_examples=30, deadline=None)
@given(u=st.fractions(0, 1), v=st.fractions(0, 1), lam=st.sampled_from([Fr(1, 2), Fr(2, 3), Fr(3, 2)]))
def test_mode_polynomial_balls_hold_the_exact_coefficients_at_every_point_of_the_box(u: Fr, v: Fr, lam: Fr) -> None:
    from flint import ctx, fmpq

    from verify.interval_region import mode_polynomial_in_box, resilient_block

    values = design_values(oscillator().design)
    poly = mode_polynomial_in_box(values, lam, resilient=True)
    c_box, t_box = (Fr(1), Fr(5, 4)), (Fr(1, 5), Fr(1, 4))
    c, theta = c_box[0] + u * (c_box[1] - c_box[0]), t_box[0] + v * (t_box[1] - t_box[0])
    exact = resilient_block(values, lam * c, theta).charpoly().coeffs()
    with ctx.workprec(64):
        balls = poly.balls(c_box, t_box).coeffs()
    assert len(balls) == len(exact)
    for ball, x in zip(balls, exact):
        assert ball.contains(fmpq(x))
    assert max(float(b.rad()) for b in balls) < 1  # not a trivial enclosure


@pytest.mark.parametrize(("diagonal", "expected"), [((Fr(1, 2), Fr(1, 5)), Status.PROVED),
                                                    ((Fr(1, 2), Fr(2)), Status.REFUTED),
                                                    ((Fr(1, 2), Fr(1)), Status.INCONCLUSIVE)])
def test_gershgorin_discs_after_the_float_eigenvectors(diagonal: tuple[Fr, Fr], expected: Status) -> None:
    from flint import acb_mat, ctx, fmpq_mat

    from verify.interval_region import _gershgorin
    from verify.kernel import to_fmpq_mat

    T = fmpq_mat([[1, 1], [0, 1]])
    M = T * to_fmpq_mat([[diagonal[0], 0], [0, diagonal[1]]]) * T.inv()  # not diagonal, the same eigenvalues
    with ctx.workprec(64):
        assert _gershgorin(acb_mat(M)) is expected


def test_the_designs_margin_is_a_certified_lower_bound_on_its_distance_to_the_boundary() -> None:
    """A = 1/2, K = 1, lambda = 1/2 (path 1 -> 2): Schur for |1/2 - c/2| < 1, c in (-1, 3); the design's c = 1 is
    at least 1 - 0 from the window end kept inside, and 2 (exactly 3 - 1) from the upper end."""
    case = scalar(Fr(1, 2), Fr(1))
    report = certify_region(case, (Fr(0), Fr(5)))
    consensus = report.regions[0]
    margin = report.margin(consensus)
    assert margin.inside and margin.c == 1
    assert margin.at_window_edge == (True, False)  # [0, 3): 0 is the window's end, inside the region
    assert margin.above is not None and margin.above <= 2 and margin.above > 2 - Fr(1, 10**9)
    assert margin.below == 1
    assert report.to_json()["regions"][0]["design_margin"]["inside"] is True
    out = consensus.margin(Fr(4))  # beyond the region
    assert not out.inside and out.below is None and "not in it" in out.describe()


def test_critical_points_closer_than_refinement_separates_are_one_undecided_cluster() -> None:
    """cycle:4 with the DARE oscillator design: its binary-float K splits what would be a double boundary at
    c = 1 + sqrt(3) into two roots of a 130-digit quadratic, too close to separate; the region ends there
    (it used to refine forever) and the cluster is not called proved or refuted by continuity."""
    case = Case.from_dict({**OSCILLATOR, "graph": {"name": "cycle:4"}})
    region = c_region(case, Fr(0), Fr(3), resilient=False)
    (lo, _, hi, _), = region.stable_runs()
    assert abs(float(hi) - (1 + 3 ** 0.5)) < 1e-9
    clusters = [p for p in region.pieces if p.is_point and p.low.polynomial == "several roots"]
    assert all(p.status is not Status.REFUTED or "Schur-Cohn" not in p.detail for p in clusters)
    assert _rho(case, float(hi) * (1 - 1e-6), False) < 1 < _rho(case, float(hi) * (1 + 1e-6), False)
