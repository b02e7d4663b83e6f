"""Actuator models of book §3.6: DC motors, gears, arm + motors, third-order and elastic joints.

Gear convention (all models): ``Link.gear_ratio`` is N = motor turns per joint turn, the book's
R = N⁻¹ of q = R q_M (3.260), and the motor feels R τ (the printed (3.258)/(3.262) are
inconsistent with (3.260); see :mod:`.gear` and notes T3.17).

* :class:`DCMotors` — electrical and rotor-friction parameters, (3.258), (3.259), (3.266).
* :class:`ArmWithMotors` — inductance neglected, x = [q, q̇], divided form
  (M + R⁻²J_M)q̈ + … = R⁻¹K_M v (corrected (3.262)); independent-joint view (3.264)–(3.265).
* :class:`ThirdOrderArmWithMotors` — with inductance, x = [q, q̇, I] (3.266)–(3.270), corrected.
* :class:`FlexibleJointArm` — elastic joints, x = [q, q_M, q̇, q̇_M] (3.271)–(3.273), sign corrected.
* :class:`MotorWithFlexibleShaft` — ex. 3.6-1, 5-state model and its rigid reduction.
"""

from .arm_with_motors import ArmWithMotors
from .dc_motor import DCMotors
from .flexible_joint import FlexibleJointArm
from .gear import gear_ratios, joint_coordinates, motor_coordinates, reflected_inertia
from .motor_shaft_example import FLEXIBLE_STATES, RIGID_STATES, MotorWithFlexibleShaft
from .third_order_arm import ThirdOrderArmWithMotors

__all__ = [
    "DCMotors",
    "ArmWithMotors",
    "ThirdOrderArmWithMotors",
    "FlexibleJointArm",
    "MotorWithFlexibleShaft",
    "FLEXIBLE_STATES",
    "RIGID_STATES",
    "gear_ratios",
    "motor_coordinates",
    "joint_coordinates",
    "reflected_inertia",
]
