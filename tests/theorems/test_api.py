"""theorems.api: the claim author's front door, with one rational type (fmpq) converted once."""

from __future__ import annotations

import ast
import re
from decimal import Decimal
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest
from flint import fmpq, fmpq_mat
from hypothesis import given
from hypothesis import strategies as st

import theorems.api as api
from verify.kernel import KernelError

EXAMPLES = Path(__file__).resolve().parents[2] / "examples" / "claims"


@given(st.fractions())
def test_rational_reads_every_exact_spelling_as_the_same_fmpq(q: Fraction) -> None:
    expected = fmpq(q.numerator, q.denominator)
    for spelling in (q, str(q), fmpq(q.numerator, q.denominator)):
        assert api.rational(spelling) == expected and isinstance(api.rational(spelling), fmpq)
    if q.denominator == 1:
        assert api.rational(int(q)) == expected


def test_rational_reads_decimals_as_written_and_refuses_floats_and_bools() -> None:
    assert api.rational("0.1") == api.rational(Decimal("0.1")) == fmpq(1, 10)
    assert api.rational("3/4") == fmpq(3, 4) and api.rational(np.int64(-3)) == -3
    for bad, words in ((0.1, "the float 0.1"), (np.float64(0.5), "the float"), (True, "not a bool"), ("x", "p/q")):
        with pytest.raises(KernelError, match=words):
            api.rational(bad, "step")


def test_matrices_and_vectors_are_read_entry_by_entry_and_mix_with_rationals() -> None:
    M = api.matrix([[1, "1/2"], [Decimal("0.25"), Fraction(1, 3)]])
    assert api.entries(M) == [[1, fmpq(1, 2)], [fmpq(1, 4), fmpq(1, 3)]]
    assert api.rational("2") * M == api.matrix([[2, 1], ["0.5", "2/3"]])  # one type: scalars and matrices mix
    assert api.matrix(np.array([[1, 2]])) == fmpq_mat([[1, 2]])
    assert api.matrix(np.array([[Fraction(1, 3), "0.5"]], dtype=object)) == fmpq_mat([[fmpq(1, 3), fmpq(1, 2)]])
    assert api.matrix(M) is M
    assert api.vector(["1/2", 3]) == fmpq_mat([[fmpq(1, 2)], [3]])
    with pytest.raises(KernelError, match=r"M\[1\]\[0\] is the float 0.5"):
        api.matrix([[1], [0.5]])
    with pytest.raises(KernelError, match="numpy array of float64"):
        api.matrix(np.eye(2))
    with pytest.raises(KernelError, match="expected a list of rows"):
        api.matrix([1, 2])


def test_every_name_of_the_api_is_the_engines_own_object() -> None:
    import sim.case
    import theorems.plots
    import verify.kernel
    import verify.systems
    from theorems import strategies

    assert sorted(api.__all__) == sorted(set(api.__all__))
    for name in api.__all__:
        assert getattr(api, name) is not None
    assert api.Claim is theorems.Claim and api.Paper is theorems.Paper and api.CaseInstance is theorems.CaseInstance
    assert api.consensus_run is sim.consensus_run and api.consensus_long_run is verify.systems.consensus_long_run
    assert api.strategies is strategies and api.digraphs is strategies.digraphs
    assert api.validate_spec is sim.case.validate_spec and api.Figure is theorems.plots.Figure
    assert api.is_lyapunov_certificate is verify.kernel.is_lyapunov_certificate
    assert api.schur_certificate is verify.kernel.schur_certificate


def test_the_docstring_lists_every_name_of_the_api() -> None:
    listed = api.__doc__.split("What is here")[1]
    named = set(re.findall(r":(?:func|class|data|mod):`~?(?:[\w.]*\.)?(\w+)`", listed))
    assert set(api.__all__) - named == set()


def test_a_claim_written_against_the_api_alone_is_decided() -> None:
    graph = api.Digraph.from_edges([[1, 2], [2, 3], [3, 1]], n_agents=3)

    def agrees(step: str) -> api.Outcome:
        """x(k+1) = (I - step L) x(k), decided exactly on the disagreements."""
        run = api.consensus_long_run(api.consensus_iteration(graph, api.rational(step)))
        ok = run.behaviour is api.CONVERGES
        return api.Outcome(api.Status.PROVED if ok else api.Status.REFUTED, run.detail, decided_by=api.DecidedBy.EXACT)

    claim = api.Claim(id="cycle-agrees", statement="the directed 3-cycle agrees for every step in (0, 1/2]",
                      check=agrees)
    assert claim.method == "x(k+1) = (I - step L) x(k), decided exactly on the disagreements"
    assert claim.check("1/2").status is api.Status.PROVED
    assert claim.check("1").status is api.Status.REFUTED  # 1 - (3 +- i sqrt 3)/2 on the unit circle: no agreement


@pytest.mark.parametrize("path", sorted(EXAMPLES.glob("*.py")), ids=lambda p: p.name)
def test_the_example_papers_reach_the_engine_through_the_api_alone(path: Path) -> None:
    engine = ("sim", "verify", "theorems", "reports")
    for node in ast.walk(ast.parse(path.read_text())):
        modules = [node.module or ""] if isinstance(node, ast.ImportFrom) else \
            [a.name for a in node.names] if isinstance(node, ast.Import) else []
        for module in modules:
            if module.split(".")[0] in engine:
                assert module == "theorems.api", f"{path.name} imports {module}; expected theorems.api only"
