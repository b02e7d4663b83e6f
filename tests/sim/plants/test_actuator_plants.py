"""The arm with DC motors, the third-order (RLED) arm and the flexible-joint (RLFJ) arm as plants.

Each plant's compiled derivative equals the independent numpy model of ``model.actuators``
(M solved by numpy, not the articulated-body algorithm); a single link without gravity is a
linear system whose response is the matrix exponential (scipy.linalg.expm), which the plant's
RK4 reproduces; on the PUMA 560 the plant's integration agrees with scipy's DOP853 on the
model's derivative; and a law that reads the motor currents or the motor velocities runs in the
compiled loop exactly as in the Python loop, with the extra states logged by name.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from numba import njit
from scipy.integrate import solve_ivp
from scipy.linalg import expm

from armcontrol.control import LawController, pack
from armcontrol.model import Link, Robot
from armcontrol.model.actuators import (
    ArmWithMotors,
    DCMotors,
    FlexibleJointArm,
    ThirdOrderArmWithMotors,
)
from armcontrol.model.arms.puma560 import nominal_configuration, puma560
from armcontrol.sim import Actuation, Sensors, simulate
from armcontrol.sim.plants import ElasticJointArm, ElectricallyDrivenArm, MotorDrivenArm
from armcontrol.trajectory import Sinusoid

MOTORS = DCMotors(torque_constant=0.26, back_emf=0.26, resistance=1.6, damping=2e-4, coulomb=0.01)
INDUCTIVE = DCMotors(
    torque_constant=0.26, back_emf=0.26, resistance=1.6, inductance=4e-3, damping=2e-4,
    coulomb=0.01,
)  # fmt: skip
PUMA = puma560()


def plants(robot, coulomb=0.01):
    motors = replace(MOTORS, coulomb=coulomb)
    inductive = replace(INDUCTIVE, coulomb=coulomb)
    return {
        "motor": (
            MotorDrivenArm(ArmWithMotors(robot, motors)),
            ArmWithMotors(robot, motors),
        ),
        "third_order": (
            ElectricallyDrivenArm(ThirdOrderArmWithMotors(robot, inductive)),
            ThirdOrderArmWithMotors(robot, inductive),
        ),
        "flexible": (
            ElasticJointArm(FlexibleJointArm(robot, motors, stiffness=200.0, shaft_damping=0.3)),
            FlexibleJointArm(robot, motors, stiffness=200.0, shaft_damping=0.3),
        ),
    }


@pytest.mark.parametrize("kind", ["motor", "third_order", "flexible"])
def test_the_compiled_derivative_is_the_models(kind):
    plant, model = plants(PUMA)[kind]
    rng = np.random.default_rng(3)
    for _ in range(5):
        x = rng.standard_normal(plant.state_size())
        v = rng.uniform(-10, 10, 6)
        expected = model.state_derivative(x, v)
        got = plant.derivative(0.0, x, v)
        np.testing.assert_allclose(got, expected, rtol=1e-10, atol=1e-9 * np.abs(expected).max())


def one_link() -> Robot:
    """A link about a vertical axis (no gravity torque), gear 20, no link friction."""
    link = Link(a=0.4, mass=2.0, inertia=np.diag([0.01, 0.01, 0.02]), motor_inertia=3e-4,
                gear_ratio=20.0)  # fmt: skip
    return Robot(links=(link,), gravity=(0.0, 0.0, -9.81), name="one link")


def linear_motors(inductance=0.0):
    return DCMotors(torque_constant=0.2, back_emf=0.2, resistance=2.0, inductance=inductance,
                    damping=1e-4)  # fmt: skip


def _joint_inertia(robot):
    from armcontrol.model import inertia

    return float(inertia(robot, np.zeros(1))[0, 0])


def test_motor_driven_link_under_a_step_voltage_is_the_closed_form():
    """J_t q̈ + b_t q̇ = K'v: q̇(t) = (K'v/b_t)(1 − e^{−b_t t/J_t}), q(t) its integral."""
    robot = one_link()
    model = ArmWithMotors(robot, linear_motors())
    plant = MotorDrivenArm(model)
    J = _joint_inertia(robot) + model.reflected_inertia[0]
    b = model.reflected_damping[0]
    k = model.input_gain[0]
    v = 3.0
    t = 0.4
    x = plant.advance(0.0, np.zeros(2), np.array([v]), t, 400)
    w = k * v / b
    tau = J / b
    np.testing.assert_allclose(x[1], w * (1 - np.exp(-t / tau)), rtol=1e-9)
    np.testing.assert_allclose(x[0], w * (t - tau * (1 - np.exp(-t / tau))), rtol=1e-9)


def test_electrically_driven_link_is_the_matrix_exponential():
    """x = [q, q̇, I]: linear, ẋ = A x + B v, so x(t) = e^{At} x0 + ∫ e^{As} ds B v."""
    robot = one_link()
    model = ThirdOrderArmWithMotors(robot, linear_motors(inductance=0.05))
    plant = ElectricallyDrivenArm(model)
    mot = model.motors
    J = _joint_inertia(robot) + model.reflected_inertia[0]
    N = model.gear[0]
    A = np.array([
        [0.0, 1.0, 0.0],
        [0.0, -(N**2) * mot.damping[0] / J, N * mot.torque_constant[0] / J],
        [0.0, -mot.back_emf[0] * N / mot.inductance[0], -mot.resistance[0] / mot.inductance[0]],
    ])  # fmt: skip
    B = np.array([0.0, 0.0, 1.0 / mot.inductance[0]])
    x0 = np.array([0.1, -0.5, 0.2])
    v, t = 2.0, 0.3
    aug = np.zeros((4, 4))
    aug[:3, :3], aug[:3, 3] = A, B * v
    exact = (expm(aug * t) @ np.append(x0, 1.0))[:3]
    x = plant.advance(0.0, x0, np.array([v]), t, 3000)
    np.testing.assert_allclose(x, exact, rtol=1e-9, atol=1e-12)


def test_flexible_joint_link_is_the_matrix_exponential():
    """x = [q, q_M, q̇, q̇_M]: a two-inertia spring–damper system, linear without gravity."""
    robot = one_link()
    model = FlexibleJointArm(robot, linear_motors(), stiffness=50.0, shaft_damping=0.2)
    plant = ElasticJointArm(model)
    mot = model.motors
    J = _joint_inertia(robot)
    Jm = model.motor_inertia[0]
    N = model.gear[0]
    ks, bs = model.stiffness[0], model.shaft_damping[0]
    bm = mot.damping[0] + mot.back_emf_damping[0]
    km = mot.motor_gain[0]
    # τ_s = ks (q_M/N − q) + bs (q̇_M/N − q̇)
    A = np.zeros((4, 4))
    A[0, 2] = A[1, 3] = 1.0
    A[2] = np.array([-ks, ks / N, -bs, bs / N]) / J
    A[3] = np.array([ks / N, -ks / N**2, bs / N, -bm - bs / N**2]) / Jm
    B = np.array([0.0, 0.0, 0.0, km / Jm])
    x0 = np.array([0.05, 0.0, 0.0, 2.0])
    v, t = 1.5, 0.25
    aug = np.zeros((5, 5))
    aug[:4, :4], aug[:4, 4] = A, B * v
    exact = (expm(aug * t) @ np.append(x0, 1.0))[:4]
    x = plant.advance(0.0, x0, np.array([v]), t, 5000)
    np.testing.assert_allclose(x, exact, rtol=1e-8, atol=1e-10)


@pytest.mark.parametrize("kind", ["motor", "third_order", "flexible"])
def test_the_puma_plant_integrates_as_scipy_on_the_model(kind):
    """Open loop under constant voltages for 0.2 s: the plant's RK4 against DOP853 (rtol 1e-11)
    on the numpy model's derivative (no Coulomb friction: an adaptive solver stalls on its
    discontinuity)."""
    plant, model = plants(puma560(friction=False), coulomb=0.0)[kind]
    x0 = plant.initial_state(nominal_configuration())
    v = np.array([2.0, 4.0, 1.0, 0.2, 0.2, 0.1])
    x = plant.advance(0.0, x0, v, 0.2, 2000)
    y = solve_ivp(lambda t, s: model.state_derivative(s, v), (0.0, 0.2), x0, method="DOP853",
                  rtol=1e-11, atol=1e-12).y[:, -1]  # fmt: skip
    assert np.abs(x - x0).max() > 1e-3  # it moved
    np.testing.assert_allclose(x, y, rtol=1e-7, atol=1e-8 * np.abs(y).max())


@njit(cache=True)
def voltage_pd_with_inner_feedback(t, period, measured, reference, state, params, work):
    """v = k_p e + k_v ė − k_i I (currents, when measured) − k_m q̇_M / N (motor velocities,
    when measured): a law that reads the plant's extra outputs."""
    n = measured.q.shape[0]
    v = np.empty(n)
    for i in range(n):
        v[i] = params[0] * (reference[0, i] - measured.q[i]) + params[1] * (
            reference[1, i] - measured.qd[i]
        )
        if measured.current.shape[0] == n:
            v[i] -= params[2] * measured.current[i]
        if measured.extra.shape[0] == 2 * n:
            v[i] -= params[3] * measured.extra[n + i] / params[4 + i]
    return v, state


