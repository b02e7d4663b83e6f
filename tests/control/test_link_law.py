"""The §7.4 corrective controllers with a rigid-link law u_L chosen among the library's laws
(control/actuator/link_law.py): the generic form equals the exact computed-torque laws of
tables 7.4.1 / 7.4.2 (corrected), the actuator error decays as the designs say with another
u_L, and the laws whose smoothness the design lacks are refused with the reason."""

from __future__ import annotations

import numpy as np
import pytest

from armcontrol.control import PD, ComputedTorquePD
from armcontrol.control.actuator import RLEDCorrective, RLFJCorrective
from armcontrol.control.actuator.link_law import (
    RLEDLinkLaw,
    RLFJLinkLaw,
    link_law_problem,
    link_side_robot,
)
from armcontrol.control.base import Controller, Measurement
from armcontrol.control.neural import TwoLayerNN
from armcontrol.control.reduced_computation import RepetitiveControl
from armcontrol.control.robust import SlotineSlidingMode
from armcontrol.model.actuators import DCMotors, FlexibleJointArm, ThirdOrderArmWithMotors
from armcontrol.model.arms import get
from armcontrol.trajectory import Sinusoid

REF = Sinusoid.create([0.1, 0.2], 0.5, 2.0)


def arm():
    robot = get("two_link")
    for i in range(robot.n):
        robot = robot.replace_link(i, motor_inertia=0.2, gear_ratio=2.0)
    return robot


def rled_model():
    motors = DCMotors(torque_constant=2.0, back_emf=0.3, resistance=5.0, inductance=0.1,
                      damping=0.01)  # fmt: skip
    return ThirdOrderArmWithMotors(arm(), motors)


def rlfj_model():
    motors = DCMotors(torque_constant=2.0, back_emf=0.3, resistance=5.0, damping=0.01)
    return FlexibleJointArm(arm(), motors, stiffness=100.0)


def computed_torque(model, kp, kv):
    return ComputedTorquePD.create(link_side_robot(model), kp, kv)


@pytest.mark.slow  # compiles the exact law's kernel
def test_with_computed_torque_as_u_l_the_rled_law_is_table_7_4_1():
    """The reference: the exact law (u̇_L by Newton–Euler in Taylor arithmetic); threshold
    1e-9 relative for a central difference of step 1e-5 s (measured ~1e-11)."""
    m = rled_model()
    exact = RLEDCorrective.create(m, 5.0, 6.0, 7.0)
    general = RLEDLinkLaw.create(m, computed_torque(m, 5.0, 6.0), 7.0)
    rng = np.random.default_rng(0)
    for _ in range(5):
        t = rng.uniform(0, 2)
        meas = Measurement(q=rng.normal(size=2), qd=rng.normal(size=2), current=rng.normal(size=2))
        a = exact.torque(t, meas, REF(t, 1), np.zeros(0))
        b = general.torque(t, meas, REF(t, general.reference_order), np.zeros(0))
        assert np.abs(a - b).max() < 1e-9 * np.abs(a).max()


def test_with_computed_torque_as_u_l_the_rlfj_law_is_table_7_4_2():
    """The reference: the exact law; threshold 1e-5 relative for ü_L by a second central
    difference of step 3e-5 s (measured ~1e-7)."""
    m = rlfj_model()
    exact = RLFJCorrective.create(m, 5.0, 6.0, 10.0, 11.0)
    general = RLFJLinkLaw.create(m, computed_torque(m, 5.0, 6.0), 10.0, 11.0)
    rng = np.random.default_rng(5)
    for _ in range(5):
        t = rng.uniform(0, 2)
        meas = Measurement(q=rng.normal(size=2), qd=rng.normal(size=2), extra=rng.normal(size=4))
        a = exact.torque(t, meas, REF(t, 2), np.zeros(0))
        b = general.torque(t, meas, REF(t, general.reference_order), np.zeros(0))
        assert np.abs(a - b).max() < 1e-5 * np.abs(a).max()


def test_a_stateful_u_l_is_differentiated_along_its_own_state():
    """u_L = computed torque with a PID outer loop (state ε, ε̇ = e): u̇_L against a 5-point
    (4th-order) difference, step 1e-3 s, of u_L(t + s, q + q̇s + q̈s²/2, q̇ + q̈s, ε + e s)
    — an independent stencil; threshold 1e-6 relative."""
    from armcontrol.control.computed_torque_pid import ComputedTorquePID

    m = rled_model()
    law = ComputedTorquePID.create(link_side_robot(m), 25.0, 10.0, 40.0)
    c = RLEDLinkLaw.create(m, law, 7.0)
    t0, q, qd, z = 0.4, np.array([0.3, -0.2]), np.array([0.5, 0.1]), np.array([1.0, -0.5])
    meas = Measurement(q=q, qd=qd, current=np.array([1.0, 0.5]))
    qdd = c._acceleration(meas)
    e = REF(t0).q - q  # ε̇ = e

    def u(s):
        return law.torque(t0 + s, Measurement(q=q + qd * s + 0.5 * qdd * s * s, qd=qd + qdd * s),
                          REF(t0 + s), z + e * s)  # fmt: skip

    h = 1e-3
    expected = (u(-2 * h) - 8 * u(-h) + 8 * u(h) - u(2 * h)) / (12 * h)
    got = c.signals(t0, meas, REF(t0, c.reference_order), z)["desired_torque_rate"]
    assert np.abs(got - expected).max() < 1e-6 * np.abs(expected).max()
    assert np.abs(40.0 * e).max() > 1.0  # the state's part K_i ε̇ is not negligible


