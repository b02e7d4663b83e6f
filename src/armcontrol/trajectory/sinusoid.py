"""q_d(t) = q_0 + A sin(2π t / P + φ), per joint — the benchmark reference of the simulator."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from .reference import Trajectory


@dataclass(frozen=True, eq=False)
class Sinusoid(Trajectory):
    """A sinusoid about ``center`` per joint; every derivative in closed form.

    d^k/dt^k [A sin(ωt + φ)] = A ω^k sin(ωt + φ + kπ/2).
    """

    center: np.ndarray
    amplitude: np.ndarray
    period: float
    phase: np.ndarray

    @classmethod
    def create(
        cls,
        center: ArrayLike,
        amplitude: ArrayLike = 0.5,
        period: float = 5.0,
        phase: ArrayLike = 0.0,
    ) -> Sinusoid:
        c = np.asarray(center, dtype=float)
        n = c.shape[0]
        a = np.broadcast_to(np.asarray(amplitude, dtype=float), (n,)).copy()
        p = np.broadcast_to(np.asarray(phase, dtype=float), (n,)).copy()
        if not (math.isfinite(period) and period > 0):
            raise ValueError(f"sinusoid period must be > 0 s, got {period!r}")
        return cls(center=c, amplitude=a, period=float(period), phase=p)

    @property
    def n(self) -> int:
        return self.center.shape[0]

    def derivative(self, t: float | np.ndarray, k: int) -> np.ndarray:
        w = 2.0 * math.pi / self.period
        value = self.amplitude * w**k * np.sin(w * t + self.phase + 0.5 * k * math.pi)
        return self.center + value if k == 0 else value
