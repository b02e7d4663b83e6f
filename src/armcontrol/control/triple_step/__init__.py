"""The triple-step controller of Yu et al. (2020) and its error dynamics."""

from ...lazy import lazy_exports

#: name → the module that defines it (loaded on first use, see armcontrol.lazy)
_LAZY = {
    "AffineForm": ".affine_form",
    "RigidArmForm": ".affine_form",
    "TripleStep": ".controller",
    "TripleStepParts": ".controller",
    "PAPER_GAINS": ".controller",
    "pid_gains": ".error_dynamics",
    "error_system_matrix": ".error_dynamics",
    "characteristic_polynomial": ".error_dynamics",
    "error_poles": ".error_dynamics",
    "analytic_error": ".error_dynamics",
    "settling_time_estimate": ".error_dynamics",
}
__getattr__, __dir__ = lazy_exports(__name__, _LAZY)
__all__ = list(_LAZY)
