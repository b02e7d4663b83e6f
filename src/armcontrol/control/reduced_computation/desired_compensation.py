"""The desired compensation adaptation law, DCAL (Sadegh & Horowitz 1990; book §7.2, 表 7.2.1).

With e = q_d − q (7.2), r = ė + Λe (7.6; the book takes Λ = I), the regressor evaluated on the
*desired* trajectory only,

    Y_d θ + τ₀_d = M(q_d) q̈_d + V_m(q_d, q̇_d) q̇_d + G(q_d) + F_d q̇_d               (7.4) corr.

(Y_d = Y(q_d, q̇_d, q̇_d, q̈_d) B, τ₀_d = Y(q_d, q̇_d, q̇_d, q̈_d) φ₀ from a
:class:`~armcontrol.control.adaptive.LinearParametrisation`, i.e.
:func:`armcontrol.model.regressor_desired`), the law is

    τ = Y_d θ̂ + τ₀_d + K_v r + K_p e + k_a ‖e‖² r                                (7.5)
    θ̂̇ = Γ Y_dᵀ r                                                                 (7.7)

Y_d and τ₀_d depend on t only (through q_d, q̇_d, q̈_d), never on a measurement, so they can be
computed offline and tabulated along a repeated trajectory — the point of the law. The kernel
evaluates them from the reference rows at each call (the same numbers a table would hold; a
servo loop that tabulates them runs the same law).

Corrections of the print (notes-ch7-8 §5, T1–T4), each proven in
``tests/control/test_reduced_computation.py``:

* (7.4) prints Y_d with q̇_r, q̈_r; these contain e, ė, so that Y_d could not be computed
  offline as the text says. The law uses q̇_d, q̈_d (T1); the 2-link entries printed in (7.31)
  are garbled as well (no trigonometric or gravity terms; T2): the regressor here equals the
  derived desired-only entries of the notes to machine precision, and the printed entries do
  not make the error converge (ex. 7.2-1).
* Error system, derived (T3): q̇ = q̇_r − r, q̈ = q̈_r − ṙ with q̇_r = q̇_d + Λe, q̈_r = q̈_d + Λė
  in (7.1) give M ṙ = −V_m r − F_d r + Yφ − τ with Yφ = M q̈_r + V_m(q, q̇) q̇_r + G + F_d q̇_r
  (the print (7.11) has M ṙ + V_m r + Yφ = τ). With (7.5),

      M ṙ = −(V_m + F_d + K_v) r − K_p e − k_a‖e‖² r + Y_d θ̃ + Ỹ,   Ỹ = Yφ − Y_dφ (7.10)

  (θ̃ = θ − θ̂; the print has −Y_dθ̃ − Ỹ and drops −F_d r).
* With V = ½rᵀMr + ½eᵀK_p e + ½θ̃ᵀΓ⁻¹θ̃ (7.14), skew symmetry of Ṁ − 2V_m and (7.7),

      V̇ = −rᵀ(K_v + F_d) r − eᵀK_pΛ e − k_a‖e‖²‖r‖² + rᵀỸ                      (7.17) corr.

  (this needs K_pΛ symmetric positive definite: K_p, Λ scalar or diagonal). Ỹ vanishes at
  e = ė = 0, so ζ₄ of (7.9) is 0 (T4; a ζ₄ > 0 would contradict the asymptotic claim), and
  ‖Ỹ‖ ≤ ζ₁‖e‖ + ζ₂‖e‖‖r‖ + ζ₃‖r‖ on a bounded set; the term ζ₂‖e‖‖r‖² is dominated by
  nonlinear damping, ζ₂‖e‖‖r‖² − k_a‖e‖²‖r‖² ≤ ζ₂²‖r‖²/(4k_a) (instead of the state-dependent
  (7.22) k_a > (ζ₁+ζ₂)/‖e‖), so V̇ ≤ 0 when [[k_p, −ζ₁/2], [−ζ₁/2, k_v − ζ₃ − ζ₂²/(4k_a)]] > 0:
  then e, r → 0 (7.27)–(7.28) (Barbalat) and θ̂ stays bounded. The result is semi-global
  (the ζ's hold on a ball); :func:`dcal_lyapunov_history` evaluates V along a run.

:class:`DesiredCompensation` is the law, its kernel :func:`desired_compensation_law`
(``update="rate"``: continuous and digital).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...jit import kernel
from ...model import Robot, inertia
from ..adaptive.parametrisation import LinearParametrisation
from ..adaptive.slotine_li import (
    adaptation_gain,
    check_theta,
    gradient_rate,
    parametrised_regressor,
    unpack_parametrisation,
)
from ..base import (
    Controller,
    GainError,
    Measurement,
    Reference,
    check_number,
    check_symmetric_gain,
    is_positive_gain,
    tracking_error,
)
from ..law import Law, pack, take_matrix, take_vector


@kernel(inline="always")
def error_signals(lam, measured, reference, e, r):
    """e = q_d − q (7.2) and r = ė + Λe (7.6)."""
    n = e.shape[0]
    for i in range(n):
        e[i] = reference[0, i] - measured.q[i]
    for i in range(n):
        le = 0.0
        for j in range(n):
            le += lam[i, j] * e[j]
        r[i] = reference[1, i] - measured.qd[i] + le


@kernel(inline="always")
def pd_terms(kv, kp, ka, e, r, tau):
    """tau ← tau + K_v r + K_p e + k_a‖e‖² r, the feedback of (7.5) and (7.36)."""
    n = e.shape[0]
    ee = 0.0
    for i in range(n):
        ee += e[i] * e[i]
    for i in range(n):
        acc = ka * ee * r[i]
        for j in range(n):
            acc += kv[i, j] * r[j] + kp[i, j] * e[j]
        tau[i] += acc


@kernel
def desired_compensation_law(t, period, measured, reference, state, params, work):
    """τ = Y_d θ̂ + τ₀_d + K_v r + K_p e + k_a‖e‖²r (7.5), θ̂̇ = Γ Y_dᵀ r (7.7), with
    (Y_d, τ₀_d) = the parametrised regressor at (q_d, q̇_d, q̇_d, q̈_d) (7.4 corrected: the
    desired trajectory only). params (Λ, K_v, K_p, k_a, Γ, the parametrisation)."""
    n = measured.q.shape[0]
    p = state.shape[0]
    lam, o = take_matrix(params, 0, n, n)
    kv, o = take_matrix(params, o, n, n)
    kp, o = take_matrix(params, o, n, n)
    ka = params[o]
    gamma, o = take_matrix(params, o + 1, p, p)
    basis, offset, chain, param_map, o = unpack_parametrisation(params, o, n, p)
    e, w = take_vector(work, 0, n)
    r, w = take_vector(work, w, n)
    tau0, w = take_vector(work, w, n)
    tau, w = take_vector(work, w, n)
    rate, w = take_vector(work, w, p)
    Y, w = take_matrix(work, w, n, 13 * n)
    Yd, w = take_matrix(work, w, n, p)
    error_signals(lam, measured, reference, e, r)
    qd_d = reference[1]
    parametrised_regressor(
        chain, param_map, basis, offset, reference[0], qd_d, qd_d, reference[2], Y, Yd, tau0
    )
    for i in range(n):
        acc = tau0[i]
        for b in range(p):
            acc += Yd[i, b] * state[b]
        tau[i] = acc
    pd_terms(kv, kp, ka, e, r, tau)
    gradient_rate(gamma, Yd, r, rate)
    return tau, rate


def desired_compensation_work(n: int, p: int) -> int:
    """Scratch of :func:`desired_compensation_law`: e, r, τ₀_d, τ (n each), θ̂̇, Y, Y_d."""
    return 4 * n + p + n * 13 * n + n * p


#: What K_pΛ must be (the e-term −eᵀK_pΛe of V̇, (7.17) corrected): the words of the API and
#: the job file alike (the refusal is at ``kp``, with the Λ and the product it made).
KP_LAM_RULE = (
    "kp @ lam must be symmetric positive definite (the term eᵀK_pΛe of V̇, (7.17) corrected; "
    "symmetric only with allow_unstable): take kp and lam diagonal, or commuting"
)


def check_feedback_gains(n: int, lam, kv, kp, ka, *, allow_unstable: bool = False):
    """(Λ, K_v, K_p, k_a) validated in the words a job file prints (:mod:`armcontrol.ranges`):
    Λ, K_v, K_p symmetric and positive definite (:data:`~armcontrol.control.base.POSITIVE_GAIN`
    unless ``allow_unstable``, then :data:`~armcontrol.control.base.SYMMETRIC_GAIN`), K_pΛ
    symmetric positive definite (:data:`KP_LAM_RULE`), k_a a finite number ≥ 0; a
    :class:`~armcontrol.control.base.GainError` names the gain and the value given."""
    lam_m, kv_m, kp_m = (check_symmetric_gain(value, n, name, allow_unstable=allow_unstable)
                         for value, name in ((lam, "lam"), (kv, "kv"), (kp, "kp")))  # fmt: skip
    product = kp_m @ lam_m
    if not np.allclose(product, product.T) or not (allow_unstable or is_positive_gain(product)):
        raise GainError(
            "kp", kp, f"{KP_LAM_RULE}; here lam = {lam_m.tolist()}, kp @ lam = {product.tolist()}"
        )
    return lam_m, kv_m, kp_m, check_number(ka, "ka", ge=0)


@dataclass(frozen=True, eq=False)
class DesiredCompensation(Controller):
    """The desired compensation adaptation law (表 7.2.1), state θ̂ (p entries).

    ``lam`` Λ, ``kv`` K_v, ``kp`` K_p (scalar, n numbers or n×n; Λ = I in the book), ``ka``
    k_a ≥ 0, ``gamma`` Γ (a number γ: Γ = γI, p numbers or p×p) positive definite, ``theta0``
    θ̂(0); ``allow_unstable`` accepts Λ, K_v, K_p that are not positive definite.
    """

    parametrisation: LinearParametrisation
    lam: np.ndarray
    kv: np.ndarray
    kp: np.ndarray
    ka: float
    gamma: np.ndarray
    theta0: np.ndarray

    @classmethod
    def create(
        cls, parametrisation: LinearParametrisation, kv, kp, ka, gamma, *, lam=1.0, theta0=None,
        allow_unstable: bool = False,
    ) -> DesiredCompensation:  # fmt: skip
        """Validate the gains (the words of a job file); θ̂(0) defaults to the θ of the
        controller's model."""
        n, p = parametrisation.model.n, parametrisation.size
        lam, kv, kp, ka = check_feedback_gains(n, lam, kv, kp, ka, allow_unstable=allow_unstable)
        gamma = adaptation_gain(gamma, p)
        if theta0 is None:
            theta0 = parametrisation.theta_of(parametrisation.model)
        return cls(parametrisation, lam, kv, kp, ka, gamma, check_theta(theta0, p, "theta0"))

    @property
    def n(self) -> int:
        return self.parametrisation.model.n

    def state_size(self) -> int:
        return self.parametrisation.size

    def state_names(self) -> list[str]:
        return [f"{name}_hat" for name in self.parametrisation.names]

    def initial_state(
        self, t0: float, measurement: Measurement, reference: Reference
    ) -> np.ndarray:
        return np.array(self.theta0, dtype=float)

    def desired_regressor(self, reference: Reference) -> tuple[np.ndarray, np.ndarray]:
        """(Y_d, τ₀_d) at (q_d, q̇_d, q̈_d): a function of the reference only (7.4 corrected)."""
        return self.parametrisation.regressor(reference.q, reference.qd, reference.qd,
                                              reference.qdd)  # fmt: skip

    def compiled_law(self) -> Law:
        """:func:`desired_compensation_law` (``update="rate"``)."""
        n, p = self.n, self.parametrisation.size
        params = pack(self.lam, self.kv, self.kp, self.ka, self.gamma,
                      self.parametrisation.packed())  # fmt: skip
        return Law(desired_compensation_law, params, p, "rate",
                   desired_compensation_work(n, p), name="DesiredCompensation")  # fmt: skip

    # -- analysis -------------------------------------------------------------------------
    def lyapunov(
        self, true_robot: Robot, measurement: Measurement, reference: Reference, theta_hat
    ) -> float:
        """V = ½rᵀM(q)r + ½eᵀK_p e + ½θ̃ᵀΓ⁻¹θ̃ (7.14), M and θ = theta_of of the true arm."""
        theta = self.parametrisation.theta_of(true_robot)
        e, ed = tracking_error(measurement, reference)
        r = ed + self.lam @ e
        tt = theta - np.asarray(theta_hat, dtype=float)
        M = inertia(true_robot, measurement.q)
        return float(0.5 * r @ M @ r + 0.5 * e @ self.kp @ e
                     + 0.5 * tt @ np.linalg.solve(self.gamma, tt))  # fmt: skip


def dcal_lyapunov_history(controller: DesiredCompensation, true_robot: Robot, result):
    """V(t_k) of (7.14) at every logged sample of ``result`` (its logged θ̂)."""
    out = np.empty(result.t.size)
    for k in range(result.t.size):
        meas = Measurement(q=result.q[k], qd=result.qd[k])
        ref = Reference(q=result.q_ref[k], qd=result.qd_ref[k], qdd=result.qdd_ref[k])
        out[k] = controller.lyapunov(true_robot, meas, ref, result.controller_state[k])
    return out


__all__ = ["DesiredCompensation", "dcal_lyapunov_history", "desired_compensation_law"]
