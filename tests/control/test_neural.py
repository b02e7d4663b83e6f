"""The NN controllers of chapter 8 (FunctionalLinkNN, TwoLayerNN) and the proofs' claims.

Proven here, each against an independent computation or along simulated runs on the *true*
arm (which the laws never see):

* the kernels equal a numpy evaluation of (8.36)/(8.40) and (8.51)/(8.58)/(8.60)/(8.61);
* the corrected tuning cancels the weight terms of L̇ exactly (8.64)→(8.65) for any ideal
  weights, and direct back-propagation's power form is Theorem 8.5-3's;
* the corrected b_W (8.50) zeroes the bracket of (8.48); the print does not;
* the RBF grid is the separable product (8.20) = exp(−½(x − x̄)ᵀP⁻¹(x − x̄)) with the ½ (N1);
* along continuous runs: L(t) − L(0) = ∫L̇ with L̇ of (8.44)/(8.65), L non-increasing wherever
  the state is outside the theorem's residual set (constants measured on the run), the power
  forms and passivity inequalities of Theorems 8.5-2 to 8.5-4;
* without PE (set point + bounded τ_d) the e-modified tuning keeps the weights bounded where
  direct back-propagation drifts; the tracking error ends below PD's at the same gains on the
  two-link arm and the PUMA 560; compiled and Python loops agree on both arms.
"""

import math

import numpy as np
import pytest

from armcontrol.control.base import Measurement
from armcontrol.control.neural import (
    ACTIVATIONS,
    BASES,
    TUNINGS,
    FunctionalLinkNN,
    RBFGrid,
    TwoLayerNN,
    activation,
    input_index,
    input_names,
)
from armcontrol.control.neural import analysis as an
from armcontrol.control.pd import PD
from armcontrol.model import inertia
from armcontrol.model.arms import get
from armcontrol.model.arms.puma560 import nominal_configuration
from armcontrol.sim import RigidArm, simulate
from armcontrol.sim.result import ARRAYS
from armcontrol.trajectory import Reference, Sinusoid

ARM = get("two_link", parameter_set="ex7.3-1")  # m = (0.8, 2.3) kg, viscous friction 3
CIRCLE = Sinusoid.create([0.0, 0.0], 1.0, 2 * math.pi, phase=[0.0, 0.5 * math.pi])
LAM, KV = 5.0, 20.0


def td(t):
    """A bounded disturbance on the two-link arm, (len(t), 2)."""
    t = np.atleast_1d(np.asarray(t, dtype=float))
    return np.stack([0.5 * np.sin(3 * t), 0.3 * np.cos(2 * t)], axis=1)


def two_layer(kv=KV, **kw):
    return TwoLayerNN.create(2, 10, LAM, kv, 20.0, 20.0, 0.05, 0.1, 10.0, seed=1, **kw)


def flnn(kv=KV, **kw):
    grid = RBFGrid.create([input_index(2, "q_d", 0), input_index(2, "q_d", 1)], -1.2, 1.2, 9)
    return FunctionalLinkNN.create(2, LAM, kv, kw.pop("F", 200.0), kw.pop("kappa", 0.01),
                                   grid=grid, **kw)  # fmt: skip


def random_state(rng, n=2):
    meas = Measurement(q=rng.uniform(-1, 1, n), qd=rng.uniform(-1, 1, n))
    ref = Reference(q=rng.uniform(-1, 1, n), qd=rng.uniform(-1, 1, n), qdd=rng.uniform(-1, 1, n))
    return meas, ref


def x_bar(meas, ref):
    e, ed = ref.q - meas.q, ref.qd - meas.qd
    return np.concatenate([[1.0], e, ed, ref.q, ref.qd, ref.qdd]), e, ed