@pytest.mark.slow
@pytest.mark.parametrize("kind", ["motor", "third_order", "flexible"])
def test_a_law_reading_the_motor_outputs_runs_alike_in_both_loops(kind):
    plant, _ = plants(PUMA)[kind]
    ctl = LawController.create(
        voltage_pd_with_inner_feedback, pack(40.0, 4.0, 0.5, 0.05, PUMA.gear_ratio), n=6
    )
    ref = Sinusoid.create(nominal_configuration(), 0.2, 2.0)
    kw = dict(period=1e-3, sensors=Sensors(resolution=1e-6), actuation=Actuation(delay=1))
    a = simulate(plant, ctl, ref, 0.3, compiled=False, **kw)
    b = simulate(plant, ctl, ref, 0.3, compiled=True, **kw)
    assert (a.info["loop"], b.info["loop"]) == ("python", "compiled")
    assert b.info["input"] == "voltage"
    assert b.plant_state_names == plant.state_names()
    for name in ("state", "q", "qd", "torque", "torque_commanded"):
        x, y = getattr(a, name), getattr(b, name)
        np.testing.assert_allclose(x, y, rtol=0, atol=1e-12 * max(1.0, np.abs(x).max()))
    c = simulate(plant, ctl, ref, 0.3, output_interval=1e-3, compiled=False)
    d = simulate(plant, ctl, ref, 0.3, output_interval=1e-3, compiled=True)
    np.testing.assert_allclose(c.state, d.state, rtol=0, atol=1e-12 * np.abs(c.state).max())
    # the law saw the plant's own outputs: its command at the last sample, by hand
    k = -1
    e = b.q_ref[k] - b.q_measured[k]
    ed = b.qd_ref[k] - b.qd_measured[k]
    v = 40.0 * e + 4.0 * ed
    if kind == "third_order":
        v -= 0.5 * b.state[k, 12:18]
    if kind == "flexible":
        v -= 0.05 * b.state[k, 18:24] / PUMA.gear_ratio
    np.testing.assert_allclose(b.torque_commanded[k], v, rtol=1e-12, atol=1e-12)
    assert np.abs(b.state[k] - b.state[0]).max() > 1e-3  # it moved


def test_state_names_and_outputs():
    third, _ = plants(PUMA)["third_order"]
    flex, _ = plants(PUMA)["flexible"]
    assert third.state_names()[12:] == [f"I{i}" for i in range(1, 7)]
    x = np.arange(18.0)
    np.testing.assert_array_equal(third.measure(x).current, x[12:])
    assert flex.output_names() == [f"qm{i}" for i in range(1, 7)] + [f"qdm{i}" for i in range(1, 7)]
    x = np.arange(24.0)
    m = flex.measure(x)
    np.testing.assert_array_equal(m.q, x[:6])
    np.testing.assert_array_equal(m.qd, x[12:18])
    np.testing.assert_array_equal(m.extra, np.r_[x[6:12], x[18:24]])
    # the springs start relaxed: q_M = N q
    x0 = flex.initial_state(nominal_configuration())
    np.testing.assert_allclose(x0[6:12], PUMA.gear_ratio * nominal_configuration())
