"""Ex. 6.5-2: Slotine–Li on (a) sin t, (b) sin t + cos 3t with the printed data (6.125)–(6.126).

Claim (a) of the book — sin t is not PE and the estimates do not converge — is FALSE for
τ = m q̈ + b q̇ (notes §5 item 42): ∫_t^{t+2π}Y_dᵀY_d = πI and θ̂ → (1, 1). The example reports
those two statements as not reproduced; this test checks that it does, with the evidence.

Derived here: Y_d = [q̈_d, q̇_d]; for sin t, ∫_0^{2π} Y_dᵀY_d = diag(π, π); for sin t + cos 3t,
q̇_d = cos t − 3 sin 3t, q̈_d = −sin t − 9 cos 3t, so the integral is diag(82π, 10π) =
diag(257.61, 31.42) (the cross term integrates d(q̇_d²)/2 over a period: 0). "e → 0" (book) is
read as max |e| over the last 2 s below 2e-4 rad.
"""

import numpy as np
import pytest

from armcontrol.examples import run as run_example

pytestmark = [pytest.mark.book, pytest.mark.slow]


@pytest.fixture(scope="module")
def outcome():
    return run_example("6.5-2", quick=True)


def _window_integral(qd, qdd) -> np.ndarray:
    t = np.linspace(0.0, 2 * np.pi, 20001)
    Y = np.stack([qdd(t), qd(t)], axis=-1)
    return np.trapezoid(Y[:, :, None] * Y[:, None, :], t, axis=0)


def test_claim_a_sin_t_not_pe_is_false(outcome):
    W = _window_integral(np.cos, lambda t: -np.sin(t))
    np.testing.assert_allclose(W, np.pi * np.eye(2), atol=1e-6)
    s = outcome.statement("a_not_exciting")
    assert not s.reproduced and "[3.14159, 3.14159]" in s.measured
    s = outcome.statement("a_estimates_not_true")
    assert not s.reproduced and "DO converge" in s.measured


def test_the_estimates_converge_on_sin_t(outcome):
    res = outcome.results["sin"]
    k = abs(res.t - 10.0).argmin()
    assert res.controller_state[k] == pytest.approx([1.0007, 1.0012], abs=1e-4)
    assert outcome.statement("a_converges").reproduced


def test_claim_b_reproduced(outcome):
    assert outcome.statement("b_exciting").reproduced
    W = _window_integral(
        lambda t: np.cos(t) - 3 * np.sin(3 * t), lambda t: -np.sin(t) - 9 * np.cos(3 * t)
    )
    np.testing.assert_allclose(W, np.diag([82 * np.pi, 10 * np.pi]), atol=1e-5)
    assert f"diag({W[0, 0]:.2f}, {W[1, 1]:.2f})" in outcome.statement("b_exciting").measured
    for name in ("sin", "sin_cos3"):
        res = outcome.results[name]
        assert np.abs(res.error[res.t >= res.t[-1] - 2]).max() < 2e-4
    assert outcome.statement("b_converges").reproduced
    assert outcome.results["sin_cos3"].controller_state[-1] == pytest.approx([1.0, 1.0], abs=1e-4)


def test_derived_and_own_numbers(outcome):
    assert outcome.statement("sin_integral").reproduced
    assert outcome.statement("estimates_at_10_s").reproduced
    assert "NOT REPRODUCED" in outcome.verdict
