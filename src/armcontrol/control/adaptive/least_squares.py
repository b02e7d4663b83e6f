"""Least-squares estimation of the parameters from the filtered torque (book (6.145)–(6.148)).

With the filtered regressor W_f and filtered torque τ_f of :mod:`.torque_filtering`
(τ_f = W_f θ + w_f0 for the true θ), the continuous-time least-squares estimator is

    θ̂̇ = −P W_fᵀ (W_f θ̂ + w_f0 − τ_f),      Ṗ = −P W_fᵀ W_f P,      P(0) = P₀ ≻ 0.

Corrected from (6.145): the book multiplies P W_fᵀ by the measured τ_f itself; the estimator
needs the *prediction error* τ̃_f = W_f θ̂ − τ_f (notes-ch5-6 §5 item 45; the same in
(6.155)–(6.156), whose hats are missing). The covariance law (6.146) gives
d/dt P⁻¹ = W_fᵀW_f, so (the book's missing "(6.6.21)", notes §0.1)

    P⁻¹(t) = P₀⁻¹ + ∫₀ᵗ W_fᵀW_f dσ,      P⁻¹(t) θ̂(t) = P₀⁻¹ θ̂(0) + ∫₀ᵗ W_fᵀ(τ_f − w_f0) dσ,

which is the *information form* used by :func:`identify`; the estimate converges to θ when
λ_min(∫₀ᵗ W_fᵀW_f) → ∞ (6.147)–(6.148), a weaker requirement than persistency of excitation.

Additions that are not in the book (documented options):

* ``forgetting`` λ ≥ 0: Ṗ = λP − P W_fᵀW_f P (d/dt P⁻¹ = −λP⁻¹ + W_fᵀW_f), exponential
  forgetting of old data so the gain does not vanish; P grows like e^{λt} without excitation.
* ``reset_below``: covariance resetting, P ← P₀ whenever λ_min(P) falls below the threshold. It
  is an event, so it acts in :func:`identify` and in the sampled update of the composite law
  (the digital update its kernel writes, :func:`covariance_reset`); the continuous law ignores
  it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ...jit import kernel
from ..law import pack
from .parametrisation import LinearParametrisation
from .torque_filtering import TorqueFilter


def spd_matrix(value, p: int, name: str) -> np.ndarray:
    """A p × p symmetric positive-definite matrix from a scalar, p numbers (diagonal) or p × p."""
    a = np.asarray(value, dtype=float)
    if a.ndim == 0:
        a = np.full(p, float(a))
    if a.ndim == 1:
        if a.shape != (p,):
            raise ValueError(f"{name} must be a scalar, {p} numbers or a {p}×{p} matrix; got {a}")
        a = np.diag(a)
    if a.shape != (p, p) or not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be a finite {p}×{p} matrix, got shape {a.shape}")
    if np.max(np.abs(a - a.T)) > 1e-12 * max(1.0, np.abs(a).max()):
        raise ValueError(f"{name} must be symmetric, got {a.tolist()}")
    if np.linalg.eigvalsh(a)[0] <= 0:
        raise ValueError(f"{name} must be positive definite, eigenvalues {np.linalg.eigvalsh(a)}")
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class LeastSquares:
    """The estimator law θ̂̇ = −P W_fᵀ τ̃_f, Ṗ = λP − P W_fᵀW_f P (corrected (6.145)–(6.146))."""

    P0: np.ndarray
    forgetting: float = 0.0
    reset_below: float = 0.0

    @classmethod
    def create(
        cls, p: int, P0: ArrayLike = 1.0, forgetting: float = 0.0, reset_below: float = 0.0
    ) -> LeastSquares:
        if not (np.isfinite(forgetting) and forgetting >= 0):
            raise ValueError(f"forgetting must be >= 0 1/s, got {forgetting!r}")
        if not (np.isfinite(reset_below) and reset_below >= 0):
            raise ValueError(f"reset_below must be >= 0, got {reset_below!r}")
        P0 = spd_matrix(P0, p, "P0")
        if reset_below >= np.linalg.eigvalsh(P0)[0]:
            raise ValueError(f"reset_below = {reset_below} must be below λ_min(P0)")
        return cls(P0, float(forgetting), float(reset_below))

    @property
    def size(self) -> int:
        return self.P0.shape[0]

    def rates(self, theta: ArrayLike, P, W_f, residual) -> tuple[np.ndarray, np.ndarray]:
        """(θ̂̇, Ṗ) for the prediction error ``residual`` = W_f θ̂ + w_f0 − τ_f."""
        PWt = P @ W_f.T
        dP = -PWt @ PWt.T
        if self.forgetting:
            dP = dP + self.forgetting * P
        return -PWt @ residual, dP

    def reset(self, P) -> np.ndarray:
        """P₀ when λ_min(P) < ``reset_below`` (covariance resetting), else P."""
        if self.reset_below and np.linalg.eigvalsh(P)[0] < self.reset_below:
            return np.array(self.P0)
        return P

    def packed(self) -> np.ndarray:
        """(λ, reset_below, P₀) flat, as a law kernel reads them."""
        return pack(self.forgetting, self.reset_below, self.P0)


@kernel(inline="always")
def least_squares_rates(P, W, residual, forgetting, PWt, dtheta, dP):
    """The kernel form of :meth:`LeastSquares.rates`: PWt ← P W_fᵀ (p × n),
    dθ ← −P W_fᵀ ``residual``, dP ← −(P W_fᵀ)(P W_fᵀ)ᵀ + λP (λ = ``forgetting``)."""
    p = P.shape[0]
    n = W.shape[0]
    for a in range(p):
        for i in range(n):
            s = 0.0
            for b in range(p):
                s += P[a, b] * W[i, b]
            PWt[a, i] = s
    for a in range(p):
        s = 0.0
        for i in range(n):
            s += PWt[a, i] * residual[i]
        dtheta[a] = -s
        for b in range(p):
            s = 0.0
            for i in range(n):
                s += PWt[a, i] * PWt[b, i]
            dP[a, b] = -s
            if forgetting != 0.0:
                dP[a, b] += forgetting * P[a, b]


@kernel(inline="always")
def covariance_reset(P, P0, reset_below):
    """P ← P₀ in place when λ_min(P) < ``reset_below`` > 0 (:meth:`LeastSquares.reset`)."""
    if reset_below > 0.0 and np.linalg.eigvalsh(P)[0] < reset_below:
        P[:, :] = P0


@dataclass(frozen=True)
class Identification:
    """Estimates along a record: ``theta`` (N × p), ``P`` (N × p × p), ``resets`` (sample
    indices where the covariance was reset) and the filtered signals used."""

    t: np.ndarray
    theta: np.ndarray
    P: np.ndarray
    W_f: np.ndarray
    tau_f: np.ndarray
    resets: tuple[int, ...]


def identify(
    parametrisation: LinearParametrisation,
    times,
    q,
    qd,
    tau,
    *,
    bandwidth: float = 1.0,
    theta0=None,
    P0=1.0,
    forgetting: float = 0.0,
    reset_below: float = 0.0,
) -> Identification:
    """Least-squares identification of θ from a record of q, q̇ and the applied torque τ.

    Filters the record (:meth:`TorqueFilter.filter_samples`) and integrates the estimator in
    its information form, R = P⁻¹, s = P⁻¹θ̂:  Ṙ = −λR + W_fᵀW_f,  ṡ = −λs + W_fᵀ(τ_f − w_f0),
    by the trapezoid rule with the exact decay e^{−λh} per interval; θ̂ = R⁻¹s. This is the
    solution of the P-form law of :class:`LeastSquares` (exactly, for λ = 0, up to the
    quadrature of the integrals), without integrating the stiff Riccati equation.
    """
    filt = TorqueFilter.create(parametrisation, bandwidth)
    law = LeastSquares.create(parametrisation.size, P0, forgetting, reset_below)
    times = np.asarray(times, dtype=float)
    W, w0, tf = filt.filter_samples(times, q, qd, tau)
    p = parametrisation.size
    theta0 = np.zeros(p) if theta0 is None else np.asarray(theta0, dtype=float)
    if theta0.shape != (p,):
        raise ValueError(f"theta0 must have {p} entries, got shape {theta0.shape}")
    gram = np.einsum("kij,kil->kjl", W, W)
    cross = np.einsum("kij,ki->kj", W, tf - w0)
    R = np.linalg.inv(law.P0)
    s = R @ theta0
    thetas = np.empty((times.size, p))
    covs = np.empty((times.size, p, p))
    thetas[0], covs[0] = theta0, law.P0
    resets = []
    for k in range(times.size - 1):
        h = times[k + 1] - times[k]
        d = np.exp(-forgetting * h)
        R = d * R + 0.5 * h * (d * gram[k] + gram[k + 1])
        s = d * s + 0.5 * h * (d * cross[k] + cross[k + 1])
        R = 0.5 * (R + R.T)
        theta = np.linalg.solve(R, s)
        P = np.linalg.inv(R)
        P_reset = law.reset(P)
        if P_reset is not P:
            resets.append(k + 1)
            P = P_reset
            R = np.linalg.inv(P)
            s = R @ theta
        thetas[k + 1], covs[k + 1] = theta, P
    return Identification(times, thetas, covs, W, tf, tuple(resets))


__all__ = [
    "Identification",
    "LeastSquares",
    "covariance_reset",
    "identify",
    "least_squares_rates",
    "spd_matrix",
]
