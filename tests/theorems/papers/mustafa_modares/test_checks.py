"""The conclusions several claims share: Theorem 1's check, the exact outcomes, the symbolic adapter."""

from __future__ import annotations

from fractions import Fraction

import pytest

from sim import Case
from theorems import get_claim
from theorems.instances import CaseInstance
from theorems.papers.mustafa_modares.checks import (
    check_theorem1,
    eps_and_gamma,
    state_decisions,
    eps_rows,
    exact_outcome,
    outcome_by_reading,
    symbolic_outcome,
)
from theorems.papers.mustafa_modares.fixtures import example_1_case, paper_designs
from theorems.families import SymbolicResult
from verify import Status
from verify.longrun import BOUNDED, CONVERGES, UNDECIDED
from verify.verdict import DecidedBy


@pytest.mark.parametrize("claim_id", ["theorem-1", "theorem-2.1", "lemma-3"])
def test_theorem_1_check_serves_every_claim_that_concludes_consensus(claim_id: str) -> None:
    assert get_claim(claim_id).check is check_theorem1


def test_exact_outcomes_and_readings() -> None:
    assert exact_outcome(True, (CONVERGES, UNDECIDED), "g", "b", {}).status is Status.INCONCLUSIVE  # undecided wins
    proved = exact_outcome(True, (CONVERGES, BOUNDED), "g", "b", {})
    assert proved.status is Status.PROVED and proved.summary == "g" and proved.decided_by is DecidedBy.LINEAR_STRUCTURE
    refuted = outcome_by_reading({"Def. 2": False, "eq. (10)": True}, (BOUNDED,), "g", {"Def. 2": "bad", "eq. (10)": ""},
                                 {}, ())
    assert refuted.status is Status.REFUTED and refuted.kind == "Def. 2 reading only"
    assert refuted.summary == "bad (Def. 2 reading only)"


def test_eps_and_gamma_without_attack_converge() -> None:
    inst = CaseInstance.parse(paper_designs()[0].case)
    eps, gamma = eps_and_gamma(inst)
    assert {d.behaviour for d in eps.values()} == {CONVERGES} and gamma.behaviour is CONVERGES
    states = state_decisions(inst)
    assert sorted(states) == list(range(inst.case.graph.n))
    assert {d.C.nrows() for d in states.values()} == {inst.case.model.n} and {d.behaviour for d in states.values()} == {BOUNDED}
    assert eps_rows(Case.from_dict(example_1_case(1)), [0, 2]) == [0, 2]
    attacked = CaseInstance.parse(example_1_case(1))
    calm, _ = eps_and_gamma(attacked.without_attacks())  # every agent intact again: eps of all of them
    assert {d.C.nrows() for d in calm.values()} == {4} and {d.behaviour for d in calm.values()} == {CONVERGES}


def test_a_symbolic_counterexample_becomes_a_case() -> None:
    result = SymbolicResult("s", False, "f", 1, {"graph": {"edges": [[1, 2, Fraction(1, 2)]], "agents": 2}}, "d")
    out = symbolic_outcome(result)
    assert out.status is Status.REFUTED and out.decided_by is DecidedBy.SYMBOLIC
    assert str(out.decided_by) == "symbolic (sympy, exact)"
    assert out.case["graph"] == {"edges": [[1, 2, 0.5]], "agents": 2}
    Case.from_dict(out.case)  # a case simulate and certify accept
    assert symbolic_outcome(SymbolicResult("s", None, "f", 1, None, "d")).status is Status.INCONCLUSIVE
