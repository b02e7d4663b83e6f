"""Ex. 9.2-2 (quick run): the ellipse's frame, the printed (9.30), (9.31), (9.33) refuted and
corrected, the decomposition of the plant's force, and a press that finds the matching normal."""

import numpy as np
import pytest

from armcontrol.examples import ex_9_2_2 as example

pytestmark = pytest.mark.book


@pytest.fixture(scope="module")
def outcome():
    return example.run(quick=True)


@pytest.mark.slow
def test_every_statement_reproduced(outcome):
    failed = [s.text for s in outcome.statements if not s.reproduced]
    assert not failed, outcome.verdict


def test_the_corrections_by_hand():
    """At q₂ = 0.5 on the ellipse (q₁ = √3): the printed v has norm 2/√1.75, the corrected
    u = (√3/2, 1)/√1.75 and v = (−1, √3/2)/√1.75 (notes-ch9-10-app §2)."""
    q = example.on_ellipse(0.5)
    assert q[0] == pytest.approx(np.sqrt(3.0))
    pv, pu, pJ = example.printed(q[None])
    assert np.linalg.norm(pv[0]) == pytest.approx(2 / np.sqrt(1.75))
    u, v = example.corrected(q[None])
    np.testing.assert_allclose(u[0], np.array([np.sqrt(3) / 2, 1.0]) / np.sqrt(1.75))
    np.testing.assert_allclose(v[0], np.array([-1.0, np.sqrt(3) / 2]) / np.sqrt(1.75))
    np.testing.assert_allclose(example.tangent_929(0.5), v[0], atol=1e-15)


@pytest.mark.slow
def test_the_press_numbers(outcome):
    r = outcome.results["press at q₂* = 0.5"]
    log = example.plant(0.0).contact_log(r)
    assert log.penetration[-1, 0] == pytest.approx(2.0 / 1000.0, abs=1e-8)  # f_n/K_e