@pytest.mark.slow
def test_with_a_pd_u_l_the_rled_current_error_decays_as_exp_minus_kep_t():
    """(7.114): η̇ = −K_Ep η whatever u_L is; η(t) = η(0)e^{−K_Ep t} along a run (threshold
    1e-9 η(0) for the O(h²) difference and RK4 at 0.5 ms; measured 1e-12)."""
    from armcontrol.sim import simulate
    from armcontrol.sim.plants import ElectricallyDrivenArm

    m = rled_model()
    kep = 8.0
    c = RLEDLinkLaw.create(m, PD.create(2, 100.0, 20.0), kep)
    res = simulate(ElectricallyDrivenArm(m), c, REF, 0.3, q0=[0.0, 0.0], output_interval=2e-3,
                   substeps=4)  # fmt: skip
    eta = np.array([
        c.signals(t, Measurement(q=x[:2], qd=x[2:4], current=x[4:]),
                  REF(t, c.reference_order), np.zeros(0))["current_error"]
        for t, x in zip(res.t, res.state, strict=True)
    ])  # fmt: skip
    expected = eta[0] * np.exp(-kep * res.t)[:, None]
    assert np.abs(eta[0]).max() > 0.1
    assert np.abs(eta - expected).max() < 1e-9 * np.abs(eta[0]).max()


@pytest.mark.slow
def test_with_a_pd_u_l_the_rlfj_torque_error_obeys_its_second_order_law():
    """η̈ + K_Fv η̇ + K_Fp η = 0 (table 7.4.2, corrected) whatever u_L is: with K_Fp = 100,
    K_Fv = 20 (a double root −10), η(t) = (η(0) + (η̇(0) + 10η(0))t)e^{−10t} (threshold 1e-8 of
    the initial size for ü_L by differences and RK4 at 0.5 ms; measured 6e-11)."""
    from armcontrol.sim import simulate
    from armcontrol.sim.plants import ElasticJointArm

    m = rlfj_model()
    c = RLFJLinkLaw.create(m, PD.create(2, 100.0, 20.0), 100.0, 20.0)
    res = simulate(ElasticJointArm(m), c, REF, 0.3, q0=[0.0, 0.0], output_interval=2e-3,
                   substeps=4)  # fmt: skip
    sig = [
        c.signals(t, Measurement(q=x[:2], qd=x[4:6], extra=np.r_[x[2:4], x[6:8]]),
                  REF(t, c.reference_order), np.zeros(0))
        for t, x in zip(res.t, res.state, strict=True)
    ]  # fmt: skip
    eta = np.array([s["torque_error"] for s in sig])
    e0, e1 = eta[0], sig[0]["torque_error_rate"]
    t = res.t[:, None]
    expected = (e0 + (e1 + 10.0 * e0) * t) * np.exp(-10.0 * t)
    scale = max(np.abs(e0).max(), np.abs(e1).max() / 10.0)
    assert scale > 0.1
    assert np.abs(eta - expected).max() < 1e-8 * scale


class _UserLaw(Controller):
    def torque(self, t, measurement, reference, state):
        return np.zeros(2)


@pytest.mark.parametrize(
    "law, order, words",
    [
        (lambda: SlotineSlidingMode.create(get("two_link"), 5.0, 2.0, "sign"), 1,
         "sgn(s) is discontinuous"),
        (lambda: SlotineSlidingMode.create(get("two_link"), 5.0, 2.0, "saturation", width=0.1),
         2, "kinks at |s| = φ"),
        (lambda: RepetitiveControl.create(2, 1.0, 0.01, 20.0, 100.0, 1.0, 10.0), 1,
         "not a continuous-time law"),
        (lambda: _UserLaw(), 1, "not one of the library laws"),
        (lambda: TwoLayerNN.create(2, 4, 5.0, 20.0, 50.0, 50.0, 0.05, 0.1, 10.0), 2,
         "κ‖r‖Ŵ is not differentiable at r = 0"),
    ],
)  # fmt: skip
def test_laws_the_design_cannot_differentiate_are_refused_with_the_reason(law, order, words):
    law = law()
    why = link_law_problem(law, order)
    assert why is not None and words in why
    build = RLEDLinkLaw.create if order == 1 else RLFJLinkLaw.create
    model = rled_model() if order == 1 else rlfj_model()
    gains = (5.0,) if order == 1 else (5.0, 5.0)
    with pytest.raises(ValueError, match="link_law: "):
        build(model, law, *gains)


def test_admissible_laws_pass_with_their_order():
    robot = get("two_link")
    assert link_law_problem(PD.create(2, 1.0, 1.0), 2) is None
    assert (
        link_law_problem(SlotineSlidingMode.create(robot, 5.0, 2.0, "tanh", gain=50.0), 2) is None
    )
    assert (
        link_law_problem(TwoLayerNN.create(2, 4, 5.0, 20.0, 50.0, 50.0, 0.0, 0.1, 10.0), 2) is None
    )
    sat = SlotineSlidingMode.create(robot, 5.0, 2.0, "saturation", width=0.1)
    assert link_law_problem(sat, 1) is None  # C¹ a.e.: admitted for RLED only
