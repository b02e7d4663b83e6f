"""The rigid gear between motor i and joint i, and the gear convention used by §3.6.

The library stores ``Link.gear_ratio`` as N_i = motor turns per joint turn, so

    q_M = N q,        τ_joint = N τ_motor,        J_reflected = N² J_M,

with N = diag{N_i}. The book writes q = R q_M (3.260) with R = diag{r_i}, r_i < 1, i.e.
**R = N⁻¹**. Power through an ideal gear is conserved (τ_jointᵀ q̇ = τ_motorᵀ q̇_M), so the
motor feels the joint torque τ as R τ = N⁻¹ τ. The printed motor equation (3.258) has τ
unscaled, which is inconsistent with (3.260) (notes T3.17); every model in this package uses
the physically consistent form J_M q̈_M + B_M q̇_M + F_M + R τ = K_M v.

A prismatic joint has r_i in m/rad (N_i in rad/m); nothing below depends on the joint type.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from ..robot import Robot


def gear_ratios(robot: Robot) -> np.ndarray:
    """N = (N_1, …, N_n), motor turns per joint turn (the book's r_i = 1/N_i)."""
    return np.asarray(robot.gear_ratio, dtype=float)


def motor_coordinates(robot: Robot, q: ArrayLike) -> np.ndarray:
    """q_M = N q = R⁻¹ q (3.260); also maps joint velocities to motor velocities."""
    return gear_ratios(robot) * np.asarray(q, dtype=float)


def joint_coordinates(robot: Robot, q_motor) -> np.ndarray:
    """q = R q_M = N⁻¹ q_M (3.260)."""
    return np.asarray(q_motor, dtype=float) / gear_ratios(robot)


def reflected_inertia(robot: Robot) -> np.ndarray:
    """Diagonal of R⁻² J_M = N² J_M: the rotor inertias seen at the joints (kg m² or kg).

    Do not also put the rotor into ``Link.armature``, or it is counted twice.
    """
    return gear_ratios(robot) ** 2 * np.asarray(robot.motor_inertia, dtype=float)
