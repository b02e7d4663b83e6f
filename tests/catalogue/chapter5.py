"""Chapter 5 (robust control): feedback linearisation (Lyapunov and input–output designs), the
dynamic compensators (Youla/Bezout, Sugie 2-DOF), the passive controller, the sliding-mode laws
(Slotine, Chen, Young) with each switching function, the saturation-type laws (Spong, Dawson),
the decoupled design and the virtual robot."""

from __future__ import annotations

import numpy as np

from armcontrol.control.robust import (
    ChenSlidingMode,
    ConstantInertiaNominal,
    DawsonSaturation,
    DecoupledPD,
    LinearCompensator,
    PassiveController,
    RobustFeedbackLinearisation,
    SlotineSlidingMode,
    SpongSaturation,
    TaskMap,
    TwoDegreeOfFreedom,
    VirtualRobot,
    YoungSetPointVSS,
    bezout_family,
    desired_velocity_term,
    elementwise_bounds,
    integral_action_parameter,
    sugie_pid,
)
from armcontrol.control.robust.bounds import BoundingFunction
from armcontrol.model.arms.cartesian_pp import cartesian_pp
from armcontrol.sim import RigidArm
from armcontrol.trajectory import Sinusoid

from .example import TWO_LINK, Example, disturbance

_M6 = ConstantInertiaNominal.create(6.0, n=2)  # the examples' crude M̂ = 6I (5.140)
_FAMILY = bezout_family(10.0, 5.0)
_NOMINAL_ARM = TWO_LINK.replace_link(1, mass=TWO_LINK.links[1].mass * 1.2)


def _chen_bounds():
    """Element-wise bounds (5.118) of the two-link arm against a 20 % heavier link 2 model."""
    return elementwise_bounds(TWO_LINK, _NOMINAL_ARM, disturbance=0.5, samples=256)


def _cartesian_plant():
    return RigidArm(cartesian_pp(m1=2.0, m2=1.0), disturbance=disturbance)


_PP_REFERENCE = Sinusoid.create([0.2, 0.1], amplitude=0.1, period=2.0)
_SWITCHING = (("sign", {}), ("saturation", {"width": 0.05}), ("tanh", {"gain": 20.0}))

EXAMPLES = [
    Example(
        "RobustFeedbackLinearisation (Robot nominal)",
        lambda: RobustFeedbackLinearisation.create(_NOMINAL_ARM, 100.0, 20.0),
    ),
    Example(
        "RobustFeedbackLinearisation (Lyapunov design, M̂ = 6I)",
        lambda: RobustFeedbackLinearisation.lyapunov_design(6.0, 5.0, n=2),
    ),
    Example(
        "RobustFeedbackLinearisation (input-output design)",
        lambda: RobustFeedbackLinearisation.input_output_design(_NOMINAL_ARM, [64.0, 49.0]),
    ),
    Example(
        "LinearCompensator (Bezout central controller)",
        lambda: LinearCompensator.create(_NOMINAL_ARM, _FAMILY.controller()),
    ),
    Example(
        "LinearCompensator (integral action)",
        lambda: LinearCompensator.create(
            _M6, _FAMILY.controller(integral_action_parameter(_FAMILY))
        ),
    ),
    Example(
        "TwoDegreeOfFreedom (Sugie PID)",
        lambda: TwoDegreeOfFreedom.create(
            _NOMINAL_ARM, 8.0, 1.0, sugie_pid(12.0, 10.0, 10.0), prefilter_at_reference=True
        ),
    ),
    Example(
        "PassiveController (u2 = 0)", lambda: PassiveController.from_filter(TWO_LINK, 5.0, 20.0)
    ),
    Example(
        "PassiveController (u2 = q̇_d)",
        lambda: PassiveController.from_filter(TWO_LINK, 5.0, 20.0, desired_velocity_term),
    ),
    *[
        Example(
            f"SlotineSlidingMode ({name})",
            lambda name=name, kw=kw: SlotineSlidingMode.create(
                _NOMINAL_ARM, 5.0, [20.0, 10.0], name, **kw
            ),
        )
        for name, kw in _SWITCHING
    ],
    Example(
        "SlotineSlidingMode (saturation, M̂ = 6I)",
        lambda: SlotineSlidingMode.create(_M6, 5.0, 40.0, "saturation", width=0.05),
    ),
    Example(
        "ChenSlidingMode (element-wise bounds, saturation)",
        lambda: ChenSlidingMode.create(
            _NOMINAL_ARM, 5.0, 2.0, "saturation", width=0.05, bounds=_chen_bounds()
        ),
    ),
    Example(
        "ChenSlidingMode (constant gain, tanh)",
        lambda: ChenSlidingMode.create(_NOMINAL_ARM, 5.0, 20.0, "tanh", gain=20.0),
    ),
    *[
        Example(
            f"YoungSetPointVSS ({name})",
            lambda name=name, kw=kw: YoungSetPointVSS.create(
                [80.0, 30.0], [-40.0, -20.0], 5.0, name, **kw
            ),
        )
        for name, kw in _SWITCHING
    ],
    Example(
        "SpongSaturation (ε > 0)",
        lambda: SpongSaturation.create(_NOMINAL_ARM, 100.0, 20.0, BoundingFunction(2.0, 1.0), 0.05),
    ),
    Example(
        "SpongSaturation (ε = 0, M̂ = 6I)",
        lambda: SpongSaturation.create(_M6, 100.0, 20.0, BoundingFunction(5.0, 2.0, 0.5, 0.3), 0.0),
    ),
    Example(
        "DawsonSaturation",
        lambda: DawsonSaturation.create(
            _NOMINAL_ARM, 5.0, 50.0, 20.0, BoundingFunction(2.0, 1.0, 0.5), 0.05
        ),
    ),
    Example(
        "DecoupledPD (Cartesian PP arm)",
        lambda: DecoupledPD.natural_frequency(cartesian_pp(m1=2.0, m2=1.0), 10.0, 1.0),
        plant=_cartesian_plant,
        reference=_PP_REFERENCE,
        q0=(0.25, 0.05),
    ),  # fmt: skip
    Example(
        "VirtualRobot (task reference from the joint reference)",
        lambda: VirtualRobot.create(
            _NOMINAL_ARM, TWO_LINK, TaskMap.tool_position(TWO_LINK, (0, 1)), 64.0, 16.0
        ),
    ),
    Example(
        "VirtualRobot (M̂ = 3I)",
        lambda: VirtualRobot.create(
            3.0 * np.eye(2), TWO_LINK, TaskMap.tool_position(TWO_LINK, (0, 1)), 64.0, 16.0
        ),
    ),
]
