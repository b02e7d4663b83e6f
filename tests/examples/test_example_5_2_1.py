"""Ex. 5.2-1, static robust feedback linearisation (Lyapunov design), M̂ = 6I, N̂ = 0.

The book prints no number; it claims the gain effect (notes §4 item 23). The notes' own
numbers (q(0) = [0, 1], q̇(0) = [1, 0], 10 s) are regression values; the printed bounds
μ1 = 0.5, μ2 = 3.5 are wrong and must be reported as not reproduced.
"""

import numpy as np
import pytest

from armcontrol.examples import ex_5_2_1

pytestmark = pytest.mark.book


@pytest.fixture(scope="module")
def outcome():
    return ex_5_2_1.run(quick=True)


def test_gain_effect(outcome):
    """Item 23: max|e| falls ~4× from (50, 25) to (225, 30); more torque initially."""
    assert outcome.statement("with K_p = 225").reproduced
    assert outcome.statement("the high-gain case").reproduced
    low = np.abs(outcome.results["Kp=50, Kv=25"].error).max(axis=0)
    high = np.abs(outcome.results["Kp=225, Kv=30"].error).max(axis=0)
    assert low == pytest.approx([0.0924, 0.0446], abs=1e-3)
    assert high == pytest.approx([0.0218, 0.0111], abs=5e-4)
    assert np.all(low / high > 3.8)


def test_printed_bounds_are_reported_wrong(outcome):
    s = outcome.statement("(5.39)")
    assert not s.reproduced and "0.1716" in s.measured and "5.8284" in s.measured
    assert outcome.statement("M̂ = 6I satisfies").reproduced


def test_verdict(outcome):
    text = outcome.verdict
    assert "NOT REPRODUCED] (5.39)" in text
    assert "2 of 3 statements of the book reproduced" in text
