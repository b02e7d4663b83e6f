"""Ex. 9.5-1 (quick run): the constraints of the incline and the ellipse, the reduced model,
and the reduced-state controller on the constrained plant (digital, with its K_f limit).

Expected values and their sources:

* ψ of the incline (q₁ − q₂)/√2 − 1/√2 and of the ellipse ¼q₁² + q₂² − 1 (book §9.5);
* λ_d = 4 N at the end (the reference: 2 N + 2 N ramped in at t = 2 s), so λ → 4 N by (9.126)
  (book: e_λ → 0), within 1e-2 N over the last second;
* the normal force f₁ = |∇ψ|λ (derived, problem 9.5-2): λ on the incline (|∇ψ| = 1),
  √(q₁²/4 + 4q₂²)λ = √(1 + 3x²)λ on the ellipse;
* the sampled force loop (derived in the test): a = e^(−2π·200·0.001), r = a − (1 − a)K_f
  = −0.0731 for K_f = 0.5; |r| < 1 needs K_f < (1 + a)/(1 − a) = 1.80, so K_f = 3 diverges.
"""

import math

import numpy as np
import pytest

from armcontrol.examples import ex_9_5_1 as example
from armcontrol.examples import run as run_example

pytestmark = pytest.mark.book

A = math.exp(-2 * math.pi * 200.0 * 1e-3)


@pytest.fixture(scope="module")
def outcome():
    return run_example("9.5-1", quick=True)


def test_the_sampled_loop_by_hand():
    assert A - (1 - A) * 0.5 == pytest.approx(-0.0731, abs=1e-4)
    assert (1 + A) / (1 - A) == pytest.approx(1.80, abs=5e-3)
    assert abs(A - (1 - A) * 3.0) > 1.0  # K_f = 3: |r| = 1.862 > 1
    assert example.R_PRED == pytest.approx(A - (1 - A) * 0.5)


def test_the_constraints_and_the_reduced_model():
    points = np.linspace(-0.8, 0.8, 5)
    for name, surface in (("incline", example.incline()), ("ellipse", example.the_ellipse())):
        c = example.reduced_check(name, surface, points)
        assert c["psi"] < 1e-14  # the book's ψ
        assert max(c["sigma"], c["mstar"], c["nstar"]) < 1e-9  # (9.112)–(9.117), derived


@pytest.mark.slow
def test_every_statement_reproduced(outcome):
    assert outcome.all_reproduced, outcome.verdict
    book = [s.key for s in outcome.statements if s.source == "book"]
    assert book == ["constraints", "position_error", "force_error"]


@pytest.mark.slow
def test_numbers(outcome):
    for key, surface in (("incline", example.incline()), ("ellipse", example.the_ellipse())):
        r = outcome.results[key]
        p = example.constrained_plant(surface)
        lam = p.multipliers(r.state[-1], r.torque[-1])[0]
        assert lam == pytest.approx(4.0, abs=1e-2)  # λ_d(end) = 4 N
        q1, q2 = r.q[-1]
        grad = math.hypot(q1 / 2, 2 * q2) if key == "ellipse" else 1.0
        f1 = np.linalg.norm(p.constraint(r.q[-1])["A"][0]) * lam
        assert f1 == pytest.approx(grad * lam, abs=1e-9)
        late = r.t >= r.t[-1] - 1.0
        assert np.abs(r.q_ref[late, 0] - r.q[late, 1]).max() < 5e-4  # (9.124)
    x = outcome.results["ellipse"].q[-1, 1]
    assert math.hypot(outcome.results["ellipse"].q[-1, 0] / 2, 2 * x) == pytest.approx(
        math.sqrt(1 + 3 * x * x), abs=1e-9
    )  # on the ellipse |∇ψ| = √(1 + 3x²) (problem 9.5-2)
    # the first sampled force-error ratios equal r (derived above)
    r = outcome.results["incline"]
    es = r.q_ref[:6, 1] - r.state[:6, 4]
    np.testing.assert_allclose(es[2:5] / es[1:4], A - (1 - A) * 0.5, atol=0.02)


@pytest.mark.slow
def test_the_unstable_gain_stops(outcome):
    bad = outcome.results["unstable"]
    assert bad.info["status"].startswith("stopped")
    # |r| = 1.862 per sample (derived): the force error grows 1e5-fold within ~20 samples
    assert bad.t[-1] < 0.1
