"""The hypotheses the paper's claims share, and the predicates behind them that are the paper's.

The engine decides the general facts exactly (:mod:`verify.attacks`: which agents an
attack affects, marginal stability, Lemma 1's left null vector); this module states the
paper's conditions on them: Assumption 1, the certified protocol of Theorems 1-3, Def. 2's
compromised agents, Def. 3's IMP-based attacks and Theorem 4's constant attack (on each
attacked agent's whole signal, for every ``k >= 0`` or from the launch on), ``S(k)`` of
eq. (20c) and the graph's root set ("on a root node"), the single integrators of
Theorem 4, and the readings under which the claims are decided and reported apart: of
"compromised" (Def. 2 and eq. (10)), of Def. 3 (:data:`GENERATED_READINGS`) and of
"S(k) != 0, i.e., if attack is on a root node" (:data:`ROOT_READINGS`). Every
predicate on a case takes its typed instance (:class:`theorems.instances.CaseInstance`),
parsed once, and reads the values it shares with the checks from it.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace
from fractions import Fraction

from flint import fmpq_mat

from theorems.claim import Hypothesis, Outcome
from theorems.instances import CaseInstance, every_listed_agent_compromised
from verify.attacks import (
    attack_tables,
    identically_zero,
    model_marginally_stable,
    table_agents,
    table_term,
)
from verify import Status
from verify.consensus import consensus_verdict
from verify.exact import eye, fraction, to_fmpq, to_fmpq_mat

#: The two readings of "compromised" (they differ only under sensor attacks): Def. 2's agents
#: whose own channel is attacked, and the proofs' agents with a nonzero injection f_i (eq. 10).
DEF2 = "Def. 2"
EQ10 = "eq. (10)"
READINGS = (DEF2, EQ10)
#: Said in the method of every claim that decides under both readings.
READINGS_NOTE = (" 'Compromised' is read two ways, reported apart as failure kinds: Def. 2 (the agent's own channel is "
                 "attacked: B u^a or x^a not identically zero) and eq. (10) (its overall injection B f_i is not "
                 "identically zero, as the proofs take f_i = 0 for an intact agent); they differ under sensor attacks, "
                 "which also inject into the out-neighbours.")

#: Def. 2 for every table: an instance whose tables name an agent they do not affect is
#: the same instance without that agent, which the search draws too, so nothing is lost.
COMPROMISED_NAME = ("every agent an [[attack]] table names is compromised under Def. 2: the attack on its own channel "
                    "(B u^a, or x^a on a sensor) is not identically zero (exact); under a sensor attack its injection "
                    "B f_i of eq. (10) may still be zero")


def compromised_by_reading(inst: CaseInstance) -> dict[str, tuple[int, ...]]:
    """The compromised agents under each reading (:data:`READINGS`), 0-based."""
    return {DEF2: inst.compromised, EQ10: inst.injected}


def reading_kind(failed: list[str], prefix: str = "") -> str:
    """The failure kind for the readings under which a conclusion fails (``"both readings"``...)."""
    word = "both readings" if len(failed) == len(READINGS) else f"{failed[0]} reading only"
    return f"{prefix}{word}"


def reading_kinds(prefix: str = "") -> tuple[str, ...]:
    """Failure kinds by reading, strongest (false under both) first."""
    return (f"{prefix}both readings",) + tuple(f"{prefix}{r} reading only" for r in READINGS)


def s_identically_zero(inst: CaseInstance, r: list[Fraction]) -> bool:
    """``S(k) = sum_j p_1j f_j(k)`` (eq. 20c) identically zero, with ``f`` of eq. (14).

    Sensor attacks enter ``f`` as ``-c (Lhat kron K) x^a`` and ``r^T Lhat = 0``, so only
    actuator tables contribute: ``S(k) = sum_j r_j u_j^a(k)``.
    """
    terms = [table_term(t, eye(inst.case.model.m), weight=r[a], field=f"attack[{i + 1}]")
             for i, t in enumerate(attack_tables(inst.spec)) if t.get("channel", "actuator") == "actuator"
             for a in table_agents(t) if r[a] != 0]
    return identically_zero(terms)


def s_nonzero(inst: CaseInstance) -> bool:
    """``S(k) != 0`` (eq. 20c, "S(k) = sum_j p_1j f_j(k)"): not identically zero, exactly (see :func:`s_identically_zero`).

    The formula reading of Theorem 3's "S(k) != 0, i.e., if attack is on a root node";
    :func:`on_root` is the other (:data:`ROOT_READINGS`).
    """
    return not s_identically_zero(inst, [fraction(x) for x in inst.left_null_vector])


def single_integrators_unit_gain(inst: CaseInstance) -> bool:
    """``A = B = [1]`` and ``c K = 1`` exactly: the dynamics (si_1)-(si_2), ``u = -Lhat x + f``."""
    v = inst.values
    one = fmpq_mat([[1]])
    return v.A == one and v.B == one and v.BK * to_fmpq(v.c) == one


def protocol_certified(inst: CaseInstance) -> bool:
    """Hypothesis of Theorems 1-3 and Lemma 3: every A - c lambda_i BK (i >= 2) certified Schur."""
    return consensus_verdict(inst.case.design).status is Status.PROVED


#: Two readings of "generated by f(k+1) = W f(k)" (Def. 3) and of Theorem 4's "constant f(k+1) = f(k)", on
#: each attacked agent's whole signal (:class:`verify.attacks.WholeSignal`): for every k >= 0, as written
#: (a table that starts later leaves a transient before its start, which only the eigenvalue 0 generates), or
#: from the launch on (the last start; the paper's own attacks are launched at t = 61 s).
FROM_ZERO = "for every k >= 0"
FROM_LAUNCH = "from the launch on"
GENERATED_READINGS = (FROM_ZERO, FROM_LAUNCH)
#: Two readings of where Theorem 3 and Corollary 2 put the attack: the formula S(k) != 0 of eq. (20c), and "on a
#: root node" (the graph's root set, Lemma 1: p_i > 0 iff i is a root, applied to the compromised agents, Def. 2).
#: They differ for sensor attacks (r^T Lhat = 0: S(k) = 0 on a root) and for attacks on several roots that cancel in S.
S_READING = "S(k) != 0 (eq. 20c)"
ROOT_READING = "on a root node"
ROOT_READINGS = (S_READING, ROOT_READING)
#: Said in the method of every claim whose hypotheses are read two ways.
GENERATED_NOTE = (" Def. 3 ('generated by f(k+1) = W f(k)') is decided on each attacked agent's whole signal per channel "
                  "(the sum of its tables, as it enters the agent), by its exact minimal generator, read two ways: for "
                  "every k >= 0 as written, and from the launch (last start) on; a counterexample under the second "
                  "only is reported apart.")
#: The hypotheses read several ways, as :func:`with_readings` names them, and their readings.
IMP_HYPOTHESIS = "IMP-based (Def. 3)"
CONSTANT_HYPOTHESIS = "constant attack (Theorem 4)"
ROOT_HYPOTHESIS = "attack on a root node (Theorem 3)"
_READINGS_OF = {IMP_HYPOTHESIS: GENERATED_READINGS, CONSTANT_HYPOTHESIS: GENERATED_READINGS, ROOT_HYPOTHESIS: ROOT_READINGS}
ROOT_NOTE = (" 'S(k) != 0, i.e., if attack is on a root node' is read two ways: the formula S(k) != 0 of eq. (20c), "
             "and some compromised agent (Def. 2) in the graph's root set (Lemma 1); a counterexample under one only "
             "is reported apart.")


def _generated(inst: CaseInstance, holds: str) -> tuple[str, ...]:
    """The readings of :data:`GENERATED_READINGS` under which every attacked agent's whole signal ``holds``."""
    A = to_fmpq_mat(inst.case.model.A_exact if inst.case.model.A_exact is not None else inst.case.model.A, "A")
    test = {"imp": lambda w, z: w.imp(A, z), "constant": lambda w, z: w.constant(z)}[holds]
    signals = inst.signals
    return tuple(r for r in GENERATED_READINGS if signals and all(test(w, r == FROM_ZERO) for w in signals))


