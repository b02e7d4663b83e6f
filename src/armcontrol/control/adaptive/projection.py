"""Projection of a parameter update onto a priori bounds θ_min ≤ θ̂ ≤ θ_max.

Craig's adaptive computed torque needs M̂(θ̂)⁻¹, and he resets θ̂ "in software" into a known
region (book §6.2, prose after (6.38); the region is not specified, notes-ch5-6 §1.14). The
a priori ranges of ex. 6.2-1 (m1 = 0.8 ± 0.05 kg, m2 = 2.3 ± 0.1 kg) are such a region. The
book has no projection operator (notes §0.1: it is not in ch. 6); this is the standard one
(Ioannou & Sun, *Robust Adaptive Control*, §8.5.1, for a box and a diagonal gain):

    (Proj ρ)_i = 0    if θ̂_i ≥ θ_max,i and ρ_i > 0, or θ̂_i ≤ θ_min,i and ρ_i < 0,
    (Proj ρ)_i = ρ_i  otherwise,

applied to the rate ρ = θ̂̇ of any gradient law ρ = Γ(…) with Γ diagonal. If θ* lies in the box,
every zeroed component has θ̃_i ρ_i ≤ 0 (θ̃ = θ* − θ̂), so −θ̃ᵀΓ⁻¹ Proj ρ ≤ −θ̃ᵀΓ⁻¹ρ: the
projection never increases the Lyapunov derivative of the law it modifies. A digital law resets
the estimate after each step (:meth:`BoxProjection.clip`, Craig's resetting), and a law that
uses θ̂ uses the clipped value, so a box of physical link masses keeps M̂(θ̂) positive
definite (invertible) even when an integrator stage overshoots the bound. (A continuous
simulation of a stiff law, e.g. ex. 6.2-2's Γ = 500 with its large initial q̈, can carry the
stored θ̂ past a bound by O(h |ρ|) in one RK4 step; the projected rate never pushes it further
out and the law keeps using the clipped value. Measured in ex. 6.2-2 with h = 1 ms: the stored
m̂2 reaches 8.3 kg in the first steps and is back inside the box by t ≈ 2.1 s.)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ...jit import kernel
from ..law import pack


@dataclass(frozen=True, eq=False)
class BoxProjection:
    """The box θ_min ≤ θ ≤ θ_max (p entries each; ±inf for an unbounded side)."""

    lower: np.ndarray
    upper: np.ndarray

    @classmethod
    def create(cls, lower, upper) -> BoxProjection:
        lo = np.array(lower, dtype=float).reshape(-1)
        hi = np.array(upper, dtype=float).reshape(-1)
        if lo.shape != hi.shape or lo.size == 0:
            raise ValueError(
                f"projection bounds lower {lo.tolist()} and upper {hi.tolist()} "
                "must be non-empty and of one length"
            )
        if np.any(np.isnan(lo)) or np.any(np.isnan(hi)) or np.any(lo > hi):
            raise ValueError(
                f"projection bounds need lower ≤ upper, got {lo.tolist()}, {hi.tolist()}"
            )
        lo.setflags(write=False)
        hi.setflags(write=False)
        return cls(lo, hi)

    @classmethod
    def around(cls, centre: ArrayLike, half_width) -> BoxProjection:
        """The box centre ± half_width (e.g. ex. 6.2-1: (0.8, 2.3) ± (0.05, 0.1))."""
        c = np.asarray(centre, dtype=float)
        w = np.abs(np.asarray(half_width, dtype=float))
        return cls.create(c - w, c + w)

    @property
    def size(self) -> int:
        return self.lower.size

    def check(self, p: int) -> None:
        if self.size != p:
            raise ValueError(f"projection has {self.size} bounds but the law estimates {p}")

    def contains(self, theta: ArrayLike) -> bool:
        theta = np.asarray(theta, dtype=float)
        return bool(np.all(theta >= self.lower) and np.all(theta <= self.upper))

    def clip(self, theta: ArrayLike) -> np.ndarray:
        """The nearest point of the box (parameter resetting)."""
        return np.clip(np.asarray(theta, dtype=float), self.lower, self.upper)

    def project_rate(self, theta: ArrayLike, rate) -> np.ndarray:
        """Proj ρ: the components of ``rate`` that push θ̂ out of the box set to zero."""
        theta = np.asarray(theta, dtype=float)
        rate = np.array(rate, dtype=float)
        out = ((theta >= self.upper) & (rate > 0)) | ((theta <= self.lower) & (rate < 0))
        rate[out] = 0.0
        return rate

    def packed(self) -> np.ndarray:
        """(1, θ_min, θ_max) flat, as :func:`unpack_box` reads them."""
        return pack(1.0, self.lower, self.upper)


def box_params(box: BoxProjection | None, p: int) -> np.ndarray:
    """The flat form of an optional box: (1, θ_min, θ_max) or (0, −∞…, +∞…) (no box)."""
    if box is not None:
        return box.packed()
    return pack(0.0, np.full(p, -np.inf), np.full(p, np.inf))


@kernel(inline="always")
def unpack_box(params, o, p):
    """(has_box, θ_min, θ_max, next offset) as :func:`box_params` stores them."""
    has = params[o] != 0.0
    lower = params[o + 1 : o + 1 + p]
    upper = params[o + 1 + p : o + 1 + 2 * p]
    return has, lower, upper, o + 1 + 2 * p


@kernel(inline="always")
def box_clip(lower, upper, theta, out):
    """out ← the nearest point of the box to θ (:meth:`BoxProjection.clip`)."""
    for i in range(theta.shape[0]):
        out[i] = min(max(theta[i], lower[i]), upper[i])


@kernel(inline="always")
def box_project_rate(lower, upper, theta, rate):
    """rate ← Proj ρ in place: components that push θ out of the box set to 0
    (:meth:`BoxProjection.project_rate`)."""
    for i in range(theta.shape[0]):
        if (theta[i] >= upper[i] and rate[i] > 0.0) or (theta[i] <= lower[i] and rate[i] < 0.0):
            rate[i] = 0.0


def require_diagonal(gamma: np.ndarray) -> None:
    """The box projection preserves the Lyapunov argument only for a diagonal Γ."""
    if np.any(gamma != np.diag(np.diag(gamma))):
        raise ValueError("a box projection needs a diagonal adaptation gain gamma")


__all__ = [
    "BoxProjection",
    "box_clip",
    "box_params",
    "box_project_rate",
    "require_diagonal",
    "unpack_box",
]
