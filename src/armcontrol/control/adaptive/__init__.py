"""Adaptive controllers of book chapter 6: the controller estimates the arm's parameters.

Every law runs on any arm through the general regressor and a :class:`LinearParametrisation`
(φ = φ₀ + Bθ, the estimated θ inside the 13 parameters per link): Craig's adaptive computed
torque (table 6.1) with projection, Slotine–Li (table 6.2) and its robust modifications
(K_d sgn(r) / boundary layer, switching σ-modification, projection), the passivity-based class
(table 6.3, PID-type and Landau PI variants), persistency-of-excitation tools (§6.5), torque
filtering and least squares (§6.6) and the composite law (table 6.4), corrected as the notes
derive.

The package exports the controllers, their building blocks and the design tools
(``window_excitation``, ``reference_excitation``, ``identify``); the Lyapunov functions, error
systems and the regressor helpers behind them stay in their modules.
"""

from ...lazy import lazy_exports

#: name → the module that defines it (loaded on first use, see armcontrol.lazy)
_LAZY = {
    "LinearParametrisation": ".parametrisation",
    "AdaptiveComputedTorque": ".adaptive_computed_torque",
    "MeasurementWithAcceleration": ".adaptive_computed_torque",
    "SlotineLi": ".slotine_li",
    "ModifiedSlotineLi": ".slotine_li",
    "PassivityBasedAdaptive": ".passivity_based",
    "SwitchingTerm": ".robust_term",
    "SwitchingSigma": ".sigma_modification",
    "BoxProjection": ".projection",
    "reference_excitation": ".persistency_of_excitation",
    "window_excitation": ".persistency_of_excitation",
    "TorqueFilter": ".torque_filtering",
    "LeastSquares": ".least_squares",
    "identify": ".least_squares",
    "CompositeAdaptive": ".composite",
}
__getattr__, __dir__ = lazy_exports(__name__, _LAZY)
__all__ = list(_LAZY)
