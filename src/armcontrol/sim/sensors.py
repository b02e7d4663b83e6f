"""Joint sensors of a digital controller: encoders, noise, velocity estimation (book ch. 1, §4.5).

Per sample k the controller sees p_k = quantize(q(kT)) + noise and a velocity that is either
the plant's (plus noise) or the filtered backward difference of ch. 1 (§1.4.2),

    v_k = (p_k − p_{k−1})/T + α (v_{k−1} − v_k)
    ⇔   v_k = [(p_k − p_{k−1})/T + α v_{k−1}] / (1 + α),

a first-order low-pass of unit DC gain with pole α/(1+α); v_0 = 0 (ex. 4.5-1's rule: the
estimate is zeroed on the first iteration).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Sensors:
    """Sensor settings (all optional; the default is perfect measurement of q and q̇).

    Parameters
    ----------
    counts_per_revolution : int, optional
        Encoder counts per joint revolution (revolute joints): q is rounded to multiples of
        2π/counts.
    resolution : float, optional
        Quantization step in joint units (rad or m) for every joint; overrides the above.
    position_noise, velocity_noise : float
        Standard deviations of additive Gaussian noise (seeded by ``seed``).
    velocity : {"measured", "difference"}
        Use the plant's q̇ (a tachometer) or the filtered backward difference of positions.
    filter_alpha : float
        α ≥ 0 of the velocity filter (0: plain backward difference).
    """

    counts_per_revolution: int | None = None
    resolution: float | None = None
    position_noise: float = 0.0
    velocity_noise: float = 0.0
    velocity: str = "measured"
    filter_alpha: float = 0.0
    seed: int | None = None

    def __post_init__(self):
        if self.counts_per_revolution is not None and (
            int(self.counts_per_revolution) != self.counts_per_revolution
            or self.counts_per_revolution < 1
        ):
            raise ValueError(
                "sensors.counts_per_revolution must be a positive integer, "
                f"got {self.counts_per_revolution!r}"
            )
        if self.resolution is not None and not (
            math.isfinite(self.resolution) and self.resolution > 0
        ):
            raise ValueError(f"sensors.resolution must be > 0, got {self.resolution!r}")
        for name in ("position_noise", "velocity_noise", "filter_alpha"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0):
                raise ValueError(f"sensors.{name} must be >= 0, got {v!r}")
        if self.velocity not in ("measured", "difference"):
            raise ValueError(
                f"sensors.velocity must be 'measured' or 'difference', got {self.velocity!r}"
            )

    @property
    def step(self) -> float | None:
        if self.resolution is not None:
            return self.resolution
        if self.counts_per_revolution is not None:
            return 2.0 * math.pi / self.counts_per_revolution
        return None

    def start(self, n: int) -> SensorState:
        return SensorState(self, n)


class SensorState:
    """The running state of the sensors (random stream, last position, last velocity)."""

    def __init__(self, sensors: Sensors, n: int):
        self.sensors = sensors
        self.rng = np.random.default_rng(sensors.seed)
        self.previous_position: np.ndarray | None = None
        self.velocity = np.zeros(n)

    def read(
        self, q: np.ndarray, qd: np.ndarray, period: float | None
    ) -> tuple[np.ndarray, np.ndarray]:
        """(p_k, v_k) for the plant's (q, q̇) at a sample instant."""
        s = self.sensors
        p = np.array(q, dtype=float)
        step = s.step
        if step is not None:
            p = step * np.round(p / step)
        if s.position_noise:
            p = p + s.position_noise * self.rng.standard_normal(p.shape)
        if s.velocity == "measured":
            v = np.array(qd, dtype=float)
            if s.velocity_noise:
                v = v + s.velocity_noise * self.rng.standard_normal(v.shape)
        else:
            if period is None:
                raise ValueError(
                    "sensors.velocity = 'difference' needs a digital controller (a sample period)"
                )
            if self.previous_position is None:
                v = np.zeros_like(p)
            else:
                a = s.filter_alpha
                v = ((p - self.previous_position) / period + a * self.velocity) / (1.0 + a)
            self.previous_position = p
        self.velocity = v
        return p, v
