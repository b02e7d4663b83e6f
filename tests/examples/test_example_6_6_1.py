"""Ex. 6.6-1: torque filtering, W_f φ = f*τ (corrected (6.143) and the initial-condition term),
and the printed (6.133) failing on the two-link arm (notes §5 items 43–44)."""

import pytest

from armcontrol.examples import ex_6_6_1

pytestmark = pytest.mark.book


@pytest.fixture(scope="module")
def outcome(tmp_path_factory):
    return ex_6_6_1.run(out_dir=tmp_path_factory.mktemp("ex_6_6_1"), quick=True)


def test_filtered_torque_identity(outcome):
    assert outcome.statement("τ_f = f*τ = W_f φ").reproduced


def test_misprints_and_initial_condition_term(outcome):
    assert outcome.statement("(6.143) W_f = [f*q̇, f*q̇] is a misprint").reproduced
    assert outcome.statement("from q̇(0) ≠ 0").reproduced
    assert outcome.statement("two-link arm").reproduced
    assert outcome.all_reproduced


def test_figures(outcome):
    files = outcome.files
    assert [f.name for f in files] == ["filtered_torque.png"] and files[0].stat().st_size > 0