def imp_readings(inst: CaseInstance) -> tuple[str, ...]:
    """The readings (:data:`GENERATED_READINGS`) under which the attack is IMP-based (Def. 3), exactly.

    Def. 3: "Let the attack signal f_i(k) be generated by f_i(k+1) = W f_i(k) ... if
    Lambda_W is a subset of Lambda_A, the attack signal is called the IMP-based attack".
    Decided on values: every attacked agent's whole signal on each channel (the sum of its
    tables, through ``B`` on the actuator) has a rational minimal generator all of whose
    eigenvalues are ``A``'s (:meth:`verify.attacks.WholeSignal.imp`); a random part, a
    sinusoid of nonzero frequency (transcendental ``exp(+-i w)``) or a transient that
    needs the eigenvalue 0 make it non-IMP.
    """
    return _generated(inst, "imp")


def imp_based(inst: CaseInstance) -> bool:
    """IMP-based attack (Def. 3) under some reading of :data:`GENERATED_READINGS` (:func:`imp_readings`)."""
    return bool(imp_readings(inst))


def constant_readings(inst: CaseInstance) -> tuple[str, ...]:
    """The readings under which the attack is constant (Theorem 4: "a constant attack signal f(k)", f(k+1) = f(k)).

    Decided on values: every attacked agent's whole signal on each channel has minimal
    polynomial ``z - 1`` (:meth:`verify.attacks.WholeSignal.constant`), whatever
    tables wrote it: an ``imp`` table with ``W = [[1]]``, a ``sin`` of frequency 0 and
    nonzero phase, tables that add to a constant. A table starting later is constant from
    the launch on, not for every ``k >= 0``.
    """
    return _generated(inst, "constant")


