"""The quantities of chapter 8's proofs along a simulated run (analysis only, not the laws).

Everything is evaluated at the logged samples of a :class:`~armcontrol.sim.result.Result`
(a continuous run, for identities in time) with the *true* arm, which the controllers never
see:

* the robot function f(x) = M(q)(q̈_d + Λė) + V_m(q, q̇)(q̇_d + Λe) + G(q) + F(q̇) (8.25), so
  that M ṙ = −V_m r + f + τ_d − τ (8.24, τ_d added: notes N2);
* ideal weights: the theorems hold for *any* constant W (and V) with ‖f − Wᵀσ(Vᵀx)‖ ≤ ε_M on
  the set the run visits, so :func:`ideal_output_weights` fits W by least squares on the run
  and returns the ε it leaves;
* the Lyapunov functions (8.41), (8.62) and their rates (8.44), (8.65);
* the residual-set radii (8.49)–(8.50) and (8.70)–(8.71) (with the corrections below);
* the power forms L̇ = uᵀy − g of the passivity theorems 8.5-2 … 8.5-4 (§8.5.1).

Corrections: (8.50) prints b_W = W_B/2 + √(κW_B²/4 + (d_B + ε_M)/κ); completing the square in
(8.48), K_vmin‖r‖ + κ(‖W̃‖_F − W_B/2)² − κW_B²/4 − (d_B + ε_M) > 0 holds for
‖W̃‖_F > W_B/2 + √(W_B²/4 + (d_B + ε_M)/κ) (notes N5). (8.70)–(8.71) carry
(C₃ + Z_B/2)²/(K_z − C₂) terms that are not needed: with ‖Z̃‖_F ≤ ‖Ẑ‖_F + Z_B and K_z ≥ C₂ the
robustifying term absorbs C₂‖Z̃‖_F‖r‖², leaving b_r = (κC₃²/4 + C₀)/K_vmin and
b_Z = C₃/2 + √(C₃²/4 + C₀/κ), C₃ = Z_B + C₁/κ (notes N9); both forms are offered. Theorems
8.5-3/8.5-4 print swapped hats and tildes (notes N11); the power forms here are derived from
the tuning laws: for the W block u = r and

    backprop (8.72):  L̇_W = rᵀ(−W̃ᵀσ̂),                     g_W = 0            (Thm 8.5-3)
    augmented:        L̇_W = rᵀ(−W̃ᵀ(σ̂ − σ̂'V̂ᵀx̄)) − g_W,  g_W = κ‖r‖(‖W̃‖²_F − tr W̃ᵀW)
    V block, both:    L̇_V = rᵀ(−Ŵᵀσ̂'Ṽᵀx̄) − g_V,         g_V = κ‖r‖(‖Ṽ‖²_F − tr ṼᵀV)

(g ≥ κ‖r‖‖Z̃‖(‖Z̃‖ − Z_B), quadratic in the weight error: state-strict passivity, Thm 8.5-4);
the FLNN is the W block with φ̄ for σ̂ and no σ̂' term. The W block's storage is
½tr{W̃ᵀF⁻¹W̃H⁻¹} with the laws' output gain H (I in the book).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ...model import inertia, two_velocity
from .common import activation
from .functional_link import FunctionalLinkNN
from .two_layer import TwoLayerNN


def filtered_error(lam: ArrayLike, result) -> np.ndarray:
    """r = ė + Λe (8.23) at every sample, (N, n)."""
    return result.error_rate + result.error @ np.asarray(lam).T


def nn_inputs(result) -> np.ndarray:
    """x̄ = [1, e, ė, q_d, q̇_d, q̈_d] (8.26) at every sample, (N, 5n+1)."""
    ones = np.ones((len(result), 1))
    return np.hstack(
        [ones, result.error, result.error_rate, result.q_ref, result.qd_ref, result.qdd_ref]
    )


def robot_function(robot, lam: ArrayLike, result) -> np.ndarray:
    """f(x) (8.25) of the arm ``robot`` at every sample (friction included), (N, n)."""
    lam = np.asarray(lam)
    e, ed = result.error, result.error_rate
    v = result.qd_ref + e @ lam.T
    a = result.qdd_ref + ed @ lam.T
    return np.array(
        [two_velocity(robot, result.q[k], result.qd[k], v[k], a[k]) for k in range(len(result))]
    )


def true_inertia(robot, result) -> np.ndarray:
    """M(q) of the arm ``robot`` at every sample, (N, n, n)."""
    return np.array([inertia(robot, q) for q in result.q])


def ideal_output_weights(features: np.ndarray, target: np.ndarray, ridge: float = 0.0):
    """(W, ε): W minimising Σ_k ‖target_k − Wᵀφ_k‖² + ridge · N · ‖W‖²_F over the samples, and
    the residual ε = target − features @ W, (N, n). Any constant W serves as the theorems'
    ideal weights with ε_M = max ‖ε‖ over the set visited; the ridge trades a small ‖W‖_F
    (W_B) against ε_M (sigmoid features are nearly collinear)."""
    A = features.T @ features + ridge * features.shape[0] * np.eye(features.shape[1])
    W = np.linalg.solve(A, features.T @ target)
    return W, target - features @ W


def hidden_signals(controller: TwoLayerNN, V_hat: np.ndarray, x: np.ndarray):
    """(z, σ̂, σ'(z)) at every sample for logged V̂ (N, 5n+1, L) and x̄ (N, 5n+1): z = V̂ᵀx̄,
    σ̂ = [1, σ(z)] (the activation kernel of the law)."""
    z = np.einsum("kil,ki->kl", V_hat, x)
    s, ds = activation(controller.activation, z.ravel())
    s, ds = s.reshape(z.shape), ds.reshape(z.shape)
    return z, np.hstack([np.ones((z.shape[0], 1)), s]), ds


def _trace_quadratic(gain: np.ndarray, A: np.ndarray, right=None) -> np.ndarray:
    """½ tr{Aᵀ gain⁻¹ A right⁻¹} for every sample of A (N, rows, cols) (right = I if None)."""
    B = np.einsum("il,klj->kij", np.linalg.inv(gain), A)
    if right is not None:
        B = B @ np.linalg.inv(right)
    return 0.5 * np.einsum("kij,kij->k", A, B)


# --- Lyapunov functions ---------------------------------------------------------------------
def flnn_lyapunov(controller: FunctionalLinkNN, robot, result, W: np.ndarray) -> np.ndarray:
    """L = ½rᵀMr + ½tr{W̃ᵀF⁻¹W̃H⁻¹} (8.41; H = I in the book), W̃ = W − Ŵ, with the true
    arm's M."""
    r = filtered_error(controller.lam, result)
    M = true_inertia(robot, result)
    W_tilde = W[None] - controller.weights(result.controller_state)
    storage = _trace_quadratic(controller.F, W_tilde, controller.H)
    return 0.5 * np.einsum("ki,kij,kj->k", r, M, r) + storage


def flnn_lyapunov_rate(
    controller: FunctionalLinkNN, result, W, epsilon: ArrayLike, td
) -> np.ndarray:
    """L̇ = −rᵀK_v r + κ‖r‖tr{W̃ᵀŴ} + rᵀ(τ_d + ε) (8.44), ε = f − Wᵀφ̄ and τ_d (N, n)."""
    r = filtered_error(controller.lam, result)
    W_hat = controller.weights(result.controller_state)
    W_tilde = W[None] - W_hat
    rn = np.linalg.norm(r, axis=1)
    return (
        -np.einsum("ki,ij,kj->k", r, controller.kv, r)
        + controller.kappa * rn * np.einsum("kij,kij->k", W_tilde, W_hat)
        + np.einsum("ki,ki->k", r, td + epsilon)
    )


def two_layer_lyapunov(controller: TwoLayerNN, robot, result, W, V) -> np.ndarray:
    """L = ½rᵀMr + ½tr{W̃ᵀF⁻¹W̃H⁻¹} + ½tr{ṼᵀG⁻¹Ṽ} (8.62; H = I in the book), with the true
    arm's M."""
    r = filtered_error(controller.lam, result)
    M = true_inertia(robot, result)
    W_hat, V_hat = controller.weights(result.controller_state)
    return (
        0.5 * np.einsum("ki,kij,kj->k", r, M, r)
        + _trace_quadratic(controller.F, W[None] - W_hat, controller.H)
        + _trace_quadratic(controller.G, V[None] - V_hat)
    )


@dataclass(frozen=True)
class TwoLayerTerms:
    """The terms of the two-layer closed loop at every sample, for ideal weights (W, V):
    f̃ = W̃ᵀ(σ̂ − σ̂'V̂ᵀx̄) + Ŵᵀσ̂'Ṽᵀx̄ + w (8.13), v = −K_z(‖Ẑ‖_F + Z_B)r (8.58)."""

    r: np.ndarray
    f_tilde: np.ndarray
    w: np.ndarray
    v: np.ndarray
    W_tilde: np.ndarray
    V_tilde: np.ndarray
    W_hat: np.ndarray
    V_hat: np.ndarray
    sigma: np.ndarray
    sigma_prime_vx: np.ndarray
    hidden_term: np.ndarray

    @property
    def z_tilde_norm(self) -> np.ndarray:
        return np.sqrt(
            np.einsum("kij,kij->k", self.W_tilde, self.W_tilde)
            + np.einsum("kij,kij->k", self.V_tilde, self.V_tilde)
        )


def two_layer_terms(controller: TwoLayerNN, robot, result, W, V) -> TwoLayerTerms:
    """:class:`TwoLayerTerms` along ``result`` on the true arm ``robot``."""
    x = nn_inputs(result)
    r = filtered_error(controller.lam, result)
    W_hat, V_hat = controller.weights(result.controller_state)
    z, s, ds = hidden_signals(controller, V_hat, x)
    f_hat = np.einsum("kij,ki->kj", W_hat, s)
    f_tilde = robot_function(robot, controller.lam, result) - f_hat
    W_tilde, V_tilde = W[None] - W_hat, V[None] - V_hat
    spvx = np.hstack([np.zeros((len(result), 1)), ds * z])  # σ̂'V̂ᵀx̄, first entry 0
    vt_x = np.einsum("kil,ki->kl", V_tilde, x)  # Ṽᵀx̄
    hidden_term = np.einsum("klj,kl->kj", W_hat[:, 1:, :], ds * vt_x)  # Ŵᵀσ̂'Ṽᵀx̄
    w = f_tilde - np.einsum("kij,ki->kj", W_tilde, s - spvx) - hidden_term
    zn = np.linalg.norm(result.controller_state, axis=1)
    v = -(zn + controller.zb)[:, None] * controller.kz[None, :] * r
    return TwoLayerTerms(r, f_tilde, w, v, W_tilde, V_tilde, W_hat, V_hat, s, spvx, hidden_term)


def two_layer_lyapunov_rate(controller: TwoLayerNN, terms: TwoLayerTerms, td) -> np.ndarray:
    """L̇ = −rᵀK_v r + κ‖r‖tr{Z̃ᵀẐ} + rᵀ(w + τ_d + v) (8.65, with −rᵀv of (8.64) → +rᵀv);
    direct back-propagation (8.72) leaves the term −rᵀW̃ᵀσ̂'V̂ᵀx̄ uncancelled."""
    r = terms.r
    rn = np.linalg.norm(r, axis=1)
    tr = np.einsum("kij,kij->k", terms.W_tilde, terms.W_hat) + np.einsum(
        "kij,kij->k", terms.V_tilde, terms.V_hat
    )
    out = (
        -np.einsum("ki,ij,kj->k", r, controller.kv, r)
        + controller.kappa * rn * tr
        + np.einsum("ki,ki->k", r, terms.w + td + terms.v)
    )
    if controller.tuning == "backprop":
        out -= np.einsum("ki,kli,kl->k", r, terms.W_tilde, terms.sigma_prime_vx)
    return out


# --- residual sets --------------------------------------------------------------------------
def flnn_residual_bounds(kv_min, kappa, w_bound, disturbance_bound, approximation_bound,
                         *, printed: bool = False) -> tuple[float, float]:  # fmt: skip
    """(b_r, b_W) of Theorem 8.4-1: L̇ < 0 where ‖r‖ > b_r or ‖W̃‖_F > b_W.

    b_r = (κW_B²/4 + d_B + ε_M)/K_vmin (8.49); b_W = W_B/2 + √(W_B²/4 + (d_B + ε_M)/κ)
    (8.50, corrected; ``printed=True`` gives the print's √(κW_B²/4 + …))."""
    c = disturbance_bound + approximation_bound
    b_r = (kappa * w_bound**2 / 4 + c) / kv_min
    head = kappa * w_bound**2 / 4 if printed else w_bound**2 / 4
    b_w = w_bound / 2 + np.sqrt(head + c / kappa) if kappa > 0 else np.inf
    return float(b_r), float(b_w)


def two_layer_residual_bounds(kv_min, kappa, kz: ArrayLike, z_bound, c0, c1=0.0, c2=0.0,
                              *, printed: bool = False) -> tuple[float, float]:  # fmt: skip
    """(b_r, b_Z) of Theorem 8.5-1 for ‖w + τ_d‖ ≤ C₀ + C₁‖Z̃‖_F + C₂‖Z̃‖_F‖r‖, K_z ≥ C₂.

    Tight form (notes N9): b_r = (κC₃²/4 + C₀)/K_vmin, b_Z = C₃/2 + √(C₃²/4 + C₀/κ),
    C₃ = Z_B + C₁/κ. ``printed=True``: (8.70), (8.71) with their (C₃ + Z_B/2)²/(K_z − C₂) terms
    (K_z > C₂ needed)."""
    kz = float(np.min(kz))  # K_z per joint: its smallest entry
    if kz < c2 or (printed and kz <= c2):
        raise ValueError(f"the bounds need K_z > C₂ (8.59), got K_z = {kz}, C₂ = {c2}")
    c3 = z_bound + c1 / kappa
    extra = (c3 + z_bound / 2) ** 2 / (kz - c2) if printed else 0.0
    b_r = (kappa * c3**2 / 4 + c0) / kv_min + extra / kv_min
    b_z = c3 / 2 + np.sqrt(c3**2 / 4 + c0 / kappa + extra / kappa)
    return float(b_r), float(b_z)


# --- passivity (§8.5.1) ---------------------------------------------------------------------
@dataclass(frozen=True)
class PowerForm:
    """L̇ = uᵀy − g at every sample: ``storage`` L ≥ 0, ``supply`` uᵀy, ``dissipation`` g."""

    storage: np.ndarray
    supply: np.ndarray
    dissipation: np.ndarray


def error_system_power(controller, robot, result, td) -> PowerForm:
    """Theorem 8.5-2: M ṙ = −(V_m + K_v)r + ξ₀ (8.76) from ξ₀ to r, L = ½rᵀMr (8.77),
    L̇ = rᵀξ₀ − rᵀK_v r (8.79). ξ₀ = f + τ_d − τ + K_v r from the true arm and the logged
    torque (any law with the outer loop K_v r)."""
    r = filtered_error(controller.lam, result)
    M = true_inertia(robot, result)
    f = robot_function(robot, controller.lam, result)
    xi0 = f + td - result.torque + r @ np.asarray(controller.kv).T
    return PowerForm(
        0.5 * np.einsum("ki,kij,kj->k", r, M, r),
        np.einsum("ki,ki->k", r, xi0),
        np.einsum("ki,ij,kj->k", r, controller.kv, r),
    )


def flnn_weight_power(controller: FunctionalLinkNN, result, W) -> PowerForm:
    """The FLNN's weight-error block (§8.5.1, last paragraph): u = r, y = −W̃ᵀφ̄,
    g = κ‖r‖(‖W̃‖²_F − tr W̃ᵀW), L = ½tr{W̃ᵀF⁻¹W̃}."""
    r = filtered_error(controller.lam, result)
    phi = controller.features(nn_inputs(result))
    W_tilde = W[None] - controller.weights(result.controller_state)
    rn = np.linalg.norm(r, axis=1)
    y = -np.einsum("kij,ki->kj", W_tilde, phi)
    g = (
        controller.kappa
        * rn
        * (np.einsum("kij,kij->k", W_tilde, W_tilde) - np.einsum("kij,ij->k", W_tilde, W))
    )
    storage = _trace_quadratic(controller.F, W_tilde, controller.H)
    return PowerForm(storage, np.einsum("ki,ki->k", r, y), g)


def two_layer_weight_power(controller: TwoLayerNN, terms: TwoLayerTerms, W, V):
    """(W block, V block) power forms of Theorems 8.5-3 (backprop) / 8.5-4 (augmented)."""
    r = terms.r
    rn = np.linalg.norm(r, axis=1)
    a = terms.sigma - terms.sigma_prime_vx if controller.tuning == "augmented" else terms.sigma
    y_w = -np.einsum("kij,ki->kj", terms.W_tilde, a)
    y_v = -terms.hidden_term
    k = controller.kappa
    g_w = (
        k
        * rn
        * (
            np.einsum("kij,kij->k", terms.W_tilde, terms.W_tilde)
            - np.einsum("kij,ij->k", terms.W_tilde, W)
        )
    )
    g_v = (
        k
        * rn
        * (
            np.einsum("kij,kij->k", terms.V_tilde, terms.V_tilde)
            - np.einsum("kij,ij->k", terms.V_tilde, V)
        )
    )
    block_w = PowerForm(
        _trace_quadratic(controller.F, terms.W_tilde, controller.H),
        np.einsum("ki,ki->k", r, y_w),
        g_w,
    )
    block_v = PowerForm(
        _trace_quadratic(controller.G, terms.V_tilde), np.einsum("ki,ki->k", r, y_v), g_v
    )
    return block_w, block_v


def integral(t: np.ndarray, y: np.ndarray) -> np.ndarray:
    """∫₀ᵗ y dt at every sample (cumulative Simpson's rule)."""
    from scipy.integrate import cumulative_simpson

    return cumulative_simpson(y, x=t, initial=0.0)


__all__ = [
    "PowerForm",
    "TwoLayerTerms",
    "error_system_power",
    "filtered_error",
    "flnn_lyapunov",
    "flnn_lyapunov_rate",
    "flnn_residual_bounds",
    "flnn_weight_power",
    "hidden_signals",
    "ideal_output_weights",
    "integral",
    "nn_inputs",
    "robot_function",
    "true_inertia",
    "two_layer_lyapunov",
    "two_layer_lyapunov_rate",
    "two_layer_residual_bounds",
    "two_layer_terms",
    "two_layer_weight_power",
]
