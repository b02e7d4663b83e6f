"""Static robust feedback-linearisation controllers (book §5.2.1, thms 5.2-1 and 5.2-2).

Both theorems use the computed-torque structure with a nominal model (5.11), (5.18):

    τ = M̂(q)(q̈_d + K_v ė + K_p e) + N̂(q, q̇),   e = q_d − q,

so that ë + K_v ė + K_p e = η (5.46) with the perturbation (5.13)

    η = M⁻¹[ΔM ν + ΔN] + M⁻¹τ_d,   ΔM = M − M̂,  ΔN = N − N̂,  ν = q̈_d + K_v ė + K_p e

(with u = −K_p e − K_v ė the printed (5.12)/(5.14) ë = u − η has the opposite sign of
η; immaterial for the norm bounds, notes-ch5-6 §5 #6; :func:`perturbation` is exact).
The designs differ only in how the gains are tied to the bounds

    (5.15) μ1 I ≤ M⁻¹(q) ≤ μ2 I,   (5.16) ‖M⁻¹ΔM‖ ≤ a < 1,   (5.17) ‖η‖ ≤ α0 + α1‖e‖ + α2‖e‖²

* thm 5.2-1 (Lyapunov/SPR, table 5.2.1 rebuilt in notes §3.1): M̂ ≥ μ2 I, K_v = 2aI,
  K_p = 4a²I, a > α1 + α2‖e‖ ⇒ e uniformly ultimately bounded (GAS if ΔN = 0). The printed
  (5.29) "K_p = 4aI" contradicts (5.23) and (5.35); the consistent K_p = 4a²I is used
  (notes §5 #2). Here "a" is a gain parameter, not the a of (5.16).
* thm 5.2-2 (input–output, Craig 1988, table 5.2.2): M̂ ≥ μ1 I, K_v = 2√K_p (critical
  damping), a/μ1 < 1 (q̈_d = 0, e(0) = 0) ⇒ L∞ stable. The printed L1 gains (5.49)
  ‖P11‖ = 1/λ²min(K_p), ‖P12‖ = 1/λmin(K_p) are wrong: for 1/(s² + 2√k s + k) they are
  1/k and 2/(e√k) (:func:`critically_damped_l1_gains`, notes §5 #7).

The gain-design helpers compute μ1, μ2, a and α0, α1, α2 from a robot and a nominal model over
joint-space samples. For the ch. 5 two-link arm (m = a = 1) the printed numbers are not
reproducible (notes §2, §5 #4, #9):

* (5.39) μ1 = 0.5, μ2 = 3.5: the true eigen-range of M and of M⁻¹ over all q is
  [3 − 2√2, 3 + 2√2] = [0.1716, 5.828] (0.5/3.5 bracket the eigenvalues 2 ∓ √2 of M at
  cos q2 = 0 only). M̂ = 6I ≥ μ2 I = 5.828 I does hold.
* "a = 172" (Ex 5.2-1) is unverifiable; the simulated gains K_p = 50, K_v = 25 are not of the
  form K_v = 2a, K_p = 4a².
* (5.59) a = 0.72 for M̂ = [[6, 1], [1, 2]]: sup_q‖M⁻¹(M − M̂)‖∞ = 14.0 (2.0 at best),
  ‖M̂⁻¹M − I‖₂ ∈ [0.687, 0.979] over q; 0.72 matches no norm tried.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ...jit import kernel
from ...model import Robot, inertia, two_velocity
from ..base import Controller, Measurement, Reference, as_gain, python_fallback, tracking_error
from ..law import Law, pack, take_matrix
from .nominal_model import (
    ConstantInertiaNominal,
    NominalModel,
    nominal_model,
    nominal_two_velocity,
    packed_nominal,
    take_nominal,
)


def as_nominal(nominal, n: int | None = None) -> NominalModel:
    """A nominal model from a Robot, a NominalModel or a constant M̂ (number, n numbers or an
    n×n matrix; then N̂ = 0, the examples' M̂ = 6I)."""
    if isinstance(nominal, NominalModel | Robot):
        nom = nominal_model(nominal)
    else:
        nom = ConstantInertiaNominal.create(nominal, n)
    if n is not None and nom.n != n:
        raise ValueError(f"nominal model has n = {nom.n} joints, expected {n}")
    return nom


def nominal_torque(nominal: NominalModel, q: ArrayLike, qd: ArrayLike, nu) -> np.ndarray:
    """M̂(q)ν + N̂(q, q̇), N̂ = V̂_m(q, q̇)q̇ + Ĝ(q) + F̂(q̇) (5.11)."""
    return nominal.two_velocity(q, qd, qd, nu)


@kernel
def feedback_linearisation_law(t, period, measured, reference, state, params, work):
    """τ = M̂(q)ν + N̂(q, q̇), ν = q̈_d + K_v ė + K_p e, e = q_d − q (5.11), (5.18) (thms 5.2-1,
    5.2-2); params (K_p, K_v, nominal model (:func:`~.nominal_model.take_nominal`))."""
    n = measured.q.shape[0]
    kp, o = take_matrix(params, 0, n, n)
    kv, o = take_matrix(params, o, n, n)
    nominal, o = take_nominal(params, o, n)
    nu = work[:n]
    tau = work[n : 2 * n]
    for i in range(n):
        s = reference[2, i]
        for j in range(n):
            s += kv[i, j] * (reference[1, j] - measured.qd[j])
            s += kp[i, j] * (reference[0, j] - measured.q[j])
        nu[i] = s
    nominal_two_velocity(nominal, measured.q, measured.qd, measured.qd, nu, tau)
    return tau, state


@dataclass(frozen=True, eq=False)
class RobustFeedbackLinearisation(Controller):
    """τ = M̂(q)(q̈_d + K_v ė + K_p e) + N̂(q, q̇) (5.11), (5.18) with a nominal model.

    The law is :func:`feedback_linearisation_law`; a nominal model written in Python (no
    packed form) runs the same formula in Python.
    """

    nominal: NominalModel
    kp: np.ndarray
    kv: np.ndarray

    @classmethod
    def create(
        cls, nominal, kp: ArrayLike, kv: ArrayLike, n: int | None = None
    ) -> RobustFeedbackLinearisation:
        """``nominal``: a Robot, a :class:`NominalModel` or a constant M̂ (N̂ = 0)."""
        nom = as_nominal(nominal, n)
        return cls(nominal=nom, kp=as_gain(kp, nom.n, "kp"), kv=as_gain(kv, nom.n, "kv"))

    @classmethod
    def lyapunov_design(cls, nominal, a: float, n: int | None = None):
        """Thm 5.2-1: K_v = 2aI, K_p = 4a²I ((5.23); (5.29) printed 4aI, corrected)."""
        if not (math.isfinite(a) and a > 0):
            raise ValueError(f"design parameter a must be > 0, got {a!r}")
        nom = as_nominal(nominal, n)
        return cls.create(nom, 4.0 * a * a, 2.0 * a)

    @classmethod
    def input_output_design(cls, nominal, kp: ArrayLike, n: int | None = None):
        """Thm 5.2-2 (Craig): K_v = 2√K_p, critical damping (5.54). ``kp`` scalar or diagonal."""
        nom = as_nominal(nominal, n)
        kp_ = as_gain(kp, nom.n, "kp")
        d = np.diag(kp_)
        if not np.allclose(kp_, np.diag(d)) or np.any(d <= 0):
            raise ValueError(f"kp must be positive diagonal, got {kp_.tolist()}")
        return cls.create(nom, kp_, np.diag(2.0 * np.sqrt(d)))

    @property
    def n(self) -> int:
        return self.nominal.n

    def compiled_law(self) -> Law | None:
        nominal = packed_nominal(self.nominal)
        if nominal is None:
            return None
        params = pack(self.kp, self.kv, nominal)
        return Law(
            feedback_linearisation_law, params, work_size=2 * self.n,
            name="RobustFeedbackLinearisation",
        )  # fmt: skip

    @python_fallback
    def torque(
        self, t: float, measurement: Measurement, reference: Reference, state: np.ndarray
    ) -> np.ndarray:
        """The kernel's torque; for a nominal model written in Python, the same law here."""
        if self.built_law() is not None:
            return super().torque(t, measurement, reference, state)
        e, ed = tracking_error(measurement, reference)
        nu = reference.qdd + self.kv @ ed + self.kp @ e
        return nominal_torque(self.nominal, measurement.q, measurement.qd, nu)


# --------------------------------------------------------------------------- gain design


def joint_grid(robot: Robot, points: int = 25, limits=None) -> np.ndarray:
    """A regular grid of joint positions over ``limits`` ((n, 2); default ``robot.qlim``,
    infinite limits of a revolute joint replaced by [−π, π]). Returns (points**n, n)."""
    lim = np.array(robot.qlim if limits is None else limits, dtype=float)
    if lim.shape != (robot.n, 2):
        raise ValueError(f"limits must have shape ({robot.n}, 2), got {lim.shape}")
    lim = np.where(np.isfinite(lim), lim, np.array([-math.pi, math.pi]))
    axes = [np.linspace(lo, hi, points) for lo, hi in lim]
    return np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, robot.n)