def constant_attack(inst: CaseInstance) -> bool:
    """A constant attack (Theorem 4) under some reading of :data:`GENERATED_READINGS` (:func:`constant_readings`)."""
    return bool(constant_readings(inst))


def on_root(inst: CaseInstance) -> bool:
    """Some compromised agent (Def. 2) is in the graph's root set, exactly.

    The paper's words: "S(k) != 0, i.e., if attack is on a root node" (Theorem 3) and "an
    IMP-based attack on the root node" (Corollary 2); "a node is called a root node if it
    can reach all other nodes of the graph through a directed path" (Sec. II-A), and
    Lemma 1: ``p_i > 0`` iff ``i`` is a root. Decided on the graph and on the agents whose
    injection is not identically zero, whatever the channel. Its negation is Corollary 2's
    "on the non-root node": no compromised agent is a root.
    """
    roots = {int(a) for a in inst.case.graph.root_set}
    return any(a in roots for a in inst.compromised)


def root_readings(inst: CaseInstance) -> tuple[str, ...]:
    """The readings of :data:`ROOT_READINGS` that hold: ``S(k) != 0`` (:func:`s_nonzero`), on a root (:func:`on_root`)."""
    return tuple(r for r, holds in ((S_READING, s_nonzero), (ROOT_READING, on_root)) if holds(inst))


def only_suffix(held: Sequence[str], readings: Sequence[str]) -> str:
    """``""`` when every reading holds, else ``", <the readings that hold> only"``: a failure kind's part for one hypothesis."""
    return "" if len(held) == len(readings) else f", {' and '.join(held)} only"


def reading_suffixes(readings: Sequence[str]) -> tuple[str, ...]:
    """Every :func:`only_suffix` of one hypothesis read as ``readings`` (at least one holding), strongest (all) first."""
    return ("",) + tuple(f", {r} only" for r in readings)


