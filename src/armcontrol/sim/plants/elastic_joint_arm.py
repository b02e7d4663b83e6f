"""An arm with elastic joints between motors and links (book §3.6.3, (3.271)–(3.273), Spong).

The plant of :class:`~armcontrol.model.actuators.FlexibleJointArm` (the rigid-link
flexible-joint arm, RLFJ, of §7.4), x = [q, q_M, q̇, q̇_M], input the motor voltages v:

    τ_s = K_s(N⁻¹q_M − q) + B_s(N⁻¹q̇_M − q̇)                                   (3.271)
    M q̈ + V_m q̇ + F(q̇) + G + τ_d = τ_s                                        (3.272)
    J_M q̈_M + (B_M + K_M K_b) q̇_M + F_M sgn(q̇_M) + N⁻¹τ_s = K_M v              (3.273), corrected

q̈ by the articulated-body algorithm; the motor angles and velocities are measured
(``Measured.extra`` = [q_M, q̇_M], named by :meth:`ElasticJointArm.output_names`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ...control.law import Measured, pack, take_matrix, take_vector
from ...jit import kernel
from ...model import kernels as mk
from ...model.actuators import FlexibleJointArm
from ...model.articulated_body import (
    WORKSPACE_WIDTH,
    inward_inertias,
    joint_trig,
    outward_accelerations,
    outward_velocities,
)
from .base import Plant, PlantKernels, rk4_advance


@dataclass(frozen=True, eq=False)
class ElasticJointArm(Plant):
    """The flexible-joint plant of ``model``; u = voltages (V), outputs q, q̇ and [q_M, q̇_M]."""

    model: FlexibleJointArm
    disturbance: Callable | None = None
    input_name = "voltage"

    @property
    def n(self) -> int:  # type: ignore[override]  # Plant.n: int, here the robot's
        return self.model.robot.n

    def state_size(self) -> int:
        return 4 * self.n

    def state_names(self) -> list[str]:
        r = range(1, self.n + 1)
        return (
            [f"q{i}" for i in r] + [f"qm{i}" for i in r] + [f"qd{i}" for i in r]
            + [f"qdm{i}" for i in r]
        )  # fmt: skip

    def output_names(self) -> list[str]:
        r = range(1, self.n + 1)
        return [f"qm{i}" for i in r] + [f"qdm{i}" for i in r]

    def initial_state(self, q0, qd0=None) -> np.ndarray:
        """Links at q0 (velocities qd0) with the springs relaxed: q_M = N q, q̇_M = N q̇."""
        n = self.n
        q0 = np.asarray(q0, dtype=float)
        qd0 = np.zeros(n) if qd0 is None else np.asarray(qd0, dtype=float)
        for name, v in (("q0", q0), ("qd0", qd0)):
            if v.shape != (n,):
                raise ValueError(f"{name} must have {n} entries, got shape {v.shape}")
        N = self.model.gear
        return np.concatenate([q0, N * q0, qd0, N * qd0])

    def kernels(self) -> PlantKernels:
        m = self.model
        mot = m.motors
        n = self.n
        params = pack(
            m.robot.kin.chain, m.gear, m.stiffness, m.shaft_damping, m.motor_inertia,
            mot.motor_gain, mot.damping + mot.back_emf_damping, mot.coulomb,
        )  # fmt: skip
        deriv_work = (n + 1) * WORKSPACE_WIDTH + 6 * n
        return PlantKernels(
            derivative=elastic_joint_arm_derivative,
            advance=rk4_advance,
            outputs=elastic_joint_arm_outputs,
            params=params,
            work_size=5 * 4 * n + deriv_work + 2 * n,  # the last 2n: the outputs' extra
            acceleration_offset=2 * n,
            input_size=n,
        )


@kernel
def elastic_joint_arm_derivative(t, x, u, tau_d, params, work):
    """ẋ = [q̇; q̇_M; M⁻¹(τ_s − τ_d − V_m q̇ − G − F); J_M⁻¹(K_M v − B q̇_M − F_M − N⁻¹τ_s)]."""
    n = u.shape[0]
    chain, o = take_matrix(params, 0, n + 1, mk.CHAIN_WIDTH)
    gear, o = take_vector(params, o, n)
    ks, o = take_vector(params, o, n)
    bs, o = take_vector(params, o, n)
    jm, o = take_vector(params, o, n)
    km, o = take_vector(params, o, n)
    bm, o = take_vector(params, o, n)
    fm, o = take_vector(params, o, n)
    W, w = take_matrix(work, 0, n + 1, WORKSPACE_WIDTH)
    tau, w = take_vector(work, w, n)
    ts, w = take_vector(work, w, n)
    dx, w = take_vector(work, w, 4 * n)
    q = x[:n]
    qd = x[2 * n : 3 * n]
    for i in range(n):
        qm = x[n + i]
        qdm = x[3 * n + i]
        ts[i] = ks[i] * (qm / gear[i] - q[i]) + bs[i] * (qdm / gear[i] - qd[i])
        tau[i] = ts[i] - tau_d[i]
    joint_trig(chain, q, 0, W)
    outward_velocities(chain, q, 0, qd, 0, W)
    inward_inertias(chain, qd, 0, tau, W)
    outward_accelerations(chain, dx[2 * n : 3 * n], W)
    for i in range(n):
        qdm = x[3 * n + i]
        s = 1.0 if qdm > 0.0 else (-1.0 if qdm < 0.0 else 0.0)
        dx[i] = qd[i]
        dx[n + i] = qdm
        dx[3 * n + i] = (km[i] * u[i] - bm[i] * qdm - fm[i] * s - ts[i] / gear[i]) / jm[i]
    return dx


@kernel
def elastic_joint_arm_outputs(t, x, params, work):
    """Measured q, q̇ and extra = [q_M, q̇_M]."""
    n = x.shape[0] // 4
    empty = work[0:0]
    extra = work[work.shape[0] - 2 * n :]  # the end of the scratch: no other kernel writes it
    for i in range(n):
        extra[i] = x[n + i]
        extra[n + i] = x[3 * n + i]
    return Measured(x[:n], x[2 * n : 3 * n], empty, empty, empty, extra)
