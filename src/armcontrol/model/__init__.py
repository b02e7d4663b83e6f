"""Robot models: description, kinematics, dynamics, regressors (book ch. 3, app. A and C)."""

from .dynamics import (
    coriolis,
    coriolis_vector,
    forward_dynamics,
    forward_dynamics_crba,
    friction,
    gravity,
    inertia,
    inverse_dynamics,
    kinetic_energy,
    potential_energy,
    total_energy,
    two_velocity,
)
from .kinematics import fkine, jacobian, jacobian_dot, jacobian_dot_qd, link_frames, manipulability
from .link import Link, ModelError
from .regressor import (
    base_parameters,
    parameter_names,
    parameters,
    regressor,
    regressor_desired,
    robot_from_parameters,
)
from .robot import Robot

__all__ = [
    "Link",
    "ModelError",
    "Robot",
    "inertia",
    "coriolis",
    "coriolis_vector",
    "gravity",
    "friction",
    "two_velocity",
    "inverse_dynamics",
    "forward_dynamics",
    "forward_dynamics_crba",
    "kinetic_energy",
    "potential_energy",
    "total_energy",
    "fkine",
    "jacobian",
    "jacobian_dot",
    "jacobian_dot_qd",
    "link_frames",
    "manipulability",
    "regressor",
    "regressor_desired",
    "parameters",
    "parameter_names",
    "robot_from_parameters",
    "base_parameters",
]
