"""Ex. 6.7-1 (quick run): the book's statements and the derived checks are reproduced.

The translation prints no figure or number for this example; the numeric checks are those of
the notes' authors or of this implementation (see the example's docstring). Measured here from
the run (Slotine–Li, λ = 2.5, K_v = 10, T_d = (2, 1) N m):

* "the estimates do not become unbounded" (book): |θ̂| < 50 kg throughout;
* "the error is no longer asymptotically stable" (book): max |e| for t > 10 s above 5e-3 rad;
* ‖r‖ stays inside ‖T_d‖/λ_min(K_v) = √5/10 = 0.2236 (derived: V̇ ≤ −K_v‖r‖² + ‖r‖‖T_d‖);
  the notes' value max ‖r‖ (t > 10 s) = 0.155, to 5e-3.
"""

import numpy as np
import pytest

from armcontrol.examples import run as run_example

pytestmark = pytest.mark.book


@pytest.fixture(scope="module")
def outcome():
    return run_example("6.7-1", quick=True)


def test_every_statement_reproduced(outcome):
    failed = [s.text for s in outcome.statements if not s.reproduced]
    assert not failed, outcome.verdict
    assert any(s.source == "book" for s in outcome.statements)
    assert "NOT REPRODUCED" not in outcome.verdict


def test_residual_set(outcome):
    res = outcome.results["disturbed"]
    late = res.t > 10
    r = res.error_rate + 2.5 * res.error
    bound = np.linalg.norm([2.0, 1.0]) / 10.0
    assert bound == pytest.approx(0.2236, abs=1e-4)
    assert np.linalg.norm(r[late], axis=1).max() < bound
    assert np.linalg.norm(r[late], axis=1).max() == pytest.approx(0.155, abs=5e-3)
    assert outcome.statement("residual_set").reproduced


def test_bounded_estimates_and_persistent_error(outcome):
    res = outcome.results["disturbed"]
    assert np.abs(res.controller_state).max() < 50
    assert outcome.statement("estimates_bounded").reproduced
    assert np.abs(res.error[res.t > 10]).max() > 5e-3
    assert outcome.statement("not_asymptotically_stable").reproduced
