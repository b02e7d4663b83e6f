"""Ex. 6.7-1 (quick run): the book's statements and the derived checks are reproduced.

The translation prints no figure or number for this example; the numeric checks are those of
the notes' authors or of this implementation (see the example's docstring).
"""

import pytest

from armcontrol.examples import ex_6_7_1 as example

pytestmark = pytest.mark.book


@pytest.fixture(scope="module")
def outcome():
    return example.run(quick=True)


def test_every_statement_reproduced(outcome):
    failed = [s.text for s in outcome.statements if not s.reproduced]
    assert not failed, outcome.verdict
    assert any(s.source == "book" for s in outcome.statements)
    assert "NOT REPRODUCED" not in outcome.verdict


def test_residual_set(outcome):
    import numpy as np

    res = outcome.results["T_d = (2, 1)"]
    r = res.error_rate + 2.5 * res.error
    assert np.linalg.norm(r[res.t > 10], axis=1).max() == pytest.approx(0.155, abs=5e-3)
