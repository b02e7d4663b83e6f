"""Switching σ-modification of a gradient adaptation law (book §6.7, (6.189)–(6.191)).

Reed & Ioannou's leakage, switched on only when the estimate leaves a ball it should stay in:

    θ̂̇ = Γ Yᵀ r − σ_s Γ θ̂                                                     (6.189)

    σ_s = 0                          if ‖θ̂‖ ≤ φ₀
    σ_s = σ₀ (‖θ̂‖/φ₀ − 1)            if φ₀ ≤ ‖θ̂‖ ≤ 2φ₀                       (6.190)
    σ_s = σ₀                         if ‖θ̂‖ ≥ 2φ₀

σ_s is continuous (0 at ‖θ̂‖ = φ₀, σ₀ at 2φ₀) and non-decreasing, so θ̂̇ has no jumps and
neither has the torque. With a bounded disturbance T_d, V = ½rᵀMr + ½θ̃ᵀΓ⁻¹θ̃ has, for
‖θ̂‖ ≥ 2φ₀, V̇ = −rᵀK_v r − σ₀θ̃ᵀθ̃ + σ₀θ̃ᵀθ + rᵀT_d: Γ cancels, so (6.194)–(6.196) hold with
K_s = diag(K_v, σ₀I) and h = [T_d; σ₀θ] (notes-ch5-6 §5 #48 corrects the printed extra Γ), and
all signals are ultimately bounded. φ₀ should exceed ‖θ*‖ (then σ_s θ̃ᵀθ̂ ≥ 0 also in the
band). The bound (6.191) on σ₀ is quoted from Reed & Ioannou and not derived in the book.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ...jit import kernel
from ..law import pack


@dataclass(frozen=True)
class SwitchingSigma:
    """σ_s(θ̂) of (6.190): ``sigma0`` σ₀ > 0, ``phi0`` φ₀ > 0."""

    sigma0: float
    phi0: float

    def __post_init__(self):
        for name in ("sigma0", "phi0"):
            v = getattr(self, name)
            try:
                ok = math.isfinite(float(v)) and float(v) > 0
            except (TypeError, ValueError):
                ok = False
            if not ok:
                raise ValueError(f"SwitchingSigma.{name} must be a finite number > 0, got {v!r}")
            object.__setattr__(self, name, float(v))

    def sigma(self, theta: ArrayLike) -> float:
        """σ_s(θ̂) (6.190)."""
        ratio = float(np.linalg.norm(theta)) / self.phi0
        return self.sigma0 * min(max(ratio - 1.0, 0.0), 1.0)

    def leakage(self, theta: ArrayLike, gamma: np.ndarray) -> np.ndarray:
        """σ_s Γ θ̂, the term (6.189) subtracts from the gradient law."""
        theta = np.asarray(theta, dtype=float)
        return self.sigma(theta) * (gamma @ theta)

    def packed(self) -> np.ndarray:
        """(1, σ₀, φ₀) flat, as :func:`unpack_sigma` reads them."""
        return pack(1.0, self.sigma0, self.phi0)

    @staticmethod
    def sigma0_bound(disturbance_norm: float, phi0: float, kv_min: float, gamma_min: float):
        """The right side of (6.191): ‖T_d‖² / (φ₀² λ_min(K_v) λ_min(Γ))."""
        return disturbance_norm**2 / (phi0**2 * kv_min * gamma_min)


def sigma_params(sigma: SwitchingSigma | None) -> np.ndarray:
    """The flat form of an optional σ-modification ((0, 0, 1) for none)."""
    return pack(0.0, 0.0, 1.0) if sigma is None else sigma.packed()


@kernel(inline="always")
def unpack_sigma(params, o):
    """(has σ-modification, σ₀, φ₀, next offset) as :func:`sigma_params` stores them."""
    return params[o] != 0.0, params[o + 1], params[o + 2], o + 3


@kernel(inline="always")
def switching_sigma(sigma0, phi0, theta):
    """σ_s(θ̂) = σ₀ min(max(‖θ̂‖/φ₀ − 1, 0), 1) (6.190)."""
    s = 0.0
    for i in range(theta.shape[0]):
        s += theta[i] * theta[i]
    ratio = np.sqrt(s) / phi0
    return sigma0 * min(max(ratio - 1.0, 0.0), 1.0)


__all__ = ["SwitchingSigma", "sigma_params", "switching_sigma", "unpack_sigma"]
