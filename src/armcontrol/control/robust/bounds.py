"""Bounds of the robot and of the model error that chapter 5's robust designs need.

All suprema over joint space are estimated on a fixed-seed sample of configurations
(:func:`joint_space_samples`: revolute joints without finite limits uniformly on [−π, π], joints
with finite limits inside them) and then widened by a relative safety ``margin`` (default 5 %):
a maximum m̂ over the samples is reported as (1 + margin)·m̂, a minimum as (1 − margin)·m̂. A
sampled supremum can only under-estimate the true one; for the smooth, 2π-periodic dynamics of
revolute arms the default 4096 samples come within a fraction of a percent of it on small arms,
which the margin covers (tests check the bounds on random states with hypothesis). Velocity
dependence is bounded exactly, not sampled: V_m(q, q̇) is linear in q̇ (Christoffel form),
V_m(q, q̇) = Σ_k C_k(q) q̇_k with C_k(q) = V_m(q, e_k), so
‖V_m(q, q̇)‖₂ ≤ (Σ_k ‖C_k(q)‖₂²)^½ ‖q̇‖ (Cauchy–Schwarz) and |V_m,ij| ≤ Σ_k |C_k,ij| |q̇_k|.

What is here:

* the robot's own bounds: (5.15) μ_min I ≤ M(q) ≤ μ_max I (:func:`inertia_eigenvalue_bounds`),
  ‖V_m(q, q̇)‖ ≤ ζ_c ‖q̇‖, ‖G(q)‖ ≤ g_b, ‖F(q̇)‖ ≤ f_v ‖q̇‖ + f_c (:func:`model_norm_bounds` with
  no nominal model);
* the same for the model error true − nominal (:func:`model_norm_bounds` with a nominal model),
  the book's a = ‖M̂⁻¹M − I‖ (5.134) (:func:`inertia_mismatch`), and the element-wise bounds
  (5.118) of Chen's controller (:func:`elementwise_bounds`);
* the bounding functions ρ(·) of the saturation-type controllers, Spong's thm 5.3-4
  (:func:`spong_bounding_function`) and Dawson's thm 5.3-5 (:func:`dawson_bounding_function`),
  built from those bounds and the reference bounds max |q̇_d|, max |q̈_d| (:class:`ReferenceBounds`).

What a law evaluates per sample has a kernel form: ρ(x) (:meth:`BoundingFunction.packed`,
:func:`bounding_value`) and Chen's online bound of the model error
(:meth:`ElementwiseBounds.packed`, :func:`take_elementwise_bounds`,
:func:`elementwise_uncertainty`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ...jit import kernel
from ...model import Robot
from ..law import pack, take_array3, take_matrix, take_vector
from .nominal_model import NominalModel, nominal_model

DEFAULT_SAMPLES = 4096
DEFAULT_MARGIN = 0.05


def _check_margin(margin: float) -> float:
    margin = float(margin)
    if not (0.0 <= margin < 1.0):
        raise ValueError(f"margin must be in [0, 1), got {margin!r}")
    return margin


def _nonnegative_vector(value, n: int, name: str) -> np.ndarray:
    a = np.broadcast_to(np.asarray(value, dtype=float), (n,)).copy()
    if not (np.all(np.isfinite(a)) and np.all(a >= 0)):
        raise ValueError(f"{name} must be finite and >= 0 (a number or {n} numbers), got {value!r}")
    a.setflags(write=False)
    return a


def joint_space_samples(robot: Robot, count: int = DEFAULT_SAMPLES, seed: int = 0) -> np.ndarray:
    """``count`` configurations (count × n), uniform in the joint box.

    A joint with finite limits is sampled inside them; a revolute joint without limits on
    [−π, π] (its dynamics are 2π-periodic); a prismatic joint without finite limits is refused.
    """
    if int(count) < 1:
        raise ValueError(f"count must be >= 1, got {count!r}")
    rng = np.random.default_rng(seed)
    lim = np.asarray(robot.qlim, dtype=float)
    lo, hi = lim[:, 0].copy(), lim[:, 1].copy()
    for i, kind in enumerate(robot.joint_types):
        if math.isfinite(lo[i]) and math.isfinite(hi[i]):
            continue
        if kind == "R":
            lo[i] = max(lo[i], -math.pi) if math.isfinite(lo[i]) else -math.pi
            hi[i] = min(hi[i], math.pi) if math.isfinite(hi[i]) else math.pi
        else:
            raise ValueError(
                f"joint {i} of {robot.name!r} is prismatic without finite limits: bounds over "
                "joint space need its qlim"
            )
    return lo + (hi - lo) * rng.random((int(count), robot.n))


@dataclass(frozen=True)
class ReferenceBounds:
    """Per joint max |q̇_d,i| and max |q̈_d,i| over the motion; ``speed``/``acceleration`` are
    the norms ‖(max|q̇_d,i|)_i‖ ≥ sup ‖q̇_d‖ and likewise for q̈_d."""

    velocity: np.ndarray
    acceleration: np.ndarray

    @classmethod
    def create(cls, velocity, acceleration, n: int) -> ReferenceBounds:
        return cls(
            velocity=_nonnegative_vector(velocity, n, "reference velocity bound"),
            acceleration=_nonnegative_vector(acceleration, n, "reference acceleration bound"),
        )

    @classmethod
    def of(cls, reference, duration: float, samples: int = 4001) -> ReferenceBounds:
        """Sampled maxima of |q̇_d|, |q̈_d| of ``reference`` (t ↦ Reference) on [0, duration]."""
        if not (math.isfinite(duration) and duration > 0):
            raise ValueError(f"duration must be > 0 s, got {duration!r}")
        refs = [reference(float(t)) for t in np.linspace(0.0, duration, int(samples))]
        v = np.max(np.abs([r.qd for r in refs]), axis=0)
        a = np.max(np.abs([r.qdd for r in refs]), axis=0)
        return cls.create(v, a, v.shape[0])

    @property
    def speed(self) -> float:
        return float(np.linalg.norm(self.velocity))

    @property
    def acceleration_norm(self) -> float:
        return float(np.linalg.norm(self.acceleration))


class _ZeroModel(NominalModel):
    """M̂ = 0, V̂_m = 0, Ĝ = 0, F̂ = 0: bounds of the robot itself are bounds of robot − 0."""

    n: int

    def __init__(self, n: int):
        self.n = n

    def inertia(self, q: ArrayLike):
        return np.zeros((self.n, self.n))

    def coriolis(self, q: ArrayLike, qd: ArrayLike):
        return np.zeros((self.n, self.n))

    def gravity(self, q: ArrayLike):
        return np.zeros(self.n)

    def friction(self, qd: ArrayLike):
        return np.zeros(self.n)

    def friction_coefficients(self):
        return np.zeros(self.n), np.zeros(self.n)


def _pair(robot: Robot, nominal) -> tuple[NominalModel, NominalModel]:
    if not isinstance(robot, Robot):
        raise TypeError(f"robot must be an armcontrol Robot, got {type(robot).__name__}")
    true = nominal_model(robot)
    nom = _ZeroModel(robot.n) if nominal is None else nominal_model(nominal)
    if nom.n != robot.n:
        raise ValueError(f"nominal model has {nom.n} joints, the robot {robot.n}")
    return true, nom


def _coriolis_slices(model: NominalModel, q: np.ndarray) -> np.ndarray:
    """C[k] = V_m(q, e_k) (n × n × n): V_m(q, q̇) = Σ_k C[k] q̇_k."""
    n = q.shape[0]
    return np.stack([model.coriolis(q, np.eye(n)[k]) for k in range(n)])


def inertia_eigenvalue_bounds(
    robot: Robot, *, samples: int = DEFAULT_SAMPLES, margin: float = DEFAULT_MARGIN, seed: int = 0
) -> tuple[float, float]:
    """(μ_min, μ_max) with μ_min I ≤ M(q) ≤ μ_max I over joint space (book (5.15)).

    Sampled extreme eigenvalues widened by ``margin`` (module docstring). For the ch. 5 two-link
    arm (m = a = 1) the exact values are 3 ∓ 2√2 = 0.1716, 5.828 (notes §4 item 6).
    """
    margin = _check_margin(margin)
    true, _ = _pair(robot, None)
    lo, hi = math.inf, -math.inf
    for q in joint_space_samples(robot, samples, seed):
        w = np.linalg.eigvalsh(true.inertia(q))
        lo, hi = min(lo, w[0]), max(hi, w[-1])
    return (1.0 - margin) * lo, (1.0 + margin) * hi


def inertia_mismatch(
    robot: Robot,
    nominal,
    *,
    samples: int = DEFAULT_SAMPLES,
    margin: float = 0.01,
    seed: int = 0,
) -> float:
    """a = sup_q ‖M̂(q)⁻¹M(q) − I‖₂ (book (5.134)); thm 5.3-4 needs a < 1.

    For M̂ = cI the infimum over c is (μ_max − μ_min)/(μ_max + μ_min) (notes §1.0); M̂ = 6I on
    the ch. 5 arm gives 1 − 0.1716/6 = 0.971. The default margin is 1 % (not 5 %): a is often
    close to 1, where a 5 % widening alone would break a < 1.
    """
    margin = _check_margin(margin)
    true, nom = _pair(robot, nominal)
    worst = 0.0
    eye = np.eye(robot.n)
    for q in joint_space_samples(robot, samples, seed):
        worst = max(
            worst,
            float(np.linalg.norm(np.linalg.solve(nom.inertia(q), true.inertia(q)) - eye, 2)),
        )
    return (1.0 + margin) * worst


@dataclass(frozen=True)
class ModelNormBounds:
    """Norm bounds of true − nominal (or of the robot itself when no nominal is given).

    ‖ΔM(q)‖₂ ≤ ``inertia``, ‖ΔV_m(q, q̇)‖₂ ≤ ``coriolis``·‖q̇‖, ‖ΔG(q)‖ ≤ ``gravity``,
    ‖ΔF(q̇)‖ ≤ ``viscous``·‖q̇‖ + ``coulomb``, for every q and q̇; Δ = true − nominal.
    """

    inertia: float
    coriolis: float
    gravity: float
    viscous: float
    coulomb: float


def model_norm_bounds(
    robot: Robot,
    nominal=None,
    *,
    samples: int = DEFAULT_SAMPLES,
    margin: float = DEFAULT_MARGIN,
    seed: int = 0,
) -> ModelNormBounds:
    """:class:`ModelNormBounds` of ``robot`` − ``nominal`` (``nominal`` None: of the robot).

    Sampled over joint space with a ``margin``; the velocity dependence is exact (module
    docstring). With no nominal, ``inertia`` is μ_max (‖M‖₂ = λmax(M)) and ``coriolis`` the
    ζ_c of ‖V_m(q, q̇)‖ ≤ ζ_c‖q̇‖.
    """
    margin = _check_margin(margin)
    true, nom = _pair(robot, nominal)
    m = c = g = 0.0
    for q in joint_space_samples(robot, samples, seed):
        m = max(m, float(np.linalg.norm(true.inertia(q) - nom.inertia(q), 2)))
        dc = _coriolis_slices(true, q) - _coriolis_slices(nom, q)
        c = max(c, math.sqrt(sum(np.linalg.norm(dc[k], 2) ** 2 for k in range(robot.n))))
        g = max(g, float(np.linalg.norm(true.gravity(q) - nom.gravity(q))))
    fv, fc = true.friction_coefficients()
    nv, nc = nom.friction_coefficients()
    grow = 1.0 + margin
    return ModelNormBounds(
        inertia=grow * m,
        coriolis=grow * c,
        gravity=grow * g,
        viscous=float(np.max(np.abs(fv - nv))),
        coulomb=float(np.linalg.norm(fc - nc)),
    )


@dataclass(frozen=True)
class ElementwiseBounds:
    """Element-wise model-error bounds of Chen et al. (book (5.118)), Δ = true − nominal.

    |ΔM_ij(q)| ≤ ``inertia[i, j]``; |ΔV_m,ij(q, q̇)| ≤ Σ_k ``coriolis[i, j, k]``·|q̇_k| (the
    book's constant V̄_ij is this at a velocity bound, :meth:`coriolis_at`); |ΔG_i| ≤
    ``gravity[i]``; |ΔF_i(q̇)| ≤ ``viscous[i]``·|q̇_i| + ``coulomb[i]``; |τ_d,i| ≤
    ``disturbance[i]``.
    """

    inertia: np.ndarray
    coriolis: np.ndarray
    gravity: np.ndarray
    viscous: np.ndarray
    coulomb: np.ndarray
    disturbance: np.ndarray

    @property
    def n(self) -> int:
        return self.gravity.shape[0]

    def coriolis_at(self, qd: ArrayLike) -> np.ndarray:
        """V̄_ij = Σ_k coriolis[i, j, k]·|q̇_k| (n × n), the bound (5.118) at velocity |q̇|."""
        return self.coriolis @ np.abs(np.asarray(qd, dtype=float))

    def uncertainty(self, qd: ArrayLike, qr_dot, qr_ddot) -> np.ndarray:
        """Per joint bound of |ΔM q̈_r + ΔV_m(q, q̇) q̇_r + ΔG + ΔF(q̇) + τ_d| (the sliding
        condition (5.116) with element-wise bounds (5.118)); arguments may be |·| maxima."""
        qd = np.abs(np.asarray(qd, dtype=float))
        return (
            self.inertia @ np.abs(qr_ddot)
            + self.coriolis_at(qd) @ np.abs(qr_dot)
            + self.gravity
            + self.viscous * qd
            + self.coulomb
            + self.disturbance
        )

    def packed(self) -> np.ndarray:
        """(M̄, V̄ slices, Ḡ, F̄_v, F̄_c, d̄) flat, as :func:`take_elementwise_bounds` reads them."""
        return pack(
            self.inertia, self.coriolis, self.gravity, self.viscous, self.coulomb, self.disturbance
        )


def elementwise_bounds(
    robot: Robot,
    nominal,
    *,
    disturbance=0.0,
    samples: int = DEFAULT_SAMPLES,
    margin: float = DEFAULT_MARGIN,
    seed: int = 0,
) -> ElementwiseBounds:
    """:class:`ElementwiseBounds` (5.118) of ``robot`` − ``nominal``; |τ_d,i| ≤ ``disturbance``.

    Entry-wise sampled maxima over joint space widened by ``margin``; exact in q̇.
    """
    margin = _check_margin(margin)
    true, nom = _pair(robot, nominal)
    n = robot.n
    m = np.zeros((n, n))
    c = np.zeros((n, n, n))
    g = np.zeros(n)
    for q in joint_space_samples(robot, samples, seed):
        m = np.maximum(m, np.abs(true.inertia(q) - nom.inertia(q)))
        dc = _coriolis_slices(true, q) - _coriolis_slices(nom, q)  # dc[k, i, j]
        c = np.maximum(c, np.abs(np.transpose(dc, (1, 2, 0))))
        g = np.maximum(g, np.abs(true.gravity(q) - nom.gravity(q)))
    fv, fc = true.friction_coefficients()
    nv, nc = nom.friction_coefficients()
    grow = 1.0 + margin
    out = [grow * m, grow * c, grow * g, np.abs(fv - nv), np.abs(fc - nc)]
    out.append(_nonnegative_vector(disturbance, n, "disturbance bound"))
    for a in out:
        a.setflags(write=False)
    return ElementwiseBounds(*out)


@dataclass(frozen=True)
class BoundingFunction:
    """ρ(x) = (β0 + β1 x + β2 x²)/(1 − a), x ≥ 0 a norm of the error (book (5.132), (5.144)).

    β_i ≥ 0 and 0 ≤ a < 1 (the book's a = ‖M̂⁻¹M − I‖ (5.134); a = 0 drops the factor).
    """

    beta0: float
    beta1: float = 0.0
    beta2: float = 0.0
    a: float = 0.0

    def __post_init__(self):
        for name in ("beta0", "beta1", "beta2"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0):
                raise ValueError(f"bounding function {name} must be finite and >= 0, got {v!r}")
        if not (math.isfinite(self.a) and 0.0 <= self.a < 1.0):
            raise ValueError(
                f"bounding function a must be in [0, 1) (thm 5.3-4 needs a < 1), got {self.a!r}"
            )

    def __call__(self, x: float) -> float:
        return (self.beta0 + self.beta1 * x + self.beta2 * x * x) / (1.0 - self.a)

    def packed(self) -> np.ndarray:
        """(β0, β1, β2, a), as :func:`bounding_value` reads them."""
        return pack(self.beta0, self.beta1, self.beta2, self.a)


@kernel(inline="always")
def bounding_value(rho, x):
    """ρ(x) = (β0 + β1 x + β2 x²)/(1 − a) from ``rho`` = (β0, β1, β2, a)
    (:meth:`BoundingFunction.packed`)."""
    return (rho[0] + rho[1] * x + rho[2] * x * x) / (1.0 - rho[3])


@kernel(inline="always")
def take_elementwise_bounds(params, offset, n):
    """((M̄, V̄, Ḡ, F̄_v, F̄_c, d̄), next offset) stored by :meth:`ElementwiseBounds.packed`."""
    m, o = take_matrix(params, offset, n, n)
    c, o = take_array3(params, o, n, n, n)
    g, o = take_vector(params, o, n)
    fv, o = take_vector(params, o, n)
    fc, o = take_vector(params, o, n)
    d, o = take_vector(params, o, n)
    return (m, c, g, fv, fc, d), o


@kernel
def elementwise_uncertainty(bounds, qd, qr_dot, qr_ddot, out):
    """out ← M̄|q̈_r| + V̄(|q̇|)|q̇_r| + Ḡ + F̄_v|q̇| + F̄_c + d̄, V̄_ij = Σ_k V̄_ijk|q̇_k| (5.118):
    :meth:`ElementwiseBounds.uncertainty` per sample (Chen's gain, thm 5.3-3)."""
    m, c, g, fv, fc, d = bounds
    n = qd.shape[0]
    for i in range(n):
        s = 0.0
        for j in range(n):
            vij = 0.0
            for k in range(n):
                vij += c[i, j, k] * abs(qd[k])
            s += m[i, j] * abs(qr_ddot[j]) + vij * abs(qr_dot[j])
        out[i] = s + g[i] + fv[i] * abs(qd[i]) + fc[i] + d[i]


def _reference(reference: ReferenceBounds, n: int) -> ReferenceBounds:
    if not isinstance(reference, ReferenceBounds):
        raise TypeError(f"reference must be ReferenceBounds, got {type(reference).__name__}")
    if reference.velocity.shape != (n,):
        raise ValueError(f"reference bounds have {reference.velocity.shape[0]} joints, need {n}")
    return reference


def spong_bounding_function(
    robot: Robot,
    nominal,
    reference: ReferenceBounds,
    *,
    disturbance: float = 0.0,
    book_factor: bool = False,
    samples: int = DEFAULT_SAMPLES,
    margin: float = DEFAULT_MARGIN,
    seed: int = 0,
) -> BoundingFunction:
    """ρ(‖x‖), x = [e; ė], for Spong's law (5.131) (thm 5.3-4), from the model-error bounds.

    With τ = M̂q̈_d + V̂_m q̇_d + Ĝ + K_v ė + K_p e + v_r the closed loop is (derived)
    M ë + V_m ė + K_v ė + K_p e = w̃ − v_r,
    w̃ = ΔM q̈_d + ΔV_m(q, q̇) q̇_d + ΔG + ΔF(q̇) + τ_d (Δ = true − nominal). With
    ‖q̇‖ ≤ Q̇ + ‖x‖ (Q̇ = ``reference.speed``, Q̈ = ``reference.acceleration_norm``)
    ‖w̃‖ ≤ β0 + β1‖x‖:  β0 = m_Δ Q̈ + ζ_Δ Q̇² + g_Δ + f_v Q̇ + f_c + d,  β1 = ζ_Δ Q̇ + f_v, β2 = 0.
    This is the form (5.132) with a = 0; ``book_factor=True`` also divides by 1 − a with
    a = ‖M̂⁻¹M − I‖ (5.134) as printed. That factor belongs to Spong's acceleration-level
    law (v_r multiplied by M̂); for the torque-level law (5.131) it is not needed and only
    enlarges ρ (M̂ = 6I on the ch. 5 arm: a = 0.971, a factor 35).
    """
    b = model_norm_bounds(robot, nominal, samples=samples, margin=margin, seed=seed)
    ref = _reference(reference, robot.n)
    d = float(disturbance)
    if not (math.isfinite(d) and d >= 0):
        raise ValueError(f"disturbance bound must be >= 0, got {disturbance!r}")
    qv, qa = ref.speed, ref.acceleration_norm
    beta0 = b.inertia * qa + b.coriolis * qv * qv + b.gravity + b.viscous * qv + b.coulomb + d
    beta1 = b.coriolis * qv + b.viscous
    a = inertia_mismatch(robot, nominal, samples=samples, seed=seed) if book_factor else 0.0
    return BoundingFunction(beta0, beta1, 0.0, a)


def dawson_bounding_function(
    robot: Robot,
    nominal,
    reference: ReferenceBounds,
    lam: ArrayLike,
    *,
    disturbance: float = 0.0,
    book_factor: bool = False,
    samples: int = DEFAULT_SAMPLES,
    margin: float = DEFAULT_MARGIN,
    seed: int = 0,
) -> BoundingFunction:
    """ρ(‖x‖), x = [e; s], for Dawson's law (5.142) (thm 5.3-5), from the model-error bounds.

    With τ = M̂q̈_r + V̂_m q̇_r + Ĝ + K_v s + K_p e + v_r (q̇_r = q̇_d + Λe, q̈_r = q̈_d + Λė) the
    closed loop is (derived) M ṡ + V_m s + K_v s + K_p e = w̃ − v_r,
    w̃ = ΔM q̈_r + ΔV_m(q, q̇) q̇_r + ΔG + ΔF(q̇) + τ_d. With λ̄ = max λ_i, ‖q̇_r‖ ≤ Q̇ + λ̄‖x‖,
    ‖q̈_r‖ = ‖q̈_d + Λs − Λ²e‖ ≤ Q̈ + c_a‖x‖ (c_a = max λ_i(1 + λ_i²)^½), ‖q̇‖ = ‖q̇_r − s‖ ≤
    Q̇ + c_v‖x‖ (c_v = max (1 + λ_i²)^½):
    β0 = m_Δ Q̈ + ζ_Δ Q̇² + g_Δ + f_v Q̇ + f_c + d, β1 = m_Δ c_a + ζ_Δ Q̇ (c_v + λ̄) + f_v c_v,
    β2 = ζ_Δ c_v λ̄. The book prints ρ(‖s‖) (5.144); s alone cannot bound the Λe in q̇_r, so
    the argument here is ‖[e; s]‖ (≥ ‖s‖). ``book_factor`` as in :func:`spong_bounding_function`.
    """
    b = model_norm_bounds(robot, nominal, samples=samples, margin=margin, seed=seed)
    ref = _reference(reference, robot.n)
    lam = (
        np.diag(np.asarray(lam, dtype=float))
        if np.ndim(lam) == 2
        else np.broadcast_to(np.asarray(lam, dtype=float), (robot.n,))
    )
    if not (np.all(np.isfinite(lam)) and np.all(lam > 0)):
        raise ValueError(f"Λ must be positive, got {lam!r}")
    d = float(disturbance)
    if not (math.isfinite(d) and d >= 0):
        raise ValueError(f"disturbance bound must be >= 0, got {disturbance!r}")
    lmax = float(np.max(lam))
    ca = float(np.max(lam * np.sqrt(1.0 + lam**2)))
    cv = float(np.max(np.sqrt(1.0 + lam**2)))
    qv, qa = ref.speed, ref.acceleration_norm
    beta0 = b.inertia * qa + b.coriolis * qv * qv + b.gravity + b.viscous * qv + b.coulomb + d
    beta1 = b.inertia * ca + b.coriolis * qv * (cv + lmax) + b.viscous * cv
    beta2 = b.coriolis * cv * lmax
    a = inertia_mismatch(robot, nominal, samples=samples, seed=seed) if book_factor else 0.0
    return BoundingFunction(beta0, beta1, beta2, a)
