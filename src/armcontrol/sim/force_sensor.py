"""A wrist force/torque sensor: bias, first-order bandwidth, noise, saturation.

The reading r of a true force f (per component; the contact plants measure the force on the
environment at the tool point in the world frame, whose moment there is zero, so the model
carries the force part):

    ideal (``bandwidth=None``):   r = sat(f + b)
    first order (bandwidth f_c):  ṡ = ω_c (f + σ_w w(t) − s),  ω_c = 2π f_c,   r = sat(s + b)

The filter state s is part of the plant's state (so both loops integrate the same ODE and the
run's log holds the sensor's state). The noise w(t) is a seeded standard-normal sequence held
constant over intervals of 1/``noise_rate`` (a strain-gauge amplifier's noise ahead of the
sensor's low-pass), read from a table carried in the plant's parameters by t (so the compiled
and the Python loops see the same numbers); its input deviation σ_w is chosen so that the
*reading's* standard deviation is ``noise`` at the sample instants: for the exact
zero-order-hold filter s_{k+1} = α s_k + (1 − α) σ_w w_k, α = exp(−ω_c / noise_rate),
var s = (1 − α)/(1 + α) σ_w², so σ_w = noise · √((1 + α)/(1 − α)). Noise needs a bandwidth (it
enters ahead of the filter). ``saturation`` clips each component to ±limit (the sensor's range).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

#: Numbers of the packed sensor block ahead of its noise table.
SENSOR_HEAD = 8


@dataclass(frozen=True)
class ForceSensor:
    """Settings of the wrist force sensor (module docstring); the default is ideal.

    Parameters
    ----------
    bandwidth : float, optional
        f_c [Hz] of the first-order low-pass; None: no dynamics (r = f).
    noise : float
        Standard deviation of the reading's noise [N] (needs a bandwidth).
    bias : float or sequence
        Constant offset per component [N].
    saturation : float, optional
        Range: each component of the reading is clipped to ±saturation [N].
    noise_rate : float
        Rate [Hz] at which the noise sequence changes (keep the integrator step ≤ 1/rate).
    seed : int
        Seed of the noise sequence.
    table_length : int
        Length of the (cyclic) noise table per component.
    """

    bandwidth: float | None = None
    noise: float = 0.0
    bias: float | tuple = 0.0
    saturation: float | None = None
    noise_rate: float = 1000.0
    seed: int = 0
    table_length: int = 16384

    def __post_init__(self):
        if self.bandwidth is not None and not (
            math.isfinite(self.bandwidth) and self.bandwidth > 0
        ):
            raise ValueError(
                f"ForceSensor.bandwidth must be > 0 Hz or None, got {self.bandwidth!r}"
            )
        if not (math.isfinite(self.noise) and self.noise >= 0):
            raise ValueError(f"ForceSensor.noise must be >= 0 N, got {self.noise!r}")
        if self.noise > 0 and self.bandwidth is None:
            raise ValueError(
                "ForceSensor.noise enters ahead of the sensor's first-order filter: give "
                "ForceSensor.bandwidth too"
            )
        b = np.asarray(self.bias, dtype=float)
        if b.ndim > 1 or not np.all(np.isfinite(b)):
            raise ValueError(f"ForceSensor.bias must be a number or a vector, got {self.bias!r}")
        if self.saturation is not None and not (
            math.isfinite(self.saturation) and self.saturation > 0
        ):
            raise ValueError(
                f"ForceSensor.saturation must be > 0 N or None, got {self.saturation!r}"
            )
        if not (math.isfinite(self.noise_rate) and self.noise_rate > 0):
            raise ValueError(f"ForceSensor.noise_rate must be > 0 Hz, got {self.noise_rate!r}")
        if int(self.table_length) != self.table_length or self.table_length < 1:
            raise ValueError(
                f"ForceSensor.table_length must be a positive integer, got {self.table_length!r}"
            )

    @property
    def filtered(self) -> bool:
        return self.bandwidth is not None

    @property
    def omega(self) -> float:
        return 2.0 * math.pi * self.bandwidth if self.bandwidth is not None else math.inf

    def input_deviation(self) -> float:
        """σ_w of the noise ahead of the filter that gives the reading a deviation ``noise``."""
        if not self.noise:
            return 0.0
        alpha = math.exp(-self.omega / self.noise_rate)
        return self.noise * math.sqrt((1.0 + alpha) / (1.0 - alpha))

    def bias_vector(self, m: int) -> np.ndarray:
        b = np.asarray(self.bias, dtype=float)
        if b.ndim == 0:
            return np.full(m, float(b))
        if b.shape != (m,):
            raise ValueError(f"ForceSensor.bias must be a number or {m} numbers, got {b.shape}")
        return b.copy()

    def packed(self, m: int) -> np.ndarray:
        """[filtered, ω_c, σ_w, noise rate, table length L, saturation (0: none), has noise,
        m] + bias (m) + the noise table (m × L, or none)."""
        L = int(self.table_length) if self.noise else 0
        head = [
            1.0 if self.filtered else 0.0, self.omega if self.filtered else 0.0,
            self.input_deviation(), float(self.noise_rate), float(L),
            float(self.saturation or 0.0), 1.0 if self.noise else 0.0, float(m),
        ]  # fmt: skip
        table = np.zeros(0)
        if L:
            table = np.random.default_rng(self.seed).standard_normal((m, L)).ravel()
        return np.concatenate([head, self.bias_vector(m), table])

    def apply(self, value: np.ndarray) -> np.ndarray:
        """The reading from a true force or a filter state (bias, then saturation): for logs."""
        v = np.asarray(value, dtype=float) + self.bias_vector(np.shape(value)[-1])
        if self.saturation:
            v = np.clip(v, -self.saturation, self.saturation)
        return v


__all__ = ["SENSOR_HEAD", "ForceSensor"]
