"""The actuator-compensation laws of §7.4: the RLED and RLFJ corrective controllers.

Each runs on the two-link arm with the drives of its worked example (problems 7.4-2 and 7.4-4:
"both motors as in ex. 7.4-1 / both joints like ex. 7.4-2"), the plant carrying the 0.3 kg
payload and the disturbance the controllers do not know; and a geared variant with real dc
motor constants and rotor Coulomb friction (the sgn branches of both laws). The plant inputs
are volts: the default saturation of 400 / 200 V does not bind.
"""

from __future__ import annotations

from armcontrol.control.actuator import RLEDCorrective, RLFJCorrective
from armcontrol.control.actuator.link_law import RLEDLinkLaw, RLFJLinkLaw, _Corrective
from armcontrol.model.actuators import DCMotors, FlexibleJointArm, ThirdOrderArmWithMotors
from armcontrol.model.arms.two_link import two_link_planar
from armcontrol.sim.plants import ElasticJointArm, ElectricallyDrivenArm

from .example import Example, disturbance

#: The two-link arm with the rotor of ex. 7.4-1 / 7.4-2 (J = 0.2 kg·m², gear 1), f_d = 3.
BOOK_ARM = two_link_planar(motor_inertia=0.2, gear_ratio=1.0, v1=3.0, v2=3.0)
#: Geared drives: rotor 2e-3 kg·m² through gear 10 (reflected 0.2 kg·m²).
GEARED_ARM = two_link_planar(motor_inertia=2e-3, gear_ratio=10.0, v1=1.0, v2=1.0)
#: The dc motor of ex. 7.4-1 (K_T = 2, k_b = 0.3, R = 5 Ω, L_a = 0.1 H).
BOOK_MOTOR = DCMotors(torque_constant=2.0, back_emf=0.3, resistance=5.0, inductance=0.1)
#: A small servo motor (the PUMA-like constants of tests/sim/plants), rotor friction included.
SERVO = dict(torque_constant=0.26, back_emf=0.26, resistance=1.6, damping=2e-4, coulomb=0.01)
#: The torque-input motor of ex. 7.4-2 (K_M = 1 N·m/V, B = 5 N·m·s).
TORQUE_MOTOR = DCMotors(torque_constant=1.0, back_emf=0.0, resistance=1.0, damping=5.0)


#: The corrective laws around any library law u_L (control/actuator/link_law.py) take u̇_L (and
#: ü_L) by central differences of u_L's own Python methods along the motion the model predicts:
#: a Python computation by construction (the README's "What runs in Python").
NOT_COMPILED = {
    RLEDLinkLaw: "u̇_L by central differences of the link law's Python methods",
    RLFJLinkLaw: "u̇_L, ü_L by central differences of the link law's Python methods",
    _Corrective: "the private base of RLEDLinkLaw and RLFJLinkLaw",
}


def _rled(arm, motors):
    return ThirdOrderArmWithMotors(arm, motors)


def _rlfj(arm, motors):
    return FlexibleJointArm(arm, motors, stiffness=100.0)


def _servo(inductance=0.0):
    return DCMotors(**SERVO, inductance=inductance)


EXAMPLES = [
    Example(
        "RLEDCorrective (two-link, motors of ex. 7.4-1)",
        lambda: RLEDCorrective.create(_rled(BOOK_ARM, BOOK_MOTOR), 25.0, 10.0, 20.0),
        plant=lambda: ElectricallyDrivenArm(
            _rled(BOOK_ARM.with_payload(0.3), BOOK_MOTOR), disturbance=disturbance
        ),
    ),
    Example(
        "RLEDCorrective (geared servo motors, rotor Coulomb friction)",
        lambda: RLEDCorrective.create(_rled(GEARED_ARM, _servo(0.02)), 25.0, 10.0, 30.0),
        plant=lambda: ElectricallyDrivenArm(
            _rled(GEARED_ARM.with_payload(0.3), _servo(0.02)), disturbance=disturbance
        ),
    ),
    Example(
        "RLFJCorrective (two-link, joints of ex. 7.4-2, K = 100)",
        lambda: RLFJCorrective.create(_rlfj(BOOK_ARM, TORQUE_MOTOR), 25.0, 10.0, 100.0, 20.0),
        plant=lambda: ElasticJointArm(
            _rlfj(BOOK_ARM.with_payload(0.3), TORQUE_MOTOR), disturbance=disturbance
        ),
    ),
    Example(
        "RLFJCorrective (geared servo motors, rotor Coulomb friction)",
        lambda: RLFJCorrective.create(_rlfj(GEARED_ARM, _servo()), 25.0, 10.0, 100.0, 20.0),
        plant=lambda: ElasticJointArm(
            _rlfj(GEARED_ARM.with_payload(0.3), _servo()), disturbance=disturbance
        ),
    ),
]
