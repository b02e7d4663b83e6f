"""Ex. 7.2-1: DCAL on the two-link arm; the corrected regressor reaches |e| < 1e-8 rad within
the 20 s horizon, the printed (7.31) does not converge (notes-ch7-8 §2: their independent RK4
run gives |e| < 4e-9 on [15, 20] s, m̂ → (0.8, 2.3) and, with (7.31), |e| ≈ 0.38 and
m̂ → (−6.2, 11.4))."""

import numpy as np
import pytest

from armcontrol.examples import ex_7_2_1 as example

pytestmark = pytest.mark.book


@pytest.fixture(scope="module")
def outcome():
    return example.run(quick=True)


@pytest.mark.slow
def test_every_statement_reproduced(outcome):
    failed = [s.text for s in outcome.statements if not s.reproduced]
    assert not failed, outcome.verdict
    assert sum(s.source == "book" for s in outcome.statements) == 2


@pytest.mark.slow
def test_corrected_regressor_reaches_1e_8_and_the_printed_one_does_not(outcome):
    good, printed = outcome.results["DCAL"], outcome.results["DCAL, printed (7.31)"]
    assert good.t[-1] == pytest.approx(20.0) and printed.t[-1] == pytest.approx(20.0)
    late = good.t >= 15.0
    assert np.abs(good.error[late]).max() < 1e-8
    assert np.abs(good.error_rate[late]).max() < 1e-7
    assert np.abs(printed.error[printed.t >= 15.0]).max() > 0.1  # notes: ≈ 0.38
    assert printed.controller_state[-1] == pytest.approx([-6.2, 11.4], abs=0.1)


def test_numbers_of_the_notes(outcome):
    res = outcome.results["DCAL"]
    t, theta = res.t, res.controller_state
    assert np.abs(res.error[t <= 1]).max() == pytest.approx(0.0359, abs=5e-4)
    assert theta[-1] == pytest.approx([0.8, 2.3], abs=1e-6)
    assert theta[np.argmin(abs(t - 2))] == pytest.approx([0.874, 2.221], abs=2e-3)
    assert theta[np.argmin(abs(t - 5))] == pytest.approx([0.8016, 2.2972], abs=2e-4)
