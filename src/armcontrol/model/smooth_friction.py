"""Smooth Coulomb friction f_i(q̇) = c_i arctan(k q̇_i): a friction law the engine's
F_v q̇ + F_c sgn(q̇) ((3.150)–(3.151)) cannot express.

The triple-step paper's arm uses it (eq. (1), f = (0.2, 0.25, 0.15)·arctan(100 q̇), argument
corrected to q̇). It tends to c_i sgn(q̇_i) as k → ∞ and is smooth, so a fixed-step integrator
needs no event handling. A plant carries it as ``RigidArm(smooth_friction=...)``, integrated in
compiled code; a controller that knows it adds it to its model's torque.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np


@dataclass(frozen=True, eq=False)
class SmoothFriction:
    """f_i(q̇) = c_i arctan(k q̇_i), validated once, cheap to call; ``c`` (n,) in N m."""

    c: np.ndarray
    sharpness: float = 100.0
    if TYPE_CHECKING:  # set in __post_init__, not a field
        _table: np.ndarray = field(init=False)

    def __post_init__(self):
        c = np.array(self.c, dtype=float)
        if c.ndim != 1 or c.size == 0 or not np.all(np.isfinite(c)) or np.any(c < 0):
            raise ValueError(f"c must be finite coefficients >= 0, one per joint, got {c.tolist()}")
        k = float(self.sharpness)
        if not (math.isfinite(k) and k > 0):
            raise ValueError(f"sharpness must be finite and > 0, got {self.sharpness!r}")
        c.setflags(write=False)
        object.__setattr__(self, "c", c)
        object.__setattr__(self, "sharpness", k)
        object.__setattr__(self, "_table", np.column_stack([c, np.full(c.size, k)]))

    @property
    def n(self) -> int:
        return self.c.size

    def __call__(self, qd) -> np.ndarray:
        return self.c * np.arctan(self.sharpness * qd)

    def table(self) -> np.ndarray:
        """(n, 2) rows (c_i, k) as the compiled integrator reads them (do not modify)."""
        return self._table


__all__ = ["SmoothFriction"]
