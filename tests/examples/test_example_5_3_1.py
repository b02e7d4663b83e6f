"""Ex. 5.3-1, direct passive controller with u2 = q̇_d (λ, K_p, K_v are documented defaults)."""

import pytest

from armcontrol.examples import ex_5_3_1

pytestmark = pytest.mark.book


@pytest.fixture(scope="module")
def outcome():
    return ex_5_3_1.run(quick=True)


def test_good_tracking_although_u2_not_in_l2(outcome):
    assert outcome.statement("good tracking").reproduced


def test_exact_loop_keeps_zero_error_without_u2(outcome):
    assert outcome.statement("with u2 = 0").reproduced
    assert outcome.all_reproduced
