"""Checkers: matrices in, Verdicts out; the small trusted kernel of exact and rigorous checks.

The trusted base
----------------
A ``proved`` (and a ``refuted``) rests only on exact rational arithmetic (flint
``fmpq_mat``, Python ``Fraction``), on exact symbolic algebra (sympy over rationals and
positive symbols) and on ball arithmetic whose balls enclose every rounding error (flint
``arb``, ``acb``), in exactly the modules of :data:`TRUSTED_MODULES`; :data:`RESTS_ON` says
which of them each rigorous :class:`verify.verdict.DecidedBy` rests on. A trusted module
imports only the standard library, flint, numpy, scipy, sympy, mpmath, :mod:`sim` and other
trusted modules (never the solver, the claim engine or the reports: a test reads every
import). The modules:

* :mod:`verify.kernel`: the exact conversion of every input (:func:`to_fmpq_mat`), exact
  definiteness, the exact check of a Lyapunov certificate, rigorous eigenvalue enclosures
  and Schur certificates. It imports no solver.
* :mod:`verify.exact`: exact matrix assembly (Kronecker products, blocks, stacks) on the
  kernel's conversion; :mod:`verify.verdict`: the statuses and the bases they rest on;
  :mod:`verify.memo`: the caches of exact results.
* :mod:`verify.systems`: the paper's loops, Laplacians, attack injections and outputs, each
  built once, exactly, from the design's values as written; :mod:`verify.loop` the loops'
  exact forms for the long-run decisions.
* :mod:`verify.spectrum` (exact Laplacian rows, exact deflation, ball enclosures of the
  modes), :mod:`verify.enclosure` (the balls), :mod:`verify.modes` (ball arithmetic on
  ``A - [s] BK``, kernel-checked vertex certificates) and :mod:`verify.longrun` (exact
  minimal polynomials, roots located by balls).
* :mod:`verify.response`: the attacked loops' exact responses (each ``[[attack]]`` table's
  generator in the state) and their long-run decisions; :mod:`verify.attacks` and
  :mod:`verify.imp`: the exact injection algebra (which agents an attack affects, each
  agent's whole signal and its minimal generator, marginal stability, Lemma 1's vector).
* :mod:`verify.symbolic`: digraph shapes with positive symbolic weights, their exact
  Laplacians and the sign of a rational function of positive weights (sympy);
  :mod:`verify.parametric`: rational functions of one parameter; :mod:`verify.theta`: the
  resilient loop's response as an exact function of theta (its limit as theta -> 0+, bounded
  for every theta in a range).
* The checks that decide through those modules without a solver: :mod:`verify.consensus`,
  :mod:`verify.dare` (scipy proposes the DARE solution, the kernel's enclosure decides),
  :mod:`verify.region` and :mod:`verify.interval_region` (certified coupling regions).

A paper's own design checks live in its package and decide through these modules the same
way (Theorem 5's ranges and the form V of (d16) in
``theorems/papers/mustafa_modares/theorem5_conditions.py``, assembled exactly with
:mod:`verify.exact`, decided by the kernel).

Everything else only proposes or reports: cvxpy with Clarabel (:mod:`verify.solver`,
driven by :mod:`verify.lyapunov` and :mod:`verify.hinf_norm`) proposes certificates that
the kernel re-checks exactly (:attr:`~verify.verdict.DecidedBy.SOLVER_CERTIFICATE`; the
exact assembly of the bounded real lemma's matrices, :func:`verify.hinf_norm.is_brl_certificate`
and :func:`verify.hinf_norm.is_box_brl_certificate`, still sits beside the solver driver, so
:mod:`verify.hinf` is not listed), and
numpy/scipy floats propose candidates (a DARE solution, a Lyapunov matrix, a bracket) or
give estimates reported as such (sweeps, DC gains, scans). The simulator's cross-check of
the long-run decisions is a second route outside the base (:mod:`theorems.crosscheck`).
The solver proposes, the kernel decides.
"""

from verify.kernel import (
    SCHUR_MARGIN,
    EigenvalueEnclosure,
    KernelError,
    SchurCertificate,
    eigenvalue_enclosures,
    is_lyapunov_certificate,
    is_positive_definite_exact,
    is_positive_definite_hermitian_exact,
    is_positive_semidefinite_exact,
    schur_certificate,
    to_fmpq_mat,
)
from verify.verdict import DecidedBy, Status, Tolerance, Verdict, combine_statuses, to_jsonable

#: Every module a ``proved`` or ``refuted`` rests on: the trusted base, as importable names.
TRUSTED_MODULES: tuple[str, ...] = (
    "verify.kernel",
    "verify.exact",
    "verify.verdict",
    "verify.memo",
    "verify.systems",
    "verify.loop",
    "verify.enclosure",
    "verify.spectrum",
    "verify.modes",
    "verify.longrun",
    "verify.response",
    "verify.imp",
    "verify.attacks",
    "verify.symbolic",
    "verify.parametric",
    "verify.theta",
    "verify.consensus",
    "verify.dare",
    "verify.region",
    "verify.interval_region",
)

_CORE = ("verify.kernel", "verify.exact", "verify.verdict")
_LOOPS = (*_CORE, "verify.memo", "verify.systems", "verify.loop", "verify.enclosure", "verify.spectrum", "verify.modes",
          "verify.longrun")

#: The modules each rigorous base (:attr:`DecidedBy.rigorous`) rests on: within :data:`TRUSTED_MODULES`, and with
#: every module they import (a test reads the imports).
RESTS_ON: dict[DecidedBy, tuple[str, ...]] = {
    DecidedBy.EXACT: (*_CORE, "verify.memo", "verify.systems", "verify.enclosure", "verify.spectrum", "verify.modes",
                      "verify.longrun", "verify.imp", "verify.attacks"),
    DecidedBy.SYMBOLIC: (*_CORE, "verify.longrun", "verify.symbolic", "verify.parametric", "verify.theta"),
    DecidedBy.BALL_ARITHMETIC: (*_LOOPS, "verify.consensus", "verify.dare", "verify.region", "verify.interval_region",
                                "verify.parametric"),
    DecidedBy.SOLVER_CERTIFICATE: _CORE,
    DecidedBy.LINEAR_STRUCTURE: (*_LOOPS, "verify.response", "verify.imp", "verify.attacks", "verify.parametric",
                                 "verify.theta"),
}

__all__ = [
    "RESTS_ON",
    "SCHUR_MARGIN",
    "TRUSTED_MODULES",
    "EigenvalueEnclosure",
    "KernelError",
    "SchurCertificate",
    "Status",
    "Tolerance",
    "Verdict",
    "combine_statuses",
    "eigenvalue_enclosures",
    "is_lyapunov_certificate",
    "is_positive_definite_exact",
    "is_positive_definite_hermitian_exact",
    "is_positive_semidefinite_exact",
    "schur_certificate",
    "to_fmpq_mat",
    "to_jsonable",
]
