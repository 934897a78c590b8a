"""The consensus check: every mode A - c lambda_i BK, certified, refuted with its name."""

from __future__ import annotations

from decimal import Decimal
from fractions import Fraction
from typing import Any

import mpmath
import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from sim import Case
from verify import Status
from verify.certify import certify
from verify.consensus import check_modes, check_pencil, consensus_verdict, consensus_verdict_from
from verify.exact import to_fmpq_mat
from verify.modes import Pencil
from verify.spectrum import Mode


def _case(c: float, graph: dict[str, Any], model: str = "oscillator") -> Case:
    return Case.from_dict({"agents": {"model": model}, "graph": graph, "gain": {"Q": "identity", "R": "identity", "c": c}})


def test_c_outside_the_region_is_refuted_and_names_the_mode() -> None:
    v = consensus_verdict(_case(7.0, {"edges": [[2, 1], [2, 3], [3, 4], [4, 5]]}).design)
    assert v.status is Status.REFUTED
    assert "lambda = 0.5 (x4; block of agents" in v.summary
    assert any(m["refuted"] for m in v.evidence["modes"])


def test_design_example_graph_with_a_leader_on_agent_1_has_no_c_for_the_auv() -> None:
    """1 <-> 2, 2 -> 3, 3 -> 4, 4 -> 5 (a five-agent example with two roots), leader -> 1: lambda = 1, 1/6, 1/2."""
    for c in (0.8, 1.5, 2.0, 3.0, 5.0):
        spec = {
            "agents": {"model": "auv-diving"},
            "graph": {"edges": [[1, 2], [2, 1], [2, 3], [3, 4], [4, 5]]},
            "gain": {"Q": "identity", "R": "identity", "c": c},
            "leader": {"sign": -1, "listeners": [1]},
        }
        checks = {v.id: v for v in certify(Case.from_dict(spec))}
        assert checks["consensus"].status is Status.REFUTED, c
    # without the leader the same graph has lambda = 1, 1/2 and admits c = 1.5
    assert consensus_verdict(_case(1.5, {"edges": [[1, 2], [2, 1], [2, 3], [3, 4], [4, 5]]}, "auv-diving").design).status is Status.PROVED


def test_example_1_is_proved() -> None:
    case = Case.from_dict({"agents": {"model": "single-integrator"}, "graph": {"name": "example-1"}, "gain": {"K": [[1]], "c": 1}})
    assert consensus_verdict(case.design).status is Status.PROVED


@given(st.integers(2, 9), st.integers(0, 10**6), st.floats(0.2, 3.0), st.sampled_from(["oscillator", "single-integrator"]))
def test_every_proved_mode_agrees_with_50_digits(n: int, seed: int, c: float, model: str) -> None:
    case = _case(c, {"name": f"random:{n}:{seed}"}, model)
    _, checks = check_modes(case.design)
    mpmath.mp.dps = 50
    A = case.model.A
    BK = case.design.BK
    for ch in checks:
        z = ch.mode.center
        M = mpmath.matrix((A - c * z * BK).tolist())
        eig = mpmath.eig(M, left=False, right=False)
        eig = eig[0] if isinstance(eig, tuple) else eig  # mpmath returns a tuple for 1 x 1
        radius = max(abs(e) for e in eig)
        if ch.certified:
            assert radius < 1 + 1e-9 * max(1.0, ch.mode.half_width * 1e6)
        if ch.refuted:
            assert radius > 1 - 1e-9
    v = consensus_verdict(case.design)
    numeric = max(np.max(np.abs(np.linalg.eigvals(A - c * ch.mode.center * BK))) for ch in checks)
    if v.status is Status.PROVED:
        assert numeric < 1
    if v.status is Status.REFUTED:
        assert numeric > 1


def test_exact_design_matrices_are_the_decimals_as_written(tmp_path) -> None:
    from fractions import Fraction

    from flint import fmpq, fmpq_mat

    from sim import load_case
    from verify.consensus import exact_design_matrices

    path = tmp_path / "design.toml"
    path.write_text('[agents]\nA = [[0.65, 0.54], [0.21, 1.48]]\nB = [[0.08], [0.13]]\n[graph]\nedges = [[1, 2]]\n'
                    "[gain]\nK = [[0.65, -1.1]]\nc = 0.3\n", encoding="utf-8")
    A, BK, c = exact_design_matrices(load_case(path).design)
    assert c == Fraction(3, 10) and c != Fraction(0.3)
    assert A[0, 0] == fmpq(13, 20)
    B, K = fmpq_mat([[fmpq(2, 25)], [fmpq(13, 100)]]), fmpq_mat([[fmpq(13, 20), fmpq(-11, 10)]])
    assert BK == B * K
    assert BK[0, 0] == fmpq(13, 250)  # 0.08 * 0.65 exactly, not the product of two binary floats


def _float_radius(case: Case) -> float:
    """Largest spectral radius of the modes in floats (the dense spectrum of Lhat)."""
    A, BK, c = case.model.A, case.design.BK, case.design.c
    eig = np.linalg.eigvals(case.graph.normalized_laplacian(sparse=False))
    eig = eig[np.argsort(np.abs(eig))][1:]
    return float(np.max(np.abs(np.linalg.eigvals(A[None] - c * eig[:, None, None] * BK[None]))))