def inertia_eigenvalue_range(robot: Robot, samples) -> tuple[float, float]:
    """(min, max) of the eigenvalues of M(q) over the given samples (Rayleigh–Ritz, thm 2.2).

    Exactly the sampled extremes; :func:`.bounds.inertia_eigenvalue_bounds` samples the joint
    space itself and widens the result by a safety margin.
    """
    eig = np.array([np.linalg.eigvalsh(inertia(robot, q)) for q in np.atleast_2d(samples)])
    return float(eig.min()), float(eig.max())


def inverse_inertia_bounds(robot: Robot, samples) -> tuple[float, float]:
    """μ1, μ2 of (5.15) μ1 I ≤ M⁻¹(q) ≤ μ2 I: 1/λmax(M) and 1/λmin(M) over the samples.

    Two-link arm of ch. 5 (m = a = 1): μ1 = 3 − 2√2 = 0.1716, μ2 = 3 + 2√2 = 5.828 (any grid
    with q2 = 0), not the printed (5.39) μ1 = 0.5, μ2 = 3.5.
    """
    lo, hi = inertia_eigenvalue_range(robot, samples)
    return 1.0 / hi, 1.0 / lo


def best_scalar_inertia(mu1: float, mu2: float) -> tuple[float, float]:
    """(c, a): M̂ = cI minimising sup‖M⁻¹ΔM‖₂ = sup‖I − cM⁻¹‖₂ when μ1 I ≤ M⁻¹ ≤ μ2 I.

    c = 2/(μ1 + μ2) gives a = (μ2 − μ1)/(μ2 + μ1) < 1 (the text after (5.17)).
    """
    if not (0 < mu1 <= mu2):
        raise ValueError(f"need 0 < mu1 <= mu2, got mu1={mu1!r}, mu2={mu2!r}")
    return 2.0 / (mu1 + mu2), (mu2 - mu1) / (mu2 + mu1)


