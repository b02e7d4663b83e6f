"""The two-layer NN controller of Theorem 8.5-1 and plain back-propagation (§8.5, (8.51)–(8.72)).

With e = q_d − q, r = ė + Λe (8.23), the augmented input x̄ = [1, e, ė, q_d, q̇_d, q̈_d] (8.26),
first-layer weights V̂ ((5n+1) × L), z = V̂ᵀx̄, the augmented hidden output σ̂ = [1, σ(z)]
((L+1),) and its Jacobian σ̂' = [0; diag σ'(z)] ((L+1) × L, zero first row: the threshold unit
is constant), output weights Ŵ ((L+1) × n), Ẑ = diag(Ŵ, V̂) (8.54):

    τ = Ŵᵀσ̂ + K_v r − v,   v = −K_z (‖Ẑ‖_F + Z_B) r                          (8.51), (8.58)
    Ŵ̇ = F σ̂ rᵀ H − F σ̂'V̂ᵀx̄ rᵀ H − κ F ‖r‖ Ŵ H                            (8.60) corrected
    V̂̇ = G x̄ (σ̂'ᵀŴ r)ᵀ − κ G ‖r‖ V̂                                         (8.61)

with F, G symmetric positive definite, κ > 0 small and K_z > C₂ (8.59). ``tuning="backprop"``
is the direct back-propagation law (8.72), corrected: Ŵ̇ = F σ̂ rᵀ H, V̂̇ = G x̄ (σ̂'ᵀŴ r)ᵀ (its
κ and K_z are then normally 0: :meth:`TwoLayerNN.backprop`).

Two generalisations beyond the print, both default to it: the output gain H = Hᵀ > 0 (n × n,
default I) — the W-law in vec form is vec Ŵ̇ = (H ⊗ F) vec(…), any symmetric positive-definite
gain on vec Ŵ keeps the proof, with ½tr{W̃ᵀF⁻¹W̃H⁻¹} in (8.62) — and K_z given per joint
(diagonal, K_z,min > C₂ then plays (8.59)'s role). Both let one law run an arm whose joint
inertias span four decades (the PUMA 560) in a sampled loop.

Corrections of the print, each derived and tested:

* (8.60) prints Ŵ̇ = Fσ̂'V̂ᵀxrᵀ − Fσ̂'Ṽᵀxrᵀ − κ‖r‖FŴ, which cannot be implemented (Ṽ = V − V̂ is
  unknown). With the Taylor form f̃ = W̃ᵀ(σ̂ − σ̂'V̂ᵀx̄) + Ŵᵀσ̂'Ṽᵀx̄ + w (8.13), the closed loop
  M ṙ = −(V_m + K_v)r + W̃ᵀ(σ̂ − σ̂'V̂ᵀx̄) + Ŵᵀσ̂'Ṽᵀx̄ + w + τ_d + v (8.52, corrected, notes N6)
  and L = ½rᵀMr + ½tr{W̃ᵀF⁻¹W̃H⁻¹} + ½tr{ṼᵀG⁻¹Ṽ} (8.62) give
  L̇ = −rᵀK_v r + rᵀ(w + τ_d + v) + tr{W̃ᵀ[(σ̂ − σ̂'V̂ᵀx̄)rᵀ − F⁻¹Ŵ̇H⁻¹]}
      + tr{Ṽᵀ[x̄ rᵀŴᵀσ̂' − G⁻¹V̂̇]};
  the brackets equal κ‖r‖Ŵ and κ‖r‖V̂ exactly for the laws above, so
  L̇ = −rᵀK_v r + κ‖r‖tr{Z̃ᵀ(Z − Z̃)} + rᵀ(w + τ_d + v) (8.65) (notes N7; (8.64) also has
  −rᵀv for +rᵀv and σ̂'rᵀ for σ̂rᵀ, N8).
* (8.72) prints the W-law of direct back-propagation with σ̂'V̂ᵀx for σ̂ (N10); its power form
  (Theorem 8.5-3) needs Ŵ̇ = Fσ̂rᵀ.

The law is the kernel :func:`two_layer_law` (update ``"rate"``; state: Ŵ then V̂, row-major).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike

from ...jit import kernel
from ..base import Controller, Measurement, Reference, check_gain
from ..law import Law, pack, take_matrix, take_vector
from .common import (
    ACTIVATIONS,
    activate,
    activation_code,
    apply_gain,
    apply_gains,
    check_scalar,
    gain_params,
    input_size,
    nn_input,
    tuning_gain,
    unpack_gain,
)

#: Weight-tuning laws of the two-layer net: Theorem 8.5-1's and direct back-propagation (8.72).
TUNINGS = ("augmented", "backprop")


@kernel
def two_layer_law(t, period, measured, reference, state, params, work):
    """τ = Ŵᵀσ̂ + K_v r + K_z(‖Ẑ‖_F + Z_B) r (8.51), (8.58) and the rates (Ŵ̇, V̂̇) of (8.60),
    (8.61) (``augmented``) or (8.72) (``backprop``); params (L, activation, tuning, Λ, K_v, κ,
    Z_B, K_z (n), F, H, G)."""
    n = measured.q.shape[0]
    nx = 5 * n + 1
    L = int(params[0])
    code = int(params[1])
    augmented = params[2] != 0.0
    L1 = L + 1
    lam, o = take_matrix(params, 3, n, n)
    kv, o = take_matrix(params, o, n, n)
    kappa = params[o]
    zb = params[o + 1]
    kz, o = take_vector(params, o + 2, n)
    ffull, fdiag, fmat, o = unpack_gain(params, o, L1)
    hfull, hdiag, hmat, o = unpack_gain(params, o, n)
    gfull, gdiag, gmat, o = unpack_gain(params, o, nx)
    pw = L1 * n
    p = state.shape[0]
    W = state[:pw].reshape((L1, n))
    V = state[pw:].reshape((nx, L))
    x, w = take_vector(work, 0, nx)
    r, w = take_vector(work, w, n)
    z, w = take_vector(work, w, L)
    s, w = take_vector(work, w, L1)
    ds, w = take_vector(work, w, L)
    b, w = take_vector(work, w, L)
    tau, w = take_vector(work, w, n)
    rate, w = take_vector(work, w, p)
    gw, w = take_matrix(work, w, L1, n)
    gv, w = take_matrix(work, w, nx, L)
    tmp, w = take_matrix(work, w, L1, n)
    nn_input(lam, measured, reference, x, r)
    for j in range(L):
        acc = 0.0
        for i in range(nx):
            acc += V[i, j] * x[i]
        z[j] = acc
    s[0] = 1.0
    activate(code, z, s[1:], ds)
    rn = 0.0
    for j in range(n):
        rn += r[j] * r[j]
    rn = math.sqrt(rn)
    zn = 0.0
    for i in range(p):
        zn += state[i] * state[i]
    zn = math.sqrt(zn)
    for j in range(n):
        acc = 0.0
        for i in range(L1):
            acc += W[i, j] * s[i]
        for k in range(n):
            acc += kv[j, k] * r[k]
        tau[j] = acc + kz[j] * (zn + zb) * r[j]
    # Ŵ̇ = F[(σ̂ − σ̂'V̂ᵀx̄) rᵀ − κ‖r‖Ŵ]H  (backprop: F[σ̂ rᵀ − κ‖r‖Ŵ]H)
    for i in range(L1):
        a = s[i]
        if augmented and i > 0:
            a -= ds[i - 1] * z[i - 1]
        for j in range(n):
            gw[i, j] = a * r[j] - kappa * rn * W[i, j]
    # V̂̇ = G[x̄ (σ̂'ᵀŴ r)ᵀ − κ‖r‖V̂]
    for j in range(L):
        acc = 0.0
        for k in range(n):
            acc += W[j + 1, k] * r[k]
        b[j] = ds[j] * acc
    for i in range(nx):
        for j in range(L):
            gv[i, j] = x[i] * b[j] - kappa * rn * V[i, j]
    apply_gains(ffull, fdiag, fmat, hfull, hdiag, hmat, gw, tmp, rate[:pw].reshape((L1, n)))
    apply_gain(gfull, gdiag, gmat, gv, rate[pw:].reshape((nx, L)))
    return tau, rate


def two_layer_work(n: int, hidden: int) -> int:
    """Scratch of :func:`two_layer_law`: x̄, r, z, σ̂, σ', b, τ, the rate, two gradients and
    F·gradient."""
    nx, L1 = input_size(n), hidden + 1
    p = L1 * n + nx * hidden
    return nx + 2 * n + 3 * hidden + L1 + 2 * p + L1 * n


@dataclass(frozen=True, eq=False)
class TwoLayerNN(Controller):
    """The two-layer NN controller (module docstring). State: Ŵ ((L+1) × n) then V̂ ((5n+1) × L).

    ``hidden`` L, ``activation`` one of :data:`~.common.ACTIVATIONS`, ``tuning`` one of
    :data:`TUNINGS`; ``lam`` Λ, ``kv`` K_v (n × n), ``F`` ((L+1)²), ``G`` ((5n+1)²), ``H``
    (n × n, output gain, I in the book), ``kappa`` κ ≥ 0, ``kz`` K_z ≥ 0 (n, per joint),
    ``zb`` Z_B ≥ 0; ``W0``, ``V0`` the initial weights.
    """

    n: int
    hidden: int
    activation: str
    tuning: str
    lam: np.ndarray
    kv: np.ndarray
    F: np.ndarray
    G: np.ndarray
    H: np.ndarray
    kappa: float
    kz: np.ndarray
    zb: float
    W0: np.ndarray = field(repr=False)
    V0: np.ndarray = field(repr=False)

    @classmethod
    def create(
        cls,
        n: int,
        hidden: int,
        lam,
        kv,
        F,
        G,
        kappa: float,
        kz: ArrayLike,
        zb: float,
        *,
        activation: str = "sigmoid",
        tuning: str = "augmented",
        V0=None,
        W0=None,
        H=1.0,
        scale: float = 0.5,
        seed: int = 0,
    ) -> TwoLayerNN:
        """Validate; V̂(0) ~ U(−scale, scale) (seeded) unless ``V0`` is given, Ŵ(0) = 0 unless
        ``W0`` is: the net's output starts at zero and the law at PD, τ = K_v r (§8.5, "a good
        choice is V̂(0) random, Ŵ(0) = 0"). ``kz`` is a scalar or n numbers (per joint)."""
        activation_code(activation, "activation", ACTIVATIONS)
        activation_code(tuning, "tuning", TUNINGS)
        if int(hidden) != hidden or hidden < 1:
            raise ValueError(f"hidden must be a whole number >= 1, got {hidden!r}")
        hidden = int(hidden)
        nx, L1 = input_size(n), hidden + 1
        lam, kv = check_gain(lam, n, "lam"), check_gain(kv, n, "kv")
        F, G, H = tuning_gain(F, L1, "F"), tuning_gain(G, nx, "G"), tuning_gain(H, n, "H")
        kappa, zb = check_scalar(kappa, "kappa"), check_scalar(zb, "zb")
        kz_given = np.asarray(kz, dtype=float)
        if kz_given.shape not in ((), (n,)):
            raise ValueError(f"kz must be a scalar or {n} numbers, got shape {kz_given.shape}")
        kz_joint = np.array([check_scalar(k, "kz") for k in np.broadcast_to(kz_given, (n,))])
        kz_joint.setflags(write=False)
        if V0 is None:
            V0 = np.random.default_rng(seed).uniform(-scale, scale, size=(nx, hidden))
        if W0 is None:
            W0 = np.zeros((L1, n))
        V0, W0 = np.array(V0, dtype=float), np.array(W0, dtype=float)
        for a, shape, name in ((V0, (nx, hidden), "V0"), (W0, (L1, n), "W0")):
            if a.shape != shape or not np.all(np.isfinite(a)):
                raise ValueError(f"{name} must be finite, shape {shape}, got {a.shape}")
            a.setflags(write=False)
        return cls(n, hidden, activation, tuning, lam, kv, F, G, H, kappa, kz_joint, zb, W0, V0)

    @classmethod
    def backprop(
        cls, n: int, hidden: int, lam: ArrayLike, kv: ArrayLike, F, G, **options
    ) -> TwoLayerNN:
        """Direct back-propagation tuning (8.72), corrected: Ŵ̇ = Fσ̂rᵀ, V̂̇ = Gx̄(σ̂'ᵀŴr)ᵀ,
        no e-modification, no robustifying term (κ = K_z = Z_B = 0)."""
        return cls.create(n, hidden, lam, kv, F, G, 0.0, 0.0, 0.0, tuning="backprop", **options)

    @property
    def inputs(self) -> int:
        """5n + 1, the length of x̄."""
        return input_size(self.n)

    def state_size(self) -> int:
        return (self.hidden + 1) * self.n + self.inputs * self.hidden

    def state_names(self) -> list[str]:
        w = [f"W[{i},{j + 1}]" for i in range(self.hidden + 1) for j in range(self.n)]
        v = [f"V[{i},{j + 1}]" for i in range(self.inputs) for j in range(self.hidden)]
        return w + v

    def initial_state(
        self, t0: float, measurement: Measurement, reference: Reference
    ) -> np.ndarray:
        return np.concatenate([self.W0.ravel(), self.V0.ravel()])

    def weights(self, state) -> tuple[np.ndarray, np.ndarray]:
        """(Ŵ, V̂) of a state vector, or of each row of a logged state: ((N, L+1, n),
        (N, 5n+1, L))."""
        z = np.asarray(state, dtype=float)
        pw = (self.hidden + 1) * self.n
        lead = z.shape[:-1]
        return (
            z[..., :pw].reshape(*lead, self.hidden + 1, self.n),
            z[..., pw:].reshape(*lead, self.inputs, self.hidden),
        )

    def compiled_law(self) -> Law:
        """:func:`two_layer_law` with (L, activation, tuning, Λ, K_v, κ, Z_B, K_z, F, H, G)."""
        params = pack(
            self.hidden, activation_code(self.activation), float(self.tuning == "augmented"),
            self.lam, self.kv, self.kappa, self.zb, self.kz, gain_params(self.F),
            gain_params(self.H), gain_params(self.G),
        )  # fmt: skip
        return Law(
            two_layer_law, params, self.state_size(), "rate", two_layer_work(self.n, self.hidden),
            name=f"TwoLayerNN ({self.tuning})",
        )  # fmt: skip


__all__ = ["TUNINGS", "TwoLayerNN", "two_layer_law"]
