"""Plants: what a controller drives (the Plant protocol and its implementations).

* :class:`RigidArm` — M q̈ + V_m q̇ + G + F + τ_d = u (torques).
* :class:`MotorDrivenArm` — the arm with DC motors, inductance neglected (§3.6.1; voltages).
* :class:`ElectricallyDrivenArm` — with inductance, x = [q, q̇, I] (§3.6.2, the RLED arm).
* :class:`ElasticJointArm` — flexible joints, x = [q, q_M, q̇, q̇_M] (§3.6.3, the RLFJ arm).

A plant of one's own brings its compiled kernels in a :class:`PlantKernels`, usually with
:func:`rk4_advance` as its step; the pure-Python RK4 the tests compare with is ``base.rk4_python``.
"""

from .base import Plant, PlantKernels, PythonPlant, as_plant, rk4_advance
from .elastic_joint_arm import ElasticJointArm
from .electrically_driven_arm import ElectricallyDrivenArm
from .motor_driven_arm import MotorDrivenArm
from .rigid_arm import RigidArm

__all__ = [
    "ElasticJointArm",
    "ElectricallyDrivenArm",
    "MotorDrivenArm",
    "Plant",
    "PlantKernels",
    "PythonPlant",
    "RigidArm",
    "as_plant",
    "rk4_advance",
]

from ...lazy import lazy_exports  # noqa: E402

#: the contact plants of chapter 9, loaded on first use (see armcontrol.lazy):
#: ArmInContact — M q̈ + N + τ_d + J_pᵀf = u against environments (compliant contact);
#: ConstrainedArm — the tool held exactly on surfaces, M q̈ + N + τ_d + Aᵀλ = u.
_LAZY = {
    "ArmInContact": ".arm_in_contact",
    "ContactLog": ".arm_in_contact",
    "ConstrainedArm": ".constrained_arm",
}
__getattr__, __dir__ = lazy_exports(__name__, _LAZY)
__all__ += list(_LAZY)
