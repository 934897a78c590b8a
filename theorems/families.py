"""The symbolic families' claim-facing part: what a decision over a family returns, and where a search proposes.

A paper's claims over parametric families decide a statement for all positive weights of
every digraph shape of a family with :mod:`verify.symbolic` (the shapes, their exact
Laplacians, :func:`verify.symbolic.sign_for_positive`; part of the trusted base). A
:class:`SymbolicResult` says

- ``holds=True`` only when sympy established the statement for every positive weight of
  every shape of the family;
- ``holds=False`` with a counterexample: explicit rational weights (or matrices) at
  which the statement fails, re-checked in exact arithmetic;
- ``holds=None`` when neither was reached.

Searches for counterexamples only propose weights (:func:`weight_grid`); every refutation
is decided exactly (flint / sympy rationals, :func:`verify.symbolic.exact_lhat`,
:func:`verify.symbolic.sympy_matrix`), never by floating point. A family's outcome rests on
:attr:`verify.verdict.DecidedBy.SYMBOLIC`. The statements themselves live in the papers'
claim modules (:mod:`theorems.papers`).
"""

from __future__ import annotations

import itertools
from collections.abc import Iterable, Sequence
from dataclasses import asdict, dataclass
from fractions import Fraction
from typing import Any

import sympy as sp

from verify.symbolic import GraphShape
from verify.verdict import to_jsonable

__all__ = [
    "GRID_WEIGHTS",
    "SymbolicResult",
    "matrix_text",
    "spanning_tree_family",
    "weight_grid",
]

#: Weights tried, in every combination, when searching a shape for a counterexample.
GRID_WEIGHTS = (1, 2, Fraction(1, 2))


# --- results ---------------------------------------------------------------------------


@dataclass(frozen=True)
class SymbolicResult:
    """The exact decision of one statement over a parametric family.

    Attributes
    ----------
    statement : str
        What was decided.
    holds : bool or None
        True: proved by sympy for every parameter value of the family; False: refuted by
        the exactly verified `counterexample`; None: undecided.
    family : str
        The family: graph shapes and the range of their parameters.
    instances : int
        Number of graph shapes covered (up to isomorphism).
    counterexample : dict or None
        Explicit parameter values where the statement fails: the graph as
        ``{"edges": [[from, to, weight], ...], "agents": N}`` (1-based; node 0 is the
        leader in pinned graphs), weights as ``int`` or ``Fraction``, and the witness.
    detail : str
        Which proof or which exact check decided, in a few sentences.
    parts : tuple of SymbolicResult
        Sub-statements decided alongside (a proof step, another reading), each with its
        own decision.
    """

    statement: str
    holds: bool | None
    family: str
    instances: int
    counterexample: dict[str, Any] | None
    detail: str
    parts: tuple[SymbolicResult, ...] = ()

    def to_dict(self) -> dict[str, Any]:
        """Return the fields as plain JSON data (rationals as ``"p/q"`` strings)."""
        return to_jsonable(asdict(self))


def weight_grid(count: int) -> Iterable[tuple[int | Fraction, ...]]:
    """Every assignment of :data:`GRID_WEIGHTS` to `count` edges, all ones first."""
    return itertools.product(GRID_WEIGHTS, repeat=count)


def matrix_text(M: sp.Matrix) -> list[list[str]]:
    """A matrix as rows of strings (for evidence)."""
    return [[str(x) for x in M.row(i)] for i in range(M.rows)]


def spanning_tree_family(max_nodes: int, shapes: Sequence[GraphShape]) -> str:
    """The family of :func:`spanning_tree_shapes` in words, for a :class:`SymbolicResult`."""
    return (
        f"all {len(shapes)} digraphs on 2..{max_nodes} nodes with a spanning tree (up to isomorphism), "
        "every edge weight a_ij a positive symbol"
    )
