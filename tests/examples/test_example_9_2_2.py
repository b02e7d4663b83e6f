"""Ex. 9.2-2 (quick run): the ellipse's frame, the printed (9.30), (9.31), (9.33) refuted and
corrected, the decomposition of the plant's force, and a press that finds the matching normal.

Expected values and their sources:

* on the ellipse ¼q₁² + q₂² = 1 (book (9.27)) at q₂ = 0.5: q₁ = √3; the printed v (9.30) has
  norm 2/√(1 + 3q₂²) = 2/√1.75; the corrected u = ∇ψ/|∇ψ| = (√3/2, 1)/√1.75 and
  v = (−1, √3/2)/√1.75, equal to the book's (9.29) (derived here by hand, notes-ch9-10-app §2);
* (9.33) at q₂ = 0 (q₁ = 2): rows (1, 0), (0, 2) (book, evaluated in the test);
* the press τ = G + J_ntᵀ(q*)(2, 0) (derived): f_n = 2 N, f_t = 0 on a frictionless surface,
  δ = f_n/K_e = 2/1000 m; the tool ends within 5 mm of q* (the example's own bound: it stops
  where the normal matches, δ deep, not exactly at q*).
"""

import numpy as np
import pytest

from armcontrol.examples import ex_9_2_2 as example
from armcontrol.examples import run as run_example

pytestmark = pytest.mark.book


@pytest.fixture(scope="module")
def outcome(tmp_path_factory):
    return run_example("9.2-2", out_dir=tmp_path_factory.mktemp("ex922"), quick=True)


@pytest.mark.slow
def test_every_statement_reproduced(outcome):
    assert outcome.all_reproduced, outcome.verdict
    assert [s.key for s in outcome.statements if s.source == "book"] == ["tangent"]


def test_the_corrections_by_hand():
    q = example.on_ellipse(0.5)
    assert q[0] == pytest.approx(np.sqrt(3.0))
    pv, pu, pJ = example.printed(q[None])
    assert np.linalg.norm(pv[0]) == pytest.approx(2 / np.sqrt(1.75))
    u, v = example.corrected(q[None])
    np.testing.assert_allclose(u[0], np.array([np.sqrt(3) / 2, 1.0]) / np.sqrt(1.75))
    np.testing.assert_allclose(v[0], np.array([-1.0, np.sqrt(3) / 2]) / np.sqrt(1.75))
    np.testing.assert_allclose(example.tangent_929(0.5), v[0], atol=1e-15)
    # the printed normal (9.31) at q₂ = 0.5, (1, √3/2)/√1.75, is not ⊥ v:
    # u·v = (−1 + 3/4)/1.75 = −1/7 (derived by hand)
    assert pu[0] @ v[0] == pytest.approx(-1.0 / 7.0, abs=1e-12)
    _, _, J0 = example.printed(example.on_ellipse(0.0)[None])
    np.testing.assert_allclose(J0[0], [[1.0, 0.0], [0.0, 2.0]], atol=1e-15)


def test_the_force_decomposition():
    c = example.decomposition_check(samples=5)
    assert c["normal"] < 1e-9 and c["tangential"] < 1e-9  # the contact law (derived)
    assert c["printed"] > 0.1  # the printed normal (9.31) does not decompose it


@pytest.mark.slow
def test_the_press_numbers(outcome):
    r = outcome.results["press"]
    assert r.contact.penetration[-1, 0] == pytest.approx(2.0 / 1000.0, abs=1e-8)  # f_n/K_e
    fw = r.contact.force[-1]
    u, v = example.corrected(r.q[-1][None])
    fq = np.array([fw[1], fw[0]])  # the tool is at world (q₂, q₁)
    assert u[0] @ fq == pytest.approx(2.0, abs=1e-6)
    assert v[0] @ fq == pytest.approx(0.0, abs=1e-6)
    assert np.abs(r.q[-1] - example.on_ellipse(0.5)).max() < 5e-3


@pytest.mark.slow
def test_figures(outcome):
    assert {p.name for p in outcome.files} == {"path.png", "contact.png"}
    assert all(p.stat().st_size > 0 for p in outcome.files)
