"""Ex. 6.7-2 (quick run): the book's statements and the derived checks are reproduced.

The translation prints no figure or number for this example; the numeric checks are those of
the notes' authors or of this implementation (see the example's docstring). Measured here from
the runs (Slotine–Li + K_d sgn(r), k_d = 3 > the disturbance, λ = 2.5):

* "the tracking error goes to zero despite T_d" (book): to the chatter floor of the 1 ms RK4,
  max |e| for t ≥ 5 s below 2e-3 rad;
* "the estimates stay bounded" (book): |θ̂| < 50 kg;
* with sat(r/φ), φ = 0.01, |r_i| ends within the layer's O(φ): below 2φ for t ≥ 5 s (own).
"""

import numpy as np
import pytest

from armcontrol.examples import run as run_example

pytestmark = pytest.mark.book

PHI = 0.01


@pytest.fixture(scope="module")
def outcome():
    return run_example("6.7-2", quick=True)


def test_every_statement_reproduced(outcome):
    failed = [s.text for s in outcome.statements if not s.reproduced]
    assert not failed, outcome.verdict
    assert any(s.source == "book" for s in outcome.statements)
    assert "NOT REPRODUCED" not in outcome.verdict


def test_numbers(outcome):
    sgn, sat = outcome.results["sign"], outcome.results["saturation"]
    assert np.abs(sgn.error[sgn.t >= 5]).max() < 2e-3
    assert np.abs(sgn.controller_state).max() < 50
    r = sat.error_rate + 2.5 * sat.error
    assert np.abs(r[sat.t >= 5]).max() < 2 * PHI
