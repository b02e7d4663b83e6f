"""Ex. 6.6-2: least-squares identification of (m, b) with the corrected (6.145) (item 45)."""

import pytest

from armcontrol.examples import ex_6_6_2

pytestmark = pytest.mark.book


@pytest.fixture(scope="module")
def outcome():
    return ex_6_6_2.run(quick=True)


def test_convergence_under_infinite_information(outcome):
    assert outcome.statement("when λ_min(∫W_fᵀW_f) → ∞").reproduced


def test_information_identities(outcome):
    assert outcome.statement("P⁻¹(t) = P⁻¹(0)").reproduced
    assert outcome.statement("noise-free data").reproduced


def test_decaying_trajectory_and_printed_law(outcome):
    assert outcome.statement("q_d = 1 − e^{−2t}").reproduced
    assert outcome.statement("the printed (6.145)").reproduced
    assert outcome.all_reproduced
