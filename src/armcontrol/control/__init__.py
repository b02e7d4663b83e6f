"""Controllers, one family per module, mirroring the book's chapters."""

from .anti_windup import AntiWindupPID
from .base import Controller, Measurement, Reference
from .cartesian_computed_torque import CartesianComputedTorque
from .classical_joint import ClassicalJointPD, ClassicalJointPID, require_stable_ki, routh_ki_limit
from .computed_torque import ComputedTorquePD
from .computed_torque_like import ComputedTorqueLike
from .computed_torque_pid import ComputedTorquePID
from .discretisation import DigitalLTIController, StateSpace, discretise, pd_lead
from .gain_design import (
    LQOuterLoop,
    discrete_error_system,
    error_system_hinf_norms,
    error_transfer_functions,
    hinf_norm,
    lq_diagonal_gains,
    lq_outer_loop,
    natural_frequency_gains,
    sampling_period_bound,
)
from .law import Law, LawError, Measured, pack
from .law_controller import LawController
from .pd import PD
from .pd_gravity import PDGravity

__all__ = [
    "Controller",
    "Law",
    "LawController",
    "LawError",
    "Measured",
    "pack",
    "Measurement",
    "Reference",
    "PD",
    "ComputedTorquePD",
    "ComputedTorquePID",
    "PDGravity",
    "ClassicalJointPD",
    "ClassicalJointPID",
    "routh_ki_limit",
    "require_stable_ki",
    "LQOuterLoop",
    "lq_outer_loop",
    "lq_diagonal_gains",
    "natural_frequency_gains",
    "AntiWindupPID",
    "StateSpace",
    "discretise",
    "pd_lead",
    "DigitalLTIController",
    "CartesianComputedTorque",
    "ComputedTorqueLike",
    "sampling_period_bound",
    "discrete_error_system",
    "error_transfer_functions",
    "hinf_norm",
    "error_system_hinf_norms",
]
