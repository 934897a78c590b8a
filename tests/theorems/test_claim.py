"""The vocabulary of an outcome (its basis, the long-run statuses) and a claim built from its required fields."""

from __future__ import annotations

import json

import pytest

from theorems.claim import HYPOTHESES, Basis, Claim, Hypothesis, Outcome, Simulated, behaviour_status
from verify import Status, to_jsonable
from verify.longrun import BOUNDED, CONVERGES, UNBOUNDED, UNDECIDED
from verify.verdict import DecidedBy


def test_a_basis_prints_the_texts_the_reports_print() -> None:
    exact = Basis(DecidedBy.LINEAR_STRUCTURE)
    assert str(exact) == "exact linear structure"
    assert str(exact.cross_checked(True)) == "exact linear structure, simulation agrees"
    assert str(exact.cross_checked(False)) == "exact linear structure vs simulation"
    scan = Basis(DecidedBy.LINEAR_STRUCTURE, DecidedBy.NUMERIC, "exact linear structure + numeric theta scan")
    assert str(scan.cross_checked(True)) == "exact linear structure + numeric theta scan, simulation agrees"
    assert scan.cross_checked(True).simulated is Simulated.AGREES and scan.secondary is DecidedBy.NUMERIC
    assert str(HYPOTHESES) == "hypotheses" and HYPOTHESES.base is DecidedBy.EXACT


def test_an_outcome_reads_its_basis_from_a_trust_base_or_a_basis() -> None:
    assert Outcome(Status.HOLDS, "s").basis == Basis(DecidedBy.NUMERIC)
    assert Outcome(Status.PROVED, "s", decided_by=DecidedBy.EXACT).basis == Basis(DecidedBy.EXACT)
    assert Outcome(Status.VACUOUS, "s", decided_by=HYPOTHESES).basis is HYPOTHESES
    assert json.dumps(to_jsonable({"decided_by": str(HYPOTHESES.cross_checked(False))})) == \
        '{"decided_by": "hypotheses vs simulation"}'


@pytest.mark.parametrize(("behaviours", "holds", "passed", "expected"), [
    ((UNBOUNDED, UNBOUNDED), True, Status.PROVED, Status.PROVED),
    ((BOUNDED,), False, Status.PROVED, Status.REFUTED),
    ((CONVERGES, UNDECIDED), True, Status.PROVED, Status.INCONCLUSIVE),  # undecided wins over holds
    ((UNDECIDED,), False, Status.HOLDS, Status.INCONCLUSIVE),  # and over fails
    ((BOUNDED,), True, Status.HOLDS, Status.HOLDS),
    ((), True, Status.PROVED, Status.PROVED),
])
def test_behaviour_status(behaviours: tuple, holds: bool, passed: Status, expected: Status) -> None:
    assert behaviour_status(behaviours, holds, passed) is expected


def test_a_claim_without_a_figure_gets_the_engines_and_one_with_draws_its_own() -> None:
    from theorems.claim import Claim
    from theorems.plots import Figure, Panel, series

    plain = Claim(id="c", where="w", statement="s", hypotheses=(), check=None, paper_instances=list, strategy=None,
                  method="m")
    assert plain.figure is None
    drawn = Figure("n", (Panel("n", (series("n", [1]),)),))
    own = Claim(id="c", where="w", statement="s", hypotheses=(), check=None, paper_instances=list, strategy=None,
                method="m", figure=lambda n: drawn if n else None)
    assert own.figure(1) is drawn and own.figure(0) is None


def _positive(n: int) -> Outcome:
    """n compared with 0, exactly. The rest of this docstring is not the method."""
    return Outcome(Status.PROVED if n > 0 else Status.REFUTED, f"n = {n}")


def test_a_claim_needs_only_an_id_a_statement_and_a_check() -> None:
    claim = Claim(id="positive", statement="n > 0", check=_positive)
    assert (claim.where, claim.hypotheses, list(claim.paper_instances()), claim.strategy, claim.extra) == ("", (), [], None, None)
    assert claim.method == "n compared with 0, exactly"  # the check's first sentence
    assert Claim(id="p", statement="n > 0", check=_positive, method="by hand").method == "by hand"
    assert Claim(id="p", statement="n > 0", check=lambda n: _positive(n)).method == ""  # no docstring: no method
    assert Claim(id="p", statement="s", check=None).method == ""
    assert claim.failed_hypotheses(1) == []
    with pytest.raises(TypeError):
        Claim(id="positive", statement="n > 0")  # type: ignore[call-arg]
    with pytest.raises(TypeError):
        Claim("positive", "n > 0", _positive)  # type: ignore[misc]
    narrowed = Claim(id="p", statement="s", check=_positive, hypotheses=(Hypothesis("n odd", lambda n: n % 2 == 1),))
    assert narrowed.failed_hypotheses(2) == ["n odd"]
