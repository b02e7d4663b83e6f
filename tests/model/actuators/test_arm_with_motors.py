"""Rigid arm + DC motors, inductance neglected: the corrected (3.262) in divided form."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy import signal

from armcontrol.model import Link, ModelError, Robot, inertia
from armcontrol.model.actuators import ArmWithMotors, DCMotors, MotorWithFlexibleShaft

from arms_for_tests import random_arm


def arm_with_motors(seed: int, n: int = 4, gears=None) -> ArmWithMotors:
    rng = np.random.default_rng(seed)
    robot = random_arm(seed, n=n, friction=True)
    gears = rng.choice([-1, 1], n) * rng.uniform(5, 100, n) if gears is None else gears
    for i in range(n):
        robot = robot.replace_link(
            i, motor_inertia=rng.uniform(1e-4, 1e-3), gear_ratio=float(gears[i])
        )
    motors = DCMotors(
        torque_constant=rng.uniform(0.05, 0.5, n),
        back_emf=rng.uniform(0.05, 0.5, n),
        resistance=rng.uniform(0.5, 5, n),
        damping=rng.uniform(0, 1e-3, n),
        coulomb=rng.uniform(0, 0.02, n),
    )
    return ArmWithMotors(robot, motors)


def states(seed: int, n: int):
    rng = np.random.default_rng(seed + 1000)
    return (
        rng.uniform(-2, 2, n),
        rng.uniform(-2, 2, n),
        rng.uniform(-3, 3, n),
        rng.uniform(-5, 5, n),
    )


@pytest.mark.slow
@given(st.integers(0, 10_000))
def test_total_inertia_is_spd_and_total_mdot_minus_2vm_is_skew(seed):
    """Notes §4 item 13: M_total = M + R⁻²J_M SPD, Ṁ_total − 2V_m skew (table 3.3.1 holds)."""
    model = arm_with_motors(seed)
    q, qd, _, _ = states(seed, model.robot.n)
    M = model.inertia(q)
    np.testing.assert_allclose(M, M.T, atol=1e-12)
    assert np.linalg.eigvalsh(M).min() > 0
    np.testing.assert_allclose(np.diag(M - inertia(model.robot, q)), model.reflected_inertia)
    h = 1e-6
    Mdot = (model.inertia(q + h * qd) - model.inertia(q - h * qd)) / (2 * h)
    S = Mdot - 2 * model.coriolis(q, qd)
    np.testing.assert_allclose(S, -S.T, atol=1e-6 * max(1.0, np.abs(Mdot).max()))


def test_motor_side_form_r2_m_is_not_symmetric():
    """Left-multiplying by R² (the form behind (3.264)) breaks symmetry unless R is scalar."""
    q = np.array([0.3, -0.8, 1.1, 0.4])
    model = arm_with_motors(3, gears=np.array([10.0, 40.0, -25.0, 60.0]))
    r2 = np.diag(1.0 / model.gear**2)
    motor_side = r2 @ model.inertia(q)
    assert np.abs(motor_side - motor_side.T).max() > 1e-3 * np.abs(motor_side).max()
    scalar = arm_with_motors(3, gears=np.full(4, 30.0))
    motor_side = np.diag(1.0 / scalar.gear**2) @ scalar.inertia(q)
    np.testing.assert_allclose(motor_side, motor_side.T, atol=1e-15)


@given(st.integers(0, 10_000))
def test_divided_form_satisfies_the_arm_and_the_motor_equations(seed):
    """The q̈ of the model satisfies (3.257) with τ from the gear, and the motor equation
    J_M q̈_M + (B_M + K_M K_b) q̇_M + F_M + R τ = K_M v with q_M = R⁻¹q (3.258)–(3.260), corrected."""
    model = arm_with_motors(seed)
    n = model.robot.n
    q, qd, _, v = states(seed, n)
    tau_d = np.random.default_rng(seed).normal(size=n)
    xdot = model.state_derivative(np.concatenate([q, qd]), v, tau_d)
    np.testing.assert_array_equal(xdot[:n], qd)
    qdd = xdot[n:]
    tau = model.joint_torque(q, qd, qdd, tau_d)  # what the gears deliver to the links
    N, m = model.gear, model.motors
    lhs = (
        model.robot.motor_inertia * N * qdd
        + m.rotor_friction(N * qd)
        + m.back_emf_damping * N * qd
        + tau / N
    )
    np.testing.assert_allclose(lhs, m.motor_gain * v, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(model.voltage(q, qd, qdd, tau_d), v, rtol=1e-9, atol=1e-9)


@given(st.integers(0, 10_000))
def test_independent_joint_rows_3_264_corrected(seed):
    """a_i q̈_i + b_i q̇_i + r_i F_Mi + r_i² d_i = r_i K_Mi v_i per joint, d from (3.265)."""
    model = arm_with_motors(seed)
    n = model.robot.n
    q, qd, _, v = states(seed, n)
    qdd = model.acceleration(q, qd, v)
    a, b, k = model.independent_joint_coefficients(q)
    r = 1.0 / model.gear
    d = model.coupling_disturbance(q, qd, qdd)
    F_M = model.motors.coulomb * np.sign(model.gear * qd)
    np.testing.assert_allclose(a * qdd + b * qd + r * F_M + r**2 * d, k * v, rtol=1e-9, atol=1e-9)


@pytest.mark.book
def test_single_joint_is_the_rigid_motor_of_example_3_6_1_without_inductance():
    """A 1-link arm (J_L = 0.1, gear 1) on the ex. 3.6-1 motor: v → q̇ is (3.281) with L = 0."""
    ex = MotorWithFlexibleShaft.book_example()
    link = Link(a=0.5, mass=0.4, motor_inertia=ex.motor_inertia)  # m a² = J_L; joint axis ∥ g
    model = ArmWithMotors(
        Robot(links=(link,)),
        DCMotors(
            torque_constant=ex.torque_constant,
            back_emf=ex.back_emf,
            resistance=ex.resistance,
            damping=ex.motor_damping,
        ),
    )
    eps = 1e-6
    A = np.array(
        [
            [
                (
                    model.state_derivative([0.0, eps], [0.0])[1]
                    - model.state_derivative([0.0, -eps], [0.0])[1]
                )
                / (2 * eps)
            ]
        ]
    )
    B = np.array([[model.state_derivative([0.0, 0.0], [1.0])[1]]])
    num, den = signal.ss2tf(A, B, [[1.0]], [[0.0]])
    J = ex.motor_inertia + ex.load_inertia
    np.testing.assert_allclose(num[0][-1] / den[0], ex.torque_constant / (ex.resistance * J))
    np.testing.assert_allclose(
        den[-1] / den[0],
        (ex.resistance * ex.motor_damping + ex.torque_constant * ex.back_emf) / (ex.resistance * J),
    )


def test_wrong_motor_count_is_rejected():
    model = arm_with_motors(0)
    with pytest.raises(ModelError, match="motors has 2 entries but the robot has 4 joints"):
        ArmWithMotors(
            model.robot, DCMotors(torque_constant=[1.0, 1.0], back_emf=0.1, resistance=1.0)
        )
    with pytest.raises(ValueError, match=r"x must have shape \(8,\)"):
        model.state_derivative(np.zeros(4), np.zeros(4))