# --------------------------------------------------------------------- names and shapes ----
def test_names_are_checked_and_the_message_lists_the_choices():
    with pytest.raises(ValueError, match=r"activation must be one of \('sigmoid', 'tanh'"):
        TwoLayerNN.create(2, 4, 1, 1, 1, 1, 0, 0, 0, activation="relu")
    with pytest.raises(ValueError, match=r"tuning must be one of \('augmented', 'backprop'\)"):
        TwoLayerNN.create(2, 4, 1, 1, 1, 1, 0, 0, 0, tuning="plain")
    with pytest.raises(ValueError, match=r"basis must be one of \('rbf', 'sigmoid'"):
        FunctionalLinkNN.create(2, 1, 1, 1, 0, basis="cmac")
    with pytest.raises(ValueError, match="grid"):
        FunctionalLinkNN.create(2, 1, 1, 1, 0)
    with pytest.raises(ValueError, match="gain F = -1.0: must be > 0"):
        TwoLayerNN.create(2, 4, 1, 1, -1.0, 1, 0, 0, 0)
    with pytest.raises(ValueError, match=r"V0 must be finite, shape \(11, 4\)"):
        TwoLayerNN.create(2, 4, 1, 1, 1, 1, 0, 0, 0, V0=np.zeros((10, 4)))
    with pytest.raises(ValueError, match="kappa"):
        TwoLayerNN.create(2, 4, 1, 1, 1, 1, -0.1, 0, 0)
    with pytest.raises(ValueError, match="kz must be a scalar or 2 numbers"):
        TwoLayerNN.create(2, 4, 1, 1, 1, 1, 0, [1, 2, 3], 0)
    with pytest.raises(ValueError, match='grid is for basis "rbf"'):
        FunctionalLinkNN.create(2, 1, 1, 1, 0, basis="tanh", hidden=3, grid=RBFGrid.create(0, 0, 1))
    with pytest.raises(ValueError, match="RBFGrid inputs must index x"):
        FunctionalLinkNN.create(2, 1, 1, 1, 0, grid=RBFGrid.create([10], -1, 1, 3))
    assert set(BASES) == {"rbf", *ACTIVATIONS} and TUNINGS == ("augmented", "backprop")


def test_state_layout_and_names():
    c = two_layer()
    assert c.state_size() == 11 * 2 + 11 * 10  # Ŵ (L+1)×n, V̂ (5n+1)×L (notes §1.6 shapes)
    names = c.state_names()
    assert names[0] == "W[0,1]" and names[22] == "V[0,1]" and len(names) == c.state_size()
    W, V = c.weights(c.initial_state(0, None, None))
    assert np.all(W == 0) and np.array_equal(V, c.V0)
    assert input_names(2)[1 + input_index(2, "qd_d", 1)] == "qd_d2"
    f = flnn()
    assert f.hidden == 81 and f.state_size() == 82 * 2


@pytest.mark.parametrize("name", ACTIVATIONS)
def test_activation_derivative_is_the_jacobian_diagonal(name):
    z = np.linspace(-6, 6, 41)
    s, ds = activation(name, z)
    h = 1e-6
    fd = (activation(name, z + h)[0] - activation(name, z - h)[0]) / (2 * h)
    np.testing.assert_allclose(ds, fd, atol=1e-8)
    closed = {"sigmoid": 1 / (1 + np.exp(-z)), "tanh": np.tanh(z), "gaussian": np.exp(-(z**2) / 2)}
    np.testing.assert_allclose(s, closed[name], atol=1e-15)
    assert np.all(np.isfinite(activation(name, [-800.0, 800.0])[0]))  # no overflow


