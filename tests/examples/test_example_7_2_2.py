"""Ex. 7.2-2: the RCL on the two-link arm (quick: 5 of the 10 periods).

Expected values: the notes' independent simulation (notes-ch7-8 §2, RK4 with a delay buffer,
N = 6284 steps a period): max |e| per period 1.000, 0.272, 0.184, 0.124, 0.083, …; û_d keeps
a jump of k_L r(0) = 50·(1, 1) at every t = kT.
"""

import numpy as np
import pytest

from armcontrol.examples import ex_7_2_2 as example

pytestmark = [pytest.mark.book, pytest.mark.slow]


@pytest.fixture(scope="module")
def outcome():
    return example.run(quick=True)


def test_every_statement_reproduced(outcome):
    failed = [s.text for s in outcome.statements if not s.reproduced]
    assert not failed, outcome.verdict
    assert sum(s.source == "book" for s in outcome.statements) == 2


def test_peak_error_per_period_falls_as_in_the_notes(outcome):
    res = outcome.results["RCL"]
    T = 2 * np.pi
    peaks = [np.abs(res.error[(res.t >= j * T - 1e-9) & (res.t <= (j + 1) * T + 1e-9)]).max()
             for j in range(5)]  # fmt: skip
    np.testing.assert_allclose(peaks, [1.000, 0.272, 0.184, 0.124, 0.083], atol=2e-3)
    assert np.all(np.diff(peaks) < 0)


def test_theory_bound_reached_period_by_period(outcome):
    s = outcome.statement("the bound the theory gives")
    assert s.reproduced, s.measured
    s = outcome.statement("V̇ ≤ −k_p‖e‖²")
    assert s.reproduced, s.measured
