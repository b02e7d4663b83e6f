"""Digital independent-joint PID with actuator saturation and integrator anti-windup
(book §4.5.2, (4.112)–(4.113) corrected; notes-ch4 §1.3 C8 and §5 #23).

The law is the classical independent-joint PID of §4.4.6 ((4.99) with the stabilising sign,
§5 #18), on the joint side (gear ratio 1), run digitally with the forward-Euler integral of
(4.110) and followed by the actuator saturation of Ex. 4.4-4:

    v_k = K_v ė_k + K_p e_k + K_i ε_k,    u_k = sat(v_k) = min(max(v_k, −τ_max), τ_max)
    ε_{k+1} = ε_k + T e_k                                    (plain PID: winds up)

Written as the polynomial controller of (4.112), R(z⁻¹) v_k = s_k with R = 1 − z⁻¹ and
s_k = (1 − z⁻¹)(K_p e_k + K_v ė_k) + K_i T z⁻¹ e_k (the T r_k − S w_k of the book). The
Åström–Wittenmark anti-windup form, **corrected** (4.113) — the translation prints
A₀ v_k = T r_k − S w_k and drops the last term, which would change the law even when nothing
saturates — is

    A₀(z⁻¹) v_k = s_k + [A₀(z⁻¹) − R(z⁻¹)] u_k,    u_k = sat(v_k)

with a stable monic observer polynomial A₀. Here A₀ = 1 − a₀ z⁻¹ (0 ≤ a₀ < 1; a₀ = 0 is the
deadbeat choice the book mentions). Writing v_k = K_p e_k + K_v ė_k + K_i ε_k, the recursion
is exactly [derived]

    ε_{k+1} = ε_k + T e_k + (1 − a₀)(u_k − v_k) / K_i          (per joint, K_i ≠ 0)

so the integral is pulled back by the part of the command the actuator could not deliver.
Without saturation u_k = v_k and the law is the plain digital PID, bit for bit (tested); the
test suite also checks this closed form against the literal polynomial recursion.

The law is one kernel, :func:`anti_windup_pid_law`, with ``update="next"``: it returns u_k and
ε_{k+1} (``continuous = False``: a digital law, it has no continuous-time form).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ..jit import kernel
from .base import Controller
from .law import Law, pack, take_vector


def _per_joint(value, n: int, name: str) -> np.ndarray:
    a = np.asarray(value, dtype=float)
    if a.ndim == 0:
        a = np.full(n, float(a))
    if a.shape != (n,):
        raise ValueError(f"{name} must be a scalar or {n} numbers (one per joint), got {value!r}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be finite, got {a.tolist()}")
    a.setflags(write=False)
    return a


@kernel
def anti_windup_pid_law(t, period, measured, reference, state, params, work):
    """u_k = sat(v_k), v_k = K_v ė_k + K_p e_k + K_i ε_k, and the next integral
    ε_{k+1} = ε_k + T e_k + (1 − a₀)(u_k − v_k)/K_i (corrected (4.113), A₀ = 1 − a₀ z⁻¹; the
    pull-back only where K_i ≠ 0 and with anti-windup on).

    params (K_p, K_v, K_i, τ_max, each (n,), a₀, anti-windup 1/0); ``update="next"``: T is
    ``period``. sat(v) = min(max(v, −τ_max), τ_max) (Ex. 4.4-4).
    """
    n = measured.q.shape[0]
    kp, o = take_vector(params, 0, n)
    kv, o = take_vector(params, o, n)
    ki, o = take_vector(params, o, n)
    lim, o = take_vector(params, o, n)
    a0 = params[o]
    on = params[o + 1] != 0.0
    u = work[:n]
    nxt = work[n : 2 * n]
    for i in range(n):
        e = reference[0, i] - measured.q[i]
        ed = reference[1, i] - measured.qd[i]
        v = kv[i] * ed + kp[i] * e + ki[i] * state[i]
        sat = v  # NaN stays NaN
        if v > lim[i]:
            sat = lim[i]
        elif v < -lim[i]:
            sat = -lim[i]
        u[i] = sat
        nxt[i] = state[i] + period * e
        if on:
            back = 0.0
            if ki[i] != 0.0:
                back = (1.0 - a0) * (sat - v) / ki[i]  # exactly 0.0 where nothing saturates
            nxt[i] = nxt[i] + back
    return u, nxt


@dataclass(frozen=True, eq=False)
class AntiWindupPID(Controller):
    """Saturated digital independent-joint PID with the corrected (4.113) anti-windup.

    Parameters (via :meth:`create`)
    ----------
    n : int
        Number of joints.
    kp, kv, ki : float or (n,)
        Joint-side gains (independent joints: diagonal).
    torque_limit : float or (n,)
        τ_max > 0: the controller's model of its actuator, u = clip(v, −τ_max, τ_max).
    observer_pole : float
        a₀ of A₀(z⁻¹) = 1 − a₀ z⁻¹, 0 ≤ a₀ < 1 (0: deadbeat, the strongest correction).
    anti_windup : bool
        False gives the plain saturated PID (the integral winds up), for comparison.
    """

    n: int
    kp: np.ndarray
    kv: np.ndarray
    ki: np.ndarray
    torque_limit: np.ndarray
    observer_pole: float
    anti_windup: bool
    continuous = False

    @classmethod
    def create(
        cls,
        n: int,
        kp: ArrayLike,
        kv: ArrayLike,
        ki: ArrayLike,
        torque_limit,
        observer_pole: float = 0.0,
        anti_windup: bool = True,
    ) -> AntiWindupPID:
        if int(n) != n or n < 1:
            raise ValueError(f"n must be a positive whole number of joints, got {n!r}")
        lim = _per_joint(torque_limit, n, "torque_limit")
        if np.any(lim <= 0):
            raise ValueError(f"torque_limit must be > 0 on every joint, got {lim.tolist()}")
        kp_, kv_, ki_ = (_per_joint(g, n, name) for g, name in ((kp, "kp"), (kv, "kv"), (ki, "ki")))
        if np.any(kp_ <= 0):
            raise ValueError(f"kp must be > 0 on every joint, got {kp_.tolist()}")
        a0 = float(observer_pole)
        if not 0.0 <= a0 < 1.0:
            raise ValueError(
                f"observer_pole a0 of A0 = 1 - a0 z^-1 must satisfy 0 <= a0 < 1 (stable), got {a0}"
            )
        return cls(n=int(n), kp=kp_, kv=kv_, ki=ki_, torque_limit=lim,
                   observer_pole=a0, anti_windup=bool(anti_windup))  # fmt: skip

    def state_size(self) -> int:
        return self.n

    def state_names(self) -> list[str]:
        return [f"integral_e{i + 1}" for i in range(self.n)]

    def compiled_law(self) -> Law:
        """:func:`anti_windup_pid_law` (``update="next"``: the kernel returns ε_{k+1})."""
        params = pack(
            self.kp, self.kv, self.ki, self.torque_limit, self.observer_pole,
            1.0 if self.anti_windup else 0.0,
        )  # fmt: skip
        return Law(anti_windup_pid_law, params, self.n, "next", 2 * self.n, name="AntiWindupPID")
