"""Ex. 5.2-3, dynamic compensator by factorisation: the printed data fail, the corrected pass.

(notes §2 Ex 5.2-3, §4 item 7, §5 #11). The book's performance claims are not reproduced with
the corrected family (its two poles at −1 set the bandwidth; k only adds a fast pole).
"""

import numpy as np
import pytest

from armcontrol.examples import ex_5_2_3

pytestmark = pytest.mark.book


@pytest.fixture(scope="module")
def outcome():
    return ex_5_2_3.run(quick=True)


def test_printed_factorisation_fails(outcome):
    for prefix in ("(5.72)", "(5.75)", "the printed compensators"):
        assert not outcome.statement(prefix).reproduced


def test_corrected_family_passes(outcome):
    assert outcome.statement("corrected family").reproduced


def test_performance_claims_as_measured(outcome):
    """k only adds a pole at −k: k = 25 and 225 give the same (large) error."""
    assert not outcome.statement("larger k gives").reproduced
    assert not outcome.statement("the error is smaller than").reproduced
    e225 = np.abs(outcome.results["corrected central, k=225"].error).max(axis=0)
    e25 = np.abs(outcome.results["corrected central, k=25"].error).max(axis=0)
    assert np.allclose(e225, e25, rtol=0.05) and e225[0] > 1.0
    assert outcome.statement("the own design").reproduced
