"""Third-order arm + motor model with inductance (3.266)–(3.270), corrected, and its L → 0 limit."""

from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

from armcontrol.model import Link, ModelError, Robot
from armcontrol.model.actuators import (
    ArmWithMotors,
    DCMotors,
    MotorWithFlexibleShaft,
    ThirdOrderArmWithMotors,
)

from arms_for_tests import random_arm


def two_link(gears=(20.0, -10.0)) -> Robot:
    """Planar elbow arm in a vertical plane, point masses at the link ends (ex. 3.2-2 shape)."""
    return Robot(
        links=(
            Link(a=1.0, mass=1.0, motor_inertia=2e-3, gear_ratio=gears[0]),
            Link(a=0.8, mass=0.5, motor_inertia=1e-3, gear_ratio=gears[1]),
        ),
        gravity=(0.0, -9.81, 0.0),
        name="two-link point masses",
    )


def motors(inductance) -> DCMotors:
    return DCMotors(
        torque_constant=[0.5, 0.3],
        back_emf=[0.5, 0.3],
        resistance=[1.0, 1.5],
        inductance=inductance,
        damping=[1e-3, 5e-4],
    )


@given(st.integers(0, 10_000), st.floats(1e-4, 1.0))
def test_on_the_slow_manifold_it_moves_like_the_reduced_model(seed, inductance):
    """With I = R_a⁻¹(v − K_b R⁻¹q̇), q̈ of [q, q̇, I] equals q̈ of the L-neglected model (any L)."""
    rng = np.random.default_rng(seed)
    n = 3
    robot = random_arm(seed, n=n, friction=True)
    for i in range(n):
        robot = robot.replace_link(
            i,
            motor_inertia=rng.uniform(1e-4, 1e-3),
            gear_ratio=rng.uniform(5, 50) * rng.choice([-1, 1]),
        )
    m = DCMotors(
        torque_constant=rng.uniform(0.1, 1, n),
        back_emf=rng.uniform(0.1, 1, n),
        resistance=rng.uniform(0.5, 5, n),
        inductance=inductance,
        damping=rng.uniform(0, 1e-3, n),
        coulomb=rng.uniform(0, 0.01, n),
    )
    third = ThirdOrderArmWithMotors(robot, m)
    q, qd, v = rng.uniform(-2, 2, n), rng.uniform(-2, 2, n), rng.uniform(-10, 10, n)
    x = np.concatenate([q, qd, third.slow_current(qd, v)])
    xdot = third.state_derivative(x, v)
    np.testing.assert_allclose(xdot[2 * n :], 0.0, atol=1e-9)
    reduced = third.reduced().state_derivative(np.concatenate([q, qd]), v)
    np.testing.assert_allclose(xdot[: 2 * n], reduced, rtol=1e-9, atol=1e-9)


def _simulate(model, x0, voltage, t_end=1.0):
    sol = solve_ivp(
        lambda t, x: model.state_derivative(x, voltage(t)),
        (0.0, t_end),
        x0,
        method="Radau",
        rtol=1e-7,
        atol=1e-9,
        dense_output=True,
    )
    assert sol.success, sol.message
    return sol


@pytest.mark.slow
def test_third_order_trajectories_converge_to_the_reduced_model_as_l_goes_to_0():
    """Exercise 3.6-2: the error in q is O(T), T = L/R_a the electrical time constant."""
    robot = two_link()
    voltage = lambda t: np.array([2.0 * np.sin(3 * t) + 1.0, -1.5 * np.cos(2 * t)])
    q0, qd0 = np.array([-1.2, 0.6]), np.zeros(2)
    reduced = ArmWithMotors(robot, motors(0.0))
    ref = _simulate(reduced, np.concatenate([q0, qd0]), voltage)
    t = np.linspace(0, 1.0, 201)
    errors = []
    for inductance in (1e-2, 1e-3, 1e-4):
        third = ThirdOrderArmWithMotors(robot, motors(inductance))
        x0 = np.concatenate([q0, qd0, third.slow_current(qd0, voltage(0.0))])
        sol = _simulate(third, x0, voltage)
        errors.append(np.abs(sol.sol(t)[:2] - ref.sol(t)[:2]).max())
    assert errors[0] > 1e-4  # inductance does change the motion
    ratios = np.array(errors[1:]) / np.array(errors[:-1])
    np.testing.assert_allclose(ratios, 0.1, rtol=0.2)  # first order in L
    assert errors[2] < 1e-4


@pytest.mark.book
def test_single_joint_linearisation_is_the_rigid_model_3_279_corrected():
    """A 1-link arm (J_L = m a² = 0.1, gear 1) on the ex. 3.6-1 motor: state [q, q̇, I] is exactly
    the corrected (3.279) with state [θ, ω, i]."""
    ex = MotorWithFlexibleShaft.book_example()
    robot = Robot(links=(Link(a=0.5, mass=0.4, motor_inertia=ex.motor_inertia),))
    third = ThirdOrderArmWithMotors(
        robot,
        DCMotors(
            torque_constant=ex.torque_constant,
            back_emf=ex.back_emf,
            resistance=ex.resistance,
            inductance=ex.inductance,
            damping=ex.motor_damping,
        ),
    )
    A = np.column_stack([third.state_derivative(e, [0.0]) for e in np.eye(3)])
    B = third.state_derivative(np.zeros(3), [1.0])
    A_book, B_book, _ = ex.rigid_state_space()
    np.testing.assert_allclose(A, A_book, atol=1e-12)
    np.testing.assert_allclose(B, B_book[:, 0], atol=1e-12)


def test_inverse_third_order_form_reproduces_the_applied_voltage():
    """v = L K_T⁻¹ R M_total q⃛ + D(q, q̇, q̈) (corrected (3.269)) along the state model's flow."""
    third = ThirdOrderArmWithMotors(two_link(), motors([0.05, 0.02]))
    n = 2
    x = np.array([0.4, -0.9, 1.3, -0.7, 2.0, -1.0])
    v = np.array([3.0, -2.0])
    xdot = third.state_derivative(x, v)
    h = 1e-5
    qddd = (
        third.state_derivative(x + h * xdot, v)[n : 2 * n]
        - third.state_derivative(x - h * xdot, v)[n : 2 * n]
    ) / (2 * h)
    q, qd, qdd = x[:n], x[n : 2 * n], xdot[n : 2 * n]
    np.testing.assert_allclose(third.voltage(q, qd, qdd, qddd), v, rtol=1e-6)
    # the q⃛ coefficient is ∝ T = L/R_a and vanishes with L (the garbled (3.270))
    J = third.jerk_coefficient(q)
    np.testing.assert_allclose(
        J, np.diag(third.motors.inductance / third.current_gain) @ third.inertia(q)
    )
    tiny = replace(third, motors=replace(third.motors, inductance=1e-9))
    assert np.abs(tiny.jerk_coefficient(q)).max() < 1e-6 * np.abs(J).max()


def test_zero_inductance_is_rejected():
    with pytest.raises(ModelError, match="inductance must be > 0"):
        ThirdOrderArmWithMotors(two_link(), motors(0.0))
