"""Ex. 5.2-2, input–output design, M̂ = [[6, 1], [1, 2]], k_p = 225, k_v = 30.

The comparison claim is checked by simulation; (5.59) a = 0.72 is not reproducible (notes §2).
"""

import numpy as np
import pytest

from armcontrol.examples import ex_5_2_2

pytestmark = pytest.mark.book


@pytest.fixture(scope="module")
def outcome():
    return ex_5_2_2.run(quick=True)


def test_error_smaller_than_example_5_2_1_at_comparable_effort(outcome):
    assert outcome.statement("the error is much smaller").reproduced
    res = outcome.results["M̂=[[6,1],[1,2]], Kp=225, Kv=30"]
    assert np.abs(res.error).max(axis=0) == pytest.approx([0.0203, 0.0184], abs=1e-3)


def test_printed_uncertainty_bound_not_reproduced(outcome):
    s = outcome.statement("(5.59)")
    assert not s.reproduced and "14.000" in s.measured


def test_derived_and_own(outcome):
    assert outcome.statement("K_v = 2√K_p").reproduced
    assert outcome.statement("the sufficient condition").reproduced
    assert outcome.statement("max |e| = (0.020").reproduced
