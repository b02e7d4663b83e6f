"""Ex. 5.4-1, decoupled design (notes §4 item 24), on the Cartesian PP arm (no five-bar model)."""

import pytest

from armcontrol.examples import ex_5_4_1

pytestmark = pytest.mark.book


@pytest.fixture(scope="module")
def outcome():
    return ex_5_4_1.run(quick=True)


def test_exact_linear_error_dynamics(outcome):
    assert outcome.statement("with constant diagonal M").reproduced
    assert outcome.statement("the ch. 5 two-link arm is not decoupled").reproduced
    assert outcome.all_reproduced
