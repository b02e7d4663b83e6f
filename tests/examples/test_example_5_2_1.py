"""Ex. 5.2-1, static robust feedback linearisation (Lyapunov design), M̂ = 6I, N̂ = 0.

The book prints no number; it claims the gain effect (notes §4 item 23). The notes' own
numbers (q(0) = [0, 1], q̇(0) = [1, 0], 10 s) are regression values; the printed bounds
μ1 = 0.5, μ2 = 3.5 are wrong and must be reported as not reproduced. Sources of the values:

* max |e| = (0.0924, 0.0446) and (0.0218, 0.0111) rad: the notes' computed values; "greatly
  reduced" read as more than 3.8× on both joints (this file's threshold);
* "a larger torque, at least initially" (book): joint 1's largest |τ| in the first second is
  larger with the high gains;
* the eigenvalues of M⁻¹ span [3 − 2√2, 3 + 2√2] = [0.1716, 5.8284] (derived from the closed
  form M = [[3 + 2c₂, 1 + c₂], [1 + c₂, 1]] of (3.46), m = a = 1: det M = 2 − c₂², trace 4 + 2c₂).
"""

import numpy as np
import pytest

from armcontrol.examples import run as run_example

pytestmark = pytest.mark.book


@pytest.fixture(scope="module")
def outcome():
    return run_example("5.2-1", quick=True)


@pytest.mark.slow
def test_gain_effect(outcome):
    """Item 23: max|e| falls ~4× from (50, 25) to (225, 30); more torque initially."""
    assert outcome.statement("error_greatly_reduced").reproduced
    assert outcome.statement("larger_initial_torque").reproduced
    low = np.abs(outcome.results["low_gain"].error).max(axis=0)
    high = np.abs(outcome.results["high_gain"].error).max(axis=0)
    assert low == pytest.approx([0.0924, 0.0446], abs=1e-3)
    assert high == pytest.approx([0.0218, 0.0111], abs=5e-4)
    assert np.all(low / high > 3.8)
    runs = outcome.results
    early = {k: np.abs(r.torque[r.t <= 1.0, 0]).max() for k, r in runs.items()}
    assert early["high_gain"] > early["low_gain"]


def test_printed_bounds_are_reported_wrong(outcome):
    c2 = np.cos(np.linspace(-np.pi, np.pi, 3601))
    trace, det = 4 + 2 * c2, 2 - c2**2
    # eigenvalues of M⁻¹ are 1/eig(M); eig(M) = (trace ± √(trace² − 4 det))/2
    disc = np.sqrt(trace**2 - 4 * det)
    mu1, mu2 = (1 / ((trace + disc) / 2)).min(), (1 / ((trace - disc) / 2)).max()
    assert mu1 == pytest.approx(3 - 2 * np.sqrt(2), abs=1e-6)
    assert mu2 == pytest.approx(3 + 2 * np.sqrt(2), abs=1e-6)
    s = outcome.statement("printed_bounds")
    assert not s.reproduced and f"{mu1:.4f}" in s.measured and f"{mu2:.4f}" in s.measured
    assert outcome.statement("mhat_condition").reproduced


def test_verdict(outcome):
    text = outcome.verdict
    assert "NOT REPRODUCED] (5.39)" in text
    assert "2 of 3 statements of the book reproduced" in text
    # the Lyapunov-form remark is a fact of the printed gains, a note, not a counted statement
    assert any("K_v = 2aI, K_p = 4a²I" in note for note in outcome.notes)
    assert not any("K_v = 2aI" in s.text for s in outcome.statements)
