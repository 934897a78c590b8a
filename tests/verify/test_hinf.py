"""The hinf check: its systems are built exactly from the design as written, and the
kernel checks every certificate on those exact systems."""

from __future__ import annotations

import tomllib
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest
import sympy as sp
from flint import fmpq, fmpq_mat

from sim import Case, load_case
from verify import Status
from verify.hinf import MAX_BRL_STATES, gain_systems, hinf_verdict
from verify.hinf_norm import hinf_norm_brl, is_brl_certificate

from test_certify import REPRO  # tests/verify is on sys.path (rootdir-less test folders)

LEADER = """[agents]
A = [[0.65, 0.54], [0.21, 0.48]]
B = [[0.08], [0.13]]
[graph]
edges = [[1, 2], [2, 3]]
[gain]
K = [[0.35, 0.3]]
c = 1.9
[compensator]
theta = 0.35
[leader]
K0 = [[0.0, 0.0]]
listeners = [1]
[[attack]]
agent = 2
channel = "{channel}"
signal = "const"
"""


def _load(tmp_path: Path, text: str) -> Case:
    path = tmp_path / "design.toml"
    path.write_text(text, encoding="utf-8")
    return load_case(path)


def _sympy_error_loop(text: str, lhat: sp.Matrix) -> sp.Matrix:
    """The loop on (x - xhat, d) from the decimals of the TOML text, by sympy."""
    spec = tomllib.loads(text, parse_float=sp.Rational)
    A, B, K = (sp.Matrix(x) for x in (spec["agents"]["A"], spec["agents"]["B"], spec["gain"]["K"]))
    c, theta = sp.Rational(spec["gain"]["c"]), sp.Rational(spec["compensator"]["theta"])
    N, m = lhat.shape[0], B.shape[1]
    kron = sp.kronecker_product
    return sp.Matrix(sp.BlockMatrix([[kron(sp.eye(N), A) - c * kron(lhat, B * K), -kron(sp.eye(N), B)],
                                     [theta * c * kron(lhat, K), theta * sp.eye(N * m)]]))


def _fmpq(M: sp.Matrix) -> fmpq_mat:
    return fmpq_mat([[fmpq(int(sp.fraction(x)[0]), int(sp.fraction(x)[1])) for x in M.row(i)] for i in range(M.rows)])


def test_systems_are_the_exact_loop_of_the_decimals(tmp_path: Path) -> None:
    case = _load(tmp_path, REPRO)
    systems = gain_systems(case)
    lhat = sp.Matrix([[0, 0], [sp.Rational(-1, 2), sp.Rational(1, 2)]])  # path:2, agent 1 -> agent 2
    assert np.array_equal(case.graph.normalized_laplacian(sparse=False), np.array(lhat, dtype=float))
    full = systems[0]
    assert full.A_exact == _fmpq(_sympy_error_loop(REPRO, lhat))
    assert full.A_exact[4, 4] == fmpq(3, 10)  # theta as written, not the binary value of 0.3
    for s in systems:
        assert s.A_exact is not None and s.A.shape[0] <= MAX_BRL_STATES
        for X, Y in ((s.A, s.A_exact), (s.B, s.B_exact), (s.C, s.C_exact)):
            assert X.shape == (Y.nrows(), Y.ncols())
            assert all(X[i, j] == float(Fraction(int(Y[i, j].p), int(Y[i, j].q)))
                       for i in range(X.shape[0]) for j in range(X.shape[1]))


def test_reproduction_has_no_certified_gain_to_the_error(tmp_path: Path) -> None:
    v = hinf_verdict(_load(tmp_path, REPRO))
    assert v.status is Status.INCONCLUSIVE
    to_error = [g for g in v.evidence["gains"] if g["system"].endswith("x - xhat")]
    assert to_error and all(g["status"] == "inconclusive" and g["gamma_upper"] is None for g in to_error)
    assert all(g["loop_radius_upper"] >= 1 for g in to_error)


@pytest.mark.parametrize("channel", ["actuator", "sensor"])
def test_proved_gains_hold_on_the_exact_system(tmp_path: Path, channel: str) -> None:
    text = LEADER.format(channel=channel)
    case = _load(tmp_path, text)
    v = hinf_verdict(case)
    assert v.status is Status.PROVED
    full = gain_systems(case)[0]
    half = sp.Rational(1, 2)  # the followers' block of leader -> 1 -> 2 -> 3
    lhat = sp.Matrix([[half, 0, 0], [-half, half, 0], [0, -half, half]])
    exact = _sympy_error_loop(text, lhat)
    assert full.A_exact == _fmpq(exact)
    D = np.zeros((full.C.shape[0], full.B.shape[1]))
    r = hinf_norm_brl(full.A, full.B, full.C, D, exact=(full.A_exact, full.B_exact, full.C_exact, D))
    assert r.status is Status.PROVED
    assert is_brl_certificate(_fmpq(exact), full.B_exact, full.C_exact, D, r.P, r.gamma_upper)
