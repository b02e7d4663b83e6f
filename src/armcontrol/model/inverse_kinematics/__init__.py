"""Inverse kinematics: closed forms, damped least squares, Cartesian-path conversion.

- :func:`two_link_ik`, :class:`TwoLinkPlanarIK`: planar RR closed form, ex. 4.2-1 (4.2)–(4.6).
- :func:`damped_least_squares_ik`: numerical IK for any arm, position-only or full pose.
- :func:`cartesian_to_joint`: q, q̇ = J⁻¹ṗ, q̈ = J⁻¹(p̈ − J̇q̇) along a sampled Cartesian path.
- :func:`triple_step_ik`, :func:`triple_step_ik_solutions`: closed form, arm of Yu et al. 2020.
"""

from .cartesian_path import JointPath, cartesian_to_joint
from .damped_least_squares import IKResult, damped_least_squares_ik, pose_error, task_rows
from .triple_step import triple_step_ik, triple_step_ik_solutions
from .two_link import ELBOWS, TwoLinkPlanarIK, two_link_ik

__all__ = [
    "ELBOWS",
    "TwoLinkPlanarIK",
    "two_link_ik",
    "IKResult",
    "damped_least_squares_ik",
    "pose_error",
    "task_rows",
    "JointPath",
    "cartesian_to_joint",
    "triple_step_ik",
    "triple_step_ik_solutions",
]
