"""Ex. 6.2-2 (quick run): the book's statements and the derived checks are reproduced.

The translation prints no figure or number for this example; the numeric checks are those of
the notes' authors or of this implementation (see the example's docstring).
"""

import pytest

from armcontrol.examples import ex_6_2_2 as example

pytestmark = pytest.mark.book


@pytest.fixture(scope="module")
def outcome(tmp_path_factory):
    return example.run(out_dir=tmp_path_factory.mktemp("ex_6_2_2"), quick=True)


def test_every_statement_reproduced(outcome):
    failed = [s.text for s in outcome.statements if not s.reproduced]
    assert not failed, outcome.verdict
    assert any(s.source == "book" for s in outcome.statements)
    assert "NOT REPRODUCED" not in outcome.verdict


def test_figures_written(outcome):
    names = {f.name for f in outcome.files}
    assert {"errors.png", "torques.png", "states.png"} <= names
    assert all(f.exists() and f.stat().st_size > 0 for f in outcome.files)
