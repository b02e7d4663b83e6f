"""A rigid arm driven through gears by DC motors, inductance neglected (book §3.6.1).

The plant of :class:`~armcontrol.model.actuators.ArmWithMotors`, in its divided (joint-side)
form (corrected (3.262)):

    (M + N²J_M) q̈ + V_m q̇ + N²(B_M + K_M K_b) q̇ + F(q̇) + |N| F_M sgn(q̇) + G + τ_d = N K_M v

State x = [q, q̇], input the motor voltages v. This is a rigid arm whose armature, viscous and
Coulomb coefficients are increased by the reflected rotor inertia, rotor and back-emf damping
and rotor friction, driven through the input gain K' = N K_M; so it runs on the rigid arm's
kernels (:func:`~.rigid_arm.rigid_arm_kernels`) on that equivalent model.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ...model import kernels as mk
from ...model.actuators import ArmWithMotors
from .base import Plant, PlantKernels
from .rigid_arm import rigid_arm_kernels


def equivalent_chain(robot, armature=0.0, viscous=0.0, coulomb=0.0) -> np.ndarray:
    """The model chain of ``robot`` with joint armature, viscous and Coulomb terms added."""
    chain = np.array(robot.kin.chain, dtype=float)
    n = robot.n
    chain[:n, mk.ARMATURE] += armature
    chain[:n, mk.VISCOUS] += viscous
    chain[:n, mk.COULOMB] += coulomb
    return chain


@dataclass(frozen=True, eq=False)
class MotorDrivenArm(Plant):
    """The arm-plus-motor plant of ``model`` (an :class:`ArmWithMotors`); u = voltages (V).

    ``disturbance`` is τ_d at the joints, a callable t ↦ (len(t), n) as for
    :class:`~.rigid_arm.RigidArm`.
    """

    model: ArmWithMotors
    disturbance: Callable | None = None
    input_name = "voltage"

    @property
    def n(self) -> int:  # type: ignore[override]  # Plant.n: int, here the robot's
        return self.model.robot.n

    def state_size(self) -> int:
        return 2 * self.n

    def state_names(self) -> list[str]:
        n = self.n
        return [f"q{i + 1}" for i in range(n)] + [f"qd{i + 1}" for i in range(n)]

    def initial_state(self, q0, qd0=None) -> np.ndarray:
        q0 = np.asarray(q0, dtype=float)
        qd0 = np.zeros(self.n) if qd0 is None else np.asarray(qd0, dtype=float)
        for name, v in (("q0", q0), ("qd0", qd0)):
            if v.shape != (self.n,):
                raise ValueError(f"{name} must have {self.n} entries, got shape {v.shape}")
        return np.concatenate([q0, qd0])

    def kernels(self) -> PlantKernels:
        m = self.model
        chain = equivalent_chain(
            m.robot, m.reflected_inertia, m.reflected_damping, np.abs(m.gear) * m.motors.coulomb
        )
        return rigid_arm_kernels(chain, np.zeros((0, 2)), input_gain=m.input_gain)
