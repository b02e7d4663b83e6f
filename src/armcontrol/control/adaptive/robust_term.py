"""Torque-based disturbance rejection: K_d sgn(r) and its boundary layer (book §6.7).

Slotine & Li's robust term is added to the adaptive torque (表 6.2),

    τ = τ_a + K_d sgn(r),  K_d = diag(k_di),  k_di > |T_di|_max          (6.178)–(6.180)

so that with the disturbed robot (6.172), V = ½rᵀMr + ½θ̃ᵀΓ⁻¹θ̃ has
V̇ ≤ −rᵀK_v r − Σ(k_di − |T_di|_max)|r_i| ≤ −rᵀK_v r (6.184)–(6.185): e → 0 despite T_d, θ̂
bounded; the update law is unchanged. sgn chatters (in simulation at the integrator step); the
boundary-layer version replaces sgn(r_i) with sat(r_i/φ) (sat(x) = x for |x| ≤ 1, sgn x otherwise,
book ex. 5.3-2 / Fig 5.3.4a), trading asymptotic tracking for ultimate boundedness
|r_i| ≲ φ (notes-ch5-6 §4 item 19). sgn(0) = 0.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True, eq=False)
class SwitchingTerm:
    """K_d sgn(r) (``boundary`` None) or K_d sat(r/φ) (``boundary`` = φ > 0); ``kd`` (n,)."""

    kd: np.ndarray
    boundary: float | None = None

    @classmethod
    def create(cls, kd, n: int, boundary: float | None = None) -> SwitchingTerm:
        k = np.asarray(kd, dtype=float)
        if k.ndim == 0:
            k = np.full(n, float(k))
        if k.shape != (n,) or not np.all(np.isfinite(k)) or np.any(k < 0):
            raise ValueError(f"kd must be a number or {n} numbers, all finite and ≥ 0; got {kd!r}")
        if boundary is not None and not (math.isfinite(boundary) and boundary > 0):
            raise ValueError(f"boundary (the layer width φ) must be > 0, got {boundary!r}")
        k.setflags(write=False)
        return cls(k, None if boundary is None else float(boundary))

    def torque(self, r) -> np.ndarray:
        """K_d sgn(r) (6.178) or K_d sat(r/φ)."""
        r = np.asarray(r, dtype=float)
        if self.boundary is None:
            return self.kd * np.sign(r)
        return self.kd * np.clip(r / self.boundary, -1.0, 1.0)


__all__ = ["SwitchingTerm"]
