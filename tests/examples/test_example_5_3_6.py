"""Ex. 5.3-6 (quick mode): the book's statements, the derived checks and the own numbers.

The translation prints no numbers for this example; see the module docstring of
armcontrol.examples.ex_5_3_6 for the defaults. Every statement the example generates must hold.
"""

import pytest

from armcontrol.examples import ex_5_3_6

pytestmark = pytest.mark.book


@pytest.fixture(scope="module")
def outcome():
    return ex_5_3_6.run(quick=True)


def test_statements_reproduced(outcome):
    failed = [s.text for s in outcome.statements if not s.reproduced]
    assert not failed, outcome.verdict


def test_verdict_and_table(outcome):
    assert outcome.example == "5.3-6"
    assert "Statements of the book" in outcome.verdict
    assert outcome.table().count("\n") >= 3
