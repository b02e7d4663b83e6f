"""Direct passive controller (book §5.3.1, thm 5.3-1, Ortega & Spong 1988; table 5.3.1 rebuilt).

Law (5.97), with the exact model M, V_m, G of ``model``:

    τ = M(q)q̈_d + V_m(q, q̇)q̇_d + G(q) + F(q̇) + K_p e + K_v ė + u2,   e = q_d − q.

Closed loop [derived]: M ë + (V_m + K_v) ė + K_p e = −u2, a passive system: with
V = ½ėᵀMė + ½eᵀK_pe and Ṁ − 2V_m skew, V̇ = −ėᵀK_vė − ėᵀu2 (:meth:`lyapunov`), so for
u2 = 0 (or u2 ∈ L2) ė → 0 ("q̇ asymptotically stable", i.e. q̇ → q̇_d) and e stays bounded;
at a set point LaSalle gives e → 0 (table 5.3.1).

The SPR filter F(s) = 1/(s + λ) (5.100) is the designer's: the printed (5.92)–(5.99) are
garbled (notes-ch5-6 §5 #13, #14). Its role here: the PD part is K_v F⁻¹(s)e = K_v(ė + λe)
= K_v r when K_p = λK_v (:meth:`from_filter`), r = F⁻¹(s)e the filtered error of (5.92). The
friction term F(q̇) is added so the law is exact for a Robot with friction (the book's (5.97)
has none, its arm has no friction).

The law is one kernel, :func:`passive_law`; u2 is data there: none, or u2 = q̇_d
(:func:`desired_velocity_term`). Any other u2 is a Python function: that controller runs the
same law in Python.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ...jit import kernel
from ...model import Robot, inertia, two_velocity
from ..base import Controller, Measurement, Reference, as_gain, python_fallback, tracking_error
from ..law import Law, pack, take_matrix
from .nominal_model import nominal_two_velocity, pack_robot_nominal, take_nominal

#: Codes of u2 in the law's parameters: none, u2 = q̇_d.
U2_NONE, U2_DESIRED_VELOCITY = 0.0, 1.0


@kernel
def passive_law(t, period, measured, reference, state, params, work):
    """τ = M q̈_d + V_m(q, q̇)q̇_d + G + F(q̇) + K_p e + K_v ė + u2 (5.97), e = q_d − q, with
    u2 = 0 or q̇_d (ex. 5.3-1); params (K_p, K_v, u2 code, the model as a nominal model)."""
    n = measured.q.shape[0]
    kp, o = take_matrix(params, 0, n, n)
    kv, o = take_matrix(params, o, n, n)
    u2 = params[o]
    model, o = take_nominal(params, o + 1, n)
    tau = work[:n]
    nominal_two_velocity(model, measured.q, measured.qd, reference[1], reference[2], tau)
    for i in range(n):
        s = 0.0
        for j in range(n):
            s += kp[i, j] * (reference[0, j] - measured.q[j])
            s += kv[i, j] * (reference[1, j] - measured.qd[j])
        tau[i] += s
        if u2 == U2_DESIRED_VELOCITY:
            tau[i] += reference[1, i]
    return tau, state


@dataclass(frozen=True, eq=False)
class PassiveController(Controller):
    """τ = M q̈_d + V_m q̇_d + G + F + K_p e + K_v ė + u2 (5.97); ``u2(t, e, ė, reference)``
    or None (u2 = 0). Ex 5.3-1 uses u2 = q̇_d (:func:`desired_velocity_term`)."""

    model: Robot
    kp: np.ndarray
    kv: np.ndarray
    u2: Callable | None = None

    @classmethod
    def create(
        cls, model: Robot, kp: ArrayLike, kv: ArrayLike, u2: Callable | None = None
    ) -> PassiveController:
        if u2 is not None and not callable(u2):
            raise ValueError(f"u2 must be a callable (t, e, ed, reference) -> (n,), got {u2!r}")
        return cls(model, as_gain(kp, model.n, "kp"), as_gain(kv, model.n, "kv"), u2)

    @classmethod
    def from_filter(cls, model: Robot, lam: float, kv: ArrayLike, u2=None) -> PassiveController:
        """K_p = λK_v, so K_p e + K_v ė = K_v F⁻¹(s)e with the SPR F(s) = 1/(s + λ) (5.100)."""
        if not (math.isfinite(lam) and lam > 0):
            raise ValueError(f"filter pole lam must be > 0 (F(s) = 1/(s+λ) SPR), got {lam!r}")
        kv_ = as_gain(kv, model.n, "kv")
        return cls.create(model, lam * kv_, kv_, u2)

    def extra_input(self, t, e: ArrayLike, ed: ArrayLike, reference) -> np.ndarray:
        if self.u2 is None:
            return np.zeros(self.model.n)
        return np.asarray(self.u2(t, e, ed, reference), dtype=float)

    def compiled_law(self) -> Law | None:
        """:func:`passive_law`; None when u2 is a Python function other than q̇_d."""
        if self.u2 is None:
            code = U2_NONE
        elif self.u2 is desired_velocity_term:
            code = U2_DESIRED_VELOCITY
        else:
            return None
        params = pack(self.kp, self.kv, code, pack_robot_nominal(self.model))
        return Law(passive_law, params, work_size=self.model.n, name="PassiveController")

    @python_fallback
    def torque(
        self, t: float, measurement: Measurement, reference: Reference, state: np.ndarray
    ) -> np.ndarray:
        """The kernel's torque; for a u2 written in Python, the same law here."""
        if self.built_law() is not None:
            return super().torque(t, measurement, reference, state)
        e, ed = tracking_error(measurement, reference)
        # M q̈_d + V_m(q, q̇) q̇_d + G + F(q̇) in one Newton–Euler pass
        feed = two_velocity(self.model, measurement.q, measurement.qd, reference.qd, reference.qdd)
        return feed + self.kp @ e + self.kv @ ed + self.extra_input(t, e, ed, reference)

    def lyapunov(self, q, e, ed) -> float:
        """V = ½ėᵀM(q)ė + ½eᵀK_pe (V̇ = −ėᵀK_vė − ėᵀu2 with the exact model)."""
        return float(0.5 * ed @ inertia(self.model, q) @ ed + 0.5 * e @ self.kp @ e)


def desired_velocity_term(t, e: ArrayLike, ed: ArrayLike, reference) -> np.ndarray:
    """u2 = q̇_d (Ex 5.3-1; not in L2 for a sinusoid — the theorem is only sufficient)."""
    return np.asarray(reference.qd, dtype=float)