# --------------------------------------------------------------------------- RBF basis ----
@pytest.mark.slow
@pytest.mark.book
def test_rbf_grid_is_the_separable_gaussian_of_8_20():
    """图 8.2.2: a 5 × 5 grid on [−1, 1]² → 25 units; (8.20) = exp(−½(x−x̄)ᵀP⁻¹(x−x̄))."""
    grid = RBFGrid.create([0, 1], -1.0, 1.0, 5, variance=[0.2, 0.3])
    assert grid.size == 25
    c = FunctionalLinkNN.create(2, 1.0, 1.0, 1.0, 0.0, grid=grid)
    rng = np.random.default_rng(0)
    X = np.hstack([np.ones((20, 1)), rng.uniform(-1.5, 1.5, (20, 10))])
    phi = c.features(X)
    assert np.all(phi[:, 0] == 1.0)  # the threshold unit: constants representable
    centres = np.array([(a, b) for a in grid.centres[0] for b in grid.centres[1]])
    P = np.diag([0.2, 0.3])
    d = X[:, None, 1:3] - centres[None]
    full = np.exp(-0.5 * np.einsum("kja,ab,kjb->kj", d, np.linalg.inv(P), d))
    np.testing.assert_allclose(phi[:, 1:], full, rtol=1e-13, atol=1e-15)


def test_random_feature_basis_is_the_fixed_first_layer():
    c = FunctionalLinkNN.create(2, 1.0, 1.0, 1.0, 0.0, basis="tanh", hidden=6, seed=5)
    x = np.random.default_rng(1).uniform(-1, 1, 11)
    x[0] = 1.0
    np.testing.assert_allclose(c.features(x), np.r_[1.0, np.tanh(c.basis.weights.T @ x)],
                               atol=1e-15)  # fmt: skip


# -------------------------------------------------------------- kernels against numpy ----
@pytest.mark.slow
def test_flnn_kernel_is_8_36_and_8_40():
    rng = np.random.default_rng(2)
    c = flnn(kappa=0.3, H=[1.0, 0.4])
    meas, ref = random_state(rng)
    W = rng.normal(size=(82, 2))
    x, e, ed = x_bar(meas, ref)
    r = ed + LAM * e
    phi = c.features(x)
    tau = W.T @ phi + KV * r
    rate = c.F @ (np.outer(phi, r) - 0.3 * np.linalg.norm(r) * W) @ c.H
    np.testing.assert_allclose(c.torque(0, meas, ref, W.ravel()), tau, rtol=1e-13)
    np.testing.assert_allclose(c.state_rate(0, meas, ref, W.ravel()), rate.ravel(), rtol=1e-12)


@pytest.mark.slow
@pytest.mark.parametrize("tuning", TUNINGS)
def test_two_layer_kernel_is_8_51_8_58_8_60_8_61(tuning):
    rng = np.random.default_rng(3)
    F = np.diag(rng.uniform(1, 2, 11)) + 0.1
    G = np.eye(11) * 3.0
    H = np.array([[1.0, 0.2], [0.2, 0.5]])
    c = TwoLayerNN.create(2, 10, [[3, 1], [1, 4]], [[20, 2], [2, 15]], F, G, 0.2, [0.3, 0.1],
                          7.0, tuning=tuning, activation="tanh", H=H, seed=4)  # fmt: skip
    meas, ref = random_state(rng)
    W, V = rng.normal(size=(11, 2)), rng.normal(size=(11, 10))
    z = np.r_[W.ravel(), V.ravel()]
    x, e, ed = x_bar(meas, ref)
    r = ed + c.lam @ e
    zz = V.T @ x
    s = np.r_[1.0, np.tanh(zz)]
    Sp = np.vstack([np.zeros(10), np.diag(1 - np.tanh(zz) ** 2)])  # σ̂', zero first row
    tau = W.T @ s + c.kv @ r + np.array([0.3, 0.1]) * (np.linalg.norm(z) + 7.0) * r
    a = s - Sp @ V.T @ x if tuning == "augmented" else s
    rn = np.linalg.norm(r)
    W_rate = F @ (np.outer(a, r) - 0.2 * rn * W) @ H
    V_rate = G @ (np.outer(x, Sp.T @ W @ r) - 0.2 * rn * V)
    np.testing.assert_allclose(c.torque(0, meas, ref, z), tau, rtol=1e-13)
    np.testing.assert_allclose(c.state_rate(0, meas, ref, z), np.r_[W_rate.ravel(),
                               V_rate.ravel()], rtol=1e-12, atol=1e-12)  # fmt: skip


