"""The arm held exactly on surfaces: M q̈ + N + τ_d + Aᵀ(q)λ = u, ψ(q) = 0 (9.105)–(9.107).

Holonomic, frictionless constraints ψ_j(q) = φ_j(p(q)) (the tool point on each surface of
:mod:`armcontrol.control.force.geometry`), A = ∂ψ/∂q = ∇φᵀJ_p. The multipliers follow from the
constraint's acceleration form A q̈ + Ȧq̇ = −2α Aq̇ − β²ψ (Baumgarte's stabilisation with gains
α, β; 0, 0 gives the exact index-reduced dynamics, whose drift is the integrator's error):

    λ = (A M⁻¹ Aᵀ)⁻¹ (A M⁻¹(u − τ_d − N) + Ȧq̇ + 2α Aq̇ + β²ψ),   q̈ = M⁻¹(u − τ_d − N − Aᵀλ)

(M by the composite-rigid-body algorithm, N = V_m q̇ + G + F by Newton–Euler). Aᵀλ is the force
the arm exerts on the constraint in joint space (λ > 0 pushes towards φ > 0); for a plane of unit
normal λ is the normal force.

The measured force is λ, read through a first-order force sensor (its filter state s is part
of the state: x = [q, q̇, s]). A sensor *without* dynamics cannot be modelled here: λ depends on
the torque applied at the same instant, and a law that feeds λ back (9.120) would close an
algebraic loop; a real sensor has a bandwidth, and the digital loop's one sample of delay then
acts on top of it. s(0) = 0 (a tared sensor).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ...control.force.geometry import SURFACE_WIDTH, Surface, pack_surfaces
from ...control.force.reduced_state import constraint_state
from ...control.law import Measured, pack, take_matrix, take_vector
from ...jit import kernel
from ...model import kernels as mk
from ...model.kernels import CHAIN_WIDTH
from ...model.robot import Robot
from ..force_sensor import SENSOR_HEAD, ForceSensor
from .base import Plant, PlantKernels, rk4_advance


@kernel
def _layout(params):
    """(n, p, chain, surfaces, α, β, sensor head, bias (p), noise table (p × L))."""
    n = int(params[0])
    m = int(params[1])
    chain, o = take_matrix(params, 2, n + 1, CHAIN_WIDTH)
    surfaces, o = take_matrix(params, o, m, SURFACE_WIDTH)
    alpha = params[o]
    beta = params[o + 1]
    head, o = take_vector(params, o + 2, SENSOR_HEAD)
    bias, o = take_vector(params, o, m)
    L = int(head[4])
    table, o = take_matrix(params, o, m if L > 0 else 0, L)
    return n, m, chain, surfaces, alpha, beta, head, bias, table


@kernel
def constrained_dynamics(chain, surfaces, alpha, beta, q, qd, u, tau_d, qdd, lam):
    """q̈ and λ of the constrained arm (module docstring); returns ψ."""
    n = q.shape[0]
    m = surfaces.shape[0]
    psi = np.empty(m)
    A = np.empty((m, n))
    adqd = np.empty(m)
    constraint_state(chain, surfaces, q, qd, psi, A, adqd)
    M = np.empty((n, n))
    mk.crba(chain, q, M)
    N = np.empty(n)
    z = np.zeros(n)
    mk.rnea_two_velocity(chain, q, qd, qd, z, 1.0, N)
    mk.friction(chain, qd, N)
    rhs = np.empty(n)
    for i in range(n):
        rhs[i] = u[i] - tau_d[i] - N[i]
    a0 = np.linalg.solve(M, rhs)
    MiAt = np.linalg.solve(M, np.ascontiguousarray(A.T))
    S = A @ MiAt
    b = A @ a0
    for j in range(m):
        v = 0.0
        for i in range(n):
            v += A[j, i] * qd[i]
        b[j] += adqd[j] + 2.0 * alpha * v + beta * beta * psi[j]
    sol = np.linalg.solve(S, b)
    for j in range(m):
        lam[j] = sol[j]
    for i in range(n):
        s = a0[i]
        for j in range(m):
            s -= MiAt[i, j] * sol[j]
        qdd[i] = s
    return psi


@kernel
def constrained_arm_derivative(t, x, u, tau_d, params, work):
    """ẋ = [q̇; q̈; ω_c(λ + σ_w w(t) − s)] (module docstring)."""
    n, m, chain, surfaces, alpha, beta, head, bias, table = _layout(params)
    dx = work[: x.shape[0]]
    qdd = np.empty(n)
    lam = np.empty(m)
    constrained_dynamics(chain, surfaces, alpha, beta, x[:n], x[n : 2 * n], u, tau_d, qdd, lam)
    w = head[1]
    sig = head[2]
    L = int(head[4])
    k = int(np.floor(t * head[3] + 1e-9)) % L if L > 0 else 0
    for i in range(n):
        dx[i] = x[n + i]
        dx[n + i] = qdd[i]
    for j in range(m):
        noise = sig * table[j, k] if L > 0 else 0.0
        dx[2 * n + j] = w * (lam[j] + noise - x[2 * n + j])
    return dx


@kernel
def constrained_arm_outputs(t, x, params, work):
    """Measured q, q̇ and force = the sensor's reading of λ (the end of the scratch)."""
    n, m, chain, surfaces, alpha, beta, head, bias, table = _layout(params)
    out = work[work.shape[0] - m :]
    lim = head[5]
    for j in range(m):
        v = x[2 * n + j] + bias[j]
        if lim > 0.0:
            v = -lim if v < -lim else (lim if v > lim else v)
        out[j] = v
    empty = work[0:0]
    return Measured(x[:n], x[n : 2 * n], empty, out, empty, empty)


