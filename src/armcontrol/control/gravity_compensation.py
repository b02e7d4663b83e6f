"""Gravity compensation: the arm floats where it is put (the teach pendant's "zero-gravity" mode,
book ch. 10; PD-gravity (4.88) with K_p = 0).

    τ = Ĝ(q) + c_f F̂(q̇) − K_d q̇

Ĝ is the model's gravity torque, F̂(q̇) = F_v q̇ + F_d sgn(q̇) its friction ((3.150)–(3.152)),
c_f ∈ [0, 1] the share of it compensated (0 by default: the arm's own friction then damps a push)
and K_d ⪰ 0 an optional injected damping (0 by default). With Ĝ = G the closed loop is
M q̈ + V_m q̇ + (1 − c_f) F(q̇) + K_d q̇ = τ_ext: at rest and untouched the arm stays put
(q̈ = 0 at q̇ = 0), a disturbance torque τ_ext moves it, and the energy ½ q̇ᵀ M q̇ only falls
once the push ends (V̇ = −q̇ᵀ((1 − c_f)F(q̇) + K_d q̇) ≤ 0, by skew Ṁ − 2V_m (3.17)). The
reference is not used.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..jit import kernel
from ..model import Robot
from ..model import kernels as mk
from .base import Controller, as_gain
from .law import Law, pack, take_matrix, take_vector


@kernel
def gravity_compensation_law(t, period, measured, reference, state, params, work):
    """τ = Ĝ(q) + c_f F̂(q̇) − K_d q̇; params (K_d, c_f, model). Static: ``work`` holds τ and
    the friction torque."""
    n = measured.q.shape[0]
    kd, o = take_matrix(params, 0, n, n)
    cf, o = take_vector(params, o, 1)
    chain, o = take_matrix(params, o, n + 1, mk.CHAIN_WIDTH)
    tau = work[:n]
    fr = work[n : 2 * n]
    mk.gravity_torque(chain, measured.q, tau)
    for i in range(n):
        fr[i] = 0.0
    if cf[0] != 0.0:
        mk.friction(chain, measured.qd, fr)
    for i in range(n):
        s = tau[i] + cf[0] * fr[i]
        for j in range(n):
            s -= kd[i, j] * measured.qd[j]
        tau[i] = s
    return tau, state


@dataclass(frozen=True, eq=False)
class GravityCompensation(Controller):
    """τ = Ĝ(q) + c_f F̂(q̇) − K_d q̇ with Ĝ, F̂ from ``model`` (the module docstring).

    ``create`` refuses a damping that is not symmetric positive semidefinite and a friction
    share outside [0, 1].
    """

    model: Robot
    damping: np.ndarray
    friction: float = 0.0

    @classmethod
    def create(cls, model: Robot, damping=0.0, friction: float = 0.0) -> GravityCompensation:
        kd = as_gain(damping, model.n, "damping")
        if not np.allclose(kd, kd.T, rtol=1e-12, atol=0.0):
            raise ValueError("damping must be symmetric (K_d = K_dᵀ)")
        low = float(np.min(np.linalg.eigvalsh(kd)))
        if low < 0:
            raise ValueError(
                f"damping must be positive semidefinite (K_d ⪰ 0: it takes energy out, never "
                f"puts it in); its smallest eigenvalue is {low:g}"
            )
        cf = float(friction)
        if not (0.0 <= cf <= 1.0):
            raise ValueError(
                f"friction must be the share of the model's friction compensated, in [0, 1]; "
                f"got {friction!r}"
            )
        return cls(model=model, damping=kd, friction=cf)

    @property
    def n(self) -> int:
        return self.model.n

    def compiled_law(self) -> Law:
        """:func:`gravity_compensation_law` with this controller's damping, share and model."""
        params = pack(self.damping, self.friction, self.model.kin.chain)
        return Law(
            gravity_compensation_law, params, work_size=2 * self.n, name="GravityCompensation"
        )


__all__ = ["GravityCompensation", "gravity_compensation_law"]
