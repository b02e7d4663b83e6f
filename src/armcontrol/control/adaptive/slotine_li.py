"""Slotine–Li adaptive control, the adaptive inertia-related controller (book §6.3, 表 6.2).

With e = q_d − q (6.3) and Λ > 0,

    r = ė + Λe,  q̇_r = q̇_d + Λe,  q̈_r = q̈_d + Λė                          (6.53), (6.57)
    Y_θ θ + τ₀ = M(q) q̈_r + V_m(q, q̇) q̇_r + G(q) + F(q̇)                    (6.57)
    τ = Y_θ θ̂ + τ₀ + K_v r                                                  (6.60)
    θ̂̇ = Γ Y_θᵀ r                                                           (表 6.2)

(Y_θ, τ₀) come from a :class:`~.parametrisation.LinearParametrisation` (φ = φ₀ + Bθ), so the
law runs on any arm; for the two-link arm with θ = (m1, m2) Y_θ is the book's Y of
(6.70)–(6.72) (corrected, notes-ch5-6 §5 #34). The closed loop is
M ṙ + V_m r + K_v r = Y_θ θ̃ (θ̃ = θ* − θ̂), and V = ½rᵀMr + ½θ̃ᵀΓ⁻¹θ̃ (6.52) has
V̇ = −rᵀK_v r (6.63) (skew symmetry of Ṁ − 2V_m): r, e, ė → 0, θ̂ bounded, and θ̂ → θ* when the
reference is persistently exciting (§6.5).

Corrections of the print: (6.56) τ = Mṙ + V_m r + Yφ → τ = −Mṙ − V_m r + Yφ, and (6.62) prints
the update for φ̃; the law is φ̂̇ = +ΓYᵀr (表 6.2), i.e. φ̃̇ = −ΓYᵀr (notes §5 #32).

:class:`SlotineLi` is the plain law (its kernel :func:`slotine_li_law`);
:class:`ModifiedSlotineLi` adds the robust modifications of §6.7 (K_d sgn(r) / sat(r/φ),
switching σ-modification) and a parameter projection (its kernel :func:`modified_slotine_li_law`;
with a box, a ``"next"`` law with a continuous form whose digital update resets θ̂ into the
box).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Self

import numpy as np
from numpy.typing import ArrayLike

from ...jit import kernel
from ...model import Robot, inertia
from ...model import kernels as mk
from ..base import (
    SYMMETRIC_GAIN,
    Controller,
    GainError,
    Measurement,
    Reference,
    as_gain,
    check_number,
    check_symmetric_gain,
    is_positive_gain,
    tracking_error,
)
from ..law import Law, pack, take_array3, take_matrix, take_vector
from .parametrisation import LinearParametrisation
from .projection import (
    BoxProjection,
    box_clip,
    box_params,
    box_project_rate,
    require_diagonal,
    unpack_box,
)
from .robust_term import SwitchingTerm, add_switching_term, switching_term_params
from .sigma_modification import SwitchingSigma, sigma_params, switching_sigma, unpack_sigma


def check_theta(theta, p: int, name: str) -> np.ndarray:
    """A p-vector of finite numbers, or a ValueError naming ``name``."""
    a = np.array(theta, dtype=float).reshape(-1) if np.ndim(theta) else np.full(p, float(theta))
    if a.shape != (p,) or not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be {p} finite numbers, got {theta!r}")
    a.setflags(write=False)
    return a


def check_positive_definite(m: np.ndarray, name: str) -> None:
    """Refuse a gain that is not symmetric positive definite: a
    :class:`~armcontrol.control.base.GainError` naming it (:data:`SYMMETRIC_GAIN`)."""
    if not np.allclose(m, m.T) or not is_positive_gain(m):
        raise GainError(name, m, SYMMETRIC_GAIN)


def adaptation_gain(gamma: ArrayLike, p: int) -> np.ndarray:
    """Γ (p×p): a number γ > 0 (Γ = γI, judged as a job file judges ``gamma``), p numbers > 0
    or a symmetric positive definite matrix."""
    if np.ndim(gamma) == 0:
        return as_gain(check_number(gamma, "gamma", gt=0), p, "gamma")
    m = as_gain(gamma, p, "gamma")
    if not np.allclose(m, m.T) or not is_positive_gain(m):
        raise GainError("gamma", gamma, SYMMETRIC_GAIN)
    return m


@kernel(inline="always")
def filtered_signals(lam, measured, reference, r, qdr, qddr):
    """r = ė + Λe, q̇_r = q̇_d + Λe, q̈_r = q̈_d + Λė (6.53), (6.57), e = q_d − q."""
    n = r.shape[0]
    for i in range(n):
        le = 0.0
        led = 0.0
        for j in range(n):
            le += lam[i, j] * (reference[0, j] - measured.q[j])
            led += lam[i, j] * (reference[1, j] - measured.qd[j])
        r[i] = reference[1, i] - measured.qd[i] + le
        qdr[i] = reference[1, i] + le
        qddr[i] = reference[2, i] + led


@kernel(inline="always")
def parametrised_regressor(chain, param_map, basis, offset, q, qd, v, a, Y, Yb, tau0):
    """Y_θ = Y B → Yb and τ₀ = Y φ₀ with Y = Y(q, q̇, v, a) (n × 13n, the model's regressor):
    Y_θ θ + τ₀ = M(q)a + V_m(q, q̇)v + G(q) + F(q̇) for φ = φ₀ + Bθ."""
    mk.regressor_link_frames(chain, param_map, q, qd, v, a, Y)
    n = Y.shape[0]
    n_phi = basis.shape[0]
    p = basis.shape[1]
    for i in range(n):
        t0 = 0.0
        for c in range(n_phi):
            t0 += Y[i, c] * offset[c]
        tau0[i] = t0
        for b in range(p):
            acc = 0.0
            for c in range(n_phi):
                acc += Y[i, c] * basis[c, b]
            Yb[i, b] = acc


@kernel(inline="always")
def unpack_parametrisation(params, o, n, p):
    """(basis B, offset φ₀, model chain, parameter map, next offset) as
    :meth:`~.parametrisation.LinearParametrisation.packed` stores them."""
    basis, o = take_matrix(params, o, 13 * n, p)
    offset, o = take_vector(params, o, 13 * n)
    chain, o = take_matrix(params, o, n + 1, mk.CHAIN_WIDTH)
    param_map, o = take_array3(params, o, n, 10, 10)
    return basis, offset, chain, param_map, o


@kernel(inline="always")
def regressor_torque(Yb, theta, tau0, kv, r, tau):
    """tau ← Y_θ θ + τ₀ + K_v r, the torque of the Slotine–Li family (6.60)."""
    n = tau.shape[0]
    p = theta.shape[0]
    for i in range(n):
        s1 = 0.0
        for b in range(p):
            s1 += Yb[i, b] * theta[b]
        s2 = 0.0
        for j in range(n):
            s2 += kv[i, j] * r[j]
        tau[i] = s1 + tau0[i] + s2


@kernel(inline="always")
def gradient_rate(gamma, Yb, r, rate):
    """rate ← Γ Y_θᵀ r, the gradient adaptation law (表 6.2)."""
    n = r.shape[0]
    p = rate.shape[0]
    for a in range(p):
        acc = 0.0
        for b in range(p):
            yr = 0.0
            for i in range(n):
                yr += Yb[i, b] * r[i]
            acc += gamma[a, b] * yr
        rate[a] = acc


@kernel
def slotine_li_law(t, period, measured, reference, state, params, work):
    """τ = Y_θ θ̂ + τ₀ + K_v r (6.60) and θ̂̇ = Γ Y_θᵀ r (表 6.2), with Y_θ, τ₀ at
    (q, q̇, q̇_r, q̈_r); params (Λ, K_v, Γ, the parametrisation)."""
    n = measured.q.shape[0]
    p = state.shape[0]
    lam, o = take_matrix(params, 0, n, n)
    kv, o = take_matrix(params, o, n, n)
    gamma, o = take_matrix(params, o, p, p)
    basis, offset, chain, param_map, o = unpack_parametrisation(params, o, n, p)
    r, w = take_vector(work, 0, n)
    qdr, w = take_vector(work, w, n)
    qddr, w = take_vector(work, w, n)
    tau0, w = take_vector(work, w, n)
    tau, w = take_vector(work, w, n)
    rate, w = take_vector(work, w, p)
    Y, w = take_matrix(work, w, n, 13 * n)
    Yb, w = take_matrix(work, w, n, p)
    filtered_signals(lam, measured, reference, r, qdr, qddr)
    parametrised_regressor(
        chain, param_map, basis, offset, measured.q, measured.qd, qdr, qddr, Y, Yb, tau0
    )
    regressor_torque(Yb, state, tau0, kv, r, tau)
    gradient_rate(gamma, Yb, r, rate)
    return tau, rate


def slotine_li_work(n: int, p: int) -> int:
    """Scratch of :func:`slotine_li_law`: r, q̇_r, q̈_r, τ₀, τ (n each), θ̂̇ (p), Y, Y_θ."""
    return 5 * n + p + n * 13 * n + n * p


@dataclass(frozen=True, eq=False)
class SlotineLi(Controller):
    """Slotine–Li adaptive law (表 6.2). State: θ̂ (p entries, ``theta0`` at t0).

    ``lam`` Λ (n×n), ``kv`` K_v (n×n), ``gamma`` Γ (p×p), all positive definite.
    """

    parametrisation: LinearParametrisation
    lam: np.ndarray
    kv: np.ndarray
    gamma: np.ndarray
    theta0: np.ndarray

    @classmethod
    def create(
        cls, parametrisation: LinearParametrisation, lam, kv, gamma, theta0=None, **extra
    ) -> Self:
        """Validate the gains (scalar, diagonal or matrix; Λ, K_v positive definite unless
        ``allow_unstable=True``, Γ always); θ̂(0) defaults to the θ of the controller's model,
        ``parametrisation.theta_of(parametrisation.model)``."""
        n, p = parametrisation.model.n, parametrisation.size
        unstable = bool(extra.pop("allow_unstable", False))
        lam = check_symmetric_gain(lam, n, "lam", allow_unstable=unstable)
        kv = check_symmetric_gain(kv, n, "kv", allow_unstable=unstable)
        gamma = adaptation_gain(gamma, p)
        if theta0 is None:
            theta0 = parametrisation.theta_of(parametrisation.model)
        theta0 = check_theta(theta0, p, "theta0")
        return cls(parametrisation, lam, kv, gamma, theta0, **extra)

    @property
    def n(self) -> int:
        return self.parametrisation.model.n

    @property
    def model(self) -> Robot:
        return self.parametrisation.model

    def state_size(self) -> int:
        return self.parametrisation.size

    def state_names(self) -> list[str]:
        return [f"{name}_hat" for name in self.parametrisation.names]

    def initial_state(
        self, t0: float, measurement: Measurement, reference: Reference
    ) -> np.ndarray:
        return np.array(self.theta0, dtype=float)

    # -- the law --------------------------------------------------------------------------
    def signals(self, measurement: Measurement, reference: Reference):
        """(r, q̇_r, q̈_r) = (ė + Λe, q̇_d + Λe, q̈_d + Λė)."""
        e, ed = tracking_error(measurement, reference)
        return ed + self.lam @ e, reference.qd + self.lam @ e, reference.qdd + self.lam @ ed

    def regressor(self, measurement: Measurement, reference: Reference):
        """(Y_θ, τ₀, r): Y_θ θ + τ₀ = M q̈_r + V_m(q, q̇) q̇_r + G + F (6.57)."""
        r, v, a = self.signals(measurement, reference)
        Y, tau0 = self.parametrisation.regressor(measurement.q, measurement.qd, v, a)
        return Y, tau0, r

    def compiled_law(self) -> Law:
        """τ = Y_θ θ̂ + τ₀ + K_v r (6.60), θ̂̇ = Γ Y_θᵀ r (表 6.2)."""
        n, p = self.n, self.parametrisation.size
        params = pack(self.lam, self.kv, self.gamma, self.parametrisation.packed())
        return Law(slotine_li_law, params, p, "rate", slotine_li_work(n, p), name="SlotineLi")

    # -- analysis -------------------------------------------------------------------------
    def lyapunov(
        self, true_robot: Robot, measurement: Measurement, reference: Reference, state
    ) -> float:
        """V = ½rᵀM(q)r + ½θ̃ᵀΓ⁻¹θ̃ (6.52) with the true arm's M and θ* = theta_of(true_robot)."""
        theta_true = self.parametrisation.theta_of(true_robot)
        return slotine_li_lyapunov(
            true_robot, self.lam, self.gamma, theta_true, measurement, reference, state
        )


def slotine_li_lyapunov(
    true_robot: Robot, lam, gamma, theta_true, measurement: Measurement, reference, theta_hat
) -> float:
    """V = ½rᵀM(q)r + ½θ̃ᵀΓ⁻¹θ̃, r = ė + Λe, θ̃ = θ* − θ̂ (6.52)."""
    e, ed = tracking_error(measurement, reference)
    r = ed + lam @ e
    tt = np.asarray(theta_true, dtype=float) - np.asarray(theta_hat, dtype=float)
    M = inertia(true_robot, measurement.q)
    return float(0.5 * r @ M @ r + 0.5 * tt @ np.linalg.solve(gamma, tt))


def lyapunov_history(controller: SlotineLi, true_robot: Robot, result) -> np.ndarray:
    """V(t_k) of (6.52) at every sample of a simulation ``result`` (its logged θ̂)."""
    theta_true = controller.parametrisation.theta_of(true_robot)
    theta_hat = result.controller_state[:, : controller.parametrisation.size]
    out = np.empty(result.t.size)
    for k in range(result.t.size):
        meas = Measurement(q=result.q[k], qd=result.qd[k])
        ref = Reference(q=result.q_ref[k], qd=result.qd_ref[k], qdd=result.qdd_ref[k])
        out[k] = slotine_li_lyapunov(
            true_robot, controller.lam, controller.gamma, theta_true, meas, ref, theta_hat[k]
        )
    return out


@kernel
def modified_slotine_li_law(t, period, measured, reference, state, params, work):
    """Slotine–Li with the robust modifications of §6.7, θ̂_c = clip(θ̂) into the box (θ̂
    itself without one):

        τ = Y_θ θ̂_c + τ₀ + K_v r [+ K_d sgn(r) | + K_d sat(r/φ)]                  (6.178)
        θ̂̇ = Proj(Γ Y_θᵀ r − σ_s(θ̂_c) Γ θ̂_c)                                    (6.189)

    Proj is the box projection of the rate at the stored θ̂. With a box and a sample period
    T > 0 the state output is the digital update θ̂⁺ = clip(θ̂ + T θ̂̇) (forward Euler, then
    Craig's resetting into the box); otherwise (no box, or continuous time, T = 0) it is θ̂̇.
    params (Λ, K_v, Γ, the robust term, the σ-modification, the box, the parametrisation).
    """
    n = measured.q.shape[0]
    p = state.shape[0]
    lam, o = take_matrix(params, 0, n, n)
    kv, o = take_matrix(params, o, n, n)
    gamma, o = take_matrix(params, o, p, p)
    robust = o
    o += 2 + n
    has_sigma, sigma0, phi0, o = unpack_sigma(params, o)
    has_box, lower, upper, o = unpack_box(params, o, p)
    basis, offset, chain, param_map, o = unpack_parametrisation(params, o, n, p)
    r, w = take_vector(work, 0, n)
    qdr, w = take_vector(work, w, n)
    qddr, w = take_vector(work, w, n)
    tau0, w = take_vector(work, w, n)
    tau, w = take_vector(work, w, n)
    rate, w = take_vector(work, w, p)
    Y, w = take_matrix(work, w, n, 13 * n)
    Yb, w = take_matrix(work, w, n, p)
    used, w = take_vector(work, w, p)
    out, w = take_vector(work, w, p)
    filtered_signals(lam, measured, reference, r, qdr, qddr)
    parametrised_regressor(
        chain, param_map, basis, offset, measured.q, measured.qd, qdr, qddr, Y, Yb, tau0
    )
    if has_box:
        box_clip(lower, upper, state, used)
    else:
        used[:] = state
    regressor_torque(Yb, used, tau0, kv, r, tau)
    add_switching_term(params, robust, r, tau)
    gradient_rate(gamma, Yb, r, rate)
    if has_sigma:
        sigma = switching_sigma(sigma0, phi0, used)
        for a in range(p):
            g = 0.0
            for b in range(p):
                g += gamma[a, b] * used[b]
            rate[a] -= sigma * g
    if has_box:
        box_project_rate(lower, upper, state, rate)
        if period > 0.0:
            for a in range(p):
                out[a] = state[a] + period * rate[a]
            box_clip(lower, upper, out, out)
            return tau, out
    return tau, rate


@dataclass(frozen=True, eq=False)
class ModifiedSlotineLi(SlotineLi):
    """Slotine–Li with the robust modifications of §6.7 (each optional):

        τ = Y_θ θ̂ + τ₀ + K_v r + K_d sgn(r) [or K_d sat(r/φ)]                      (6.178)
        θ̂̇ = Proj(Γ Y_θᵀ r − σ_s(θ̂) Γ θ̂)                                          (6.189)

    ``robust_term`` a :class:`~.robust_term.SwitchingTerm`, ``sigma_modification`` a
    :class:`~.sigma_modification.SwitchingSigma`, ``projection`` a
    :class:`~.projection.BoxProjection` (θ̂ used clipped to the box; a digital update resets into
    it). The law is the kernel :func:`modified_slotine_li_law`.
    """

    robust_term: SwitchingTerm | None = None
    sigma_modification: SwitchingSigma | None = None
    projection: BoxProjection | None = None

    @classmethod
    def create(  # type: ignore[override]  # named options instead of the base's **extra
        cls,
        parametrisation: LinearParametrisation,
        lam,
        kv,
        gamma,
        theta0=None,
        *,
        robust_term: SwitchingTerm | None = None,
        sigma_modification: SwitchingSigma | None = None,
        projection: BoxProjection | None = None,
    ) -> ModifiedSlotineLi:
        n, p = parametrisation.model.n, parametrisation.size
        if robust_term is not None and robust_term.kd.shape != (n,):
            raise ValueError(f"robust_term.kd must have {n} entries, got {robust_term.kd.shape}")
        if projection is not None:
            projection.check(p)
            require_diagonal(as_gain(gamma, p, "gamma"))
        return super().create(
            parametrisation,
            lam,
            kv,
            gamma,
            theta0,
            robust_term=robust_term,
            sigma_modification=sigma_modification,
            projection=projection,
        )

    def compiled_law(self) -> Law:
        """:func:`modified_slotine_li_law`; with a projection box ``update="next"`` with a
        continuous form (digital update clip(θ̂ + T θ̂̇), θ̂̇ when period = 0), else "rate"."""
        n, p = self.n, self.parametrisation.size
        params = pack(
            self.lam, self.kv, self.gamma, switching_term_params(self.robust_term, n),
            sigma_params(self.sigma_modification), box_params(self.projection, p),
            self.parametrisation.packed(),
        )  # fmt: skip
        update = "rate" if self.projection is None else "next"
        work = slotine_li_work(n, p) + 2 * p
        return Law(
            modified_slotine_li_law, params, p, update, work, name="ModifiedSlotineLi",
            continuous=True,
        )  # fmt: skip


__all__ = ["ModifiedSlotineLi", "SlotineLi", "lyapunov_history", "slotine_li_lyapunov"]
