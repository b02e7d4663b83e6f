"""Reduced-state position/force control under holonomic constraints (book §9.5, rebuilt
table 9.5.1; McClamroch & Wang 1988).

Constraint (9.105): ψ(q) = 0, p < n frictionless holonomic constraints; here each is a surface
the tool point is held on, ψ_j(q) = φ_j(p(q)) (:mod:`.geometry`), with
A(q) = ∂ψ/∂q = ∇φᵀ J_p (9.107) (p×n, independent rows) and Ȧq̇ = ṗᵀ∇²φ ṗ + ∇φᵀ J̇_p q̇.
Dynamics (9.106): M q̈ + V_m q̇ + G + F + Aᵀλ = τ; on the manifold Aq̇ = 0 (9.110).

Reduction (9.111)–(9.117): the reduced coordinates x are n − p of the joints (``free_joints``;
the book: "x is a subset of q"), the others follow from ψ = 0, q = g(x). With A = [A_x A_c]
split the same way, the implicit function theorem gives Σ = ∂g/∂x with rows I (free) and
−A_c⁻¹A_x (dependent), so AΣ = 0 (9.112), q̇ = Σẋ (9.114), and Σ̇ẋ has rows 0 and −A_c⁻¹Ȧq̇
(from A q̈ + Ȧq̇ = 0), q̈ = Σẍ + Σ̇ẋ (9.115). Then MΣẍ + N + Aᵀλ = τ (9.116),
N = (V_mΣ + MΣ̇)ẋ + G + F, and Σᵀ removes λ: M*ẍ + N* = Στ (9.117), M* = ΣᵀMΣ.

The controller (9.120), with e = x_d − x (9.118), e_λ = λ_d − λ (9.119):

    τ = MΣ(ẍ_d + K_v ė + K_p e) + N + Aᵀ(λ_d + K_f e_λ)
      = M(Σa + Σ̇ẋ) + V_m q̇ + G + F + Aᵀ(λ_d + K_f e_λ),  a = ẍ_d + K_v ė + K_p e

(one Newton–Euler pass). Closed loop: MΣ(ë + K_vė + K_pe) + Aᵀ(I + K_f)e_λ = 0 (9.121; printed
Aᵀ(e_λ + K_f e_λ)), so ë + K_vė + K_pe = 0 (9.123) and (I + K_f)e_λ = 0 (9.125) when λ is
measured *at the same instant*. That is an algebraic loop (λ depends on τ, which depends on
λ): a real force measurement has dynamics or a sample of delay. With a first-order sensor of
bandwidth ω the force error obeys ė_s = −ω(1 + K_f)e_s and decays; sampled with one period of
delay it obeys e_k = −K_f e_{k−1}, which converges only for K_f < 1 (tests/force).

The measured force is the multiplier λ (``measured.force``, p entries, the constrained plant's
:mod:`armcontrol.sim.plants.constrained_arm` reports it); for a plane of unit normal λ is the
normal force, for the ellipse of ex. 9.5-1 the normal force is |∇ψ|λ = √(1 + 3q₂²) λ on it.
Reference rows: entries 0 … n−p−1 are (x_d, ẋ_d, ẍ_d) of the free joints, entries n−p … n−1 of
``reference[0]`` are λ_d.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ...jit import kernel
from ...model import Robot
from ...model import kernels as mk
from ..base import Controller
from ..computed_torque import model_torque
from ..law import Law, pack, take_matrix, take_vector
from ._checks import positive_gain
from .geometry import SURFACE_WIDTH, Surface, pack_surfaces, surface_curvature, surface_eval
from .task import tool_bias, tool_jacobian, tool_pose


@kernel
def constraint_state(chain, surfaces, q, qd, psi, A, adqd):
    """ψ (p), A = ∂ψ/∂q (p×n) and Ȧq̇ (p) of the tool-point constraints ψ_j = φ_j(p(q))."""
    n = q.shape[0]
    m = surfaces.shape[0]
    Rw = np.empty((n, 3, 3))
    pw = np.empty((n, 3))
    p = np.empty(3)
    R = np.empty((3, 3))
    J6 = np.empty((6, n))
    b6 = np.empty(6)
    grad = np.empty(3)
    pdot = np.empty(3)
    tool_pose(chain, q, Rw, pw, p, R)
    tool_jacobian(chain, Rw, pw, p, J6)
    tool_bias(chain, q, qd, b6)
    for a in range(3):
        s = 0.0
        for j in range(n):
            s += J6[a, j] * qd[j]
        pdot[a] = s
    for r in range(m):
        row = surfaces[r]
        psi[r] = surface_eval(row, p, grad)
        s = surface_curvature(row, pdot)
        for a in range(3):
            s += grad[a] * b6[a]
        adqd[r] = s
        for j in range(n):
            v = 0.0
            for a in range(3):
                v += grad[a] * J6[a, j]
            A[r, j] = v


@kernel
def reduced_state_law(t, period, measured, reference, state, params, work):
    """τ = M(Σa + Σ̇ẋ) + V_m q̇ + G + F + Aᵀ(λ_d + K_f e_λ) (9.120); params (p, surfaces
    (p × 13), free joints (n − p), dependent joints (p), K_p, K_v ((n−p)²), K_f (p²), chain)."""
    n = measured.q.shape[0]
    q, qd = measured.q, measured.qd
    m = int(params[0])
    r = n - m
    surfaces, o = take_matrix(params, 1, m, SURFACE_WIDTH)
    free, o = take_vector(params, o, r)
    dep, o = take_vector(params, o, m)
    kp, o = take_matrix(params, o, r, r)
    kv, o = take_matrix(params, o, r, r)
    kf, o = take_matrix(params, o, m, m)
    chain, o = take_matrix(params, o, n + 1, mk.CHAIN_WIDTH)
    psi = np.empty(m)
    A = np.empty((m, n))
    adqd = np.empty(m)
    constraint_state(chain, surfaces, q, qd, psi, A, adqd)
    Ac = np.empty((m, m))
    Ax = np.empty((m, r))
    for i in range(m):
        for j in range(m):
            Ac[i, j] = A[i, int(dep[j])]
        for j in range(r):
            Ax[i, j] = A[i, int(free[j])]
    Sdep = -np.linalg.solve(Ac, Ax)  # dependent rows of Σ
    bias = -np.linalg.solve(Ac, adqd)  # dependent rows of Σ̇ẋ
    a = np.empty(r)
    for i in range(r):
        s = reference[2, i]
        for j in range(r):
            k = int(free[j])
            s += kv[i, j] * (reference[1, j] - qd[k]) + kp[i, j] * (reference[0, j] - q[k])
        a[i] = s
    acc = np.empty(n)
    for j in range(r):
        acc[int(free[j])] = a[j]
    for i in range(m):
        s = bias[i]
        for j in range(r):
            s += Sdep[i, j] * a[j]
        acc[int(dep[i])] = s
    tau = work[:n]
    model_torque(chain, q, qd, acc, tau)
    has_force = measured.force.shape[0] >= m
    lam = np.empty(m)
    for i in range(m):
        lam_d = reference[0, r + i]
        s = lam_d
        for j in range(m):
            meas = measured.force[j] if has_force else 0.0
            s += kf[i, j] * (reference[0, r + j] - meas)
        lam[i] = s
    for j in range(n):
        s = 0.0
        for i in range(m):
            s += A[i, j] * lam[i]
        tau[j] += s
    return tau, state


@dataclass(frozen=True, eq=False)
class HolonomicConstraint:
    """ψ(q) = (φ_j(p(q)))_j = 0 (9.105), the tool point held on each surface, and the split of q
    into the reduced coordinates x = q[free_joints] and the dependent joints (9.111)."""

    surfaces: tuple[Surface, ...]
    free_joints: tuple[int, ...]
    n: int

    @classmethod
    def create(cls, surfaces, free_joints, n: int) -> HolonomicConstraint:
        surfaces = (surfaces,) if isinstance(surfaces, Surface) else tuple(surfaces)
        if not surfaces or not all(isinstance(s, Surface) for s in surfaces):
            raise ValueError("HolonomicConstraint.surfaces must be one or more Surface values")
        p = len(surfaces)
        if not p < n:
            raise ValueError(f"HolonomicConstraint: p = {p} constraints need p < n = {n} joints")
        free = tuple(int(j) for j in free_joints)
        if len(free) != n - p or len(set(free)) != len(free) or any(not 0 <= j < n for j in free):
            raise ValueError(
                f"HolonomicConstraint.free_joints must be {n - p} distinct joint indices in "
                f"0..{n - 1}, got {free_joints!r}"
            )
        return cls(surfaces, free, int(n))

    @property
    def p(self) -> int:
        return len(self.surfaces)

    @property
    def dependent_joints(self) -> tuple[int, ...]:
        return tuple(j for j in range(self.n) if j not in self.free_joints)

    def packed(self) -> np.ndarray:
        return pack_surfaces(self.surfaces)

    def evaluate(self, model: Robot, q, qd=None) -> dict:
        """ψ, A, Ȧq̇, Σ (n × (n−p)) and Σ̇ẋ at (q, q̇), for checks and examples."""
        n, m = self.n, self.p
        q = np.ascontiguousarray(q, dtype=float)
        qd = np.zeros(n) if qd is None else np.ascontiguousarray(qd, dtype=float)
        psi, A, adqd = np.empty(m), np.empty((m, n)), np.empty(m)
        constraint_state(model.kin.chain, self.packed(), q, qd, psi, A, adqd)
        free, dep = list(self.free_joints), list(self.dependent_joints)
        Sigma = np.zeros((n, n - m))
        Sigma[free, np.arange(n - m)] = 1.0
        Sigma[dep] = -np.linalg.solve(A[:, dep], A[:, free])
        sdx = np.zeros(n)
        sdx[dep] = -np.linalg.solve(A[:, dep], adqd)
        return dict(psi=psi, A=A, adqd=adqd, Sigma=Sigma, sigma_dot_xdot=sdx)

    def project(self, model: Robot, q_guess, iterations: int = 50) -> np.ndarray:
        """q on ψ = 0 with the free joints of ``q_guess`` kept (Newton on the dependent ones)."""
        q = np.array(q_guess, dtype=float)
        dep = list(self.dependent_joints)
        for _ in range(iterations):
            s = self.evaluate(model, q)
            if np.max(np.abs(s["psi"])) < 1e-14:
                break
            q[dep] -= np.linalg.solve(s["A"][:, dep], s["psi"])
        return q


@dataclass(frozen=True, eq=False)
class ReducedStatePositionForce(Controller):
    """The reduced-state position/force controller (9.120) (module docstring).

    ``constraint`` is the controller's model of the constraint (surfaces and the split of q);
    K_p, K_v ((n−p)×(n−p)) and K_f (p×p) positive definite (diagonal in the book).
    """

    model: Robot
    constraint: HolonomicConstraint
    kp: np.ndarray
    kv: np.ndarray
    kf: np.ndarray

    @classmethod
    def create(
        cls, model: Robot, constraint: HolonomicConstraint, kp: ArrayLike, kv: ArrayLike, kf
    ) -> ReducedStatePositionForce:
        if not isinstance(constraint, HolonomicConstraint):
            raise ValueError(
                f"constraint must be a HolonomicConstraint, got {type(constraint).__name__}"
            )
        if constraint.n != model.n:
            raise ValueError(f"constraint is for {constraint.n} joints, {model.name} has {model.n}")
        r, m = model.n - constraint.p, constraint.p
        return cls(model, constraint, positive_gain(kp, r, "kp"), positive_gain(kv, r, "kv"),
                   positive_gain(kf, m, "kf"))  # fmt: skip

    def compiled_law(self) -> Law:
        c = self.constraint
        params = pack(
            float(c.p), c.packed(), np.array(c.free_joints, float),
            np.array(c.dependent_joints, float), self.kp, self.kv, self.kf, self.model.kin.chain,
        )  # fmt: skip
        return Law(reduced_state_law, params, work_size=self.model.n,
                   name="ReducedStatePositionForce")  # fmt: skip


__all__ = [
    "HolonomicConstraint",
    "ReducedStatePositionForce",
    "constraint_state",
    "reduced_state_law",
]
