"""Ex. 4.4-3, PD-gravity control of the two-link arm for several ω_n.

Tests marked "book" check what the book states (error shrinking with ω_n but never zero, zero DC
error, smaller torques at higher gains, links' errors differing). The others check what a correct
implementation gives: the printed sign (4.88) diverging, and this implementation's own numbers.
"""

import numpy as np
import pytest

from armcontrol.examples import EXAMPLES, run
from armcontrol.examples.ex_4_4_3 import OMEGAS, key, steady_window

pytestmark = [pytest.mark.book, pytest.mark.slow]


@pytest.fixture(scope="module")
def outcome():
    return run("4.4-3", quick=True)


def _steady(outcome, quantity):
    rows = []
    for w in OMEGAS:
        res = outcome.results[key(w)]
        rows.append(getattr(res, quantity)[steady_window(res)])
    return rows


def test_registered():
    assert EXAMPLES["4.4-3"] == "armcontrol.examples.ex_4_4_3"


def test_book_error_shrinks_with_omega_n_but_is_never_zero(outcome):
    err = np.array([np.abs(e).max(axis=0) for e in _steady(outcome, "error")])
    assert np.all(np.diff(err, axis=0) < 0)
    assert np.all(err > 1e-4)
    assert err[-1, 0] < err[0, 0] / 50  # ω_n 10 → 100: roughly 1/ω_n²
    assert outcome.statement("error_shrinks_with_gain").reproduced


def test_book_zero_dc_error(outcome):
    for e in _steady(outcome, "error"):
        assert np.all(np.abs(e.mean(axis=0)) < 0.01 * np.abs(e).max(axis=0))


def test_book_smaller_torques_at_higher_gain_and_links_differ(outcome):
    tau = np.array([np.abs(x).max(axis=0) for x in _steady(outcome, "torque")])
    assert np.all(np.diff(tau, axis=0) < 0)
    err = np.array([np.abs(e).max(axis=0) for e in _steady(outcome, "error")])
    assert np.all(err[:, 0] > 2 * err[:, 1])


def test_correct_implementation_printed_sign_diverges(outcome):
    """Derived (notes §5 #16): τ = −K_v ė − K_p e + G is positive feedback."""
    res = outcome.results["printed_sign"]
    assert res.info["status"].startswith("stopped")
    assert res.t[-1] < 1.0 and np.abs(res.error).max() > 100.0


def test_own_numbers(outcome):
    """Own numbers (notes §2 'computed here'): steady max |e| and |τ1| per ω_n."""
    err = np.array([np.abs(e).max(axis=0) for e in _steady(outcome, "error")])
    np.testing.assert_allclose(
        err, [[0.0702, 0.0285], [0.0146, 0.0060], [0.0022, 0.0009], [0.0005, 0.0002]],
        rtol=0.05, atol=5e-5,
    )  # fmt: skip
    tau1 = [np.abs(x[:, 0]).max() for x in _steady(outcome, "torque")]
    np.testing.assert_allclose(tau1, [37.28, 35.28, 34.66, 34.58], atol=0.05)
    assert outcome.all_reproduced and "NOT REPRODUCED" not in outcome.verdict
