"""Arm with elastic joints between motors and links (book §3.6.3, (3.271)–(3.273); Spong 1987).

Each joint is a spring K_s and damper B_s between the gear output R q_M and the link angle q
(the book takes r_i = 1; the gear of :mod:`.gear` generalises it, q_M = N q at zero deflection):

    τ_s = K_s(R q_M − q) + B_s(R q̇_M − q̇)                                   (3.271)
    M q̈ + V_m q̇ + F(q̇) + G + τ_d = τ_s                                       (3.272)
    J_M q̈_M + (B_M + K_M K_b) q̇_M + F_M(q̇_M) + R τ_s = K_M v                 (3.273), corrected

Correction: the printed (3.273) has −B_s(q̇_M − q̇) − K_s(q_M − q), i.e. the spring would push the
motor the same way it pushes the link, against Newton's third law and against (3.275) of ex. 3.6-1;
that model gains energy (tests show it). With the "+" sign the total energy

    E = ½q̇ᵀM q̇ + P(q) + ½q̇_MᵀJ_M q̇_M + ½(R q_M − q)ᵀK_s(R q_M − q)

obeys Ė = q̇_Mᵀ K_M v − q̇ᵀF − q̇_Mᵀ(B_M + K_M K_b)q̇_M − q̇_MᵀF_M − Δ̇ᵀB_s Δ̇ (Δ = R q_M − q),
so it cannot grow with v = 0. Inductance is neglected, as in the book's (3.273).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from .. import dynamics as dyn
from ..link import ModelError
from ..robot import Robot
from .dc_motor import DCMotors
from .gear import gear_ratios


def _diag_param(value, n: int, name: str, positive: bool) -> np.ndarray:
    try:
        arr = np.broadcast_to(np.asarray(value, dtype=float), (n,)).copy()
    except (TypeError, ValueError) as exc:
        raise ModelError(
            f"FlexibleJointArm: {name} must be a scalar or length {n}, got {value!r}"
        ) from exc
    bad = ~np.isfinite(arr) | ((arr <= 0) if positive else (arr < 0))
    if np.any(bad):
        rule = "> 0" if positive else ">= 0"
        raise ModelError(f"FlexibleJointArm: {name} must be finite and {rule}, got {arr.tolist()}")
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True, eq=False)
class FlexibleJointArm:
    """Elastic-joint arm with DC motors (inductance neglected).

    State layout: x = [q, q_M, q̇, q̇_M] (4n), link angles then rotor angles (at the motor, before
    the gear). Input: voltages v (n,). ``stiffness`` K_s and ``shaft_damping`` B_s are joint-side
    (N m/rad), scalars or per joint; ``robot.motor_inertia`` must be > 0 on every joint.
    """

    robot: Robot
    motors: DCMotors
    stiffness: np.ndarray
    shaft_damping: np.ndarray = 0.0  # type: ignore[assignment]  # an array after __post_init__

    if TYPE_CHECKING:  # the signature for type checkers: K_s and B_s take an array-like

        def __init__(
            self,
            robot: Robot,
            motors: DCMotors,
            stiffness: ArrayLike,
            shaft_damping: ArrayLike = 0.0,
        ) -> None: ...

    def __post_init__(self) -> None:
        n = self.robot.n
        object.__setattr__(self, "motors", self.motors.for_joints(n, "FlexibleJointArm"))
        if np.any(self.motors.inductance > 0):
            raise ModelError(
                "FlexibleJointArm: the model neglects inductance (3.273); got "
                f"motors.inductance = {self.motors.inductance.tolist()}"
            )
        if np.any(self.robot.motor_inertia <= 0):
            raise ModelError(
                "FlexibleJointArm: every link needs motor_inertia > 0, got "
                f"{self.robot.motor_inertia.tolist()}"
            )
        object.__setattr__(self, "stiffness", _diag_param(self.stiffness, n, "stiffness", True))
        object.__setattr__(
            self, "shaft_damping", _diag_param(self.shaft_damping, n, "shaft_damping", False)
        )

    @cached_property
    def gear(self) -> np.ndarray:
        """N = R⁻¹ (the book's §3.6.3 has N = 1)."""
        return gear_ratios(self.robot)

    @cached_property
    def motor_inertia(self) -> np.ndarray:
        """Diagonal of J_M (at the motor)."""
        return np.asarray(self.robot.motor_inertia, dtype=float)

    def _split(self, x):
        x = np.asarray(x, dtype=float)
        n = self.robot.n
        if x.shape != (4 * n,):
            raise ValueError(f"x must have shape ({4 * n},) = [q, q_M, qd, qd_M], got {x.shape}")
        return x[:n], x[n : 2 * n], x[2 * n : 3 * n], x[3 * n :]

    def deflection(self, x) -> np.ndarray:
        """Δ = R q_M − q: joint-side spring deflection."""
        q, qm, _, _ = self._split(x)
        return qm / self.gear - q

    def shaft_torque(self, x) -> np.ndarray:
        """τ_s = K_s(R q_M − q) + B_s(R q̇_M − q̇) (3.271), acting on the link."""
        q, qm, qd, qdm = self._split(x)
        return self.stiffness * (qm / self.gear - q) + self.shaft_damping * (qdm / self.gear - qd)

    def state_derivative(self, x, v, disturbance=None) -> np.ndarray:
        """ẋ for x = [q, q_M, q̇, q̇_M] and voltages v; ``disturbance`` is τ_d on the links."""
        q, _, qd, qdm = self._split(x)
        tau_s = self.shaft_torque(x)
        rest = dyn.coriolis_vector(self.robot, q, qd) + dyn.gravity(self.robot, q)
        rest = rest + dyn.friction(self.robot, qd)
        if disturbance is not None:
            rest = rest + disturbance
        qdd = np.linalg.solve(dyn.inertia(self.robot, q), tau_s - rest)
        motor_torque = self.motors.torque_at_steady_current(v, qdm) - self.motors.rotor_friction(
            qdm
        )
        qddm = (motor_torque - tau_s / self.gear) / self.motor_inertia
        return np.concatenate([qd, qdm, qdd, qddm])

    def energy(self, x) -> float:
        """E = K_link + P + ½q̇_MᵀJ_M q̇_M + ½ΔᵀK_sΔ (joules)."""
        q, _, qd, qdm = self._split(x)
        delta = self.deflection(x)
        return float(
            dyn.kinetic_energy(self.robot, q, qd)
            + dyn.potential_energy(self.robot, q)
            + 0.5 * np.sum(self.motor_inertia * qdm**2)
            + 0.5 * np.sum(self.stiffness * delta**2)
        )

    def dissipated_power(self, x) -> float:
        """q̇ᵀF + q̇_Mᵀ(B_M + K_M K_b)q̇_M + q̇_MᵀF_M + Δ̇ᵀB_sΔ̇ ≥ 0, so Ė = q̇_MᵀK_M v − this."""
        q, _, qd, qdm = self._split(x)
        ddelta = qdm / self.gear - qd
        return float(
            qd @ dyn.friction(self.robot, qd)
            + qdm @ (self.motors.rotor_friction(qdm) + self.motors.back_emf_damping * qdm)
            + np.sum(self.shaft_damping * ddelta**2)
        )