def with_readings(out: Outcome, held: dict[str, Sequence[str]]) -> Outcome:
    """An outcome with the readings of its hypotheses that hold: in the evidence, and in a refutation's kind and summary.

    ``held`` maps each hypothesis read several ways (:data:`IMP_HYPOTHESIS`,
    :data:`CONSTANT_HYPOTHESIS`, :data:`ROOT_HYPOTHESIS`) to the readings that hold on the
    instance. A refutation's kind gets :func:`only_suffix` per hypothesis, in the order of
    ``held`` (the kinds of :func:`kinds_with_readings` with the reading sets in that order).
    """
    evidence = {**out.evidence, "hypothesis_readings": {h: list(r) for h, r in held.items()}}
    out = replace(out, evidence=evidence)
    if out.status is not Status.REFUTED:
        return out
    suffix = "".join(only_suffix(r, _READINGS_OF[h]) for h, r in held.items())
    if not suffix:
        return out
    base = "" if out.kind == "refuted" else out.kind
    kind = (base + suffix) if base else suffix[2:]
    return replace(out, kind=kind, summary=f"{out.summary} (hypotheses read as {suffix[2:]})")


def kinds_with_readings(base: Sequence[str], *readings: Sequence[str]) -> tuple[str, ...]:
    """Failure kinds ``base`` x the :func:`reading_suffixes` of each hypothesis read several ways, strongest first.

    Ordered by how many hypotheses hold under every reading, then as ``base``; a bare
    suffix (``base`` empty, the claim's single kind) drops its leading ``", "``.
    """
    combos: list[tuple[str, ...]] = [()]
    for r in readings:
        combos = [c + (s,) for c in combos for s in reading_suffixes(r)]
    combos.sort(key=lambda c: sum(bool(s) for s in c))
    out = []
    for c in combos:
        for b in base or ("",):
            text = b + "".join(c)
            out.append(text if b else (text[2:] if text else "refuted"))
    return tuple(out)


def agents_marginally_stable(inst: CaseInstance) -> bool:
    """The agents' A marginally stable (Sec. III-B), exactly (:func:`verify.attacks.marginally_stable`)."""
    return model_marginally_stable(inst.case)


#: Assumption 1 on a digraph (the claims about the graph alone).
SPANNING_TREE = Hypothesis("Assumption 1: the digraph has a spanning tree", lambda g: g.has_spanning_tree)
#: Assumption 1 on a case.
ASSUMPTION_1 = Hypothesis("Assumption 1", lambda inst: inst.case.graph.has_spanning_tree)
PROTOCOL = Hypothesis("A - c lambda_i BK Schur for i >= 2 (certified)", protocol_certified)
COMPROMISED = Hypothesis(COMPROMISED_NAME, every_listed_agent_compromised)
SINGLE_ATTACK = Hypothesis("one [[attack]] table (one signal, one channel, one or several agents)",
                           lambda inst: len(inst.case.attacks) == 1)
#: The dynamics of Theorem 4 and Example 1.
SINGLE_INTEGRATORS = Hypothesis("single integrators, u = -Lhat x + f: A = B = 1 and c K = 1 (eqs. si_1-si_2, exact)",
                                single_integrators_unit_gain)
IMP_BASED = Hypothesis("IMP-based attack (Def. 3, exact, on each attacked agent's whole signal; for every k >= 0 or "
                       "from the launch on)", imp_based)
CONSTANT = Hypothesis("constant attack f(k+1) = f(k) (exact, on each attacked agent's whole signal; for every k >= 0 or "
                      "from the launch on)", constant_attack)
#: "S(k) != 0, i.e., if attack is on a root node" (Theorem 3 part 1, Corollary 2 part 3) under either reading of
#: :data:`ROOT_READINGS`; the claims report which (:func:`with_readings`).
ROOT_ATTACK = Hypothesis("S(k) != 0 (eq. 20c) or on a root node (Lemma 1's root set), exact",
                         lambda inst: bool(root_readings(inst)))
#: Corollary 2 part 2's "on the non-root node": no compromised agent is a root.
NON_ROOT = Hypothesis("on a non-root node: no compromised agent (Def. 2) is a root (Lemma 1's root set)",
                      lambda inst: not on_root(inst))
MARGINAL = Hypothesis("A marginally stable: every eigenvalue on the unit circle, semisimple (Sec. III-B, exact)",
                      agents_marginally_stable)
