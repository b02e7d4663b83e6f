"""Ex. 6.6-3: composite adaptive control (table 6.4), consistent and printed updates.

The book gives no numbers; the notes' values (1.041, 1.113) / (1.259, 1.180) on 1 − e^{−2t} are
reproduced, V of (6.159) is non-increasing for the consistent law only (item 46).
"""

import pytest

from armcontrol.examples import ex_6_6_3

pytestmark = pytest.mark.book


@pytest.fixture(scope="module")
def outcome(tmp_path_factory):
    return ex_6_6_3.run(out_dir=tmp_path_factory.mktemp("ex_6_6_3"), quick=True)


def test_book_claims(outcome):
    assert outcome.statement("the tracking error converges to zero").reproduced
    assert outcome.statement("the parameter error converges to zero").reproduced


def test_no_convergence_without_infinite_information(outcome):
    assert outcome.statement("on q_d = 1 − e^{−2t} θ̃ does NOT converge").reproduced
    assert outcome.statement("1 − e^{−2t}: θ̂ stops at (1.041, 1.113)").reproduced


def test_lyapunov_and_filter_identities(outcome):
    assert outcome.statement("consistent law: V").reproduced
    assert outcome.statement("printed law (constant Γ").reproduced
    assert outcome.statement("in-loop filtering is exact").reproduced
    assert outcome.statement("P⁻¹(t) = P⁻¹(0)").reproduced
    assert outcome.all_reproduced


def test_figures(outcome):
    files = outcome.files
    assert len(files) == 3 * 4 and all(f.stat().st_size > 0 for f in files)