def test_zero_output_weights_start_as_pd():
    """§8.4/§8.5: Ŵ(0) = 0 → the net's output is zero, the law is PD (plus K_z(‖Ẑ‖+Z_B) r)."""
    meas, ref = random_state(np.random.default_rng(5))
    pd = PD.create(2, KV * LAM, KV)
    f = flnn()
    z0 = f.initial_state(0, meas, ref)
    np.testing.assert_allclose(f.torque(0, meas, ref, z0), pd.torque(0, meas, ref, []),
                               rtol=1e-14)  # fmt: skip
    c = two_layer()
    z0 = c.initial_state(0, meas, ref)
    r = ref.qd - meas.qd + LAM * (ref.q - meas.q)
    extra = 0.1 * (np.linalg.norm(z0) + 10.0) * r
    np.testing.assert_allclose(c.torque(0, meas, ref, z0), pd.torque(0, meas, ref, []) + extra,
                               rtol=1e-14)  # fmt: skip


# --------------------------------------------------------------------- proof identities ----
@pytest.mark.book
@pytest.mark.parametrize("tuning", TUNINGS)
def test_corrected_tuning_cancels_the_weight_terms_of_the_lyapunov_rate(tuning):
    """(8.64)→(8.65) with the corrected (8.60): for any ideal (W, V),
    d/dt[½tr W̃ᵀF⁻¹W̃H⁻¹ + ½tr ṼᵀG⁻¹Ṽ] = −rᵀ[W̃ᵀ(σ̂ − σ̂'V̂ᵀx̄) + Ŵᵀσ̂'Ṽᵀx̄] + κ‖r‖tr Z̃ᵀẐ
    (augmented); backprop leaves rᵀW̃ᵀσ̂'V̂ᵀx̄ over (Thm 8.5-3's power forms)."""
    rng = np.random.default_rng(6)
    F = np.diag(rng.uniform(1, 3, 11))
    G = np.diag(rng.uniform(1, 3, 11))
    H = np.diag([1.0, 0.3])
    kappa = 0.0 if tuning == "backprop" else 0.4
    c = TwoLayerNN.create(2, 10, LAM, KV, F, G, kappa, 0, 0, tuning=tuning, H=H, seed=1)
    meas, ref = random_state(rng)
    W_hat, V_hat = rng.normal(size=(11, 2)), rng.normal(size=(11, 10))
    W, V = rng.normal(size=(11, 2)), rng.normal(size=(11, 10))
    z = np.r_[W_hat.ravel(), V_hat.ravel()]
    W_dot, V_dot = c.weights(c.state_rate(0, meas, ref, z))
    Wt, Vt = W - W_hat, V - V_hat
    lhs = -np.trace(Wt.T @ np.linalg.inv(F) @ W_dot @ np.linalg.inv(H)) - np.trace(
        Vt.T @ np.linalg.inv(G) @ V_dot
    )
    x, e, ed = x_bar(meas, ref)
    r = ed + LAM * e
    zz = V_hat.T @ x
    s, ds = activation("sigmoid", zz)
    sig = np.r_[1.0, s]
    spvx = np.r_[0.0, ds * zz]
    hidden = W_hat[1:].T @ (ds * (Vt.T @ x))
    rhs = -r @ (Wt.T @ (sig - spvx)) - r @ hidden
    rhs += kappa * np.linalg.norm(r) * (np.sum(Wt * W_hat) + np.sum(Vt * V_hat))
    if tuning == "backprop":
        rhs -= r @ (Wt.T @ spvx)
    assert lhs == pytest.approx(rhs, rel=1e-12, abs=1e-12)


