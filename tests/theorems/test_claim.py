"""The vocabulary of an outcome: its basis (what the status rests on) and the long-run statuses."""

from __future__ import annotations

import json

import pytest

from theorems.claim import HYPOTHESES, Basis, Outcome, Simulated, behaviour_status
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
