"""The front door for claim authors: everything a paper file needs, from one module.

A paper file (``dmas-verify claims --paper my_claims.py``) defines ``PAPER``, a
:class:`Paper`, whose claims are :class:`Claim` records (``id``, ``statement`` and
``check`` required, the rest defaulted); a check returns an :class:`Outcome` with a
:class:`Status` and what it rests on (:class:`DecidedBy`). Write it against this module
alone::

    from theorems.api import Claim, DecidedBy, Outcome, Paper, Status, rational

Everything here is re-exported from where it lives (:mod:`sim`, :mod:`verify`,
:mod:`theorems`); the names and their meaning are a contract
(docs/contracts.md, "The claim author's API").

One rational type: ``fmpq``
---------------------------
Exact numbers at this API are flint's ``fmpq`` and exact matrices flint's ``fmpq_mat``: the
two mix (``rational("1/2") * L``, ``L[0, 1] == rational(-1)``), and every exact matrix the
engine builds holds ``fmpq`` entries. Python's ``Fraction`` does not mix with them (``fmpq(1,
2) == Fraction(1, 2)`` is False, ``Fraction(1, 2) * L`` a TypeError), so convert once, at the
boundary: :func:`rational` takes an int, a str (``"0.1"``, ``"3/4"``), a ``Fraction``, a
``Decimal`` or an ``fmpq`` and returns the ``fmpq`` it spells; :func:`matrix` and
:func:`vector` do the same entry by entry. A float is refused: its binary value is rarely the
number meant (``0.1`` is not 1/10); write the decimal as a string or a ``Decimal``.
(:func:`verify.exact.to_fmpq_mat` takes floats as their binary values, when that is what is
meant.) Out of the exact world: ``float(q)`` for a number, :func:`to_float` for a matrix.
A few values the engine hands out are ``Fraction`` (``CaseInstance.values.c`` and
``.theta``): they compare with ints, but meet an ``fmpq`` only after :func:`rational`.

What is here
------------
* claims: :class:`Claim`, :class:`Hypothesis`, :class:`Instance`, :class:`Outcome`,
  :class:`Basis`, :func:`behaviour_status`, :class:`Paper`, :class:`CaseInstance` (a case
  dict typed once: ``.case``, ``.values``, ``.laplacian``, ``.left_null_vector``);
* verdicts: :class:`Status`, :class:`DecidedBy`;
* exact numbers and matrices: :func:`rational`, :func:`matrix`, :func:`vector`,
  :func:`entries`, :func:`eye`, :func:`zeros`, :func:`kron`, :func:`submatrix`,
  :func:`to_float`;
* graphs and Laplacians: :class:`Digraph`, :func:`exact_laplacian` (plain ``L = D - A``),
  :func:`exact_normalized_laplacian` (``Lhat = (I + D)^-1 L``), :func:`deflated` (one zero
  removed), :func:`exact_left_null_vector` (Lemma 1's ``r``);
* consensus of single integrators, ``x(k+1) = (I - step L) x(k)``:
  :func:`consensus_iteration` (``I - step L`` or ``I - step Lhat``, exactly),
  :func:`consensus_states` (the exact states), :func:`consensus_long_run` (consensus
  decided exactly), :func:`consensus_run` (floats, for figures), and the paper's protocol
  (3) on a whole design: :func:`consensus_verdict`;
* long runs of linear loops: :func:`response` (``x+ = M x + E w``, ``w+ = W w``, ``y = C
  x``, decided exactly), :class:`LongRun`, :class:`Behaviour` and its values
  :data:`CONVERGES`, :data:`BOUNDED`, :data:`UNBOUNDED`, :data:`UNDECIDED`; on an attacked
  case: :func:`decide` (a :class:`Decision` the campaign cross-checks by simulation),
  :func:`attack_response`, :func:`agent_output`, :func:`error_outputs`,
  :func:`edge_differences`; :func:`marginally_stable`, :func:`model_marginally_stable`;
* exact certificates of stability: :func:`is_lyapunov_certificate` (``X > 0`` and ``X -
  M^T X M > 0`` decided in rationals, for an ``X`` proposed in floats, e.g. by
  :func:`scipy.linalg.solve_discrete_lyapunov`: its binary values are taken as they are),
  :func:`schur_certificate` (``M`` Schur certified or refuted by ball arithmetic, or neither:
  ``.certified``, ``.refuted``, ``.detail``);
* cases and simulation: :class:`Case`, :func:`validate_spec` (a case dict checked against
  the case schema, a bad field one :class:`~sim.CaseError` naming its source; with
  ``spanning_tree=False`` digraphs without a spanning tree are admitted:
  ``Paper(validate=functools.partial(validate_spec, spanning_tree=False))``),
  :func:`simulate`;
* figures, as plot data (``Claim.figure`` returns a :class:`Figure`; the reports draw it):
  :class:`Figure` (titled panels), :class:`Panel` (titled :class:`Series`, a
  :class:`Scale` for ``y``, an optional horizontal :class:`Reference`), :func:`series` (a
  :class:`Series` from an iterable of floats);
* certificates (``Claim.certificate`` returns a :class:`Witness` for a proved or refuted
  instance, which the separate checker re-verifies; docs/certificates.md):
  :class:`Witness`, :func:`consensus_witness`, :func:`left_null_vector_witness`,
  :func:`quadratic_form_witness`;
* search strategies: :mod:`strategies` (:func:`digraphs`, with ``spanning_tree`` and
  ``strongly_connected``; :func:`cases`).
"""

from __future__ import annotations