@pytest.mark.book
def test_corrected_weight_bound_8_50_makes_the_bracket_of_8_48_vanish():
    kv_min, kappa, wb, c = 20.0, 0.1, 7.0, 3.0
    b_r, b_w = an.flnn_residual_bounds(kv_min, kappa, wb, 1.0, 2.0)
    assert b_r == pytest.approx((kappa * wb**2 / 4 + c) / kv_min)
    bracket = lambda r, w: kv_min * r - kappa * wb * w + kappa * w**2 - c  # noqa: E731
    assert bracket(0.0, b_w) == pytest.approx(0.0, abs=1e-12)
    assert bracket(b_r, wb / 2) == pytest.approx(0.0, abs=1e-12)
    _, printed = an.flnn_residual_bounds(kv_min, kappa, wb, 1.0, 2.0, printed=True)
    assert abs(bracket(0.0, printed)) > 0.1  # the print's √(κW_B²/4 + …) does not


def test_two_layer_bounds_tight_and_printed():
    b_r, b_z = an.two_layer_residual_bounds(20.0, 0.1, 0.5, 10.0, 4.0, c1=0.2, c2=0.1)
    c3 = 10.0 + 0.2 / 0.1
    assert b_r == pytest.approx((0.1 * c3**2 / 4 + 4.0) / 20.0)
    assert b_z == pytest.approx(c3 / 2 + math.sqrt(c3**2 / 4 + 4.0 / 0.1))
    p_r, p_z = an.two_layer_residual_bounds(20.0, 0.1, 0.5, 10.0, 4.0, 0.2, 0.1, printed=True)
    assert p_r > b_r and p_z > b_z  # (8.70), (8.71) carry the unneeded K_z − C₂ terms
    with pytest.raises(ValueError, match="K_z > C₂"):
        an.two_layer_residual_bounds(20.0, 0.1, 0.05, 10.0, 4.0, c2=0.1)


# ------------------------------------------------------------ along continuous runs ----
def continuous(controller, duration=6.0, kv_arm=ARM, q0=(0.0, 0.0)):
    return simulate(RigidArm(kv_arm, disturbance=td), controller, CIRCLE, duration,
                    q0=list(q0), output_interval=5e-4, substeps=1)  # fmt: skip


@pytest.fixture(scope="module")
def two_layer_run():
    c = two_layer(kv=50.0)
    res = continuous(c)
    W_hat, V_hat = c.weights(res.controller_state)
    V = V_hat[-1]  # any constant V serves; the final one keeps Ṽ small
    _, s, _ = an.hidden_signals(c, np.broadcast_to(V, V_hat.shape), an.nn_inputs(res))
    W, _ = an.ideal_output_weights(s, an.robot_function(ARM, c.lam, res), ridge=1e-2)
    return c, res, W, V, an.two_layer_terms(c, ARM, res, W, V)


@pytest.fixture(scope="module")
def flnn_run():
    c = flnn(kv=50.0)
    res = continuous(c)
    phi = c.features(an.nn_inputs(res))
    W, eps = an.ideal_output_weights(phi, an.robot_function(ARM, c.lam, res), ridge=1e-2)
    return c, res, W, eps


def quadrature(L, rel=1e-4):
    """The tolerance of an integrated identity on L: rel · max |L| (see assert_integrates)."""
    return rel * max(np.abs(L).max(), 1.0)


def assert_integrates(t, L, rate, rel=1e-4):
    """L(t) − L(0) = ∫₀ᵗ rate (the rate is L's derivative along the run), to the accuracy of
    Simpson's rule on 0.5 ms samples: at q₂ = 0 the arm's fastest mode is λ_min(M)/K_v ≈
    0.15/50 s = 3 ms, and the first milliseconds leave a gap of ~1e-5 of L."""
    gap = np.abs(L - L[0] - an.integral(t, rate)).max()
    assert gap <= quadrature(L, rel), gap


