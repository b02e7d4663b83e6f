"""Adaptive robust control, Corless–Leitmann form (book §7.3, 表 7.3.1, (7.67)–(7.92)).

The controller learns the constants of a bound on the uncertainty instead of the arm's
parameters. For the arm M q̈ + V_m q̇ + G + F(q̇) + T_d = τ (7.67), with e = q_d − q,
r = ė + Λe (Λ = I in the book), q̇_r = q̇_d + Λe, q̈_r = q̈_d + Λė, the uncertainty

    w = M(q) q̈_r + V_m(q, q̇) q̇_r + G(q) + F(q̇_r) + T_d                          (7.68)

is assumed bounded as ‖w‖ ≤ ρ = δ₀ + δ₁‖e‖ + δ₂‖r‖ = S θ, S = [1 ‖e‖ ‖r‖], θ = (δ₀, δ₁, δ₂)
(7.69)–(7.77; (7.70) prints ‖ė‖, the table and S use ‖r‖: T7). The law, with K_v > 0, γ > 0,
k_ε > 0, ε(0) > 0:

    τ = K_v r + v_R,    v_R = r ρ̂² / (ρ̂‖r‖ + ε),    ρ̂ = S θ̂                   (7.72)–(7.76)
    θ̂̇ = γ Sᵀ‖r‖  (δ̂̇₀ = γ‖r‖, δ̂̇₁ = γ‖e‖‖r‖, δ̂̇₂ = γ‖r‖²),   ε̇ = −k_ε ε          (7.78), (7.74)

No model of the arm is used at all. ``per_joint=True`` is the example's printed per-joint form
(7.95)–(7.96), v_R,i = r_i ρ̂²/(ρ̂|r_i| + ε) (T8; the analysis below is for the table's ‖r‖).

**Joint weights (an extension, not in the book).** One scalar ρ̂ acts with the same size on
every joint; on an arm whose joint inertias differ by orders of magnitude (the PUMA 560's wrist,
M₆₆ ≈ 4e-5 kg m², against ≈ 3 kg m² at the shoulder) the auxiliary torque a shoulder needs
makes a digital loop unstable at the wrist. ``weights`` D = diag(d_i) > 0 replaces ‖r‖ by
‖r‖_D = √(rᵀDr) in S, in ρ̂ and in the update, and v_R by D r ρ̂²/(ρ̂‖r‖_D + ε) (per joint:
d_i r_i ρ̂²/(ρ̂√d_i|r_i| + ε)). The proof below goes through unchanged with ρ a bound of
‖w‖_{D⁻¹} (rᵀw ≤ ‖r‖_D‖w‖_{D⁻¹}, rᵀv_R = ‖r‖_D²ρ̂²/(ρ̂‖r‖_D + ε)); D = I (the default) is the
book's law.

**Analysis, corrected** (notes T7). In (7.67), with q̇ = q̇_r − r, q̈ = q̈_r − ṙ,
M ṙ = −V_m r − [F(q̇_r) − F(q̇)] + w − τ, so M ṙ = −V_m r − K_v r − v_R + w − [F(q̇_r) − F(q̇)]
((7.81) drops the friction term, which is dissipative: rᵀ[F(q̇_r) − F(q̇_r − r)] ≥ 0 for any
monotone friction). With

    V = ½ rᵀ M r + ½ θ̃ᵀ θ̃ / γ + ε / k_ε,    θ̃ = θ − θ̂                      (7.82) corr.

(the print has ε²/(2k_ε), whose derivative is −ε², not the −ε the proof uses in (7.84)) and
θ̃̇ = −γ Sᵀ‖r‖ ((7.79) prints +), rᵀw ≤ ‖r‖ S θ and θ̃ᵀSᵀ‖r‖ = ‖r‖(ρ − ρ̂):

    V̇ ≤ −rᵀK_v r − ‖r‖²ρ̂²/(ρ̂‖r‖ + ε) + ‖r‖ρ̂ − ε
      = −rᵀK_v r + ‖r‖ρ̂ ε/(ρ̂‖r‖ + ε) − ε ≤ −λ_min(K_v)‖r‖²                  (7.87)–(7.90)

((7.87)'s bracket should read ‖r‖ρ̂/(ρ̂‖r‖ + ε) − 1). Hence V is non-increasing wherever
‖w‖ ≤ S θ, r ∈ L₂ with ∫₀^∞‖r‖² dt ≤ V(0)/λ_min(K_v), θ̂ is bounded (and non-decreasing), and
e → 0 (7.91)–(7.92); ė is only shown bounded.

**Residual set** (derived here; the text states only the limit). Whenever the estimate covers
the uncertainty, ρ̂ ≥ ‖w‖, the last two terms of the first line give for W = ½rᵀMr

    Ẇ ≤ −λ_min(K_v)‖r‖² + ‖r‖ρ̂ ε/(ρ̂‖r‖ + ε) ≤ −λ_min(K_v)‖r‖² + ε,

so W decreases while ‖r‖ > r_ε := √(ε/λ_min(K_v)): r is driven into the set
{½rᵀMr ≤ ½ m₂ r_ε²}, i.e. ‖r‖ ≤ √(m₂/m₁) r_ε (m₁ ≤ M ≤ m₂ along the motion), and e into
‖e‖ ≤ √(m₂/m₁) r_ε / λ_min(Λ) (from ė = −Λe + r); the set shrinks with ε(t) = ε(0)e^{−k_ε t}.
:meth:`AdaptiveRobust.residual_radius` computes it.

The law is one kernel, :func:`adaptive_robust_law`, ``update="rate"`` (state θ̂ (3) and ε); a
digital run advances ε by forward Euler, ε_{k+1} = (1 − k_ε T)ε_k, which needs k_ε T < 1 (the
kernel uses max(ε, 0)).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ...jit import kernel
from ...model import Robot, friction, inertia, two_velocity
from ...ranges import entries_problem
from ..base import (
    Controller,
    GainError,
    Measurement,
    Reference,
    check_number,
    check_symmetric_gain,
    tracking_error,
)
from ..law import Law, pack, take_matrix, take_vector


@kernel
def adaptive_robust_law(t, period, measured, reference, state, params, work):
    """τ = K_v r + D r ρ̂²/(ρ̂‖r‖_D + ε) (7.72)–(7.73) (per joint: ρ̂√d_i|r_i|), ρ̂ = Sθ̂
    (7.75), S = [1 ‖e‖ ‖r‖_D], θ̂̇ = γ Sᵀ‖r‖_D (7.78), ε̇ = −k_ε ε (7.74); ‖r‖_D = √(rᵀDr),
    D = I in the book. State (δ̂₀, δ̂₁, δ̂₂, ε), params (per-joint flag, γ, k_ε, Λ, K_v, D)."""
    n = measured.q.shape[0]
    per_joint = params[0] != 0.0
    gamma = params[1]
    k_eps = params[2]
    lam, o = take_matrix(params, 3, n, n)
    kv, o = take_matrix(params, o, n, n)
    d, o = take_vector(params, o, n)
    e, w = take_vector(work, 0, n)
    r, w = take_vector(work, w, n)
    tau, w = take_vector(work, w, n)
    rate, w = take_vector(work, w, 4)
    ee = 0.0
    for i in range(n):
        e[i] = reference[0, i] - measured.q[i]
        ee += e[i] * e[i]
    rr = 0.0
    for i in range(n):
        le = 0.0
        for j in range(n):
            le += lam[i, j] * e[j]
        r[i] = reference[1, i] - measured.qd[i] + le
        rr += d[i] * r[i] * r[i]
    ne = math.sqrt(ee)
    nr = math.sqrt(rr)
    rho = state[0] + state[1] * ne + state[2] * nr
    eps = state[3] if state[3] > 0.0 else 0.0
    for i in range(n):
        size = math.sqrt(d[i]) * abs(r[i]) if per_joint else nr
        den = rho * size + eps
        v = d[i] * r[i] * rho * rho / den if den > 0.0 else 0.0
        acc = v
        for j in range(n):
            acc += kv[i, j] * r[j]
        tau[i] = acc
    rate[0] = gamma * nr
    rate[1] = gamma * ne * nr
    rate[2] = gamma * nr * nr
    rate[3] = -k_eps * state[3]
    return tau, rate


def _positive(value, name: str) -> float:
    """One finite number > 0, refused in the words of a job file (``check_number``)."""
    return check_number(value, name, gt=0)


@dataclass(frozen=True, eq=False)
class AdaptiveRobust(Controller):
    """The adaptive robust controller (表 7.3.1). State: δ̂₀, δ̂₁, δ̂₂ and ε.

    ``kv`` K_v, ``lam`` Λ (scalar, n numbers or n×n, positive definite), ``gamma`` γ > 0,
    ``k_eps`` k_ε > 0, ``eps0`` ε(0) > 0, ``theta0`` θ̂(0) (≥ 0), ``per_joint`` the per-joint
    form (7.95)–(7.96) instead of the table's ‖r‖, ``weights`` the diagonal of D (default
    ones: the book's law; module docstring).
    """

    n: int
    kv: np.ndarray
    lam: np.ndarray
    gamma: float
    k_eps: float
    eps0: float
    theta0: np.ndarray
    per_joint: bool = False
    weights: np.ndarray | None = None

    @classmethod
    def create(
        cls, n: int, kv, gamma, k_eps, eps0, *, lam=1.0, theta0=(0.0, 0.0, 0.0),
        per_joint: bool = False, weights=None,
    ) -> AdaptiveRobust:  # fmt: skip
        if isinstance(n, bool) or int(n) != n or n < 1:
            raise ValueError(f"n must be a positive whole number of joints, got {n!r}")
        n = int(n)
        kv, lam = check_symmetric_gain(kv, n, "kv"), check_symmetric_gain(lam, n, "lam")
        th = np.array(theta0, dtype=float).reshape(-1)
        if th.shape != (3,):
            raise ValueError(f"theta0 must be 3 numbers (δ̂₀, δ̂₁, δ̂₂), got {theta0!r}")
        why = entries_problem(th, ge=0)
        if why:
            raise GainError("theta0", theta0, why)
        th.setflags(write=False)
        d = np.ones(n) if weights is None else np.array(weights, dtype=float).reshape(-1)
        if d.shape != (n,):
            raise ValueError(f"weights must be {n} numbers (the diagonal of D), got {weights!r}")
        why = entries_problem(d, gt=0)
        if why:
            raise GainError("weights", weights, why)
        d.setflags(write=False)
        return cls(n, kv, lam, _positive(gamma, "gamma"), _positive(k_eps, "k_eps"),
                   _positive(eps0, "eps0"), th, bool(per_joint), d)  # fmt: skip

    def state_size(self) -> int:
        return 4

    def state_names(self) -> list[str]:
        return ["delta0_hat", "delta1_hat", "delta2_hat", "epsilon"]

    def initial_state(
        self, t0: float, measurement: Measurement, reference: Reference
    ) -> np.ndarray:
        return np.array([*self.theta0, self.eps0])

    def compiled_law(self) -> Law:
        """:func:`adaptive_robust_law` (``update="rate"``)."""
        params = pack(1.0 if self.per_joint else 0.0, self.gamma, self.k_eps, self.lam, self.kv,
                      self.d)  # fmt: skip
        return Law(adaptive_robust_law, params, 4, "rate", 3 * self.n + 4,
                   name="AdaptiveRobust")  # fmt: skip

    @property
    def d(self) -> np.ndarray:
        """The diagonal of D (ones: the book's law)."""
        return np.ones(self.n) if self.weights is None else self.weights

    def r_norm(self, r) -> float:
        """‖r‖_D = √(rᵀDr) (‖r‖ in the book)."""
        return float(np.sqrt(np.sum(self.d * np.asarray(r) ** 2)))

    # -- analysis -------------------------------------------------------------------------
    def signals(self, measurement: Measurement, reference: Reference):
        """(e, r, q̇_r, q̈_r)."""
        e, ed = tracking_error(measurement, reference)
        return e, ed + self.lam @ e, reference.qd + self.lam @ e, reference.qdd + self.lam @ ed

    def uncertainty(
        self, true_robot: Robot, measurement: Measurement, reference: Reference, disturbance
    ) -> np.ndarray:
        """w = M q̈_r + V_m(q, q̇) q̇_r + G + F(q̇_r) + T_d (7.68) of the true arm."""
        _, _, v, a = self.signals(measurement, reference)
        q, qd = measurement.q, measurement.qd
        w = two_velocity(true_robot, q, qd, v, a, with_friction=False) + friction(true_robot, v)
        return w + np.asarray(disturbance, dtype=float)

    def bound_estimate(self, measurement: Measurement, reference: Reference, state) -> float:
        """ρ̂ = S θ̂ = δ̂₀ + δ̂₁‖e‖ + δ̂₂‖r‖_D (7.75)."""
        e, r, _, _ = self.signals(measurement, reference)
        return float(state[0] + state[1] * np.linalg.norm(e) + state[2] * self.r_norm(r))

    def lyapunov(
        self,
        true_robot: Robot,
        theta: ArrayLike,
        measurement: Measurement,
        reference: Reference,
        state,
    ) -> float:
        """V = ½rᵀMr + ½θ̃ᵀθ̃/γ + ε/k_ε (7.82 corrected), θ̃ = θ − θ̂, θ the bound constants."""
        _, r, _, _ = self.signals(measurement, reference)
        tt = np.asarray(theta, dtype=float) - np.asarray(state[:3], dtype=float)
        M = inertia(true_robot, measurement.q)
        return float(0.5 * r @ M @ r + 0.5 * tt @ tt / self.gamma + state[3] / self.k_eps)

    def residual_radius(self, epsilon: float, m1: float, m2: float) -> tuple[float, float]:
        """(radius for ‖r‖, radius for ‖e‖) of the residual set: √(m₂/m₁)·√(ε/λ_min(K_v)) and
        that over λ_min(Λ) (module docstring), m₁ ≤ M(q) ≤ m₂ along the motion."""
        kv_min = float(np.linalg.eigvalsh(0.5 * (self.kv + self.kv.T)).min())
        lam_min = float(np.linalg.eigvalsh(0.5 * (self.lam + self.lam.T)).min())
        rr = math.sqrt(m2 / m1) * math.sqrt(max(epsilon, 0.0) / kv_min)
        return rr, rr / lam_min


def arc_signals(controller: AdaptiveRobust, true_robot: Robot, result, disturbance=None):
    """Along a run: ‖e‖, ‖r‖_D, ρ̂ and ‖w‖_{D⁻¹} (7.68) at every sample, and the extreme
    eigenvalues (m₁, m₂) of M(q) met. ``disturbance`` t ↦ T_d (None: 0)."""
    k = result.t.size
    out = {name: np.empty(k) for name in ("e", "r", "rho_hat", "w")}
    m1, m2 = math.inf, 0.0
    for i in range(k):
        meas = Measurement(q=result.q[i], qd=result.qd[i])
        ref = Reference(q=result.q_ref[i], qd=result.qd_ref[i], qdd=result.qdd_ref[i])
        e, r, _, _ = controller.signals(meas, ref)
        td = np.zeros(controller.n) if disturbance is None else np.ravel(disturbance(result.t[i]))
        out["e"][i] = np.linalg.norm(e)
        out["r"][i] = controller.r_norm(r)
        out["rho_hat"][i] = controller.bound_estimate(meas, ref, result.controller_state[i])
        w = controller.uncertainty(true_robot, meas, ref, td)
        out["w"][i] = float(np.sqrt(np.sum(w * w / controller.d)))
        ev = np.linalg.eigvalsh(inertia(true_robot, result.q[i]))
        m1, m2 = min(m1, ev[0]), max(m2, ev[-1])
    return out, (m1, m2)


def arc_lyapunov_history(controller: AdaptiveRobust, true_robot: Robot, theta: ArrayLike, result):
    """V(t_k) of (7.82 corrected) along ``result`` for the bound constants ``theta``."""
    out = np.empty(result.t.size)
    for i in range(result.t.size):
        meas = Measurement(q=result.q[i], qd=result.qd[i])
        ref = Reference(q=result.q_ref[i], qd=result.qd_ref[i], qdd=result.qdd_ref[i])
        out[i] = controller.lyapunov(true_robot, theta, meas, ref, result.controller_state[i])
    return out


__all__ = ["AdaptiveRobust", "adaptive_robust_law", "arc_lyapunov_history", "arc_signals"]
