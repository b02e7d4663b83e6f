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

from ...jit import kernel
from ..law import pack

#: Codes of the switching kind in a law's parameters.
NO_TERM, SGN, SAT = 0.0, 1.0, 2.0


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

    def packed(self) -> np.ndarray:
        """(kind code SGN or SAT, φ, K_d) flat, as :func:`add_switching_term` reads them."""
        if self.boundary is None:
            return pack(SGN, 0.0, self.kd)
        return pack(SAT, self.boundary, self.kd)


def switching_term_params(term: SwitchingTerm | None, n: int) -> np.ndarray:
    """The flat form of an optional robust term ((NO_TERM, 0, 0…) for none)."""
    return pack(NO_TERM, 0.0, np.zeros(n)) if term is None else term.packed()


@kernel(inline="always")
def add_switching_term(params, o, r, tau):
    """tau += K_d sgn(r) (SGN) or K_d sat(r/φ) (SAT), nothing (NO_TERM); params at offset
    ``o`` as :func:`switching_term_params` stores them. Returns the next offset."""
    n = r.shape[0]
    kind = params[o]
    phi = params[o + 1]
    kd = params[o + 2 : o + 2 + n]
    if kind == SGN:
        for i in range(n):
            tau[i] += kd[i] * np.sign(r[i])
    elif kind == SAT:
        for i in range(n):
            tau[i] += kd[i] * min(max(r[i] / phi, -1.0), 1.0)
    return o + 2 + n


__all__ = ["NO_TERM", "SAT", "SGN", "SwitchingTerm", "add_switching_term", "switching_term_params"]
