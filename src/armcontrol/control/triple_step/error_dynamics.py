"""The triple-step controller's closed-loop error dynamics (Yu et al. 2020, eqs. (20)–(35)).

With an exact model the error of each joint obeys, for z = (χ, e₁, ė₁), χ = ∫e₁ dt,

    ż = [[0, 1, 0], [0, 0, 1], [−K_i, −K_p, −K_d]] z,   K_p = 1 + k₀ + k₁k₂, K_i = k₀k₂,
    K_d = k₁ + k₂,

characteristic polynomial s³ + K_d s² + K_p s + K_i. The paper's (31)/(33) print the s² coefficient
as k₁ (it is k₁ + k₂ = k_I, which the paper defines and never uses) and (32) prints
s² + k₁s + (1 + k₁k₂) for s² + (k₁ + k₂)s + (1 + k₁k₂) (notes-triple-step §1). For the paper's
gains (5, 15, 38): s³ + 53s² + 576s + 190, poles −0.340, −14.70, −37.96; without the integral
term (k₀ = 0) −15 and −38.

An additive acceleration disturbance w (ë₁ = … − w) gives, at a constant w̄, a zero steady error
with the integral (and e₁ = −w̄/(1 + k₁k₂) without it); a ramp w = w̄t leaves e₁(∞) = −w̄/(k₀k₂)
(the paper's (35) drops the sign).
"""

from __future__ import annotations

import numpy as np
import scipy.linalg
from numpy.typing import ArrayLike


def _gains(k0, k1, k2) -> tuple[float, float, float]:
    k0, k1, k2 = (float(k) for k in (k0, k1, k2))
    if not all(np.isfinite(k) and k > 0 for k in (k0, k1, k2)):
        raise ValueError(f"gains k0, k1, k2 must be finite and > 0, got {(k0, k1, k2)}")
    return k0, k1, k2


def pid_gains(k0: ArrayLike, k1: ArrayLike, k2: ArrayLike) -> tuple[float, float, float]:
    """(K_p, K_i, K_d) = (1 + k₀ + k₁k₂, k₀k₂, k₁ + k₂), eq. (17)."""
    k0, k1, k2 = _gains(k0, k1, k2)
    return 1.0 + k0 + k1 * k2, k0 * k2, k1 + k2


def error_system_matrix(k0: ArrayLike, k1: ArrayLike, k2: ArrayLike) -> np.ndarray:
    """The 3 × 3 matrix of one joint's error system acting on (χ, e₁, ė₁)."""
    kp, ki, kd = pid_gains(k0, k1, k2)
    return np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [-ki, -kp, -kd]])


def characteristic_polynomial(k0: ArrayLike, k1: ArrayLike, k2: ArrayLike) -> np.ndarray:
    """Coefficients [1, K_d, K_p, K_i] of s³ + K_d s² + K_p s + K_i (corrected (31))."""
    kp, ki, kd = pid_gains(k0, k1, k2)
    return np.array([1.0, kd, kp, ki])


def error_poles(k0: ArrayLike, k1: ArrayLike, k2: ArrayLike) -> np.ndarray:
    """The three closed-loop error poles, sorted from the slowest (largest real part)."""
    poles = np.roots(characteristic_polynomial(k0, k1, k2))
    return poles[np.argsort(-poles.real)]


def analytic_error(t, k0: ArrayLike, k1: ArrayLike, k2: ArrayLike, e0, ed0, chi0=0.0) -> np.ndarray:
    """e₁(t) of the exact closed loop from e₁(0) = e0, ė₁(0) = ed0, χ(0) = chi0.

    ``e0``, ``ed0``, ``chi0`` may be per-joint arrays (n,); returns shape (len(t), n).
    """
    t = np.atleast_1d(np.asarray(t, dtype=float))
    z0 = np.atleast_2d(np.stack(np.broadcast_arrays(chi0, e0, ed0), axis=-1).astype(float))
    Acl = error_system_matrix(k0, k1, k2)
    out = np.empty((t.size, z0.shape[0]))
    for k, tk in enumerate(t):
        out[k] = (scipy.linalg.expm(Acl * tk) @ z0.T)[1]
    return out


def settling_time_estimate(
    k0: ArrayLike,
    k1: ArrayLike,
    k2: ArrayLike,
    e0: ArrayLike,
    ed0: ArrayLike,
    tolerance: float,
    chi0: ArrayLike = 0.0,
    horizon: float = 60.0,
) -> np.ndarray:
    """The last time |e₁(t)| of the exact closed loop exceeds ``tolerance`` (per joint), found on
    a 1 ms grid up to ``horizon`` s (inf if still outside at the horizon, as
    ``sim.metrics.settling_time``): what the poles predict for a settling claim."""
    t = np.arange(0.0, horizon + 5e-4, 1e-3)
    e = analytic_error(t, k0, k1, k2, e0, ed0, chi0)
    out = np.zeros(e.shape[1])
    for i in range(e.shape[1]):
        idx = np.flatnonzero(np.abs(e[:, i]) > tolerance)
        if idx.size:
            out[i] = np.inf if idx[-1] == t.size - 1 else t[idx[-1]]
    return out


__all__ = [
    "pid_gains",
    "error_system_matrix",
    "characteristic_polynomial",
    "error_poles",
    "analytic_error",
    "settling_time_estimate",
]
