"""Ex. 9.2-1 (quick run): the incline's task space (9.20)–(9.21) and model (9.22) against the
contact plant, the static balance (9.13)/(9.15), and the figures.

Expected values and their sources:

* J = (1/√2)[[1, −1], [1, 1]] (book (9.21)) and h(q) = Jq (book (9.20)): to 1e-14;
* the model (9.22) with M = diag(1, 1), G = [9.8, 0], F = q̇ (book, unit masses of ex. 9.2-3):
  the plant's q̈ equals it to 1e-10 m/s²;
* the press τ = G + Jᵀ(2, 0) (derived from (9.13)/(9.15)): f = (2, 0) N, the tool
  f₁/k_e = 2/1000 m = 2 mm into the incline (k_e = 1000 N/m, ex. 9.2-3);
* the slide τ = G + Jᵀ(2, 1) (derived, force balance along v): 1 N = v̇ (unit viscous friction,
  JF = ẋ as J is orthonormal) + μ f₁ with μ = 0.2, f₁ = 2 N: v̇ = 0.6 m/s, f₂ = μ f₁ = 0.4 N.
"""

import numpy as np
import pytest

from armcontrol.examples import ex_9_2_1 as example
from armcontrol.examples import run as run_example

pytestmark = pytest.mark.book


@pytest.fixture(scope="module")
def outcome(tmp_path_factory):
    return run_example("9.2-1", out_dir=tmp_path_factory.mktemp("ex921"), quick=True)


@pytest.mark.slow
def test_every_statement_reproduced(outcome):
    assert outcome.all_reproduced, outcome.verdict
    assert [s.key for s in outcome.statements if s.source == "book"] == ["task_frame", "model"]


def test_the_printed_jacobian_is_the_task_frame():
    # (9.21) by hand: the task axes u = (−1, 1)/√2, v = (1, 1)/√2 in (q₂, q₁) world order
    J = np.array([[1.0, -1.0], [1.0, 1.0]]) / np.sqrt(2)
    np.testing.assert_allclose(example.J_BOOK, J, atol=1e-15)
    np.testing.assert_allclose(J @ J.T, np.eye(2), atol=1e-15)


@pytest.mark.slow
def test_the_model_against_the_plant(outcome):
    assert outcome.statement("model").reproduced
    check = example.model_check()
    assert check["model"] < 1e-10  # (9.22), book
    assert check["h"] < 1e-14 and check["J"] < 1e-14  # (9.20), (9.21), book
    assert check["MG"] < 1e-12  # M = diag(1, 1), G = [9.8, 0] (unit masses)


@pytest.mark.slow
def test_the_press(outcome):
    r = outcome.results["press"]
    n = np.array(example.NORMAL) / np.sqrt(2)
    t = np.array(example.TANGENT) / np.sqrt(2)
    assert r.contact.force[-1] @ n == pytest.approx(2.0, abs=1e-6)  # f₁ = 2 N (derived)
    assert r.contact.force[-1] @ t == pytest.approx(0.0, abs=1e-6)  # f₂ = 0 (derived)
    u = (r.q[-1, 0] - r.q[-1, 1]) / np.sqrt(2)
    assert u - 1 / np.sqrt(2) == pytest.approx(2.0 / 1000.0, abs=1e-8)  # f₁/k_e (derived)


@pytest.mark.slow
def test_the_slide(outcome):
    r = outcome.results["slide"]
    vdot = (r.qd[-1, 0] + r.qd[-1, 1]) / np.sqrt(2)
    assert vdot == pytest.approx(1.0 - 0.2 * 2.0, abs=1e-4)  # v̇ = 1 − μ f₁ (derived)
    t = np.array(example.TANGENT) / np.sqrt(2)
    assert r.contact.force[-1] @ t == pytest.approx(0.2 * 2.0, abs=1e-6)  # f₂ = μ f₁ (derived)


@pytest.mark.slow
def test_figures_written(outcome):
    names = {p.name for p in outcome.files}
    assert names == {"v.png", "contact_press_f_2_0_n.png", "contact_press_and_slide_f_2_1_n.png"}
    assert all(p.is_file() and p.stat().st_size > 0 for p in outcome.files)
