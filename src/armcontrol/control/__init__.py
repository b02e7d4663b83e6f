"""Controllers, one family per module, mirroring the book's chapters.

The package exports the controllers, the law interface (``Law``, ``pack``, ``Measured``) and
the design functions that choose gains and sample periods; analysis helpers (the sampled error
system, the error transfer functions and their H∞ norms, stability checks) stay in their modules
(:mod:`.gain_design`, :mod:`.classical_joint`).
"""

from ..lazy import lazy_exports

#: name → the module that defines it (loaded on first use, see armcontrol.lazy)
_LAZY = {
    "Controller": ".base",
    "Law": ".law",
    "LawController": ".law_controller",
    "LawError": ".law",
    "Measured": ".law",
    "pack": ".law",
    "Measurement": ".base",
    "Reference": ".base",
    "PD": ".pd",
    "ComputedTorquePD": ".computed_torque",
    "ComputedTorquePID": ".computed_torque_pid",
    "PDGravity": ".pd_gravity",
    "ClassicalJointPD": ".classical_joint",
    "ClassicalJointPID": ".classical_joint",
    "routh_ki_limit": ".classical_joint",
    "lq_outer_loop": ".gain_design",
    "lq_diagonal_gains": ".gain_design",
    "natural_frequency_gains": ".gain_design",
    "AntiWindupPID": ".anti_windup",
    "StateSpace": ".discretisation",
    "discretise": ".discretisation",
    "pd_lead": ".discretisation",
    "DigitalLTIController": ".discretisation",
    "CartesianComputedTorque": ".cartesian_computed_torque",
    "ComputedTorqueLike": ".computed_torque_like",
    "sampling_period_bound": ".gain_design",
}
__getattr__, __dir__ = lazy_exports(__name__, _LAZY)
__all__ = list(_LAZY)
