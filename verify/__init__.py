"""Checkers: matrices in, Verdicts out; the small trusted kernel of exact and rigorous checks.

The trusted base
----------------
A ``proved`` (and a ``refuted``) rests only on exact rational arithmetic (flint
``fmpq_mat``, Python ``Fraction``) and on ball arithmetic whose balls enclose every rounding
error (flint ``arb``, ``acb``), in these modules:

* :mod:`verify.kernel`: the exact conversion of every input (:func:`to_fmpq_mat`), exact
  definiteness, the exact check of a Lyapunov certificate, rigorous eigenvalue enclosures
  and Schur certificates. It imports no solver.
* :mod:`verify.exact`: exact matrix assembly (Kronecker products, blocks, stacks) on the
  kernel's conversion.
* :mod:`verify.systems`: the paper's loops, Laplacians, attack injections and outputs, each
  built once, exactly, from the design's values as written.
* :mod:`verify.spectrum` (exact Laplacian rows, exact deflation, ball enclosures of the
  modes), :mod:`verify.modes` (ball arithmetic on ``A - [s] BK``, kernel-checked vertex
  certificates) and :mod:`verify.longrun` (exact minimal polynomials, roots located by balls).

The checks (:mod:`verify.consensus`, :mod:`verify.dare`, :mod:`verify.region`,
:mod:`verify.hinf`, :mod:`verify.certify`) and the exact parametric decisions
(:mod:`verify.parametric`, :mod:`verify.interval_region`, :mod:`verify.theta`) decide through
those modules; where one assembles a matrix of its own for the kernel to decide (the bounded real
lemma's in :func:`verify.hinf_norm.is_brl_certificate`, the DARE bracket's in
:mod:`verify.region`), it does so in exact
arithmetic with :mod:`verify.exact`; so do a paper's own design checks, which live in its
package (Theorem 5's ranges and the form V of (d16) in
``theorems/papers/mustafa_modares/theorem5_conditions.py``). Everything else only proposes: cvxpy with Clarabel
(:mod:`verify.solver`, driven by :mod:`verify.lyapunov` and :mod:`verify.hinf_norm`)
proposes certificates that the kernel re-checks exactly, and numpy/scipy floats propose
candidates (a DARE solution, a Lyapunov matrix, a bracket) or give estimates reported as
such (sweeps, DC gains, scans). The solver proposes, the kernel decides.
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
from verify.verdict import Status, Tolerance, Verdict, combine_statuses, to_jsonable

__all__ = [
    "SCHUR_MARGIN",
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