@pytest.mark.slow
@pytest.mark.book
def test_two_layer_lyapunov_rate_and_decrease_outside_the_residual_set(two_layer_run):
    """Thm 8.5-1: L (8.62) has L̇ (8.65); L̇ < 0 where ‖r‖ > b_r or ‖Z̃‖_F > b_Z (tight form,
    C₀ = max ‖w + τ_d‖ measured on the run, C₁ = C₂ = 0, Z_B = ‖Z‖_F of the ideal weights)."""
    c, res, W, V, terms = two_layer_run
    d = td(res.t)
    L = an.two_layer_lyapunov(c, ARM, res, W, V)
    Ld = an.two_layer_lyapunov_rate(c, terms, d)
    assert_integrates(res.t, L, Ld)
    c0 = np.linalg.norm(terms.w + d, axis=1).max()
    zb = math.sqrt(np.sum(W**2) + np.sum(V**2))
    b_r, b_z = an.two_layer_residual_bounds(50.0, c.kappa, c.kz, zb, c0)
    outside = (np.linalg.norm(terms.r, axis=1) > b_r) | (terms.z_tilde_norm > b_z)
    assert outside.sum() >= 50  # the initial error starts outside: the check bites
    assert Ld[outside].max() < 0
    both = outside[:-1] & outside[1:]
    assert np.diff(L)[both].max() < 0
    assert not outside[res.t >= 1.0].any()  # then the state stays in the residual set


@pytest.mark.slow
@pytest.mark.book
def test_flnn_lyapunov_rate_and_decrease_outside_the_residual_set(flnn_run):
    """Thm 8.4-1: L (8.41) has L̇ (8.44); L̇ < 0 where ‖r‖ > b_r (8.49) or ‖W̃‖_F > b_W (8.50,
    corrected), ε_M and d_B measured on the run."""
    c, res, W, eps = flnn_run
    d = td(res.t)
    L = an.flnn_lyapunov(c, ARM, res, W)
    Ld = an.flnn_lyapunov_rate(c, res, W, eps, d)
    assert_integrates(res.t, L, Ld)
    eps_m, d_b = np.linalg.norm(eps, axis=1).max(), np.linalg.norm(d, axis=1).max()
    b_r, b_w = an.flnn_residual_bounds(50.0, c.kappa, np.linalg.norm(W), d_b, eps_m)
    r = an.filtered_error(c.lam, res)
    w_tilde = W[None] - c.weights(res.controller_state)
    w_err = np.linalg.norm(w_tilde.reshape(len(res), -1), axis=1)
    outside = (np.linalg.norm(r, axis=1) > b_r) | (w_err > b_w)
    assert outside.sum() >= 20
    assert Ld[outside].max() < 0
    assert np.diff(L)[outside[:-1] & outside[1:]].max() < 0
    assert not outside[res.t >= 1.0].any()


@pytest.mark.slow
@pytest.mark.book
def test_thm_8_5_2_the_error_system_is_state_strictly_passive(two_layer_run, flnn_run):
    """L = ½rᵀMr (8.77): L̇ = rᵀξ₀ − rᵀK_v r (8.79), so ∫rᵀξ₀ ≥ ∫rᵀK_v r − L(0) for all t."""
    for c, res in ((two_layer_run[0], two_layer_run[1]), (flnn_run[0], flnn_run[1])):
        p = an.error_system_power(c, ARM, res, td(res.t))
        assert_integrates(res.t, p.storage, p.supply - p.dissipation)
        supplied = an.integral(res.t, p.supply)
        dissipated = an.integral(res.t, p.dissipation)
        assert np.all(supplied >= dissipated - p.storage[0] - quadrature(p.storage))
        kv_min = np.linalg.eigvalsh(c.kv).min()
        assert np.all(p.dissipation >= kv_min * np.sum(an.filtered_error(c.lam, res) ** 2, 1)
                      - 1e-9)  # fmt: skip


