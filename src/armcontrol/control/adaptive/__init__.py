"""Adaptive controllers of book chapter 6: the controller estimates the arm's parameters.

Every law runs on any arm through the general regressor and a :class:`LinearParametrisation`
(φ = φ₀ + Bθ, the estimated θ inside the 13 parameters per link): Craig's adaptive computed
torque (table 6.1) with projection, Slotine–Li (table 6.2) and its robust modifications
(K_d sgn(r) / boundary layer, switching σ-modification, projection), the passivity-based class
(table 6.3, PID-type and Landau PI variants), persistency-of-excitation tools (§6.5), torque
filtering and least squares (§6.6) and the composite law (table 6.4), corrected as the notes
derive.
"""

from .adaptive_computed_torque import (
    AdaptiveComputedTorque,
    MeasurementWithAcceleration,
    error_system,
)
from .composite import CompositeAdaptive
from .least_squares import Identification, LeastSquares, identify
from .parametrisation import LinearParametrisation
from .passivity_based import PassivityBasedAdaptive
from .persistency_of_excitation import (
    ExcitationReport,
    cumulative_excitation,
    desired_regressor,
    excitation_integral,
    logged_regressor,
    reference_excitation,
    window_excitation,
)
from .projection import BoxProjection
from .robust_term import SwitchingTerm
from .sigma_modification import SwitchingSigma
from .slotine_li import ModifiedSlotineLi, SlotineLi, lyapunov_history, slotine_li_lyapunov
from .torque_filtering import TorqueFilter, first_order_hold_filter

__all__ = [
    "LinearParametrisation",
    "AdaptiveComputedTorque",
    "MeasurementWithAcceleration",
    "error_system",
    "SlotineLi",
    "ModifiedSlotineLi",
    "slotine_li_lyapunov",
    "lyapunov_history",
    "PassivityBasedAdaptive",
    "SwitchingTerm",
    "SwitchingSigma",
    "BoxProjection",
    "ExcitationReport",
    "cumulative_excitation",
    "desired_regressor",
    "excitation_integral",
    "logged_regressor",
    "reference_excitation",
    "window_excitation",
    "TorqueFilter",
    "first_order_hold_filter",
    "LeastSquares",
    "Identification",
    "identify",
    "CompositeAdaptive",
]
