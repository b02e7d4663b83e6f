"""Ex. 9.2-1 (quick run): the incline's task space (9.20)–(9.21) and model (9.22) against the
contact plant, the static balance (9.13)/(9.15), and the figures."""

import numpy as np
import pytest

from armcontrol.examples import ex_9_2_1 as example

pytestmark = pytest.mark.book


@pytest.fixture(scope="module")
def outcome(tmp_path_factory):
    return example.run(out_dir=tmp_path_factory.mktemp("ex921"), quick=True)


@pytest.mark.slow
def test_every_statement_reproduced(outcome):
    failed = [s.text for s in outcome.statements if not s.reproduced]
    assert not failed, outcome.verdict
    assert sum(s.source == "book" for s in outcome.statements) == 2


@pytest.mark.slow
def test_numbers(outcome):
    # the press: f = (2, 0) N at u − u_e = f₁/k_e = 2 mm (k_e = 1000 N/m, ex. 9.2-3's value)
    log = example.plant().contact_log(outcome.results["press f = (2, 0) N"])
    n = np.array(example.NORMAL) / np.sqrt(2)
    assert log.force[-1] @ n == pytest.approx(2.0, abs=1e-6)
    # the slide: the unit viscous friction of (9.17) and μ = 0.2: v̇ = 1 − 0.4 = 0.6 m/s
    qd = outcome.results["press and slide f = (2, 1) N"].qd[-1]
    assert (qd[0] + qd[1]) / np.sqrt(2) == pytest.approx(0.6, abs=1e-4)


def test_figures_written(outcome):
    assert outcome.files and all(p.is_file() and p.stat().st_size > 0 for p in outcome.files)
