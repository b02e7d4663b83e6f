"""Ex. 5.2-4: compensating the quadratic velocity terms changes little on this trajectory."""

import pytest

from armcontrol.examples import ex_5_2_4

pytestmark = pytest.mark.book


@pytest.fixture(scope="module")
def outcome():
    return ex_5_2_4.run(quick=True)


def test_velocity_compensation_makes_no_significant_difference(outcome):
    assert outcome.statement("k = 150, p = 1").reproduced
    assert outcome.statement("own p = 10").reproduced
    assert outcome.all_reproduced
