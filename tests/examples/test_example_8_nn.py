"""Example "8-nn" (quick run): chapter 8's claims on the two-link arm and the PUMA 560.

Chapter 8 prints no example and no number; the thresholds here are this test's: each NN at
least 5× (two-link) / 10× (PUMA) below PD at the same gains — the nets learn the whole f(x),
PD compensates none of it — and the independent checks are computed here from the runs.
"""

import numpy as np
import pytest

from armcontrol.examples import EXAMPLES, get
from armcontrol.examples import ex_8_nn as example
from armcontrol.examples.result import SOURCES

pytestmark = pytest.mark.book


@pytest.fixture(scope="module")
def outcome(tmp_path_factory):
    return example.run(out_dir=tmp_path_factory.mktemp("ex8"), quick=True)


@pytest.mark.slow
def test_every_statement_reproduced(outcome):
    failed = [s.text for s in outcome.statements if not s.reproduced]
    assert not failed, outcome.verdict
    assert sum(s.source == "book" for s in outcome.statements) >= 5
    assert all(s.source in SOURCES for s in outcome.statements)
    assert "NOT REPRODUCED" not in outcome.verdict


def test_registered():
    assert EXAMPLES.get("8-nn") == "armcontrol.examples.ex_8_nn"
    assert get("8-nn") is example


def late(res, window):
    return np.abs(res.error[res.t >= res.t[-1] - window]).max()


@pytest.mark.slow
def test_nets_beat_pd_on_both_arms(outcome):
    r = outcome.results
    pd2 = late(r["two-link, PD"], 5.0)
    for name in example.NN_NAMES:
        assert late(r[f"two-link, {name}"], 5.0) < pd2 / 5, name
    pdp = late(r["PUMA 560, PD"], 2.5)
    for name in ("FLNN (RBF)", "two-layer NN"):
        assert late(r[f"PUMA 560, {name}"], 2.5) < pdp / 10, name


def test_pd_baseline_is_the_pd_law(outcome):
    """τ_k = K_v r_k on the logged samples of the PD run (K_v = 20, Λ = 5)."""
    res = outcome.results["two-link, PD"]
    r = res.error_rate + 5.0 * res.error
    np.testing.assert_allclose(res.torque_commanded, 20.0 * r, atol=1e-9)


def test_weights_are_the_logged_state_and_start_at_zero_output(outcome):
    res = outcome.results["two-link, two-layer NN"]
    c = example.two_layer()
    W, V = c.weights(res.controller_state)
    assert np.all(W[0] == 0) and np.array_equal(V[0], c.V0)
    assert res.state_names[0] == "W[0,1]"


def test_no_pe_drift(outcome):
    bp = np.linalg.norm(outcome.results["no PE, backprop"].controller_state, axis=1)
    aug = np.linalg.norm(outcome.results["no PE, augmented"].controller_state, axis=1)
    assert bp[-1] > bp[len(bp) // 2] > bp[len(bp) // 4]
    assert aug.max() < bp[-1]


def test_figures_written(outcome):
    names = {p.name for p in outcome.files}
    for arm in ("two_link", "puma560"):
        assert {f"{arm}_errors.png", f"{arm}_torques.png", f"{arm}_weights.png"} <= names
    assert "no_pe_weights.png" in names
    assert all(p.stat().st_size > 1000 for p in outcome.files)
