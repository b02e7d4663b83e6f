"""Example "8-nn" (quick run): chapter 8's claims on the two-link arm and the PUMA 560.

Chapter 8 prints no example and no number. Expected values and their sources:

* the book (§8.4, §8.5): with Ŵ(0) = 0 each net starts as the PD loop K_v r; derived here:
  q_d(0) = (0, 1), q(0) = 0, q̇_d(0) = (1, 0), so r(0) = ė(0) + Λe(0) = (1, 5) and
  K_v r(0) = (20, 100) N·m (Λ = 5, K_v = 20); the two-layer net adds K_z(‖Ẑ(0)‖_F + Z_B) r(0)
  (8.58), with Ẑ(0) = (0, V̂(0));
* the book: the nets improve on the PD loop, a larger K_v gives a smaller error, the weights stay
  bounded (UUB), and without PE direct back-propagation drifts while the augmented tuning does
  not (§8.5.1); the thresholds are this file's: each net at least 5× (two-link) or 10× (PUMA)
  below PD at the same gains (the nets learn the whole f(x), PD compensates none of it); the
  error falls strictly from K_v = 20 to 40 to 80; backprop's ‖Ẑ‖_F grows quarter by quarter and
  ends above the augmented run's largest.
"""

import numpy as np
import pytest

from armcontrol.examples import EXAMPLES, get
from armcontrol.examples import ex_8_nn as example
from armcontrol.examples import run as run_example
from armcontrol.examples.result import SOURCES

pytestmark = pytest.mark.book

LAM, KV = 5.0, 20.0


@pytest.fixture(scope="module")
def outcome(tmp_path_factory):
    return run_example("8-nn", out_dir=tmp_path_factory.mktemp("ex8"), quick=True)


def late(res, window):
    return np.abs(res.error[res.t >= res.t[-1] - window]).max()


def weights(res):
    return np.linalg.norm(res.controller_state, axis=1)


def test_registered():
    assert EXAMPLES.get("8-nn") == "armcontrol.examples.ex_8_nn"
    assert get("8-nn") is example


@pytest.mark.slow
def test_every_statement_reproduced(outcome):
    assert outcome.all_reproduced, outcome.verdict
    assert sum(s.source == "book" for s in outcome.statements) == 5
    assert all(s.source in SOURCES for s in outcome.statements)


@pytest.mark.slow
def test_each_law_starts_as_the_pd_loop(outcome):
    r = outcome.results
    r0 = np.array([1.0, LAM * 1.0])
    for law in ("pd", "flnn", "backprop"):
        np.testing.assert_allclose(r[f"two_link_{law}"].torque[0], KV * r0, rtol=0, atol=1e-9)
    net = example.two_layer()
    robust = float(net.kz[0]) * (np.linalg.norm(net.V0) + net.zb)
    np.testing.assert_allclose(r["two_link_two_layer"].torque[0], (KV + robust) * r0, atol=1e-9)
    assert outcome.statement("starts_as_pd").reproduced


@pytest.mark.slow
def test_pd_baseline_is_the_pd_law(outcome):
    """τ_k = K_v r_k on the logged samples of the PD run (K_v = 20, Λ = 5)."""
    res = outcome.results["two_link_pd"]
    r = res.error_rate + LAM * res.error
    np.testing.assert_allclose(res.torque_commanded, KV * r, atol=1e-9)


@pytest.mark.slow
def test_nets_beat_pd_on_both_arms(outcome):
    r = outcome.results
    pd2 = late(r["two_link_pd"], 5.0)
    for law in example.NN:
        assert late(r[f"two_link_{law}"], 5.0) < pd2 / 5, law
    pdp = late(r["puma_pd"], 2.5)
    for law in ("flnn", "two_layer"):
        assert late(r[f"puma_{law}"], 2.5) < pdp / 10, law
    assert outcome.statement("nets_beat_pd").reproduced
    assert outcome.statement("puma_nets_beat_pd").reproduced


@pytest.mark.slow
def test_larger_kv_smaller_error(outcome):
    r = outcome.results
    keys = ["two_link_two_layer", "two_link_two_layer_kv40", "two_link_two_layer_kv80"]
    errors = [late(r[k], 5.0) for k in keys]
    assert errors[0] > errors[1] > errors[2]
    assert outcome.statement("larger_kv_smaller_error").reproduced


@pytest.mark.slow
def test_weights_are_the_logged_state_and_start_at_zero_output(outcome):
    res = outcome.results["two_link_two_layer"]
    c = example.two_layer()
    W, V = c.weights(res.controller_state)
    assert np.all(W[0] == 0) and np.array_equal(V[0], c.V0)
    assert res.state_names[0] == "W[0,1]"
    for law in ("flnn", "two_layer"):
        z = weights(outcome.results[f"two_link_{law}"])
        assert np.isfinite(z).all() and z[-1] <= 1.2 * z[: z.size // 2].max(), law
    assert outcome.statement("weights_bounded").reproduced


@pytest.mark.slow
def test_no_pe_drift(outcome):
    bp = weights(outcome.results["no_pe_backprop"])
    aug = weights(outcome.results["no_pe_augmented"])
    quarters = [bp[int(f * (bp.size - 1))] for f in (0.25, 0.5, 0.75, 1.0)]
    assert np.all(np.diff(quarters) > 0)
    assert aug[aug.size // 2 :].max() <= 1.1 * aug[: aug.size // 2].max()
    assert bp[-1] > aug.max()
    assert outcome.statement("no_pe_drift").reproduced


@pytest.mark.slow
def test_figures_written(outcome):
    names = {p.name for p in outcome.files}
    for arm in ("two_link", "puma560"):
        assert {f"{arm}_errors.png", f"{arm}_torques.png", f"{arm}_weights.png"} <= names
    assert "no_pe_weights.png" in names
    assert all(p.stat().st_size > 1000 for p in outcome.files)