def test_a_thousand_agent_cycle_is_proved_with_a_margin_of_two_millionths() -> None:
    case = _case(0.8, {"name": "cycle:1000"})
    v = consensus_verdict(case.design)
    assert v.status is Status.PROVED
    assert "closed-form" in v.evidence["spectrum_method"]
    eig = 0.5 * (1 - np.exp(2j * np.pi * np.arange(1, 1000) / 1000))  # Lhat = (I - P) / 2
    A, BK = case.model.A, case.design.BK
    radius = np.max(np.abs(np.linalg.eigvals(A[None] - 0.8 * eig[:, None, None] * BK[None])))
    assert 0 < 1 - radius < 1e-5  # the near-zero eigenvalues decide, barely


def test_an_unstable_model_on_a_cycle_is_refuted_at_a_closed_form_eigenvalue() -> None:
    case = _case(0.8, {"name": "cycle:300"}, "auv-diving")
    v = consensus_verdict(case.design)
    assert v.status is Status.REFUTED and "lambda = " in v.summary
    (mode,) = [m for m in v.evidence["modes"] if m["refuted"]][:1]
    assert mode["radius_lower"] > 1.6  # the worst eigenvalue found first: float radius 1.6536
    assert _float_radius(case) >= mode["radius_lower"]


def test_random_giant_blocks_are_proved_through_the_perron_disc_and_its_cover() -> None:
    for c, method in ((0.8, "boundary"), (1.8, "free of eigenvalues")):
        case = _case(c, {"name": "random:600:1"})
        spectrum, checks = check_modes(case.design)
        v = consensus_verdict_from(case.design, spectrum, checks)
        assert v.status is Status.PROVED, (c, v.summary)
        assert any(method in ch.method for ch in checks), c
        assert _float_radius(case) < 1


def test_random_giant_block_with_the_auv_is_refuted_by_the_perron_interval() -> None:
    case = _case(1.5, {"name": "random:600:1"}, "auv-diving")
    v = consensus_verdict(case.design)
    assert v.status is Status.REFUTED
    worst = max((m for m in v.evidence["modes"] if m["refuted"]), key=lambda m: m["radius_lower"])
    assert worst["multiplicity"] == 1 and worst["lambda"]["im"] == 0 and worst["lambda"]["re"] < 0.1


def test_an_unrecognised_large_root_block_is_inconclusive_with_its_reason() -> None:
    ring = {"edges": [[i, i % 70 + 1] for i in range(1, 71)] + [[i % 70 + 1, i] for i in range(1, 71)]}
    v = consensus_verdict(_case(0.8, ring).design)
    assert v.status is Status.INCONCLUSIVE
    assert "neither a uniform directed cycle nor a uniform complete graph" in v.summary


def test_a_mode_exactly_on_the_unit_circle_is_refuted_with_its_root() -> None:
    """Path 1 -> 2: lambda = 1/2; A = B = 1, K = 4, c = 1 gives A - c lambda BK = -1 exactly, and a
    rotation by the Pythagorean angle (3/5, 4/5) with K = 0 gives roots exactly on the circle."""
    case = Case.from_dict({"agents": {"A": [[1]], "B": [[1]]}, "graph": {"edges": [[1, 2]]},
                           "gain": {"K": [[4]], "c": 1}})
    v = consensus_verdict(case.design)
    assert v.status is Status.REFUTED
    assert "z = -1 (on the unit circle" in v.summary
    rotation = Case.from_dict({"agents": {"A": [[Fraction(3, 5), Fraction(-4, 5)], [Fraction(4, 5), Fraction(3, 5)]],
                                          "B": [[1], [0]]},
                               "graph": {"edges": [[1, 2]]}, "gain": {"K": [[0, 0]], "c": 1}})
    w = consensus_verdict(rotation.design)
    assert w.status is Status.REFUTED
    assert "z = 0.6+0.8j (on the unit circle" in w.summary or "z = 0.6-0.8j (on the unit circle" in w.summary
    near = Case.from_dict({"agents": {"A": [[1]], "B": [[1]]}, "graph": {"edges": [[1, 2]]},
                           "gain": {"K": [[Decimal("3.9999999999999999")]], "c": 1}})
    assert consensus_verdict(near.design).status is Status.INCONCLUSIVE  # -1 + 5e-17: inside, within the margin


def test_exact_modes_of_any_pencil_are_decided_by_their_exact_roots() -> None:
    """The resilient block ``[[a - lambda, -1], [lambda / 2, 1/2]]`` at the exact modes
    ``lambda = 0`` (``a`` itself an eigenvalue: the compensator does not act) and ``lambda = 1/2``:
    ``a = 1`` is refuted at 0 by the root ``z = 1``; ``a = 1 - 2^-60`` stays open (inside, within
    the margin), never certified; ``a = 1/2`` is certified at both."""
    def exact(x: Fraction) -> Mode:
        return Mode(x, x, Fraction(0), Fraction(0), 1, x, (0,))

    def block(a: Fraction) -> Pencil:
        return Pencil(to_fmpq_mat([[a, -1], [0, Fraction(1, 2)]]), to_fmpq_mat([[-1, 0], [Fraction(1, 2), 0]]))

    zero, half = exact(Fraction(0)), exact(Fraction(1, 2))
    on, near = check_pencil(block(Fraction(1)), [zero])[0], check_pencil(block(1 - Fraction(1, 2**60)), [zero])[0]
    assert on.refuted and "z = 1 (on the unit circle" in on.method
    assert not near.refuted and not near.certified
    assert all(ch.certified for ch in check_pencil(block(Fraction(1, 2)), [zero, half]))
