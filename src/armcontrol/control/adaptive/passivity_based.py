"""The passivity-based class of adaptive controllers (book §6.4, 表 6.3, (6.76)–(6.111)).

A filtered error r and its filter H(s) = [sI + K(s)]⁻¹ (6.77), strictly proper and stable:

    e = H(s) r,  i.e.  r = H⁻¹(s)e = ė + K(s)e                                 (6.76) corrected
    Z θ + τ₀ = M(q̈_d + K(s)ė) + V_m(q̇_d + K(s)e) + G + F = τ + Mṙ + V_m r         (6.78) corrected
    τ = Z θ̂ + τ₀ + K_v r                                                        (6.86)

so M ṙ + V_m r + K_v r = Z θ̃ (6.88). Any update for which the passivity integral
∫₀ᵗ −rᵀZθ̃ dσ ≥ −β holds (6.79, with θ̃, not θ̂) gives V = ½rᵀMr + β − ∫₀ᵗ rᵀZθ̃ ≥ 0,
V̇ = −rᵀK_v r, r ∈ L₂ (λ_min(K_v)∫‖r‖² ≤ V(0), (6.98)), and e = H r → 0 (6.99)–(6.100).

Two filters K(s):

* K(s) = Λ (``psi`` None): r = ė + Λe, Slotine–Li (ex. 6.4-2, (6.101)–(6.105));
* K(s) = Λ + Ψ/s (ex. 6.4-3, (6.108)): r = ė + Λe + Ψε, ε̇ = e (an extra state of n entries),
  H(s) = diag[s/(s² + λ_i s + ψ_i)] (6.109); Zθ̂ = M̂(q̈_d + Λė + Ψe) + V̂_m(q̇_d + Λe + Ψε) + Ĝ + F̂
  (the exact form of the schematic PID (6.107)).

The update is Landau's PI adaptation (6.110)–(6.111) with the signs of (6.105):

    θ̂ = θ̂_I + F_p Zᵀ r,   θ̂̇_I = Γ Zᵀ r                                          (6.110), (6.111)

(``fp`` F_p ≥ 0, default 0: the plain gradient law θ̂̇ = ΓZᵀr). Corrections (notes-ch5-6 §5
#35–39): (6.76) prints r = He; (6.80) prints θ̂̇ = −ΓZᵀr, with which the identity (6.82) is false;
(6.110) writes the proportional term into θ̂̇ with − signs — in Landau's PI scheme it acts on θ̂
itself. With θ̃_I = θ* − θ̂_I, −rᵀZθ̃ = −rᵀZθ̃_I + rᵀZF_pZᵀr ≥ −rᵀZθ̃_I, and
∫₀ᵗ −rᵀZθ̃_I = ½θ̃_I(t)ᵀΓ⁻¹θ̃_I(t) − ½θ̃_I(0)ᵀΓ⁻¹θ̃_I(0), so the passivity integral holds with
β = ½θ̃_I(0)ᵀΓ⁻¹θ̃_I(0) (6.85), and V = ½rᵀMr + ½θ̃_IᵀΓ⁻¹θ̃_I has V̇ = −rᵀ(K_v + ZF_pZᵀ)r.

The law is one kernel, :func:`passivity_based_law` (``update="rate"``: a digital run advances
θ̂_I and ε by forward Euler).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...jit import kernel
from ...model import Robot, inertia
from ..base import Controller, Measurement, Reference, as_gain, tracking_error
from ..law import Law, pack, take_matrix, take_vector
from .parametrisation import LinearParametrisation
from .slotine_li import (
    check_positive_definite,
    check_theta,
    parametrised_regressor,
    regressor_torque,
    unpack_parametrisation,
)


@kernel
def passivity_based_law(t, period, measured, reference, state, params, work):
    """The passivity-based law of 表 6.3 with K(s) = Λ (+ Ψ/s), e = q_d − q, ε = ∫e:

        r = ė + Λe (+ Ψε),  v = q̇_d + Λe (+ Ψε),  a = q̈_d + Λė (+ Ψe)          (6.76), (6.108)
        Zθ + τ₀ = M a + V_m(q, q̇) v + G + F                                    (6.78)
        θ̂ = θ̂_I (+ F_p Zᵀ r),  τ = Zθ̂ + τ₀ + K_v r                             (6.86), (6.110)
        θ̂̇_I = Γ Zᵀ r,  ε̇ = e                                                 (6.105), (6.111)

    State θ̂_I (p), then ε (n) with Ψ. params (has Ψ, has F_p, Λ, K_v, Γ, Ψ, F_p, the
    parametrisation)."""
    n = measured.q.shape[0]
    has_psi = params[0] != 0.0
    has_fp = params[1] != 0.0
    p = state.shape[0] - (n if has_psi else 0)
    lam, o = take_matrix(params, 2, n, n)
    kv, o = take_matrix(params, o, n, n)
    gamma, o = take_matrix(params, o, p, p)
    psi, o = take_matrix(params, o, n, n)
    fp, o = take_matrix(params, o, p, p)
    basis, offset, chain, param_map, o = unpack_parametrisation(params, o, n, p)
    r, w = take_vector(work, 0, n)
    v, w = take_vector(work, w, n)
    a, w = take_vector(work, w, n)
    tau0, w = take_vector(work, w, n)
    tau, w = take_vector(work, w, n)
    rate, w = take_vector(work, w, p + n)
    theta, w = take_vector(work, w, p)
    zr, w = take_vector(work, w, p)
    Y, w = take_matrix(work, w, n, 13 * n)
    Z, w = take_matrix(work, w, n, p)
    for i in range(n):
        ke = 0.0
        ked = 0.0
        for j in range(n):
            ke += lam[i, j] * (reference[0, j] - measured.q[j])
            ked += lam[i, j] * (reference[1, j] - measured.qd[j])
        if has_psi:
            ke2 = 0.0
            ked2 = 0.0
            for j in range(n):
                ke2 += psi[i, j] * state[p + j]
                ked2 += psi[i, j] * (reference[0, j] - measured.q[j])
            ke += ke2
            ked += ked2
        r[i] = reference[1, i] - measured.qd[i] + ke
        v[i] = reference[1, i] + ke
        a[i] = reference[2, i] + ked
    parametrised_regressor(
        chain, param_map, basis, offset, measured.q, measured.qd, v, a, Y, Z, tau0
    )
    for b in range(p):
        s = 0.0
        for i in range(n):
            s += Z[i, b] * r[i]
        zr[b] = s
    for b in range(p):
        theta[b] = state[b]
        if has_fp:
            s = 0.0
            for c in range(p):
                s += fp[b, c] * zr[c]
            theta[b] += s
    regressor_torque(Z, theta, tau0, kv, r, tau)
    for b in range(p):
        s = 0.0
        for c in range(p):
            s += gamma[b, c] * zr[c]
        rate[b] = s
    if has_psi:
        for i in range(n):
            rate[p + i] = reference[0, i] - measured.q[i]
        return tau, rate
    return tau, rate[:p]


@dataclass(frozen=True, eq=False)
class PassivityBasedAdaptive(Controller):
    """τ = Zθ̂ + τ₀ + K_v r, r = ė + K(s)e, K(s) = Λ (+ Ψ/s). State: θ̂_I (p), then ε (n) with Ψ.

    ``fp`` is F_p (p×p, positive semidefinite; zero for the plain gradient law).
    """

    parametrisation: LinearParametrisation
    lam: np.ndarray
    kv: np.ndarray
    gamma: np.ndarray
    theta0: np.ndarray
    psi: np.ndarray | None = None
    fp: np.ndarray | None = None

    @classmethod
    def create(
        cls, parametrisation: LinearParametrisation, lam, kv, gamma, theta0=None, *, psi=None,
        fp=None,
    ) -> PassivityBasedAdaptive:  # fmt: skip
        n, p = parametrisation.model.n, parametrisation.size
        lam, kv, gamma = as_gain(lam, n, "lam"), as_gain(kv, n, "kv"), as_gain(gamma, p, "gamma")
        for m, name in ((lam, "lam"), (kv, "kv"), (gamma, "gamma")):
            check_positive_definite(m, name)
        if psi is not None:
            psi = as_gain(psi, n, "psi")
            check_positive_definite(psi, "psi")
        if fp is not None:
            fp = as_gain(fp, p, "fp")
            if not np.allclose(fp, fp.T) or np.linalg.eigvalsh(fp).min() < -1e-12:
                raise ValueError(f"gain fp must be symmetric positive semidefinite, got {fp}")
        if theta0 is None:
            theta0 = parametrisation.theta_of(parametrisation.model)
        return cls(parametrisation, lam, kv, gamma, check_theta(theta0, p, "theta0"), psi, fp)

    @property
    def n(self) -> int:
        return self.parametrisation.model.n

    def state_size(self) -> int:
        return self.parametrisation.size + (0 if self.psi is None else self.n)

    def state_names(self) -> list[str]:
        names = [f"{name}_hat_I" for name in self.parametrisation.names]
        if self.psi is not None:
            names += [f"integral_e{i + 1}" for i in range(self.n)]
        return names

    def initial_state(
        self, t0: float, measurement: Measurement, reference: Reference
    ) -> np.ndarray:
        extra = [] if self.psi is None else [np.zeros(self.n)]
        return np.concatenate([self.theta0, *extra]).astype(float)

    def filtered_error(self, measurement: Measurement, reference: Reference, state):
        """(r, v, a): r = ė + K(s)e, v = q̇_d + K(s)e, a = q̈_d + K(s)ė."""
        e, ed = tracking_error(measurement, reference)
        ke, ked = self.lam @ e, self.lam @ ed
        if self.psi is not None:
            ke = ke + self.psi @ state[self.parametrisation.size :]
            ked = ked + self.psi @ e
        return ed + ke, reference.qd + ke, reference.qdd + ked

    def regressor(self, measurement: Measurement, reference: Reference, state):
        """(Z, τ₀, r) with Zθ + τ₀ = M a + V_m(q, q̇) v + G + F (6.78)."""
        r, v, a = self.filtered_error(measurement, reference, state)
        Z, tau0 = self.parametrisation.regressor(measurement.q, measurement.qd, v, a)
        return Z, tau0, r

    def estimate(self, Z, r, state) -> np.ndarray:
        """θ̂ = θ̂_I + F_p Zᵀ r (Landau's PI adaptation)."""
        theta = state[: self.parametrisation.size]
        return theta if self.fp is None else theta + self.fp @ (Z.T @ r)

    def compiled_law(self) -> Law:
        """:func:`passivity_based_law`, ``update="rate"`` (θ̂̇_I, then ε̇ = e with Ψ)."""
        n, p = self.n, self.parametrisation.size
        psi = np.zeros((n, n)) if self.psi is None else self.psi
        fp = np.zeros((p, p)) if self.fp is None else self.fp
        params = pack(
            float(self.psi is not None), float(self.fp is not None), self.lam, self.kv,
            self.gamma, psi, fp, self.parametrisation.packed(),
        )  # fmt: skip
        work = 6 * n + 3 * p + n * 13 * n + n * p
        return Law(
            passivity_based_law, params, self.state_size(), "rate", work,
            name="PassivityBasedAdaptive",
        )  # fmt: skip

    def filter_transfer(self, s: complex) -> np.ndarray:
        """H(s) = [sI + K(s)]⁻¹ (6.77) at a complex frequency s."""
        k = self.lam.astype(complex) + (0 if self.psi is None else self.psi / s)
        return np.linalg.inv(s * np.eye(self.n) + k)

    def passivity_integrand(
        self, true_robot: Robot, measurement, reference, state, theta_true=None
    ) -> float:
        """−rᵀZθ̃ with θ̃ = θ* − θ̂ (the integrand of (6.79)); θ* = theta_of(true_robot)
        unless ``theta_true`` is given."""
        Z, _, r = self.regressor(measurement, reference, state)
        if theta_true is None:
            theta_true = self.parametrisation.theta_of(true_robot)
        theta_tilde = np.asarray(theta_true, dtype=float) - self.estimate(Z, r, state)
        return float(-r @ Z @ theta_tilde)

    def lyapunov(self, true_robot: Robot, measurement, reference, state, theta_true=None) -> float:
        """V = ½rᵀMr + ½θ̃_IᵀΓ⁻¹θ̃_I (V of (6.89) with β − ∫rᵀZθ̃_I evaluated)."""
        r, _, _ = self.filtered_error(measurement, reference, state)
        if theta_true is None:
            theta_true = self.parametrisation.theta_of(true_robot)
        tt = np.asarray(theta_true, dtype=float) - state[: self.parametrisation.size]
        M = inertia(true_robot, measurement.q)
        return float(0.5 * r @ M @ r + 0.5 * tt @ np.linalg.solve(self.gamma, tt))


__all__ = ["PassivityBasedAdaptive"]
