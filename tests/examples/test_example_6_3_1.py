"""Ex. 6.3-1 (quick run): the book's statements and the derived checks are reproduced.

The translation prints no figure or number for this example; the numeric checks are those of
the notes' authors or of this implementation (see the example's docstring). Measured here:

* "the tracking error is asymptotically stable" (book): max |e| for t ≥ 5 s below 1e-4 rad;
* "the estimates stay bounded" (book): |θ̂| < 50 kg throughout;
* V = ½rᵀM(q)r + ½θ̃ᵀΓ⁻¹θ̃ (6.76) is non-increasing (derived), computed here from the run with
  the closed-form M (3.46) of the ch. 6 arm (m₁ = 0.8, m₂ = 2.3 kg, a₁ = a₂ = 1 m),
  r = ė + λe, λ = 2.5, Γ = 20I, θ = (0.8, 2.3); V(0) = 10.898 (notes-ch5-6's value; by hand:
  r(0) = (1, 1), M(0) = [[10, 4.6], [4.6, 2.3]], θ̃(0) = θ);
* this q_d is persistently exciting for two parameters: θ̂(8 s) = (0.8, 2.3) kg to 1e-3, and the
  transient max |e|(t ≤ 2 s) = (0.038, 0.248) rad (notes-ch5-6), to 2e-3.
"""

import numpy as np
import pytest

from armcontrol.examples import run as run_example

pytestmark = pytest.mark.book

M1, M2, LAMBDA, GAMMA, THETA = 0.8, 2.3, 2.5, 20.0, np.array([0.8, 2.3])


@pytest.fixture(scope="module")
def outcome():
    return run_example("6.3-1", quick=True)


def test_every_statement_reproduced(outcome):
    failed = [s.text for s in outcome.statements if not s.reproduced]
    assert not failed, outcome.verdict
    assert any(s.source == "book" for s in outcome.statements)
    assert "NOT REPRODUCED" not in outcome.verdict


def _lyapunov(res) -> np.ndarray:
    c2 = np.cos(res.q[:, 1])
    m11, m12 = (M1 + M2) + M2 + 2 * M2 * c2, M2 + M2 * c2
    r = res.error_rate + LAMBDA * res.error
    kinetic = 0.5 * (m11 * r[:, 0] ** 2 + 2 * m12 * r[:, 0] * r[:, 1] + M2 * r[:, 1] ** 2)
    theta_error = THETA - res.controller_state[:, :2]
    return kinetic + 0.5 * (theta_error**2).sum(axis=1) / GAMMA


def test_lyapunov_function_is_non_increasing(outcome):
    V = _lyapunov(outcome.results["slotine_li"])
    assert V[0] == pytest.approx(10.898, abs=1e-3)
    assert np.diff(V).max() <= 1e-9 * V[0]
    assert outcome.statement("lyapunov_non_increasing").reproduced


def test_stable_error_and_bounded_estimates(outcome):
    res = outcome.results["slotine_li"]
    assert np.abs(res.error[res.t >= 5]).max() < 1e-4
    assert outcome.statement("asymptotically_stable").reproduced
    assert np.abs(res.controller_state[:, :2]).max() < 50
    assert outcome.statement("estimates_bounded").reproduced


def test_numbers(outcome):
    res = outcome.results["slotine_li"]
    assert res.controller_state[-1] == pytest.approx([0.8, 2.3], abs=1e-3)
    assert np.abs(res.error[res.t <= 2]).max(axis=0) == pytest.approx([0.038, 0.248], abs=2e-3)