def inertia_uncertainty(robot: Robot, nominal, samples, ord=2) -> float:
    """The a of (5.16): sup over the samples of ‖M⁻¹(q)(M(q) − M̂(q))‖ (matrix norm ``ord``).

    (5.134) of the saturation controllers uses a different a = ‖M̂⁻¹M − I‖ (notes §5 #19).
    """
    nom = as_nominal(nominal, robot.n)
    worst = 0.0
    for q in np.atleast_2d(samples):
        m = inertia(robot, q)
        worst = max(worst, float(np.linalg.norm(np.linalg.solve(m, m - nom.inertia(q)), ord)))
    return worst


def perturbation(
    robot: Robot, nominal, q: ArrayLike, qd: ArrayLike, nu, disturbance=None
) -> np.ndarray:
    """η = M⁻¹[ΔM ν + ΔN] + M⁻¹τ_d (5.13), ΔM = M − M̂, ΔN = N − N̂, exact for the plant
    M q̈ + N = τ − τ_d: with τ = M̂ν + N̂, q̈ = ν − η (so ë = q̈_d − ν + η)."""
    nom = as_nominal(nominal, robot.n)
    q, qd, nu = (np.asarray(x, dtype=float) for x in (q, qd, nu))
    true = two_velocity(robot, q, qd, qd, nu)  # M ν + N
    rhs = true - nominal_torque(nom, q, qd, nu)
    if disturbance is not None:
        rhs = rhs + np.asarray(disturbance, dtype=float)
    return np.linalg.solve(inertia(robot, q), rhs)


@dataclass(frozen=True)
class PerturbationBound:
    """α0, α1, α2 of (5.17) ‖η‖ ≤ α0 + α1‖x‖ + α2‖x‖², x = [e; ė], over ‖x‖ ≤ radius."""

    alpha0: float
    alpha1: float
    alpha2: float
    radius: float

    def __call__(self, x_norm) -> np.ndarray:
        x = np.asarray(x_norm, dtype=float)
        return self.alpha0 + self.alpha1 * x + self.alpha2 * x * x


