"""PD plus gravity compensation (book §4.4.5, (4.78)–(4.89), Theorem 4.1), sign corrected.

    τ = K_v ė + K_p e + Ĝ(q),  e = q_d − q.

The translation prints τ = −K_v ė − K_p e + G (4.78), (4.88): that is positive feedback and the
closed loop diverges (notes-ch4 §5 #16; tests/control/test_pd_gravity.py shows it). The sign used
here is the one Theorem 4.1's proof needs: with Ĝ = G, q̈_d = 0 and no disturbance the closed loop is

    M q̈ + V_m q̇ + K_v q̇ − K_p e = 0       ((4.80), corrected: the text prints + K_p e, §5 #17)

and V = ½ q̇ᵀ M q̇ + ½ eᵀ K_p e (4.81) has V̇ = ½ q̇ᵀ(Ṁ − 2V_m)q̇ − q̇ᵀ K_v q̇ = −q̇ᵀ K_v q̇ ≤ 0
(4.83)–(4.84), so a set point is reached (LaSalle). For a moving q_d the error only stays bounded,
shrinking as the gains grow (ex. 4.4-3). The law is the approximate computed torque (4.73) with
M̂ = I, N̂ = G − q̈_d.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ..jit import kernel
from ..model import Robot, inertia
from ..model import kernels as mk
from .base import Controller, as_gain
from .law import Law, pack, take_matrix


@kernel(inline="always")
def pd_gravity_torque(kp, kv, chain, q, qd, q_ref, qd_ref, tau):
    """tau ← K_v ė + K_p e + Ĝ(q), e = q_d − q (the shared body of the PD-gravity laws)."""
    n = q.shape[0]
    mk.gravity_torque(chain, q, tau)
    for i in range(n):
        sv = 0.0
        sp = 0.0
        for j in range(n):
            sv += kv[i, j] * (qd_ref[j] - qd[j])
            sp += kp[i, j] * (q_ref[j] - q[j])
        tau[i] = sv + sp + tau[i]


@kernel
def pd_gravity_law(t, period, measured, reference, state, params, work):
    """τ = K_v ė + K_p e + Ĝ(q), e = q_d − q ((4.88), sign corrected); params (K_p, K_v, model).

    Static: no state, ``work`` holds τ.
    """
    n = measured.q.shape[0]
    kp, o = take_matrix(params, 0, n, n)
    kv, o = take_matrix(params, o, n, n)
    chain, o = take_matrix(params, o, n + 1, mk.CHAIN_WIDTH)
    tau = work[:n]
    pd_gravity_torque(kp, kv, chain, measured.q, measured.qd, reference[0], reference[1], tau)
    return tau, state


@dataclass(frozen=True, eq=False)
class PDGravity(Controller):
    """τ = K_v ė + K_p e + Ĝ(q) with Ĝ from ``model`` (the controller's arm).

    ``create`` refuses gains that are not symmetric positive definite (Theorem 4.1 needs
    K_p = K_pᵀ > 0 and K_v > 0).
    """

    model: Robot
    kp: np.ndarray
    kv: np.ndarray

    @classmethod
    def create(cls, model: Robot, kp: ArrayLike, kv: ArrayLike) -> PDGravity:
        kp_, kv_ = as_gain(kp, model.n, "kp"), as_gain(kv, model.n, "kv")
        for name, k in (("kp", kp_), ("kv", kv_)):
            _require_positive_definite(name, k)
        return cls(model=model, kp=kp_, kv=kv_)

    @property
    def n(self) -> int:
        return self.model.n

    def compiled_law(self) -> Law:
        """:func:`pd_gravity_law` with this controller's gains and model."""
        params = pack(self.kp, self.kv, self.model.kin.chain)
        return Law(pd_gravity_law, params, work_size=self.n, name="PDGravity")

    def lyapunov(self, q: ArrayLike, qd: ArrayLike, q_desired) -> float:
        """V = ½ q̇ᵀ M(q) q̇ + ½ eᵀ K_p e (4.81), M from the controller's model."""
        q, qd = np.asarray(q, dtype=float), np.asarray(qd, dtype=float)
        e = np.asarray(q_desired, dtype=float) - q
        return 0.5 * float(qd @ inertia(self.model, q) @ qd) + 0.5 * float(e @ self.kp @ e)


def _require_positive_definite(name: str, k: np.ndarray) -> None:
    if not np.allclose(k, k.T, rtol=1e-12, atol=0.0) or np.min(np.linalg.eigvalsh(k)) <= 0:
        raise ValueError(
            f"gain {name} must be symmetric positive definite (Theorem 4.1), got {k.tolist()}"
        )