import numbers
from typing import Any

import numpy as np
from flint import fmpq, fmpq_mat

from sim import Case, Digraph, consensus_run, simulate
from sim.case import validate_spec
from verify import Status
from verify.certificates import Witness, consensus_witness, left_null_vector_witness, quadratic_form_witness
from verify.consensus import consensus_verdict
from verify.exact import eye, kron, submatrix, to_float, zeros
from verify.kernel import KernelError, is_lyapunov_certificate, schur_certificate, to_fmpq, to_fmpq_mat
from verify.attacks import exact_left_null_vector, marginally_stable, model_marginally_stable
from verify.longrun import BOUNDED, CONVERGES, UNBOUNDED, UNDECIDED, Behaviour, LongRun, response
from verify.response import Decision, agent_output, attack_response, decide, edge_differences, error_outputs
from verify.spectrum import deflated, exact_laplacian, exact_normalized_laplacian
from verify.systems import consensus_iteration, consensus_long_run, consensus_states
from verify.verdict import DecidedBy

from . import strategies
from .claim import Basis, Claim, Hypothesis, Instance, Outcome, behaviour_status
from .instances import CaseInstance
from .plots import Figure, Panel, Reference, Scale, Series, series
from .registry import Paper
from .strategies import cases, digraphs

__all__ = [
    "BOUNDED",
    "Basis",
    "Behaviour",
    "CONVERGES",
    "Case",
    "CaseInstance",
    "Claim",
    "DecidedBy",
    "Decision",
    "Digraph",
    "Figure",
    "Witness",
    "consensus_witness",
    "left_null_vector_witness",
    "quadratic_form_witness",
    "Hypothesis",
    "Instance",
    "LongRun",
    "Outcome",
    "Panel",
    "Paper",
    "Reference",
    "Scale",
    "Series",
    "Status",
    "UNBOUNDED",
    "UNDECIDED",
    "agent_output",
    "attack_response",
    "behaviour_status",
    "cases",
    "consensus_iteration",
    "consensus_long_run",
    "consensus_run",
    "consensus_states",
    "consensus_verdict",
    "decide",
    "deflated",
    "digraphs",
    "edge_differences",
    "entries",
    "error_outputs",
    "exact_laplacian",
    "exact_left_null_vector",
    "exact_normalized_laplacian",
    "eye",
    "is_lyapunov_certificate",
    "kron",
    "marginally_stable",
    "matrix",
    "model_marginally_stable",
    "rational",
    "response",
    "schur_certificate",
    "series",
    "simulate",
    "strategies",
    "submatrix",
    "to_float",
    "validate_spec",
    "vector",
    "zeros",
]


def rational(x: Any, where: str = "x") -> fmpq:
    """The exact rational ``x`` spells, as the API's one rational type ``fmpq``.

    Parameters
    ----------
    x : int, str, Fraction, Decimal or fmpq
        ``"0.1"`` and ``Decimal("0.1")`` are 1/10, ``"3/4"`` is 3/4.
    where : str
        The value's name in error messages.

    Returns
    -------
    fmpq

    Raises
    ------
    KernelError
        For a float (write the decimal as a str or a Decimal: ``0.1`` is not 1/10), a bool,
        or anything that is not a finite real number.

    Examples
    --------
    >>> rational("0.1") == rational(1) / 10
    True
    >>> from fractions import Fraction
    >>> rational(Fraction(2, 6))
    1/3
    """
    if isinstance(x, (float, np.floating)):
        raise KernelError(f"{where} is the float {x!r}; expected an int, str, Fraction, Decimal or fmpq "
                          f"(a float's binary value is rarely the number meant: write '{x!r}' as a string)")
    if isinstance(x, np.integer):
        x = int(x)
    return to_fmpq(x, where)


def matrix(rows: Any, name: str = "M") -> fmpq_mat:
    """An exact matrix from rows of numbers, each read by :func:`rational` (an ``fmpq_mat`` as it is).

    Raises
    ------
    KernelError
        For a float entry (see :func:`rational`), an empty or ragged matrix, or an entry that
        is not a number.

    Examples
    --------
    >>> matrix([[1, "1/2"], ["0.25", 0]])
    [  1, 1/2]
    [1/4,   0]
    """
    if isinstance(rows, fmpq_mat):
        return rows
    if isinstance(rows, np.ndarray) and np.issubdtype(rows.dtype, np.inexact):
        raise KernelError(f"{name} is a numpy array of {rows.dtype}; expected rows of int, str, Fraction, Decimal or "
                          "fmpq (verify.exact.to_fmpq_mat takes floats as their binary values, if that is meant)")
    rows = rows.tolist() if isinstance(rows, np.ndarray) else rows
    if isinstance(rows, (str, numbers.Number)) or not all(isinstance(r, (list, tuple)) for r in rows):
        raise KernelError(f"{name} is {rows!r}; expected a list of rows (lists of numbers)")
    return to_fmpq_mat([[rational(v, f"{name}[{i}][{j}]") for j, v in enumerate(row)] for i, row in enumerate(rows)],
                       name)


def vector(values: Any, name: str = "x") -> fmpq_mat:
    """An exact column from numbers, each read by :func:`rational` (an ``fmpq_mat`` column as it is)."""
    if isinstance(values, fmpq_mat):
        return values
    return matrix([[v] for v in values], name)


def entries(M: fmpq_mat) -> list[list[fmpq]]:
    """The rows of an exact matrix as lists of ``fmpq``."""
    return [[M[i, j] for j in range(M.ncols())] for i in range(M.nrows())]
