"""What happens between the controller's output and the joints: delay, saturation, rate limit."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Actuation:
    """Actuator limits of a digital controller.

    Parameters
    ----------
    torque_limit : float or (n,) array, optional
        |u_i| ≤ limit_i (saturation).
    rate_limit : float or (n,) array, optional
        |u_k − u_{k−1}| ≤ rate·T per sample (slew-rate limit, N·m/s).
    delay : int
        Samples of computation delay: with 1, the torque computed from the sample at kT is
        applied over [(k+1)T, (k+2)T) (zero before the first one arrives).
    """

    torque_limit: object = None
    rate_limit: object = None
    delay: int = 0

    def __post_init__(self):
        for name in ("torque_limit", "rate_limit"):
            v = getattr(self, name)
            if v is not None:
                a = np.asarray(v, dtype=float)
                if not np.all(np.isfinite(a)) or np.any(a <= 0):
                    raise ValueError(f"actuation.{name} must be > 0, got {v!r}")
        if int(self.delay) != self.delay or self.delay < 0:
            raise ValueError(
                f"actuation.delay must be a whole number of samples >= 0, got {self.delay!r}"
            )

    def apply(self, u: np.ndarray, previous: np.ndarray, period: float | None) -> np.ndarray:
        """Rate limit (against the previously applied torque), then saturation."""
        out = np.array(u, dtype=float)
        if self.rate_limit is not None and period is not None:
            step = np.asarray(self.rate_limit, dtype=float) * period
            out = previous + np.clip(out - previous, -step, step)
        if self.torque_limit is not None:
            lim = np.asarray(self.torque_limit, dtype=float)
            out = np.clip(out, -lim, lim)
        return out


def is_trivial(actuation: Actuation | None) -> bool:
    return actuation is None or (
        actuation.torque_limit is None and actuation.rate_limit is None and actuation.delay == 0
    )
