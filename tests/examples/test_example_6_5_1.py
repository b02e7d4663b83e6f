"""Ex. 6.5-1: Slotine–Li on q_d = 1 − e^{−2t} (single link); the book's claims and the
corrected PE argument (notes §5 item 41), with the documented defaults of ex. 6.5-2."""

import pytest

from armcontrol.examples import ex_6_5_1

pytestmark = pytest.mark.book


@pytest.fixture(scope="module")
def outcome(tmp_path_factory):
    return ex_6_5_1.run(out_dir=tmp_path_factory.mktemp("ex_6_5_1"), quick=True)


def test_book_claims_reproduced(outcome):
    assert outcome.statement("q_d = 1 − e^{−2t} is not persistently exciting").reproduced
    assert outcome.statement("the tracking error still converges").reproduced
    assert outcome.statement("the estimates do not converge").reproduced


def test_corrected_regressor_and_eigenvalues(outcome):
    s = outcome.statement("the PE regressor is Y_d = [q̈_d, q̇_d]")
    assert s.reproduced
    assert "(0, 5.0000)" in outcome.statement("q_d = 1").measured
    assert "1.677e-03" in outcome.statement("q_d = 1").measured


def test_estimates_freeze_at_the_notes_values(outcome):
    theta = outcome.results["1 - exp(-2t)"].controller_state[-1]
    assert theta == pytest.approx([1.3383, 1.5382], abs=2e-4)
    assert outcome.all_reproduced


def test_figures(outcome):
    files = outcome.files
    assert {f.name for f in files} == {
        "errors.png",
        "torques.png",
        "estimates.png",
        "excitation.png",
    }
    assert all(f.stat().st_size > 0 for f in files)
