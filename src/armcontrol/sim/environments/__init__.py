"""Environments as parts of the plant (book ch. 9): what the arm's tool touches.

:class:`CompliantSurface` (a stiff surface that pushes back only in contact: K_e δ along its
normal, optional damping, Coulomb friction along it), :class:`ViscousMedium` (a resistive
environment), :class:`ImplicitSurface` (a surface given by Python functions φ, ∇φ), the incline
and the ellipse of ex. 9.2-1 / 9.2-2; the plants that carry them are
:class:`~armcontrol.sim.plants.ArmInContact` (compliant contact) and
:class:`~armcontrol.sim.plants.ConstrainedArm` (the arm held exactly on a surface, §9.5).
:mod:`.mujoco_scene` builds the same arm and surfaces as a MuJoCo scene and runs a controller
against MuJoCo's contact (an independent physics engine); :mod:`.figures` plots contact runs.
"""

from ...lazy import lazy_exports

#: name → the module that defines it (loaded on first use, see armcontrol.lazy)
_LAZY = {
    "CompliantSurface": ".contact",
    "ViscousMedium": ".contact",
    "ImplicitSurface": ".contact",
    "inclined_plane": ".contact",
    "elliptical_surface": ".contact",
    "environment_force": ".contact",
    "MujocoScene": ".mujoco_scene",
    "mujoco_scene": ".mujoco_scene",
    "simulate_mujoco": ".mujoco_scene",
    "contact_figure": ".figures",
}
__getattr__, __dir__ = lazy_exports(__name__, _LAZY)
__all__ = list(_LAZY)
