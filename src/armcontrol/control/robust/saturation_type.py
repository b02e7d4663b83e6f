"""Saturation-type robust controllers of book §5.3.3: Spong (thm 5.3-4) and Dawson (thm 5.3-5).

Both add to a nominal model-based PD an auxiliary term v_r of magnitude ρ (a bounding function of
the error, :class:`~.bounds.BoundingFunction`) along a direction w:

    v_r = ρ w/‖w‖ if ‖w‖ > ε,   ρ w/ε if ‖w‖ ≤ ε        (:func:`robust_term`)

the continuous version (the text calls v_r "连续项"); ε = 0 is the discontinuous unit vector.
Corrections to the printed formulas (notes-ch5-6.md §5 items 18, 20, 21), derived:

* (5.132) v_r = ρ sgn(e) contradicts (5.133) ‖v_r‖ ≤ ρ (‖sgn e‖ can be √n) and the remark that P
  enters v_r: v_r = ρ w/‖w‖ with w = BᵀPx (Spong) or w = s (Dawson, (5.144)).
* (5.139) P = [[K_p + ½K_v, ½M], [½M, M]] does not solve (5.137) with Q = diag(K_p, M); it is,
  however, exactly the Lyapunov matrix of the printed law (5.131): with V = ½xᵀPx, x = [e; ė],
  V̇ = −½eᵀK_pe − ėᵀ(K_v − ½M)ė + ½eᵀV_mᵀ(q, q̇)ė + wᵀ(w̃ − v_r), w = ė + ½e,
  w̃ = ΔM q̈_d + ΔV_m q̇_d + ΔG + F + τ_d (Δ = true − nominal), so ρ ≥ ‖w̃‖ and K_v > ½λmax(M)
  give UUB with an ultimate bound that shrinks with ε. w = ė + ½e is BᵀPx for the P that solves
  A_cᵀP + PA_c = −Q with A_c = [[0, I], [−K_p, −K_v]] and Q = diag(K_p, 2K_v − I) (the book's
  P with M → I, notes §5 item 20); that Q is the default, another Q gives another direction.
* (5.143) q̇_r = q̇_d − Λe → q̇_d + Λe (library convention, :mod:`.sliding_mode`); (5.145)
  V = ½sᵀMs + eᵀK_pe → ½eᵀK_pe; (5.146): V̇ = −sᵀK_v s − eᵀK_pΛe + sᵀ(w̃ − v_r),
  w̃ = ΔM q̈_r + ΔV_m q̇_r + ΔG + F + τ_d.

The laws are kernels (:func:`spong_saturation_law`, :func:`dawson_saturation_law`) with ρ
packed (:meth:`~.bounds.BoundingFunction.packed`) and the nominal model packed
(:mod:`.nominal_model`); a nominal model written in Python runs the same law in Python.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike
from scipy.linalg import solve_continuous_lyapunov

from ...jit import kernel
from ..base import Controller, Measurement, Reference, as_gain, python_fallback, tracking_error
from ..law import Law, pack, take_matrix, take_vector
from .bounds import BoundingFunction, bounding_value
from .nominal_model import (
    NominalModel,
    nominal_model,
    nominal_two_velocity,
    packed_nominal,
    take_nominal,
)
from .sliding_mode import _positive_diagonal, sliding_variables


def robust_term(w: np.ndarray, rho: float, epsilon: float) -> np.ndarray:
    """v_r = ρ w/‖w‖ for ‖w‖ > ε, ρ w/ε for ‖w‖ ≤ ε (0 at w = 0 when ε = 0)."""
    norm = float(np.linalg.norm(w))
    if norm > epsilon:
        return (rho / norm) * w
    if epsilon == 0.0:
        return np.zeros_like(w)
    return (rho / epsilon) * w


@kernel(inline="always")
def add_robust_term(w, rho, epsilon, out):
    """out += v_r = ρ w/‖w‖ for ‖w‖ > ε, ρ w/ε for ‖w‖ ≤ ε (nothing at ‖w‖ ≤ ε = 0):
    :func:`robust_term` in a kernel."""
    ss = 0.0
    for i in range(w.shape[0]):
        ss += w[i] * w[i]
    norm = np.sqrt(ss)
    if norm > epsilon:
        scale = rho / norm
    elif epsilon == 0.0:
        return
    else:
        scale = rho / epsilon
    for i in range(w.shape[0]):
        out[i] += scale * w[i]


@kernel
def spong_saturation_law(t, period, measured, reference, state, params, work):
    """τ = M̂q̈_d + V̂_m(q, q̇)q̇_d + Ĝ + F̂ + K_v ė + K_p e + v_r (5.131) (thm 5.3-4),
    v_r = ρ(‖x‖) w/‖w‖ (ρ w/ε inside ‖w‖ ≤ ε), w = BᵀP x, x = [e; ė], e = q_d − q; params
    (K_p, K_v, BᵀP (n × 2n), ρ's (β0, β1, β2, a), ε, nominal model)."""
    n = measured.q.shape[0]
    kp, o = take_matrix(params, 0, n, n)
    kv, o = take_matrix(params, o, n, n)
    direction, o = take_matrix(params, o, n, 2 * n)
    rho, o = take_vector(params, o, 4)
    epsilon = params[o]
    nominal, o = take_nominal(params, o + 1, n)
    x = work[: 2 * n]
    w = work[2 * n : 3 * n]
    tau = work[3 * n : 4 * n]
    ss = 0.0
    for i in range(n):
        x[i] = reference[0, i] - measured.q[i]
        x[n + i] = reference[1, i] - measured.qd[i]
    for i in range(2 * n):
        ss += x[i] * x[i]
    for i in range(n):
        s = 0.0
        for j in range(2 * n):
            s += direction[i, j] * x[j]
        w[i] = s
    nominal_two_velocity(nominal, measured.q, measured.qd, reference[1], reference[2], tau)
    for i in range(n):
        s = 0.0
        for j in range(n):
            s += kv[i, j] * x[n + j] + kp[i, j] * x[j]
        tau[i] += s
    add_robust_term(w, bounding_value(rho, np.sqrt(ss)), epsilon, tau)
    return tau, state


@kernel
def dawson_saturation_law(t, period, measured, reference, state, params, work):
    """τ = M̂q̈_r + V̂_m(q, q̇)q̇_r + Ĝ + F̂ + K_v s + K_p e + v_r (5.142) (thm 5.3-5),
    v_r = ρ(‖[e; s]‖) s/‖s‖ (ρ s/ε inside ‖s‖ ≤ ε), s = ė + Λe, q̇_r = q̇_d + Λe,
    q̈_r = q̈_d + Λė; params (λ, K_p, K_v, ρ's (β0, β1, β2, a), ε, nominal model)."""
    n = measured.q.shape[0]
    lam, o = take_vector(params, 0, n)
    kp, o = take_matrix(params, o, n, n)
    kv, o = take_matrix(params, o, n, n)
    rho, o = take_vector(params, o, 4)
    epsilon = params[o]
    nominal, o = take_nominal(params, o + 1, n)
    e = work[:n]
    s = work[n : 2 * n]
    qr_dot = work[2 * n : 3 * n]
    qr_ddot = work[3 * n : 4 * n]
    tau = work[4 * n : 5 * n]
    ee = 0.0
    sss = 0.0
    for i in range(n):
        e[i] = reference[0, i] - measured.q[i]
        ed = reference[1, i] - measured.qd[i]
        s[i] = ed + lam[i] * e[i]
        qr_dot[i] = reference[1, i] + lam[i] * e[i]
        qr_ddot[i] = reference[2, i] + lam[i] * ed
        ee += e[i] * e[i]
        sss += s[i] * s[i]
    nominal_two_velocity(nominal, measured.q, measured.qd, qr_dot, qr_ddot, tau)
    for i in range(n):
        acc = 0.0
        for j in range(n):
            acc += kv[i, j] * s[j] + kp[i, j] * e[j]
        tau[i] += acc
    x_norm = math.hypot(np.sqrt(ee), np.sqrt(sss))
    add_robust_term(s, bounding_value(rho, x_norm), epsilon, tau)
    return tau, state


def _epsilon(value) -> float:
    eps = float(value)
    if not (math.isfinite(eps) and eps >= 0):
        raise ValueError(f"ε must be a finite number >= 0, got {value!r}")
    return eps


def _rho(value) -> BoundingFunction:
    if isinstance(value, BoundingFunction):
        return value
    return BoundingFunction(float(value))


def lyapunov_direction(kp: np.ndarray, kv: np.ndarray, q: np.ndarray | None = None) -> np.ndarray:
    """BᵀP (n × 2n), P solving A_cᵀP + PA_c = −Q (5.137), A_c = [[0, I], [−K_p, −K_v]], B = [0; I].

    Default Q = diag(K_p, 2K_v − I) (needs K_v > ½I), for which P = [[K_p + ½K_v, ½I], [½I, I]]
    and BᵀPx = ė + ½e (scipy.linalg.solve_continuous_lyapunov).
    """
    n = kp.shape[0]
    eye, zero = np.eye(n), np.zeros((n, n))
    if q is None:
        q = np.block([[kp, zero], [zero, 2.0 * kv - eye]])
    q = np.asarray(q, dtype=float)
    if q.shape != (2 * n, 2 * n) or not np.allclose(q, q.T):
        raise ValueError(f"Q must be a symmetric {2 * n}×{2 * n} matrix, got shape {q.shape}")
    if np.linalg.eigvalsh(q)[0] <= 0:
        raise ValueError(
            "Q must be positive definite (the default diag(K_p, 2K_v − I) needs K_v > ½I)"
        )
    a_c = np.block([[zero, eye], [-kp, -kv]])
    p = solve_continuous_lyapunov(a_c.T, -q)
    p = 0.5 * (p + p.T)
    out = p[n:, :].copy()
    out.setflags(write=False)
    return out


@dataclass(frozen=True, eq=False)
class SpongSaturation(Controller):
    """Spong, Thorp & Kleinwaks (1987), thm 5.3-4 (5.131), table 5.3.4:

        τ = M̂q̈_d + V̂_m(q, q̇)q̇_d + Ĝ + F̂ + K_v ė + K_p e + v_r,
        v_r = ρ(‖x‖) w/‖w‖ (continuous inside ‖w‖ ≤ ε),  w = BᵀPx,  x = [e; ė].

    ``rho`` a :class:`BoundingFunction` (or a constant), e.g. from
    :func:`~.bounds.spong_bounding_function`; ``direction`` is BᵀP (:func:`lyapunov_direction`).
    """

    model: NominalModel
    kp: np.ndarray
    kv: np.ndarray
    rho: BoundingFunction
    epsilon: float
    direction: np.ndarray

    @classmethod
    def create(cls, model, kp, kv, rho, epsilon, *, q=None) -> SpongSaturation:
        m = nominal_model(model)
        kp_ = as_gain(kp, m.n, "kp")
        kv_ = as_gain(kv, m.n, "kv")
        return cls(m, kp_, kv_, _rho(rho), _epsilon(epsilon), lyapunov_direction(kp_, kv_, q))

    @property
    def n(self) -> int:
        return self.model.n

    def compiled_law(self) -> Law | None:
        """:func:`spong_saturation_law`; None for a nominal model (or a ρ) written in Python."""
        nominal = packed_nominal(self.model)
        if nominal is None or type(self.rho) is not BoundingFunction:
            return None
        params = pack(self.kp, self.kv, self.direction, self.rho.packed(), self.epsilon, nominal)
        return Law(spong_saturation_law, params, work_size=4 * self.n, name="SpongSaturation")

    @python_fallback
    def torque(
        self, t: float, measurement: Measurement, reference: Reference, state: np.ndarray
    ) -> np.ndarray:
        """The kernel's torque; for a nominal model written in Python, the same law here."""
        if self.built_law() is not None:
            return super().torque(t, measurement, reference, state)
        e, ed = tracking_error(measurement, reference)
        x = np.concatenate([e, ed])
        w = self.direction @ x
        v_r = robust_term(w, self.rho(float(np.linalg.norm(x))), self.epsilon)
        nominal = self.model.two_velocity(
            measurement.q, measurement.qd, reference.qd, reference.qdd
        )
        return nominal + self.kv @ ed + self.kp @ e + v_r


@dataclass(frozen=True, eq=False)
class DawsonSaturation(Controller):
    """Dawson, Qu, Lewis & Dorsey (1990), thm 5.3-5 (5.142), table 5.3.5:

        τ = M̂q̈_r + V̂_m(q, q̇)q̇_r + Ĝ + F̂ + K_v s + K_p e + v_r,
        v_r = ρ(‖x‖) s/‖s‖ (continuous inside ‖s‖ ≤ ε),  x = [e; s],

    s = ė + Λe, q̇_r = q̇_d + Λe, q̈_r = q̈_d + Λė (library convention). ρ does not contain the
    servo gains (e.g. :func:`~.bounds.dawson_bounding_function`); the printed ρ(‖s‖) is
    evaluated at ‖[e; s]‖ (see that function).
    """

    model: NominalModel
    lam: np.ndarray
    kp: np.ndarray
    kv: np.ndarray
    rho: BoundingFunction
    epsilon: float

    @classmethod
    def create(
        cls, model, lam: ArrayLike, kp: ArrayLike, kv: ArrayLike, rho, epsilon: ArrayLike
    ) -> DawsonSaturation:
        m = nominal_model(model)
        return cls(
            m,
            _positive_diagonal(lam, m.n, "lam"),
            as_gain(kp, m.n, "kp"),
            as_gain(kv, m.n, "kv"),
            _rho(rho),
            _epsilon(epsilon),
        )

    @property
    def n(self) -> int:
        return self.model.n

    def compiled_law(self) -> Law | None:
        """:func:`dawson_saturation_law`; None for a nominal model (or a ρ) written in Python."""
        nominal = packed_nominal(self.model)
        if nominal is None or type(self.rho) is not BoundingFunction:
            return None
        params = pack(self.lam, self.kp, self.kv, self.rho.packed(), self.epsilon, nominal)
        return Law(dawson_saturation_law, params, work_size=5 * self.n, name="DawsonSaturation")

    @python_fallback
    def torque(
        self, t: float, measurement: Measurement, reference: Reference, state: np.ndarray
    ) -> np.ndarray:
        """The kernel's torque; for a nominal model written in Python, the same law here."""
        if self.built_law() is not None:
            return super().torque(t, measurement, reference, state)
        v = sliding_variables(measurement, reference, self.lam)
        x_norm = math.hypot(float(np.linalg.norm(v.e)), float(np.linalg.norm(v.s)))
        v_r = robust_term(v.s, self.rho(x_norm), self.epsilon)
        nominal = self.model.two_velocity(measurement.q, measurement.qd, v.qr_dot, v.qr_ddot)
        return nominal + self.kv @ v.s + self.kp @ v.e + v_r