def perturbation_bounds(
    robot: Robot,
    nominal,
    reference,
    times,
    kp: ArrayLike,
    kv: ArrayLike,
    radius: float,
    errors: int = 200,
    seed: int = 0,
) -> PerturbationBound:
    """Sampled α0, α1, α2 of (5.17) along a reference, for the law of thm 5.2-1/5.2-2.

    α0 = max ‖η‖ at x = 0 (on the reference); (α1, α2) ≥ 0 is the tightest quadratic envelope
    (linear programme, scipy.optimize.linprog) of ‖η‖ − α0 at ``errors`` random x with
    ‖x‖ ≤ ``radius`` per reference time. A sampled estimate, not a proof: the book derives the
    α_i by hand from norm bounds of M, V_m, G (prismatic arms: functions of q, §5.2).
    """
    nom = as_nominal(nominal, robot.n)
    n = robot.n
    kp_, kv_ = as_gain(kp, n, "kp"), as_gain(kv, n, "kv")
    rng = np.random.default_rng(seed)
    alpha0 = 0.0
    norms, values = [], []
    for t in np.atleast_1d(times):
        ref = reference(float(t))
        alpha0 = max(
            alpha0, float(np.linalg.norm(perturbation(robot, nom, ref.q, ref.qd, ref.qdd)))
        )
        x = rng.normal(size=(errors, 2 * n))
        x *= (radius * rng.uniform(size=(errors, 1)) ** (1.0 / (2 * n))) / np.linalg.norm(
            x, axis=1, keepdims=True
        )
        for xi in x:
            e, ed = xi[:n], xi[n:]
            nu = ref.qdd + kv_ @ ed + kp_ @ e
            eta = perturbation(robot, nom, ref.q - e, ref.qd - ed, nu)
            norms.append(float(np.linalg.norm(xi)))
            values.append(float(np.linalg.norm(eta)))
    s, v = np.array(norms), np.array(values)
    excess = np.maximum(v - alpha0, 0.0)
    # minimise Σ(α1 s + α2 s²) s.t. α1 s_k + α2 s_k² ≥ excess_k, α ≥ 0
    from scipy.optimize import linprog  # here: scipy.optimize is slow to import

    res = linprog(
        c=[s.sum(), (s * s).sum()],
        A_ub=-np.column_stack([s, s * s]),
        b_ub=-excess,
        bounds=[(0, None), (0, None)],
        method="highs",
    )
    if not res.success:
        raise RuntimeError(f"perturbation_bounds: envelope LP failed ({res.message})")
    return PerturbationBound(alpha0, float(res.x[0]), float(res.x[1]), float(radius))


def lyapunov_design_holds(
    nominal_min_eig: float, mu2: float, a: float, bound: PerturbationBound, e_norm: float
) -> dict[str, bool]:
    """Conditions of thm 5.2-1 (table 5.2.1): M̂ ≥ μ2 I (5.28) and a > α1 + α2‖e‖ (5.34)."""
    return {
        "M̂ ≥ μ2 I": nominal_min_eig >= mu2,
        "a > α1 + α2‖e‖": a > bound.alpha1 + bound.alpha2 * e_norm,
    }


def input_output_design_holds(a: float, mu1: float) -> bool:
    """Condition of thm 5.2-2 (5.55): a/μ1 < 1 (a of (5.16), μ1 of (5.15))."""
    return a / mu1 < 1.0


def critically_damped_l1_gains(kp: float) -> tuple[float, float]:
    """L1 norms (induced L∞ gains) of 1/(s² + 2√k s + k) and s/(s² + 2√k s + k): (1/k, 2/(e√k)).

    The impulse responses are t e^{−ωt} ≥ 0 (integral 1/ω² = 1/k) and (1 − ωt)e^{−ωt}
    (∫|·| = 2/(eω)), ω = √k. These replace the printed (5.49) (notes §5 #7).
    """
    if not (math.isfinite(kp) and kp > 0):
        raise ValueError(f"kp must be > 0, got {kp!r}")
    return 1.0 / kp, 2.0 / (math.e * math.sqrt(kp))
