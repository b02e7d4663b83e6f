"""Robust controllers of book chapter 5: the model is wrong, the controller is designed to cope.

One family per module: static feedback linearisation with Lyapunov and input–output designs
(thms 5.2-1, 5.2-2), dynamic compensators from a Youla/Bezout factorisation (thms 5.2-3 to 5.2-5),
the direct passive controller (thm 5.3-1), sliding-mode controllers (Young, Slotine thm 5.3-2,
Chen thm 5.3-3) with sign / saturation / tanh switching, the saturation-type controllers of Spong
(thm 5.3-4) and Dawson (thm 5.3-5) with bounding functions computed from the robot, the decoupled
design and the virtual robot (§5.4). Sign convention: e = q_d − q, s = ė + Λe, +K sw(s).

The package exports the controllers, what they are built from (nominal models, switching
functions, bounding functions, transfer functions, the task map) and the design functions that
choose their parameters. The analysis helpers the tests and examples use (Bezout residuals,
closed-loop characteristic polynomials, the theorems' conditions, Lyapunov functions) stay in
their modules; the book's misprinted compensators are in
:mod:`armcontrol.examples.chapter5_misprints`.
"""

from ...lazy import lazy_exports

#: name → the module that defines it (loaded on first use, see armcontrol.lazy)
_LAZY = {
    # controllers
    "AdaptiveRobust": ".adaptive_robust",
    "ChenSlidingMode": ".sliding_mode",
    "DawsonSaturation": ".saturation_type",
    "DecoupledPD": ".decoupled",
    "LinearCompensator": ".dynamic_compensator",
    "PassiveController": ".passive",
    "RobustFeedbackLinearisation": ".feedback_linearisation",
    "SlotineSlidingMode": ".sliding_mode",
    "SpongSaturation": ".saturation_type",
    "TwoDegreeOfFreedom": ".dynamic_compensator",
    "VirtualRobot": ".virtual_robot",
    "YoungSetPointVSS": ".sliding_mode",
    # what the controllers are built from
    "BoundingFunction": ".bounds",
    "ConstantInertiaNominal": ".nominal_model",
    "NominalModel": ".nominal_model",
    "Rational": ".dynamic_compensator",
    "ReferenceBounds": ".bounds",
    "RobotNominal": ".nominal_model",
    "Saturation": ".switching",
    "Sign": ".switching",
    "Switching": ".switching",
    "Tanh": ".switching",
    "TaskMap": ".virtual_robot",
    "desired_velocity_term": ".passive",
    "nominal_model": ".nominal_model",
    "switching": ".switching",
    # design functions
    "best_scalar_inertia": ".feedback_linearisation",
    "bezout_family": ".dynamic_compensator",
    "critically_damped_l1_gains": ".feedback_linearisation",
    "dawson_bounding_function": ".bounds",
    "design_switching_gain": ".sliding_mode",
    "elementwise_bounds": ".bounds",
    "inertia_eigenvalue_bounds": ".bounds",
    "integral_action_parameter": ".dynamic_compensator",
    "model_norm_bounds": ".bounds",
    "perturbation_bounds": ".feedback_linearisation",
    "spong_bounding_function": ".bounds",
    "sugie_pid": ".dynamic_compensator",
    "sugie_prefilter": ".dynamic_compensator",
    "youla_controller": ".dynamic_compensator",
}
__getattr__, __dir__ = lazy_exports(__name__, _LAZY)
__all__ = list(_LAZY)
