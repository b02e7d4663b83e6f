"""Ex. 4.4-4, classical joint PD and PID, and the ±35 N·m torque limit.

Tests marked "book" check what the book states (PD k_p = 100 very bad, higher gains better, a DC
error in every PD run, PID removing it and still worse than PD-gravity, PD less bad than PID
under saturation); two book statements that the default initial state does not reproduce (the
78 N·m peak, "very bad" saturated runs) are asserted to be reported as NOT reproduced. The others
check what a correct implementation gives (DC ≈ G/k_p, Routh limit, own numbers, anti-windup).
"""

import numpy as np
import pytest

from armcontrol.examples import EXAMPLES, run
from armcontrol.examples.ex_4_4_3 import steady_window
from armcontrol.examples.ex_4_4_4 import period_means

pytestmark = [pytest.mark.book, pytest.mark.slow]


@pytest.fixture(scope="module")
def outcome():
    return run("4.4-4", quick=True)


def _steady(res):
    w = steady_window(res)
    return np.abs(res.error[w]).max(axis=0), res.error[w].mean(axis=0)


def test_registered():
    assert EXAMPLES["4.4-4"] == "armcontrol.examples.ex_4_4_4"


def test_book_pd_very_bad_at_low_gain_better_at_high_gain_with_dc_error(outcome):
    err, mean = zip(*(_steady(outcome.results[f"pd_{w}"]) for w in (10, 20, 50)),
                    strict=True)  # fmt: skip
    err, mean = np.array(err), np.array(mean)
    assert err[0, 0] > 0.1  # worse than the reference amplitude itself
    assert np.all(np.diff(err, axis=0) < 0) and np.all(err[2] < 0.1 * err[0])
    assert np.all(mean > 0.5 * err)  # a DC offset in every case
    _, mean_pdg = _steady(outcome.results["pd_gravity_50"])
    assert np.all(np.abs(mean_pdg) < 1e-3 * mean[2])  # unlike ex. 4.4-3


def test_book_pid_removes_the_dc_error_slowly_and_stays_worse_than_pd_gravity(outcome):
    pid = outcome.results["pid_50"]
    per = period_means(pid)[:, 0]
    assert np.all(np.diff(per) < 0) and per[-1] < 0.05 * per[0]
    assert per[1] > 0.3 * per[0]  # "takes a while": no fast decay
    err_pid, _ = _steady(pid)
    err_pdg, _ = _steady(outcome.results["pd_gravity_50"])
    assert np.all(err_pid > err_pdg)


def test_book_saturation_pd_less_bad_than_pid(outcome):
    pd = outcome.results["pd_50_saturated"]
    pid = outcome.results["pid_50_saturated"]
    assert np.abs(pd.torque).max() == pytest.approx(35.0)
    assert np.abs(pd.torque_commanded).max() > 100.0  # the limit really acts
    assert np.abs(pd.error[:, 0]).max() < np.abs(pid.error[:, 0]).max()


def test_book_statements_not_reproduced_are_reported(outcome):
    """From the default initial state: the PID peak is τ2(0) = 2500·0.1 = 250 N·m (book: 78),
    and saturation changes only the start-up (book: very bad). The verdict must say so."""
    assert outcome.results["pid_50"].torque.max() == pytest.approx(250.0)
    assert not outcome.statement("pid_torque_peak").reproduced
    assert not outcome.statement("saturation_very_bad").reproduced
    book = [s for s in outcome.statements if s.source == "book"]
    assert sum(s.reproduced for s in book) == len(book) - 2
    assert "6 of 8 statements of the book reproduced" in outcome.verdict


def test_correct_implementation_dc_error_is_gravity_over_kp_and_routh(outcome):
    """Derived: mean e ≈ G(0)/k_p = (29.4, 9.8)/k_p; k_i = 1000 Routh-stable only at high gain."""
    for w in (10, 20, 50):
        _, mean = _steady(outcome.results[f"pd_{w}"])
        np.testing.assert_allclose(mean * w**2, [29.4, 9.8], rtol=0.1)
    assert outcome.statement("routh_bound").reproduced


def test_own_numbers_and_anti_windup(outcome):
    """Own numbers (notes §2 'computed here') and problem 4.5-4's anti-windup."""
    err, mean = _steady(outcome.results["pd_20"])
    np.testing.assert_allclose(err, [0.0864, 0.0297], rtol=0.03)
    np.testing.assert_allclose(mean, [0.0730, 0.0242], rtol=0.03)
    plain = outcome.results["digital_pid_saturated"]
    aw = outcome.results["digital_pid_anti_windup"]
    assert np.abs(aw.error[:, 0]).max() < 0.6 * np.abs(plain.error[:, 0]).max()
    assert np.abs(aw.torque).max() <= 35.0 + 1e-12
    for s in outcome.statements:
        if s.source != "book":
            assert s.reproduced, s.text
