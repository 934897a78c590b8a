"""Typed instances: a case dict parsed once, with the derived values its hypotheses and checks share.

A claim's instances arrive as case dicts (the paper's instances, the corpus, the search's
draws, ``check --case``); :attr:`theorems.claim.Claim.prepare` turns each into the typed
instance its hypotheses and check take, once per instance. For claims about a case that
instance is a :class:`CaseInstance`: the dict as written, the :class:`sim.Case` parsed
from it (the DARE solved once), and the exact values derived from it, each computed on
first use and then shared by every hypothesis and the check (:func:`functools.cached_property`
on a frozen dataclass: computed once, never reassigned).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np
from flint import fmpq, fmpq_mat

from sim import Case, Digraph, augmented_graph
from verify.attacks import (
    WholeSignal,
    agent_signals,
    attack_tables,
    compromised_agents,
    exact_left_null_vector,
    injected_agents,
    listed_agents,
)
from verify.response import standard
from verify.spectrum import nonzero_eigenvalues
from verify.systems import DesignValues, Loop, design_values, loop_laplacian

__all__ = ["CaseInstance", "every_listed_agent_compromised", "graph_of"]


@dataclass(frozen=True, eq=False)
class CaseInstance:
    """One case as a claim decides it: the dict as written and the :class:`sim.Case` parsed from it.

    Attributes
    ----------
    spec : dict
        The case dict as written (decimals as :class:`decimal.Decimal` when read from a
        file): what a counterexample prints (:meth:`to_case`) and what the predicates on
        the ``[[attack]]`` tables read.
    case : sim.Case
        The case parsed from ``spec`` (:meth:`sim.Case.from_dict`), once.

    Notes
    -----
    The cached properties (:attr:`values`, :attr:`laplacian`, :attr:`loop`,
    :attr:`left_null_vector`, :attr:`loop_graph`, :attr:`modes`, :attr:`signals`,
    :attr:`compromised`, :attr:`injected`) are computed on first use and kept on the instance. Equality is
    identity: two parses of one dict are two instances.
    """

    spec: dict[str, Any]
    case: Case

    @classmethod
    def parse(cls, spec: dict[str, Any]) -> CaseInstance:
        """The typed instance of a case dict: the prepare step of every claim about a case.

        Raises
        ------
        sim.CaseError
            When ``spec`` is not a valid case (:meth:`sim.Case.from_dict`).
        """
        return cls(spec, Case.from_dict(spec))

    def to_case(self) -> dict[str, Any]:
        """The case dict as written: the one way back (counterexamples, the corpus, ``check --case``)."""
        return self.spec

    def without_attacks(self) -> CaseInstance:
        """The same design with no ``[[attack]]`` table (this instance itself when it has none), not parsed again."""
        if not self.case.attacks:
            return self
        spec = {**self.spec, "attack": []}
        return CaseInstance(spec, dataclasses.replace(self.case, attacks=(), spec={**self.case.spec, "attack": []}))

    @cached_property
    def values(self) -> DesignValues:
        """The design's exact values as written (:func:`verify.systems.design_values`)."""
        return design_values(self.case.design)

    @cached_property
    def laplacian(self) -> fmpq_mat:
        """The exact ``Lhat`` of the case's loops, pinned with a leader (:func:`verify.systems.loop_laplacian`)."""
        return loop_laplacian(self.case)

    @cached_property
    def loop(self) -> Loop:
        """The standard protocol (3) under attack (:func:`verify.response.standard`, the loop every decision on this case uses)."""
        return standard(self.case, self.laplacian)

    @cached_property
    def left_null_vector(self) -> list[fmpq]:
        """Lemma 1's ``r`` of the followers' graph: ``r^T Lhat = 0``, ``r^T 1 = 1``, exactly."""
        return exact_left_null_vector(self.case.graph)

    @cached_property
    def loop_graph(self) -> Digraph:
        """The graph of the loop's ``Lhat``: the followers' graph, or with a leader its augmented graph."""
        case = self.case
        return augmented_graph(case.graph, case.leader) if case.leader is not None else case.graph

    @cached_property
    def modes(self) -> np.ndarray:
        """The nonzero eigenvalues of :attr:`loop_graph`'s ``Lhat``, as complex floats.

        From :func:`verify.spectrum.nonzero_eigenvalues`: the zero removed exactly, never by a
        threshold (for a leader, the pinned Laplacian's eigenvalues).

        Raises
        ------
        sim.CaseError
            When :attr:`loop_graph` has no spanning tree (no mode to read).
        """
        return nonzero_eigenvalues(self.loop_graph)

    @cached_property
    def compromised(self) -> tuple[int, ...]:
        """The agents the attack affects directly (Def. 2), 0-based (:func:`verify.attacks.compromised_agents`)."""
        return compromised_agents(attack_tables(self.spec), self.values.B)

    @cached_property
    def injected(self) -> tuple[int, ...]:
        """The agents with a nonzero injection ``B f_i`` (eq. 10), 0-based (:func:`verify.attacks.injected_agents`)."""
        return injected_agents(attack_tables(self.spec), self.values, self.laplacian)

    @cached_property
    def signals(self) -> tuple[WholeSignal, ...]:
        """Each attacked agent's whole signal per channel, where not identically zero (:func:`verify.attacks.agent_signals`)."""
        return agent_signals(attack_tables(self.spec), self.values.B)


def every_listed_agent_compromised(inst: CaseInstance) -> bool:
    """At least one table, and every agent a table names has a nonzero injection (Def. 2, :attr:`CaseInstance.compromised`)."""
    listed = listed_agents(inst.spec)
    return bool(listed) and inst.compromised == listed


def graph_of(spec: dict[str, Any]) -> Digraph:
    """The digraph of a case dict: the prepare step of the claims about graphs alone."""
    return Case.from_dict(spec).graph
