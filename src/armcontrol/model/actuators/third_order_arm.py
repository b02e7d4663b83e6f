"""Rigid arm plus DC motors with armature inductance: the third-order model (book §3.6.2).

Motors (3.266), (3.267) with the consistent gear of :mod:`.gear` (q_M = N q, N = R⁻¹):

    L İ + R_a I + K_b N q̇ = v                                  (3.266), K'_b = K_b R⁻¹ (3.268)
    M_total q̈ + R⁻²B_M q̇ + V_m q̇ + F(q̇) + R⁻¹F_M + G + τ_d = R⁻¹K_T I,  M_total = M + R⁻²J_M

State x = [q, q̇, I] (3n). Eliminating I (notes A3.17, corrected T3.18): with
g(q, q̇, q̈) = M_total q̈ + R⁻²B_M q̇ + V_m q̇ + F + R⁻¹F_M + G + τ_d, I = (R⁻¹K_T)⁻¹ g and

    v = L K_T⁻¹ R M_total(q) q⃛ + D(q, q̇, q̈),   D = L K_T⁻¹ R ∂g/∂t|_{q⃛=0} + R_a I + K_b R⁻¹ q̇.

The printed (3.269) "L'M' q̈" should read q⃛ and (3.270) "D = T M'" is garbled: it is the q⃛
coefficient that is ∝ T M_total, with T = L R_a⁻¹ the electrical time constants
(L K_T⁻¹ R M_total = R_a T K_T⁻¹ R M_total), and it vanishes as L → 0, which recovers
:class:`~armcontrol.model.actuators.ArmWithMotors` (exercise 3.6-2).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike

from .. import dynamics as dyn
from ..link import ModelError
from ..robot import Robot
from .arm_with_motors import ArmWithMotors
from .dc_motor import DCMotors
from .gear import gear_ratios, reflected_inertia


@dataclass(frozen=True, eq=False)
class ThirdOrderArmWithMotors:
    """Rigid arm plus DC motors with inductance L > 0; state x = [q, q̇, I], input v (volts)."""

    robot: Robot
    motors: DCMotors

    def __post_init__(self):
        object.__setattr__(
            self, "motors", self.motors.for_joints(self.robot.n, "ThirdOrderArmWithMotors")
        )
        if np.any(self.motors.inductance <= 0):
            raise ModelError(
                "ThirdOrderArmWithMotors: motors.inductance must be > 0, got "
                f"{self.motors.inductance.tolist()} (use ArmWithMotors when L is neglected)"
            )

    @cached_property
    def gear(self) -> np.ndarray:
        """N = R⁻¹."""
        return gear_ratios(self.robot)

    @cached_property
    def reflected_inertia(self) -> np.ndarray:
        """Diagonal of R⁻²J_M."""
        return reflected_inertia(self.robot)

    @cached_property
    def current_gain(self) -> np.ndarray:
        """Diagonal of R⁻¹K_T: joint torque per ampere."""
        return self.gear * self.motors.torque_constant

    def reduced(self) -> ArmWithMotors:
        """The L → 0 limit (§3.6.1): the same arm and motors with the current algebraic."""
        return ArmWithMotors(self.robot, replace(self.motors, inductance=np.zeros(self.motors.n)))

    def inertia(self, q: ArrayLike) -> np.ndarray:
        """M_total(q) = M(q) + R⁻²J_M."""
        M = dyn.inertia(self.robot, q)
        M[np.diag_indices_from(M)] += self.reflected_inertia
        return M

    def mechanical_load(
        self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike, disturbance=None
    ) -> np.ndarray:
        """g(q, q̇, q̈) = M_total q̈ + R⁻²B_M q̇ + V_m q̇ + F + R⁻¹F_M + G + τ_d = R⁻¹K_T I."""
        qd = np.asarray(qd, dtype=float)
        w = self.gear * qd
        out = (
            dyn.two_velocity(self.robot, q, qd, qd, qdd)
            + self.reflected_inertia * qdd
            + self.gear * self.motors.rotor_friction(w)
        )
        return out if disturbance is None else out + disturbance

    def slow_current(self, qd: ArrayLike, v) -> np.ndarray:
        """I on the slow manifold (L → 0): R_a⁻¹(v − K_b R⁻¹ q̇)."""
        return self.motors.steady_current(v, self.gear * np.asarray(qd, dtype=float))

    def state_derivative(self, x, v, disturbance=None) -> np.ndarray:
        """ẋ for x = [q, q̇, I] and voltages v; ``disturbance`` is τ_d at the joints or None."""
        x = np.asarray(x, dtype=float)
        n = self.robot.n
        if x.shape != (3 * n,):
            raise ValueError(f"x must have shape ({3 * n},) = [q, qd, I], got {x.shape}")
        q, qd, current = x[:n], x[n : 2 * n], x[2 * n :]
        rhs = self.current_gain * current - self.mechanical_load(q, qd, np.zeros(n), disturbance)
        qdd = np.linalg.solve(self.inertia(q), rhs)
        di = self.motors.current_rate(current, v, self.gear * qd)
        return np.concatenate([qd, qdd, di])

    # --- the third-order form (3.269), corrected ----------------------------------------------
    def jerk_coefficient(self, q: ArrayLike) -> np.ndarray:
        """L K_T⁻¹ R M_total(q): the q⃛ coefficient of the corrected (3.269)–(3.270)."""
        scale = self.motors.inductance / self.current_gain
        return scale[:, None] * self.inertia(q)

    def third_order_remainder(
        self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike, disturbance=None, disturbance_rate=None
    ) -> np.ndarray:
        """D(q, q̇, q̈) of v = jerk_coefficient(q) q⃛ + D (corrected (3.269)).

        ∂g/∂q · q̇ + ∂g/∂q̇ · q̈ is taken by a central difference along (q̇, q̈): the core has no
        analytic derivative of its recursive dynamics. Accurate to about 1e-8 relative, except
        where a Coulomb friction velocity crosses zero (g is not differentiable there).
        """
        q, qd, qdd = (np.asarray(a, dtype=float) for a in (q, qd, qdd))
        eps = 1e-5 / max(1.0, float(np.linalg.norm(np.concatenate([qd, qdd]))))
        g_plus = self.mechanical_load(q + eps * qd, qd + eps * qdd, qdd)
        g_minus = self.mechanical_load(q - eps * qd, qd - eps * qdd, qdd)
        g_dot = (g_plus - g_minus) / (2 * eps)
        if disturbance_rate is not None:
            g_dot = g_dot + disturbance_rate
        current = self.mechanical_load(q, qd, qdd, disturbance) / self.current_gain
        return (
            self.motors.inductance * g_dot / self.current_gain
            + self.motors.resistance * current
            + self.motors.back_emf * self.gear * qd
        )

    def voltage(
        self,
        q: ArrayLike,
        qd: ArrayLike,
        qdd: ArrayLike,
        qddd,
        disturbance=None,
        disturbance_rate=None,
    ) -> np.ndarray:
        """Inverse third-order dynamics: v = L K_T⁻¹ R M_total q⃛ + D(q, q̇, q̈)."""
        return self.jerk_coefficient(q) @ np.asarray(
            qddd, dtype=float
        ) + self.third_order_remainder(q, qd, qdd, disturbance, disturbance_rate)
