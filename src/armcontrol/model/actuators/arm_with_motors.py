"""Rigid arm driven through gears by DC motors, inductance neglected (book §3.6.1, (3.257)–(3.265)).

Arm (3.257) and motors (3.258), with the physically consistent gear of :mod:`.gear`
(q_M = N q, N = R⁻¹, the motor feels R τ):

    M q̈ + V_m q̇ + F(q̇) + G + τ_d = τ
    J_M q̈_M + (B_M + K_M K_b) q̇_M + F_M(q̇_M) + R τ = K_M v

Eliminating τ and q_M gives the **divided (joint-side) form** used here

    (M + R⁻²J_M) q̈ + V_m q̇ + R⁻²(B_M + K_M K_b) q̇ + F(q̇) + R⁻¹F_M(R⁻¹q̇) + G + τ_d = R⁻¹K_M v.

Correction to the book: the printed (3.262) has M + R²J_M and R K_M v; with q = R q_M (3.260)
that only follows if R is the motor-to-joint ratio (notes T3.17). The back-emf damping K_M K_b
is also missing from (3.262) (the text lists K_b but never uses it). Multiplying the divided form
by R² (the motor-side form behind (3.264)) gives the inertia R²M + J_M, which is not symmetric
unless R is a scalar; the divided form keeps M_total = M + R⁻²J_M symmetric positive definite
and Ṁ_total − 2V_m skew-symmetric, so the arm-plus-motor model has the properties of table 3.3.1
(exercise 3.6-1) and every rigid-arm controller applies with v as the input.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike

from .. import dynamics as dyn
from ..robot import Robot
from .dc_motor import DCMotors
from .gear import gear_ratios, reflected_inertia


@dataclass(frozen=True, eq=False)
class ArmWithMotors:
    """Rigid arm plus armature-controlled DC motors, inductance neglected.

    State layout for :meth:`state_derivative`: x = [q, q̇] (2n). Input: motor voltages v (n,).
    Motor parameters: ``robot.motor_inertia`` (J_M) and ``robot.gear_ratio`` (N = R⁻¹) per link,
    the rest in ``motors``; ``motors.inductance`` is ignored (that is the approximation).
    """

    robot: Robot
    motors: DCMotors

    def __post_init__(self):
        object.__setattr__(self, "motors", self.motors.for_joints(self.robot.n, "ArmWithMotors"))

    # --- constant parts --------------------------------------------------------------------
    @cached_property
    def gear(self) -> np.ndarray:
        """N = R⁻¹ (motor turns per joint turn)."""
        return gear_ratios(self.robot)

    @cached_property
    def reflected_inertia(self) -> np.ndarray:
        """Diagonal of R⁻²J_M."""
        return reflected_inertia(self.robot)

    @cached_property
    def reflected_damping(self) -> np.ndarray:
        """Diagonal of R⁻²(B_M + K_M K_b): rotor damping plus back-emf damping at the joints."""
        return self.gear**2 * (self.motors.damping + self.motors.back_emf_damping)

    @cached_property
    def input_gain(self) -> np.ndarray:
        """Diagonal of R⁻¹K_M: joint torque per volt at standstill (K' of (3.263), corrected)."""
        return self.gear * self.motors.motor_gain

    # --- the matrices of M_total q̈ + V_m q̇ + D q̇ + F'(q̇) + G + τ_d = K' v --------------------
    def inertia(self, q: ArrayLike) -> np.ndarray:
        """M_total(q) = M(q) + R⁻²J_M, symmetric positive definite."""
        M = dyn.inertia(self.robot, q)
        M[np.diag_indices_from(M)] += self.reflected_inertia
        return M

    def coriolis(self, q: ArrayLike, qd: ArrayLike) -> np.ndarray:
        """V_m(q, q̇): unchanged by the (constant) rotor inertia, so Ṁ_total − 2V_m is skew."""
        return dyn.coriolis(self.robot, q, qd)

    def gravity(self, q: ArrayLike) -> np.ndarray:
        """G(q)."""
        return dyn.gravity(self.robot, q)

    def friction(self, qd: ArrayLike) -> np.ndarray:
        """F'(q̇) = F(q̇) + R⁻²(B_M + K_M K_b) q̇ + R⁻¹F_M(R⁻¹q̇): all joint-side dissipation."""
        qd = np.asarray(qd, dtype=float)
        return (
            dyn.friction(self.robot, qd)
            + self.reflected_damping * qd
            + self.gear * self.motors.coulomb * np.sign(self.gear * qd)
        )

    def _rest(self, q, qd, disturbance) -> np.ndarray:
        out = dyn.coriolis_vector(self.robot, q, qd) + self.gravity(q) + self.friction(qd)
        return out if disturbance is None else out + disturbance

    # --- dynamics ----------------------------------------------------------------------------
    def acceleration(self, q: ArrayLike, qd: ArrayLike, v, disturbance=None) -> np.ndarray:
        """q̈ = M_total⁻¹ [R⁻¹K_M v − V_m q̇ − F'(q̇) − G − τ_d]."""
        rhs = self.input_gain * np.asarray(v, dtype=float) - self._rest(q, qd, disturbance)
        return np.linalg.solve(self.inertia(q), rhs)

    def state_derivative(self, x, v, disturbance=None) -> np.ndarray:
        """ẋ for x = [q, q̇] and voltages v; ``disturbance`` is τ_d at the joints (n,) or None."""
        x = np.asarray(x, dtype=float)
        n = self.robot.n
        if x.shape != (2 * n,):
            raise ValueError(f"x must have shape ({2 * n},) = [q, qd], got {x.shape}")
        q, qd = x[:n], x[n:]
        return np.concatenate([qd, self.acceleration(q, qd, v, disturbance)])

    def voltage(self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike, disturbance=None) -> np.ndarray:
        """Inverse dynamics: the v that produces q̈ at (q, q̇)."""
        tau = self.inertia(q) @ np.asarray(qdd, dtype=float) + self._rest(q, qd, disturbance)
        return tau / self.input_gain

    def joint_torque(
        self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike, disturbance=None
    ) -> np.ndarray:
        """τ delivered by the gears to the links: M q̈ + V_m q̇ + F(q̇) + G + τ_d (3.257)."""
        tau = dyn.two_velocity(self.robot, q, qd, qd, qdd)
        return tau if disturbance is None else tau + disturbance

    # --- independent-joint view (3.264)–(3.265), corrected -----------------------------------
    def independent_joint_coefficients(
        self, q: ArrayLike
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(a, b, k) of  a_i q̈_i + b_i q̇_i + r_i F_Mi + r_i² d_i = k_i v_i  (motor-side row i).

        This is row i of the divided form times r_i² (3.264), corrected (notes T3.17):
        a_i = J_Mi + r_i² m_ii(q), b_i = B_Mi + K_Mi K_bi, k_i = r_i K_Mi, and the coupling,
        Coriolis, gravity and link friction enter only through r_i² d_i (see
        :meth:`coupling_disturbance`). The printed (3.264) puts r_i² on J_M, double-counts
        friction and calls V_jki a friction tensor.
        """
        r = 1.0 / self.gear
        m_ii = np.diag(dyn.inertia(self.robot, q))
        a = self.robot.motor_inertia + r**2 * m_ii
        b = self.motors.damping + self.motors.back_emf_damping
        return a, b, r * self.motors.motor_gain

    def coupling_disturbance(
        self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike, disturbance=None
    ) -> np.ndarray:
        """d_i = Σ_{j≠i} m_ij q̈_j + (V_m q̇)_i + g_i + f_i(q̇_i) + τ_d,i (3.265)."""
        qdd = np.asarray(qdd, dtype=float)
        M = dyn.inertia(self.robot, q)
        return self.joint_torque(q, qd, qdd, disturbance) - np.diag(M) * qdd
