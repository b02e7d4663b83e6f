"""Ex. 6.2-1 (quick run): the book's statements and the derived checks are reproduced.

The translation prints no figure or number for this example; the numeric checks are those of
the notes' authors or of this implementation (see the example's docstring). Measured here:

* "bounded but does not go to zero" (book): max |e| < 0.2 rad over the run, and above 1e-2 rad
  over its last period 2π (this file's reading);
* steady max |e| for t ≥ 5 s = (0.0138, 0.0450) rad (notes-ch5-6's computed value), to 5e-4.
"""

import numpy as np
import pytest

from armcontrol.examples import run as run_example

pytestmark = pytest.mark.book


@pytest.fixture(scope="module")
def outcome():
    return run_example("6.2-1", quick=True)


def test_every_statement_reproduced(outcome):
    res = outcome.results["fixed_estimate"]
    last = res.t >= res.t[-1] - 2 * np.pi
    assert np.abs(res.error).max() < 0.2 and np.abs(res.error[last]).max() > 1e-2
    assert outcome.statement("bounded_not_zero").reproduced
    failed = [s.text for s in outcome.statements if not s.reproduced]
    assert not failed, outcome.verdict
    assert any(s.source == "book" for s in outcome.statements)
    assert "NOT REPRODUCED" not in outcome.verdict


def test_steady_error_matches_the_notes(outcome):
    res = outcome.results["fixed_estimate"]
    steady = np.abs(res.error[res.t >= 5]).max(axis=0)
    assert steady == pytest.approx([0.0138, 0.0450], abs=5e-4)
