"""Task-space paths that are sums of sinusoids plus a linear drift, in closed form.

    p(t) = c + v t + Σ_k (a_k cos ω_k t + b_k sin ω_k t),

    d^j p/dt^j = [j = 1] v + Σ_k ω_k^j (a_k cos(ω_k t + jπ/2) + b_k sin(ω_k t + jπ/2)).

The triple-step paper's reference paths (Yu et al. 2020, §4) are all of this form: the
lemniscate x = 0.4 + 0.3 sin t, y = 0.3 + 0.2 sin 2t, z = 0; the cylindrical helix
x = 0.3 + 0.1 cos t, y = 0.3 + 0.1 sin t, z = 0.2 − 0.033 t; the spatial circle of §4.3.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from .cartesian import CartesianPath


@dataclass(frozen=True, eq=False)
class TrigonometricPath(CartesianPath):
    """p(t) = c + v t + Σ_k (a_k cos ω_k t + b_k sin ω_k t) on [t0, tf] (module docstring).

    Build with :meth:`create`; ``terms`` holds (ω_k, a_k, b_k).
    """

    center: np.ndarray
    velocity: np.ndarray
    terms: tuple[tuple[float, np.ndarray, np.ndarray], ...]
    t0: float = 0.0
    tf: float = math.inf

    @classmethod
    def create(
        cls,
        center: ArrayLike,
        velocity: ArrayLike | None = None,
        terms=(),
        t0: float = 0.0,
        tf: float = math.inf,
    ) -> TrigonometricPath:
        """Validate and build; ``terms`` is a sequence of (ω, cos amplitudes, sin amplitudes)."""
        c = np.asarray(center, dtype=float)
        if c.ndim != 1 or c.size == 0 or not np.all(np.isfinite(c)):
            raise ValueError(f"center must be a finite vector, got {center!r}")
        m = c.size
        v = np.zeros(m) if velocity is None else np.asarray(velocity, dtype=float)
        if v.shape != (m,) or not np.all(np.isfinite(v)):
            raise ValueError(f"velocity must be {m} finite numbers, got {velocity!r}")
        checked = []
        for k, term in enumerate(terms):
            omega, a, b = term
            omega = float(omega)
            a = np.asarray(a, dtype=float)
            b = np.asarray(b, dtype=float)
            if not (math.isfinite(omega) and omega > 0):
                raise ValueError(f"terms[{k}]: frequency ω must be finite and > 0, got {omega!r}")
            if (
                a.shape != (m,)
                or b.shape != (m,)
                or not (np.isfinite(a).all() and np.isfinite(b).all())
            ):
                raise ValueError(f"terms[{k}]: amplitudes must be {m} finite numbers each")
            checked.append((omega, a, b))
        t0, tf = float(t0), float(tf)
        if not (math.isfinite(t0) and tf > t0):
            raise ValueError(f"need finite t0 < tf, got t0 = {t0!r}, tf = {tf!r}")
        return cls(center=c, velocity=v, terms=tuple(checked), t0=t0, tf=tf)

    @property
    def dimension(self) -> int:
        return self.center.size

    def derivative(self, t: float, k: int) -> np.ndarray:
        clamped = self._clamp(t, k)
        if clamped is None:
            return np.zeros(self.dimension)
        t = clamped
        if k == 0:
            out = self.center + self.velocity * t
        elif k == 1:
            out = self.velocity.copy()
        else:
            out = np.zeros(self.dimension)
        shift = 0.5 * math.pi * k
        for omega, a, b in self.terms:
            w = omega**k
            out = out + w * (a * math.cos(omega * t + shift) + b * math.sin(omega * t + shift))
        return out


__all__ = ["TrigonometricPath"]
