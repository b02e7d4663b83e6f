"""Actuator compensation (book §7.4): corrective (backstepping) controllers at the motor input.

* :class:`RLEDCorrective` — rigid links, electrically driven (dc motors with inductance,
  table 7.4.1): a computed-torque desired current I_d, the current error η = I_d − I driven to
  zero by the voltage law; plant :class:`~armcontrol.sim.plants.ElectricallyDrivenArm`.
* :class:`RLFJCorrective` — rigid links, flexible joints (Spong 1987, table 7.4.2): a
  computed-torque desired spring torque u_L, the torque error η = u_L − τ_s and η̇ driven to
  zero; plant :class:`~armcontrol.sim.plants.ElasticJointArm`.
* :func:`torque_derivatives` / :func:`rnea_taylor` — exact time derivatives of the rigid-arm
  inverse dynamics along a motion (Newton–Euler in Taylor arithmetic), which both laws need.
* :mod:`.lyapunov` — the Lyapunov functions and gain conditions of the proofs, corrected.
"""

from ...lazy import lazy_exports

#: name → the module that defines it (loaded on first use, see armcontrol.lazy)
_LAZY = {
    "RLEDCorrective": ".rled",
    "RLFJCorrective": ".rlfj",
    "rnea_taylor": ".taylor_dynamics",
    "torque_derivatives": ".taylor_dynamics",
    "link_lyapunov_matrices": ".lyapunov",
    "rled_lyapunov": ".lyapunov",
    "rlfj_lyapunov": ".lyapunov",
    "rled_gain_condition": ".lyapunov",
    "rlfj_gain_condition": ".lyapunov",
}
__getattr__, __dir__ = lazy_exports(__name__, _LAZY)
__all__ = list(_LAZY)
