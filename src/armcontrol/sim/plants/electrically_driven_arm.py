"""A rigid arm driven by DC motors with armature inductance: the third-order model (§3.6.2).

The plant of :class:`~armcontrol.model.actuators.ThirdOrderArmWithMotors` (the rigid-link
electrically-driven arm, RLED, of §7.4), x = [q, q̇, I], input the motor voltages v:

    M_total q̈ + V_m q̇ + N²B_M q̇ + F(q̇) + |N| F_M sgn(q̇) + G + τ_d = N K_T I,
    L İ + R_a I + K_b N q̇ = v                                            (3.266)–(3.267)

with M_total = M + N²J_M. q̈ by the articulated-body algorithm on the equivalent model (the
rotor inertia, damping and friction as joint armature and friction); the currents are measured
(``Measured.current``).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ...control.law import Measured, pack, take_matrix, take_vector
from ...jit import kernel
from ...model import kernels as mk
from ...model.actuators import ThirdOrderArmWithMotors
from ...model.articulated_body import (
    WORKSPACE_WIDTH,
    inward_inertias,
    joint_trig,
    outward_accelerations,
    outward_velocities,
)
from .base import Plant, PlantKernels, rk4_advance
from .motor_driven_arm import equivalent_chain


@dataclass(frozen=True, eq=False)
class ElectricallyDrivenArm(Plant):
    """The third-order arm-plus-motor plant of ``model``; u = voltages (V), outputs q, q̇, I."""

    model: ThirdOrderArmWithMotors
    disturbance: Callable | None = None
    input_name = "voltage"

    @property
    def n(self) -> int:  # type: ignore[override]  # Plant.n: int, here the robot's
        return self.model.robot.n

    def state_size(self) -> int:
        return 3 * self.n

    def state_names(self) -> list[str]:
        r = range(1, self.n + 1)
        return [f"q{i}" for i in r] + [f"qd{i}" for i in r] + [f"I{i}" for i in r]

    def output_names(self) -> list[str]:
        return []

    def initial_state(self, q0, qd0=None, current0=None) -> np.ndarray:
        n = self.n
        parts = []
        for name, v in (("q0", q0), ("qd0", qd0), ("current0", current0)):
            v = np.zeros(n) if v is None else np.asarray(v, dtype=float)
            if v.shape != (n,):
                raise ValueError(f"{name} must have {n} entries, got shape {v.shape}")
            parts.append(v)
        return np.concatenate(parts)

    def kernels(self) -> PlantKernels:
        m = self.model
        mot = m.motors
        chain = equivalent_chain(
            m.robot, m.reflected_inertia, m.gear**2 * mot.damping, np.abs(m.gear) * mot.coulomb
        )
        n = self.n
        params = pack(chain, m.current_gain, mot.inductance, mot.resistance, mot.back_emf * m.gear)
        deriv_work = (n + 1) * WORKSPACE_WIDTH + 4 * n
        return PlantKernels(
            derivative=electrically_driven_arm_derivative,
            advance=rk4_advance,
            outputs=electrically_driven_arm_outputs,
            params=params,
            work_size=5 * 3 * n + deriv_work,
            acceleration_offset=n,
            input_size=n,
        )


@kernel
def electrically_driven_arm_derivative(t, x, u, tau_d, params, work):
    """ẋ = [q̇; M_total⁻¹(N K_T I − τ_d − …); L⁻¹(v − R_a I − K_b N q̇)]."""
    n = u.shape[0]
    chain, o = take_matrix(params, 0, n + 1, mk.CHAIN_WIDTH)
    kt, o = take_vector(params, o, n)
    inductance, o = take_vector(params, o, n)
    resistance, o = take_vector(params, o, n)
    kb, o = take_vector(params, o, n)
    W, w = take_matrix(work, 0, n + 1, WORKSPACE_WIDTH)
    tau, w = take_vector(work, w, n)
    dx, w = take_vector(work, w, 3 * n)
    for i in range(n):
        tau[i] = kt[i] * x[2 * n + i] - tau_d[i]
    joint_trig(chain, x, 0, W)
    outward_velocities(chain, x, 0, x, n, W)
    inward_inertias(chain, x, n, tau, W)
    outward_accelerations(chain, dx[n : 2 * n], W)
    for i in range(n):
        dx[i] = x[n + i]
        current = x[2 * n + i]
        dx[2 * n + i] = (u[i] - resistance[i] * current - kb[i] * x[n + i]) / inductance[i]
    return dx


@kernel
def electrically_driven_arm_outputs(t, x, params, work):
    """Measured q, q̇ and the motor currents I."""
    n = x.shape[0] // 3
    empty = work[0:0]
    return Measured(x[:n], x[n : 2 * n], empty, empty, x[2 * n :], empty)