@dataclass(frozen=True, eq=False)
class ConstrainedArm(Plant):
    """The tool held on ``surfaces`` (module docstring).

    Parameters
    ----------
    robot : Robot
        The true arm.
    surfaces : Surface or sequence of Surface
        The p < n constraints φ_j(p(q)) = 0.
    sensor : ForceSensor
        The force sensor on λ; it must have a bandwidth (default 200 Hz).
    stabilisation : (α, β)
        Baumgarte gains [1/s] (default (0, 0): none).
    disturbance : callable t ↦ τ_d, optional
    """

    robot: Robot
    surfaces: tuple
    sensor: ForceSensor = ForceSensor(bandwidth=200.0)
    stabilisation: tuple = (0.0, 0.0)
    disturbance: Callable | None = None

    def __post_init__(self):
        s = (self.surfaces,) if isinstance(self.surfaces, Surface) else tuple(self.surfaces)
        if not s or not all(isinstance(x, Surface) for x in s):
            raise ValueError("ConstrainedArm.surfaces must be one or more Surface values")
        if not len(s) < self.robot.n:
            raise ValueError(
                f"ConstrainedArm: {len(s)} constraints need fewer than n = {self.robot.n} joints"
            )
        object.__setattr__(self, "surfaces", s)
        if not isinstance(self.sensor, ForceSensor) or not self.sensor.filtered:
            raise ValueError(
                "ConstrainedArm.sensor must be a ForceSensor with a bandwidth: λ depends on the "
                "torque applied at the same instant (an algebraic loop without sensor dynamics)"
            )
        a, b = (float(v) for v in self.stabilisation)
        if not (np.isfinite(a) and np.isfinite(b) and a >= 0 and b >= 0):
            raise ValueError(
                f"ConstrainedArm.stabilisation must be two numbers >= 0, got {self.stabilisation!r}"
            )
        object.__setattr__(self, "stabilisation", (a, b))
        self.sensor.bias_vector(len(s))

    @property
    def n(self) -> int:  # type: ignore[override]  # Plant.n: int, here the robot's
        return self.robot.n

    @property
    def p(self) -> int:
        return len(self.surfaces)

    def state_size(self) -> int:
        return 2 * self.n + self.p

    def state_names(self) -> list[str]:
        n = self.n
        return (
            [f"q{i + 1}" for i in range(n)] + [f"qd{i + 1}" for i in range(n)]
            + [f"sensor_lambda{j + 1}" for j in range(self.p)]
        )  # fmt: skip

    def kernels(self) -> PlantKernels:
        n, m = self.n, self.p
        params = pack(
            float(n), float(m), self.robot.kin.chain, pack_surfaces(self.surfaces),
            self.stabilisation[0], self.stabilisation[1], self.sensor.packed(m),
        )  # fmt: skip
        size = self.state_size()
        return PlantKernels(
            derivative=constrained_arm_derivative,
            advance=rk4_advance,
            outputs=constrained_arm_outputs,
            params=params,
            work_size=5 * size + size + m,
            acceleration_offset=n,
            input_size=n,
        )

    def constraint(self, q, qd=None) -> dict:
        """ψ, A, Ȧq̇ at (q, q̇)."""
        n, m = self.n, self.p
        q = np.ascontiguousarray(q, dtype=float)
        qd = np.zeros(n) if qd is None else np.ascontiguousarray(qd, dtype=float)
        psi, A, adqd = np.empty(m), np.empty((m, n)), np.empty(m)
        constraint_state(self.robot.kin.chain, pack_surfaces(self.surfaces), q, qd, psi, A, adqd)
        return dict(psi=psi, A=A, adqd=adqd)

    def initial_state(self, q0, qd0=None, tolerance: float = 1e-9) -> np.ndarray:
        """[q0, q̇0, 0]: q0 must satisfy ψ(q0) = 0 (to ``tolerance``) and q̇0 is projected onto
        Aq̇ = 0 (the velocity constraint (9.110))."""
        n = self.n
        q0 = np.asarray(q0, dtype=float)
        qd0 = np.zeros(n) if qd0 is None else np.asarray(qd0, dtype=float)
        for name, v in (("q0", q0), ("qd0", qd0)):
            if v.shape != (n,):
                raise ValueError(f"{name} must have {n} entries, got shape {v.shape}")
        c = self.constraint(q0)
        if np.max(np.abs(c["psi"])) > tolerance:
            raise ValueError(
                f"q0 = {q0.tolist()} is not on the constraint: ψ(q0) = {c['psi'].tolist()} "
                "(ConstrainedArm holds the tool exactly on its surfaces)"
            )
        A = c["A"]
        qd0 = qd0 - A.T @ np.linalg.solve(A @ A.T, A @ qd0)
        return np.concatenate([q0, qd0, np.zeros(self.p)])

    def multipliers(self, x, u) -> np.ndarray:
        """λ at state x under the torque u (the true constraint force, for logs)."""
        n, m = self.n, self.p
        x = np.ascontiguousarray(x, dtype=float)
        qdd, lam = np.empty(n), np.empty(m)
        constrained_dynamics(
            self.robot.kin.chain, pack_surfaces(self.surfaces), self.stabilisation[0],
            self.stabilisation[1], x[:n], x[n : 2 * n], np.ascontiguousarray(u, dtype=float),
            np.zeros(n), qdd, lam,
        )  # fmt: skip
        return lam


__all__ = ["ConstrainedArm", "constrained_arm_derivative", "constrained_arm_outputs"]
