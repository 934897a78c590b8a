"""The trusted base as a file boundary (verify/__init__): its modules, what each rigorous base rests on, and
that every ``proved`` or ``refuted`` a claim gives names nothing outside it."""

from __future__ import annotations

import ast
import importlib
import json
import sys
from pathlib import Path
from typing import Any

import pytest

import verify
from theorems import executable_claims, get_claim
from theorems.claim import HYPOTHESES, Basis, Outcome
from verify import RESTS_ON, TRUSTED_MODULES
from verify.verdict import RIGOROUS, DecidedBy, Status

ROOT = Path(verify.__file__).resolve().parent.parent
VERDICTS = ROOT / "reports" / "paper" / "verdicts.json"
#: What a trusted module may import besides the standard library and other trusted modules.
ALLOWED_PACKAGES = frozenset({"flint", "numpy", "scipy", "sympy", "mpmath", "sim"})
#: Minutes of simulated instances (hundreds of paper cases): their bases are read from the committed report.
SLOW_CLAIMS = frozenset({"sim-leader-follower", "sim-leaderless"})
_SIMULATED = (", simulation agrees", " vs simulation")


def _imports(module: str) -> set[str]:
    """Every module ``module``'s source imports (at any depth of its code), absolute, read with ast."""
    path = ROOT / Path(*module.split(".")).with_suffix(".py")
    package = module.rsplit(".", 1)[0]
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                base = ".".join([package, base]) if base else package
            if node.level and not node.module:  # from . import x: each x a module of the package
                found.update(f"{base}.{alias.name}" for alias in node.names)
            else:
                found.add(base)
    return found


def _verify_imports(module: str) -> set[str]:
    return {m for m in _imports(module) if m.split(".")[0] == "verify" and m != "verify"}


def test_every_trusted_module_imports_only_the_standard_library_the_exact_libraries_sim_and_trusted_modules() -> None:
    for module in TRUSTED_MODULES:
        for name in _imports(module):
            top = name.split(".")[0]
            if top == "verify":
                assert name in TRUSTED_MODULES, f"{module} imports {name}, outside the trusted base"
            else:
                assert top in sys.stdlib_module_names or top in ALLOWED_PACKAGES, f"{module} imports {name}"


def test_the_import_reader_sees_what_the_base_must_not_import() -> None:
    assert "verify.solver" in _imports("verify.lyapunov") and "cvxpy" in _imports("verify.solver")
    assert "verify.solver" not in TRUSTED_MODULES and "verify.hinf_norm" not in TRUSTED_MODULES
    assert "sympy" in _imports("verify.attacks")  # an import inside a function counts too


def test_the_trusted_modules_exist_once_and_hold_the_moved_decisions() -> None:
    assert len(set(TRUSTED_MODULES)) == len(TRUSTED_MODULES)
    for module in TRUSTED_MODULES:
        importlib.import_module(module)
    assert {"verify.response", "verify.attacks", "verify.symbolic", "verify.kernel"} <= set(TRUSTED_MODULES)


def test_each_rigorous_base_rests_on_trusted_modules_closed_under_their_imports() -> None:
    assert set(RESTS_ON) == {b for b in DecidedBy if b.rigorous}
    for base, modules in RESTS_ON.items():
        assert set(modules) <= set(TRUSTED_MODULES), base
        for module in modules:
            assert _verify_imports(module) <= set(modules), f"{base}: {module} imports {_verify_imports(module) - set(modules)}"
    assert set().union(*RESTS_ON.values()) == set(TRUSTED_MODULES)  # no trusted module that nothing rests on


# ------------------------------------------------------------------------------- the claims' verdicts


def _known_bases() -> dict[str, Basis]:
    """Every basis a claim can name, by its text: each base alone, and each named Basis of the claim modules."""
    known = {str(b): Basis(b) for b in DecidedBy}
    known[str(HYPOTHESES)] = HYPOTHESES
    executable_claims()  # the default paper's claim modules, loaded
    for name, module in list(sys.modules.items()):
        if name.startswith("theorems.papers."):
            known.update({str(v): v for v in vars(module).values() if isinstance(v, Basis)})
    return known


def _bases(basis: Basis) -> set[DecidedBy]:
    return {basis.base} | ({basis.secondary} if basis.secondary is not None else set())


def _outside(basis: Basis) -> set[DecidedBy]:
    """The bases of ``basis`` that no trusted module carries (a float computation, the simulator)."""
    return {b for b in _bases(basis) if b not in RESTS_ON}


def _rigorous_texts(report: dict[str, Any]) -> list[tuple[str, str]]:
    """(claim, decided_by) of every proved or refuted entry of the report (a refutation's counterexamples included)."""
    out = []
    for claim in report["claims"]:
        evidence = claim["evidence"]
        for part in ("paper_instances", "corpus", "families"):
            out += [(claim["claim"], e["decided_by"]) for e in evidence.get(part, [])
                    if Status(e["status"]) in RIGOROUS]
        out += [(claim["claim"], e["decided_by"]) for e in evidence.get("counterexamples", [])]
    return out


def test_every_proved_or_refuted_of_the_committed_report_names_only_the_trusted_base() -> None:
    report = json.loads(VERDICTS.read_text())
    known = _known_bases()
    texts = _rigorous_texts(report)
    assert len(texts) > 100 and {c for c, _ in texts} >= {"laplacian-spectrum", "theorem-1", "lemma-2"}
    numeric = set()
    for claim, text in texts:
        for suffix in _SIMULATED:
            text = text.removesuffix(suffix)
        assert text in known, f"{claim}: decided_by {text!r} names no known basis"
        if _outside(known[text]):
            numeric.add(claim)
    assert not numeric, f"proved or refuted on floats or the simulator: {sorted(numeric)}"


def _paper_outcomes(claim_id: str) -> list[Outcome]:
    claim = get_claim(claim_id)
    out = list(claim.extra()) if claim.extra else []
    for inst in claim.paper_instances():
        data = claim.prepare(inst.case)
        if claim.check is not None and not claim.failed_hypotheses(data):
            out.append(claim.check(data))
    return out


@pytest.mark.parametrize("claim_id", sorted(set(executable_claims()) - SLOW_CLAIMS))
def test_every_proved_or_refuted_decided_in_process_rests_on_trusted_modules(claim_id: str) -> None:
    for outcome in _paper_outcomes(claim_id):
        if outcome.status not in RIGOROUS:
            continue
        outside = _outside(outcome.basis)
        assert not outside, f"{claim_id}: {outcome.status.value} on {outcome.basis}"
        assert all(set(RESTS_ON[b]) <= set(TRUSTED_MODULES) for b in _bases(outcome.basis))


def test_the_symbolic_families_report_their_own_base() -> None:
    (family,) = get_claim("laplacian-spectrum").extra()
    assert family.status is Status.PROVED and family.basis == Basis(DecidedBy.SYMBOLIC)
    assert "verify.symbolic" in RESTS_ON[DecidedBy.SYMBOLIC]
