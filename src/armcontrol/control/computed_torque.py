"""Computed-torque control with a PD outer loop (book §4.4.1, (4.32)–(4.37)).

τ = M̂(q)(q̈_d + K_v ė + K_p e) + N̂(q, q̇),  N̂ = V̂_m(q, q̇)q̇ + Ĝ(q) + F̂(q̇),  e = q_d − q.

With an exact model (M̂ = M, N̂ = N, no disturbance) the error obeys ë + K_v ė + K_p e = 0
(4.37). The controller's model is its own Robot; the plant may differ (payload, parameter
errors), which makes this the approximate computed-torque controller of §4.4.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ..jit import kernel
from ..model import Robot
from ..model import kernels as mk
from .base import Controller, check_gain
from .law import Law, pack, take_matrix


@kernel(inline="always")
def model_torque(chain, q, qd, acc, tau):
    """tau ← M̂(q) acc + V̂_m(q, q̇)q̇ + Ĝ(q) + F̂(q̇), one Newton–Euler pass of the model."""
    mk.rnea_two_velocity(chain, q, qd, qd, acc, 1.0, tau)
    mk.friction(chain, qd, tau)


@kernel
def computed_torque_law(t, period, measured, reference, state, params, work):
    """τ = M̂(q)(q̈_d + K_v ė + K_p e) + N̂(q, q̇) (4.32)–(4.37); params (K_p, K_v, model)."""
    n = measured.q.shape[0]
    kp, o = take_matrix(params, 0, n, n)
    kv, o = take_matrix(params, o, n, n)
    chain, o = take_matrix(params, o, n + 1, mk.CHAIN_WIDTH)
    acc = work[:n]
    tau = work[n : 2 * n]
    for i in range(n):
        s = reference[2, i]
        for j in range(n):
            s += kv[i, j] * (reference[1, j] - measured.qd[j])
            s += kp[i, j] * (reference[0, j] - measured.q[j])
        acc[i] = s
    model_torque(chain, measured.q, measured.qd, acc, tau)
    return tau, state


@dataclass(frozen=True, eq=False)
class ComputedTorquePD(Controller):
    """Computed torque, PD outer loop. ``model`` is the controller's (nominal) arm."""

    model: Robot
    kp: np.ndarray
    kv: np.ndarray

    @classmethod
    def create(
        cls, model: Robot, kp: ArrayLike, kv: ArrayLike, *, allow_unstable: bool = False
    ) -> ComputedTorquePD:
        """Outer-loop gains K_p, K_v > 0 (:data:`~.base.POSITIVE_GAIN`); ``allow_unstable=True``
        accepts any finite gains."""
        n = model.n
        return cls(
            model=model,
            kp=check_gain(kp, n, "kp", allow_unstable=allow_unstable),
            kv=check_gain(kv, n, "kv", allow_unstable=allow_unstable),
        )

    @property
    def n(self) -> int:
        return self.model.n

    def compiled_law(self) -> Law:
        params = pack(self.kp, self.kv, self.model.kin.chain)
        return Law(computed_torque_law, params, work_size=2 * self.n, name="ComputedTorquePD")
