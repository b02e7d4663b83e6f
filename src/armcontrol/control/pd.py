"""Independent-joint PD control  τ = K_p e + K_v ė   (book §4.4, e = q_d − q)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ..jit import kernel
from .base import Controller, check_gain
from .law import Law, pack, take_matrix


@kernel
def pd_law(t, period, measured, reference, state, params, work):
    """τ = K_p e + K_v ė, e = q_d − q; params (K_p, K_v)."""
    n = measured.q.shape[0]
    kp, o = take_matrix(params, 0, n, n)
    kv, o = take_matrix(params, o, n, n)
    tau = work[:n]
    for i in range(n):
        s = 0.0
        for j in range(n):
            s += kp[i, j] * (reference[0, j] - measured.q[j])
            s += kv[i, j] * (reference[1, j] - measured.qd[j])
        tau[i] = s
    return tau, state


@dataclass(frozen=True, eq=False)
class PD(Controller):
    """τ = K_p e + K_v ė with e = q_d − q (4.29). Gains: scalars, vectors or matrices.

    No model, no gravity compensation: against gravity it leaves a steady offset that shrinks
    as K_p grows (ch. 4's classical joint control).
    """

    kp: np.ndarray
    kv: np.ndarray
    n: int

    @classmethod
    def create(cls, n: int, kp: ArrayLike, kv: ArrayLike, *, allow_unstable: bool = False) -> PD:
        """Gains K_p, K_v > 0 (:data:`~.base.POSITIVE_GAIN`); ``allow_unstable=True`` accepts
        any finite gains (a loop made to diverge)."""
        return cls(
            kp=check_gain(kp, n, "kp", allow_unstable=allow_unstable),
            kv=check_gain(kv, n, "kv", allow_unstable=allow_unstable),
            n=n,
        )

    def compiled_law(self) -> Law:
        return Law(pd_law, pack(self.kp, self.kv), work_size=self.n, name="PD")
