"""What happens between the controller's output and the joints: delay, saturation, rate limit.

One kernel, :func:`actuate`, applies them in every loop: the command computed at sample k − d
(d samples of delay; zero before the first arrives), then the rate limit against the torque
applied over the previous period, then the saturation.
"""

from __future__ import annotations

from collections import namedtuple
from dataclasses import dataclass

import numpy as np
from numba import types

from ..jit import kernel

#: What :func:`actuate` reads: per-joint limit and rate step (rate · T), and which are on.
ActuationArgs = namedtuple(
    "ActuationArgs", ("limit", "has_limit", "rate_step", "has_rate", "delay")
)
ACTUATION_ARGS_TYPE = types.NamedTuple(
    (types.float64[::1], types.int64, types.float64[::1], types.int64, types.int64),
    ActuationArgs,
)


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

    def args(self, n: int, period: float | None) -> ActuationArgs:
        """What :func:`actuate` reads, for n joints and sample period T (None: continuous)."""

        def per_joint(v, name):
            try:
                return np.array(np.broadcast_to(np.asarray(v, dtype=float), (n,)))
            except ValueError:
                raise ValueError(
                    f"actuation.{name} must be one number or {n} (one per joint), got {v!r}"
                ) from None

        zeros = np.zeros(n)
        limit = zeros if self.torque_limit is None else per_joint(self.torque_limit, "torque_limit")
        rate = zeros if self.rate_limit is None else per_joint(self.rate_limit, "rate_limit")
        has_rate = self.rate_limit is not None and period is not None
        return ActuationArgs(
            limit, int(self.torque_limit is not None), rate * (period or 0.0), int(has_rate),
            int(self.delay),
        )  # fmt: skip

    def apply(self, u: np.ndarray, previous: np.ndarray, period: float | None) -> np.ndarray:
        """Rate limit (against the previously applied torque), then saturation, of a command
        with no delay (one step of :func:`actuate`)."""
        u = np.array(u, dtype=float).reshape(-1)
        n = u.size
        args = self.args(n, period)._replace(delay=0)
        commanded = np.vstack([np.zeros(n), u])
        applied = np.vstack([np.asarray(previous, dtype=float).reshape(n), np.zeros(n)])
        out = np.empty(n)
        actuate(1, args, commanded, applied, out)
        return out


def is_trivial(actuation: Actuation | None) -> bool:
    return actuation is None or (
        actuation.torque_limit is None and actuation.rate_limit is None and actuation.delay == 0
    )


@kernel
def actuate(k, args, commanded, applied, u):
    """u ← the torque applied over sample k: ``commanded[k − delay]`` (zero before it exists),
    rate-limited against ``applied[k − 1]``, then saturated. ``commanded`` and ``applied`` are
    the run's logs (rows up to k filled)."""
    n = u.shape[0]
    d = args.delay
    for i in range(n):
        if d == 0:
            ui = commanded[k, i]
        elif k >= d:
            ui = commanded[k - d, i]
        else:
            ui = 0.0
        if args.has_rate:
            prev = applied[k - 1, i] if k > 0 else 0.0
            step = args.rate_step[i]
            du = ui - prev
            if du < -step:
                du = -step
            elif du > step:
                du = step
            ui = prev + du
        if args.has_limit:
            lim = args.limit[i]
            if ui < -lim:
                ui = -lim
            elif ui > lim:
                ui = lim
        u[i] = ui
