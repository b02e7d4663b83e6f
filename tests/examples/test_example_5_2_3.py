"""Ex. 5.2-3, dynamic compensator by factorisation: the printed data fail, the corrected pass.

(notes §2 Ex 5.2-3, §4 item 7, §5 #11). The book's performance claims are not reproduced with
the corrected family (its two poles at −1 set the bandwidth; k only adds a fast pole).
Expected values and their sources:

* the closed loops of 1/s² with the printed (5.74) C = (2s+1)/(s+1)² and the printed realisation
  (5.78)–(5.79) ẋ = −x + ke, u = (2+k)x + (1+2k)e, and with the corrected central compensator
  C = ((1+2k)s + k)/(s+k+2): characteristic polynomials derived here with numpy;
* "larger k gives better disturbance rejection" (book): read as max |e| 20 % smaller at
  k = 225 than at k = 25 on both joints (this file's threshold);
* "smaller than any previous controller" (book): against ex. 5.2-1's 225/30 run, max |e₁| =
  0.0218 rad (asserted by test_example_5_2_1.py);
* the own design tracks to within 0.3 rad (this implementation's regression bound).
"""

import numpy as np
import pytest

from armcontrol.examples import run as run_example

pytestmark = pytest.mark.book

K = 225.0


@pytest.fixture(scope="module")
def outcome():
    return run_example("5.2-3", quick=True)


def _closed_loop_roots(num, den):
    """Roots of s²·den(s) + num(s): 1/s² in unity feedback with C = num/den."""
    return np.roots(np.polyadd(np.polymul([1, 0, 0], den), num))


def _max_error(outcome, name):
    return np.abs(outcome.results[name].error).max(axis=0)


@pytest.mark.slow
def test_printed_factorisation_fails(outcome):
    printed_central = _closed_loop_roots([2, 1], [1, 2, 1])
    realised = _closed_loop_roots(
        np.polyadd(np.polymul([1 + 2 * K], [1, 1]), [K * (2 + K)]), [1, 1]
    )
    assert np.max(printed_central.real) > 0 and np.max(realised.real) > 0
    for key in ("printed_bezout", "printed_youla_stable", "printed_compensators_stabilise"):
        assert not outcome.statement(key).reproduced


@pytest.mark.slow
def test_corrected_family_passes(outcome):
    roots = np.sort(_closed_loop_roots([1 + 2 * K, K], [1, K + 2]).real)
    np.testing.assert_allclose(roots, [-K, -1.0, -1.0], atol=1e-6)
    assert outcome.statement("corrected_family").reproduced


def test_performance_claims_as_measured(outcome):
    """k only adds a pole at −k: k = 25 and 225 give the same (large) error."""
    e225 = _max_error(outcome, "central_k225")
    e25 = _max_error(outcome, "central_k25")
    assert not np.all(e225 < 0.8 * e25)
    assert np.allclose(e225, e25, rtol=0.05) and e225[0] > 1.0
    assert not outcome.statement("larger_k_rejects_better").reproduced
    own = _max_error(outcome, "own_p10")
    assert max(own[0], e225[0]) > 0.0218
    assert not outcome.statement("smallest_error").reproduced
    assert np.all(own < 0.3)
    assert outcome.statement("own_design_tracks").reproduced
