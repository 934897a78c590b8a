"""Agent dynamics ``x_i(k+1) = A x_i(k) + B u_i(k)`` (eq. 1) and the paper's named models."""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from typing import Any

import numpy as np

from .errors import CaseError
from .values import ExactMatrix, matrix

# The Sentry AUV diving subsystem (w, q, z, theta) as printed in the simulation section.
_AUV_A = [
    ["0.65", "0.54", "0.0", "-0.0019"],
    ["0.21", "1.48", "0.0", "-0.01"],
    ["0.83", "0.84", "1.0", "0.99"],
    ["0.11", "1.21", "0.0", "0.99"],
]
_AUV_B = [["0.08", "0.13"], ["-0.13", "0.20"], ["0.02", "0.09"], ["-0.07", "0.09"]]
_AUV_K0 = [["-0.18", "-2.25", "0.13", "-0.21"], ["1.56", "5.39", "0.49", "1.59"]]

_NAMED: dict[str, dict[str, Any]] = {
    "auv-diving": {
        "A": _AUV_A,
        "B": _AUV_B,
        "K0": _AUV_K0,
        "source": "Sentry AUV diving subsystem, Sec. V-A (leader gain K0 as printed)",
    },
    "oscillator": {"A": [["0", "-1"], ["1", "0"]], "B": [["0"], ["1"]], "source": "eq. (d1)"},
    "single-integrator": {"A": [["1"]], "B": [["1"]], "source": "eq. (ex1)"},
}

NAMED_MODELS = tuple(_NAMED)


def _exact_entries(rows: list[list[str]]) -> list[list[Fraction]]:
    return [[Fraction(v) for v in row] for row in rows]


@dataclass(frozen=True, eq=False)
class AgentModel:
    """Identical linear agents ``x(k+1) = A x(k) + B u(k)``.

    Build with :meth:`from_matrices` or :meth:`named`, which validate.

    Parameters
    ----------
    A : numpy.ndarray
        ``n x n`` system matrix.
    B : numpy.ndarray
        ``n x m`` input matrix.
    A_exact, B_exact : tuple of tuples of Fraction, optional
        The exact rational entries the user wrote (decimal input), for rigorous checks.
    name : str, optional
        The named model it came from.
    K0 : numpy.ndarray, optional
        A leader feedback gain that comes with the named model (``auv-diving``).
    source : str, optional
        Where in the paper the matrices are printed.
    """

    A: np.ndarray
    B: np.ndarray
    A_exact: ExactMatrix | None = None
    B_exact: ExactMatrix | None = None
    name: str | None = None
    K0: np.ndarray | None = None
    source: str | None = None

    @property
    def n(self) -> int:
        """State dimension."""
        return self.A.shape[0]

    @property
    def m(self) -> int:
        """Input dimension."""
        return self.B.shape[1]

    @classmethod
    def from_matrices(cls, A: Any, B: Any, field: str = "agents", **extra: Any) -> AgentModel:
        """Validate ``A`` (square, finite) and ``B`` (as many rows as ``A``, finite).

        Entries may be floats, ints, Decimals or Fractions; exact values are kept.
        """
        a, a_exact = matrix(A, f"{field}.A", exact=True)
        b, b_exact = matrix(B, f"{field}.B", exact=True)
        if a.shape[0] != a.shape[1]:
            raise CaseError(f"{field}.A", f"has shape {a.shape[0]} x {a.shape[1]}; expected a square n x n matrix")
        if b.shape[0] != a.shape[0]:
            raise CaseError(
                f"{field}.B", f"has {b.shape[0]} rows; expected {a.shape[0]} (the rows of A)"
            )
        for arr in (a, b):
            arr.setflags(write=False)
        return cls(a, b, a_exact, b_exact, **extra)

    @classmethod
    def named(cls, name: str, field: str = "agents.model") -> AgentModel:
        """One of :data:`NAMED_MODELS`: ``auv-diving``, ``oscillator``, ``single-integrator``."""
        if name not in _NAMED:
            raise CaseError(field, f"expected one of {', '.join(NAMED_MODELS)}; found {name!r}")
        spec = _NAMED[name]
        k0 = None
        if "K0" in spec:
            k0, _ = matrix(_exact_entries(spec["K0"]), f"{field}.K0")
            k0.setflags(write=False)
        return cls.from_matrices(
            _exact_entries(spec["A"]), _exact_entries(spec["B"]), field, name=name, K0=k0, source=spec["source"]
        )
