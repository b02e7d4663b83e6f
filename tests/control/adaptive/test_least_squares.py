"""Least squares (6.145)–(6.148), corrected to the prediction error (notes §5 item 45).

Item 10: d/dt P⁻¹ = W_fᵀW_f under Ṗ = −PW_fᵀW_fP, so P⁻¹(t) = P⁻¹(0) + ∫₀ᵗW_fᵀW_f; with
noise-free data θ̂(t) − θ = P(t)P⁻¹(0)(θ̂(0) − θ). Checked on an analytic regressor (P-form
integrated by scipy against the closed-form integral), on a simulated arm (identify), and with
the documented additions (forgetting, covariance reset).
"""

import numpy as np
import pytest
from scipy.integrate import quad_vec, solve_ivp

from armcontrol.control.adaptive.least_squares import LeastSquares, identify, spd_matrix
from armcontrol.control.adaptive.parametrisation import LinearParametrisation
from armcontrol.control.adaptive.slotine_li import SlotineLi
from armcontrol.model.arms.two_link import two_link_planar
from armcontrol.sim import RigidArm, simulate
from armcontrol.trajectory import Sinusoid

pytestmark = pytest.mark.slow

THETA = np.array([0.8, 2.3, -0.5])


def W_of(t):
    """An analytic 2 × 3 regressor."""
    return np.array([[np.sin(t), np.cos(2 * t), 1.0], [0.5 * t, np.sin(3 * t), np.exp(-t)]])


def _integrate(law, P0, theta0, T, forgetting_check=False):
    p = THETA.size

    def rate(t, x):
        W = W_of(t)
        theta, P = x[:p], x[p:].reshape(p, p)
        d_theta, d_P = law.rates(theta, P, W, W @ theta - W @ THETA)
        return np.concatenate([d_theta, d_P.ravel()])

    x0 = np.concatenate([theta0, P0.ravel()])
    sol = solve_ivp(rate, (0.0, T), x0, method="DOP853", rtol=1e-11, atol=1e-13)
    return sol.y[:p, -1], sol.y[p:, -1].reshape(p, p)


def test_information_form_of_the_riccati_law():
    """Item 10: P⁻¹(T) = P⁻¹(0) + ∫₀ᵀ W_fᵀW_f, and θ̂(T) − θ = P(T)P⁻¹(0)(θ̂(0) − θ)."""
    P0 = spd_matrix([4.0, 2.0, 1.0], 3, "P0")
    law = LeastSquares.create(3, P0)
    theta0 = np.zeros(3)
    T = 4.0
    theta, P = _integrate(law, P0, theta0, T)
    gram, _ = quad_vec(lambda s: W_of(s).T @ W_of(s), 0.0, T, epsabs=1e-12)
    expected = np.linalg.inv(P0) + gram
    np.testing.assert_allclose(np.linalg.inv(P), expected, rtol=1e-7)
    np.testing.assert_allclose(theta - THETA, P @ np.linalg.solve(P0, theta0 - THETA), atol=1e-8)
    assert np.abs(theta - THETA).max() < np.abs(theta0 - THETA).max()


def test_forgetting_information_form():
    """Addition: Ṗ = λP − PWᵀWP ⇔ d/dt P⁻¹ = −λP⁻¹ + WᵀW: P⁻¹(T) = e^{−λT}P₀⁻¹ + ∫e^{−λ(T−s)}WᵀW."""
    lam, T = 0.7, 3.0
    P0 = np.eye(3) * 2.0
    law = LeastSquares.create(3, P0, forgetting=lam)
    _, P = _integrate(law, P0, np.zeros(3), T)
    gram, _ = quad_vec(lambda s: np.exp(-lam * (T - s)) * W_of(s).T @ W_of(s), 0.0, T, epsabs=1e-12)
    np.testing.assert_allclose(
        np.linalg.inv(P), np.exp(-lam * T) * np.linalg.inv(P0) + gram, rtol=1e-7
    )


@pytest.fixture(scope="module")
def two_link_record():
    robot = two_link_planar("ex6.2-1").replace_link(0, viscous=0.4)
    par = LinearParametrisation.link_masses(robot)
    law = SlotineLi.create(par, 2.5, 10.0, 20.0, np.zeros(2))
    ref = Sinusoid.create([0.0, 0.0], amplitude=1.0, period=2 * np.pi)
    res = simulate(RigidArm(robot), law, ref, 3.0, q0=[0.0, 0.0], qd0=[0.0, 0.0],
                   output_interval=1e-3, substeps=2)  # fmt: skip
    return robot, par, res


def test_identify_recovers_the_two_link_masses(two_link_record):
    robot, par, res = two_link_record
    out = identify(par, res.t, res.q, res.qd, res.torque, bandwidth=2.0, P0=100.0)
    theta = par.theta_of(robot)
    assert np.abs(out.theta[-1] - theta).max() < 5e-3
    # the information identity on the record, up to P∫W_fᵀε with ε the O(h²) offline residual
    expected = out.P[-1] @ np.linalg.solve(100.0 * np.eye(2), -theta)
    np.testing.assert_allclose(out.theta[-1] - theta, expected, atol=1e-3)
    lam = np.linalg.eigvalsh(out.P)
    assert np.all(lam > 0) and lam[-1, -1] < lam[0, -1]  # P shrinks as information grows


def test_covariance_reset(two_link_record):
    robot, par, res = two_link_record
    out = identify(par, res.t, res.q, res.qd, res.torque, P0=10.0, reset_below=0.5)
    assert out.resets, "λ_min(P) falls below 0.5 on this record, so P must be reset"
    after = np.linalg.eigvalsh(out.P[list(out.resets)])
    np.testing.assert_allclose(after, 10.0)  # P ← P₀ at each reset
    assert np.abs(out.theta[-1] - par.theta_of(robot)).max() < 1e-2


def test_rejects_bad_settings():
    with pytest.raises(ValueError, match="positive definite"):
        LeastSquares.create(2, [[1.0, 2.0], [2.0, 1.0]])
    with pytest.raises(ValueError, match="symmetric"):
        spd_matrix([[1.0, 0.1], [0.0, 1.0]], 2, "P0")
    with pytest.raises(ValueError, match="forgetting"):
        LeastSquares.create(2, 1.0, forgetting=-1.0)
    with pytest.raises(ValueError, match="reset_below"):
        LeastSquares.create(2, 1.0, reset_below=2.0)
