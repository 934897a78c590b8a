"""Theorem 1 (eq. 6): with every A - c lambda_i BK Schur, consensus on (r^T kron A^k) x(0).

Decided exactly (:func:`.checks.check_theorem1`): the error ``A_c^k (I - 1 r^T kron I) x(0)``
tends to 0 for every ``x(0)`` iff ``A_c (I - 1 r^T kron I)`` is Schur. A proved or refuted instance
carries a ``consensus`` certificate (:func:`.checks.theorem1_certificate`).
"""

from __future__ import annotations

from theorems.claim import Claim

from .checks import check_theorem1, theorem1_certificate
from .fixtures import design_specs, paper_designs
from .hypotheses import ASSUMPTION_1, PROTOCOL

THEOREM_1 = Claim(
    id="theorem-1",
    where="Theorem 1, eq. (6)",
    statement="Let K be designed such that A - c lambda_i BK is Schur for i = 2..N. Then the final consensus value is "
              "x(k) = (r^T kron A^k) x(0) as k -> infinity",
    hypotheses=(ASSUMPTION_1, PROTOCOL),
    check=check_theorem1,
    paper_instances=paper_designs,
    strategy=design_specs,
    certificate=theorem1_certificate,
    method="Exact: the error A_c^k (I - 1 r^T kron I) x(0) tends to 0 iff A_c (I - 1 r^T kron I) is Schur; "
           "kernel certificate on exact rationals, simulation as cross-check.",
)

CLAIMS = (THEOREM_1,)