@pytest.mark.book
def test_thm_8_5_4_augmented_tuning_is_state_strictly_passive(two_layer_run):
    """Both weight-error blocks: L̇ = uᵀy − g with g = κ‖r‖(‖Z̃‖² − tr Z̃ᵀZ) (quadratic in
    ‖Z̃‖_F), and ∫uᵀy ≥ ∫g − L(0) (8.74)."""
    c, res, W, V, terms = two_layer_run
    for block in an.two_layer_weight_power(c, terms, W, V):
        assert_integrates(res.t, block.storage, block.supply - block.dissipation)
        supplied = an.integral(res.t, block.supply)
        dissipated = an.integral(res.t, block.dissipation)
        assert np.all(supplied >= dissipated - block.storage[0] - quadrature(block.storage))
    wb, vb = an.two_layer_weight_power(c, terms, W, V)
    rn = np.linalg.norm(terms.r, axis=1)
    wt = np.linalg.norm(terms.W_tilde.reshape(len(res), -1), axis=1)
    assert np.all(wb.dissipation >= c.kappa * rn * wt * (wt - np.linalg.norm(W)) - 1e-9)
    assert an.integral(res.t, wb.dissipation)[-1] > 0  # strictly dissipative along the run


@pytest.mark.book
def test_thm_8_5_3_backprop_tuning_is_passive():
    """Direct back-propagation (8.72): L̇_W = ⟨r, −W̃ᵀσ̂⟩, L̇_V = ⟨r, −Ŵᵀσ̂'Ṽᵀx̄⟩, g = 0 (passive,
    not strictly): ∫uᵀy ≥ −L(0)."""
    c = TwoLayerNN.backprop(2, 10, LAM, 50.0, 20.0, 20.0, seed=1)
    res = continuous(c, duration=3.0)
    W_hat, V_hat = c.weights(res.controller_state)
    W, V = W_hat[-1] + 1.0, V_hat[-1] - 0.5  # any constant ideal weights
    terms = an.two_layer_terms(c, ARM, res, W, V)
    for block in an.two_layer_weight_power(c, terms, W, V):
        assert np.all(block.dissipation == 0)
        assert_integrates(res.t, block.storage, block.supply)
        supplied = an.integral(res.t, block.supply)
        assert np.all(supplied >= -block.storage[0] - quadrature(block.storage))


@pytest.mark.slow
def test_flnn_weight_block_power_form(flnn_run):
    """§8.5.1, last paragraph: the e-modified FLNN tuning makes its weight block SSP."""
    c, res, W, _ = flnn_run
    p = an.flnn_weight_power(c, res, W)
    assert_integrates(res.t, p.storage, p.supply - p.dissipation)


# ----------------------------------------------------------------- closed-loop claims ----
def set_point_runs(duration):
    """Set point q_d = (0.5, 0.8), no PE, bounded τ_d of amplitude ~10 N·m: augmented tuning
    (κ = 0.05) against direct back-propagation at the same F, G."""
    ref = Sinusoid.create([0.5, 0.8], 0.0, 1.0)

    def dist(t):
        t = np.atleast_1d(np.asarray(t, dtype=float))
        return 10 * np.stack([np.sin(10 * t) + 0.7 * np.sin(2.3 * t),
                              np.cos(8 * t) + 0.5 * np.sin(1.7 * t)], axis=1)  # fmt: skip

    out = {}
    for name, c in (("augmented", TwoLayerNN.create(2, 10, LAM, KV, 20, 20, 0.05, 0.1, 10,
                                                    seed=1)),
                    ("backprop", TwoLayerNN.backprop(2, 10, LAM, KV, 20, 20, seed=1))):  # fmt: skip
        res = simulate(RigidArm(ARM, disturbance=dist), c, ref, duration, q0=[0.5, 0.8],
                       period=1e-3)  # fmt: skip
        out[name] = np.linalg.norm(res.controller_state, axis=1)
    return out


