"""Ex. 6.3-1 (quick run): the book's statements and the derived checks are reproduced.

The translation prints no figure or number for this example; the numeric checks are those of
the notes' authors or of this implementation (see the example's docstring).
"""

import pytest

from armcontrol.examples import ex_6_3_1 as example

pytestmark = pytest.mark.book


@pytest.fixture(scope="module")
def outcome():
    return example.run(quick=True)


def test_every_statement_reproduced(outcome):
    failed = [s.text for s in outcome.statements if not s.reproduced]
    assert not failed, outcome.verdict
    assert any(s.source == "book" for s in outcome.statements)
    assert "NOT REPRODUCED" not in outcome.verdict


def test_numbers(outcome):
    import numpy as np

    res = outcome.results["Slotine–Li"]
    assert res.controller_state[-1] == pytest.approx([0.8, 2.3], abs=1e-3)
    assert np.abs(res.error[res.t <= 2]).max(axis=0) == pytest.approx([0.038, 0.248], abs=2e-3)
