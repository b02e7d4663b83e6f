"""The triple-step controller of Yu et al. (2020) and its error dynamics."""

from .affine_form import AffineForm, RigidArmForm
from .controller import PAPER_GAINS, TripleStep, TripleStepParts
from .error_dynamics import (
    analytic_error,
    characteristic_polynomial,
    error_poles,
    error_system_matrix,
    pid_gains,
    settling_time_estimate,
)

__all__ = [
    "AffineForm",
    "RigidArmForm",
    "TripleStep",
    "TripleStepParts",
    "PAPER_GAINS",
    "pid_gains",
    "error_system_matrix",
    "characteristic_polynomial",
    "error_poles",
    "analytic_error",
    "settling_time_estimate",
]
