"""Ex. 5.2-5, Sugie 2-DOF: the printed K2 fails, the inferred PID passes, q = K1 q_d.

"K1 q_d → q_d" is false for this sinusoid: the steady error is |1 − K1(j)| q_d. Expected values
and their sources, all derived here from the book's data (ζ = 1, a1 = 2, b1 = b2 = 10, ω1 = 8,
ω2 = 12, q_d = [sin t, cos t]):

* K1(s) = ω1²/(s² + 2ζω1 s + ω1²) (5.88): |1 − K1(j)| = 0.2466, and the steady error
  e = (Im, Re)[(1 − K1(j)) e^{jt}] (from q = K1 q_d (5.87));
* the printed K2 = (a1 s + ω2)/(s(s + b2) + b1) on 1/s²: s⁴ + b2 s³ + b1 s² + a1 s + ω2, not
  Hurwitz; the inferred PID (b2ω2 s² + b1ω2² s + ω2³)/s: ω2³ p(s/ω2), p = s³ + b2 s² + b1 s + 1;
* "initially the torque and the error are too large" (book): read as the largest error in the
  first 2 s and joint 1's largest torque in the first 1 s both above 1.5× their steady values
  (t ≥ 7 s), this file's threshold.
"""

from types import SimpleNamespace

import numpy as np
import pytest

from armcontrol.examples import ex_5_2_5
from armcontrol.examples import run as run_example

pytestmark = pytest.mark.book

OMEGA1, ZETA, OMEGA2, A1, B1, B2 = 8.0, 1.0, 12.0, 2.0, 10.0, 10.0
RUN = "corrected"


@pytest.fixture(scope="module")
def outcome():
    return run_example("5.2-5", quick=True)


def _one_minus_k1():
    s = 1j
    return 1.0 - OMEGA1**2 / (s * s + 2 * ZETA * OMEGA1 * s + OMEGA1**2)


@pytest.mark.slow
def test_printed_k2_unstable_inferred_pid_stable(outcome):
    printed = np.roots([1.0, B2, B1, A1, OMEGA2])
    assert np.max(printed.real) > 0
    assert not outcome.statement("printed_k2_stabilises").reproduced
    pid = np.sort(np.roots([1.0, B2 * OMEGA2, B1 * OMEGA2**2, OMEGA2**3]).real)
    np.testing.assert_allclose(pid, OMEGA2 * np.sort(np.roots([1.0, B2, B1, 1.0]).real))
    assert np.all(pid < 0)
    assert outcome.statement("inferred_pid").reproduced


def test_initial_transient_and_steady_error(outcome):
    res = outcome.results[RUN]
    late = res.t >= 7.0
    amplitude = abs(_one_minus_k1())
    assert amplitude == pytest.approx(0.2466, abs=1e-4)
    steady = np.abs(res.error[late]).max(axis=0)
    assert steady == pytest.approx([amplitude, amplitude], abs=2e-4)
    z = _one_minus_k1() * np.exp(1j * res.t[late])
    np.testing.assert_allclose(res.error[late], np.column_stack([z.imag, z.real]), atol=1e-3)
    assert outcome.statement("steady_error_analytic").reproduced
    assert np.all(steady > 0.01)  # the error does not vanish
    assert not outcome.statement("error_vanishes").reproduced
    early_e = np.abs(res.error[res.t <= 2.0]).max()
    early_tau = np.abs(res.torque[res.t <= 1.0, 0]).max()
    assert early_e > 1.5 * steady.max()
    assert early_tau > 1.5 * np.abs(res.torque[late, 0]).max()
    assert outcome.statement("initially_too_large").reproduced


@pytest.mark.slow
def test_figures_are_written(outcome, tmp_path):
    m = SimpleNamespace(runs=outcome.results, labels=outcome.labels)
    files = ex_5_2_5.EXAMPLE.figures(m, tmp_path)
    assert files and all(p.exists() and p.stat().st_size > 0 for p in files)