@pytest.mark.slow
@pytest.mark.book
def test_without_pe_backprop_drifts_and_e_modification_stays_bounded():
    """Thm 8.5-3 (passive only: boundedness needs PE) against Thm 8.5-4 (SSP: no PE needed)."""
    z = set_point_runs(40.0)
    bp, aug = z["backprop"], z["augmented"]
    quarters = bp[[len(bp) // 4, len(bp) // 2, 3 * len(bp) // 4, -1]]
    assert np.all(np.diff(quarters) > 0.02 * quarters[0])  # still growing at the end
    half = len(aug) // 2
    assert aug[half:].max() <= 1.1 * aug[:half].max()  # no trend
    assert bp[-1] > 1.5 * aug.max()


def final_error(res, window):
    return np.abs(res.error[res.t >= res.t[-1] - window]).max()


def test_two_link_error_ends_below_pd_at_the_same_gains():
    pd, fl, nn = PD.create(2, KV * LAM, KV), flnn(F=2000.0), two_layer()
    errors = {}
    for name, c in (("pd", pd), ("flnn", fl), ("nn", nn)):
        res = simulate(RigidArm(ARM), c, CIRCLE, 12.0, q0=[0, 0], period=1e-3)
        assert res.completed
        errors[name] = final_error(res, 4.0)
    assert errors["flnn"] < 0.2 * errors["pd"] and errors["nn"] < 0.2 * errors["pd"], errors


def puma_job():
    model = get("puma560", friction=False)
    qn = nominal_configuration()
    m = np.diag(inertia(model, qn))
    kv = KV * np.diag(m)
    plant = RigidArm(model.with_payload(2.0))
    ref = Sinusoid.create(qn, 0.5, 5.0)
    nn = TwoLayerNN.create(6, 10, LAM, kv, 50.0, 10.0, 0.01, 0.005 * m, 10.0, H=5 * m, seed=1)
    grid = RBFGrid.create([input_index(6, "q_d", 1), input_index(6, "q_d", 2)],
                          [qn[1] - 0.6, qn[2] - 0.6], [qn[1] + 0.6, qn[2] + 0.6], 5)  # fmt: skip
    fl = FunctionalLinkNN.create(6, LAM, kv, 200.0, 0.01, grid=grid, H=m)
    return plant, ref, PD.create(6, kv * LAM, kv), nn, fl


def test_puma_error_ends_below_pd_with_bounded_weights():
    plant, ref, pd, nn, fl = puma_job()
    e_pd = final_error(simulate(plant, pd, ref, 6.0, period=1e-3), 2.0)
    for c in (nn, fl):
        res = simulate(plant, c, ref, 6.0, period=1e-3)
        assert final_error(res, 2.0) < 0.1 * e_pd
        z = np.linalg.norm(res.controller_state, axis=1)
        assert z[-1] <= 1.2 * z.max() and np.isfinite(z).all()


def assert_same_runs(a, b):
    assert (a.info["loop"], b.info["loop"]) == ("python", "compiled")
    for name in ARRAYS:
        x, y = getattr(a, name), getattr(b, name)
        if x.size:
            scale = max(1.0, float(np.nanmax(np.abs(x))))
            np.testing.assert_allclose(x, y, rtol=0, atol=1e-12 * scale, err_msg=name)


@pytest.mark.parametrize("which", ["two-layer", "flnn"])
def test_compiled_and_python_loops_agree_on_the_puma(which):
    plant, ref, _, nn, fl = puma_job()
    c = nn if which == "two-layer" else fl
    kw = dict(period=1e-3)
    a = simulate(plant, c, ref, 0.08, compiled=False, **kw)
    b = simulate(plant, c, ref, 0.08, compiled=True, **kw)
    assert np.abs(b.controller_state[-1] - b.controller_state[0]).max() > 1e-6  # it learned
    assert_same_runs(a, b)


@pytest.mark.parametrize("which", ["two-layer", "flnn"])
def test_compiled_and_python_loops_agree_on_the_two_link_arm(which):
    c = two_layer() if which == "two-layer" else flnn()
    a = simulate(RigidArm(ARM, disturbance=td), c, CIRCLE, 0.2, q0=[0, 0], period=1e-3,
                 compiled=False)  # fmt: skip
    b = simulate(RigidArm(ARM, disturbance=td), c, CIRCLE, 0.2, q0=[0, 0], period=1e-3,
                 compiled=True)  # fmt: skip
    assert_same_runs(a, b)
