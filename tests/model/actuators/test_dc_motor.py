"""DC motor parameters (3.258), (3.259), (3.266) and the gear convention (3.260)."""

import numpy as np
import pytest

from armcontrol.model import Link, ModelError, Robot
from armcontrol.model.actuators import (
    DCMotors,
    joint_coordinates,
    motor_coordinates,
    reflected_inertia,
)


def test_scalars_broadcast_to_the_longest_field():
    m = DCMotors(torque_constant=[1.0, 2.0, 3.0], back_emf=0.5, resistance=2.0)
    assert m.n == 3
    np.testing.assert_allclose(m.back_emf, [0.5, 0.5, 0.5])
    np.testing.assert_allclose(m.motor_gain, [0.5, 1.0, 1.5])  # K_M = K_T / R_a (3.259)
    np.testing.assert_allclose(m.back_emf_damping, [0.25, 0.5, 0.75])
    with pytest.raises(ValueError):
        m.torque_constant[0] = 5.0  # frozen arrays


@pytest.mark.parametrize(
    ("field", "value", "rule"),
    [
        ("resistance", 0.0, "> 0"),
        ("torque_constant", -1.0, "> 0"),
        ("inductance", -0.1, ">= 0"),
        ("damping", -1.0, ">= 0"),
        ("back_emf", np.nan, "finite"),
    ],
)
def test_bad_parameters_name_field_and_value(field, value, rule):
    kwargs = dict(torque_constant=1.0, back_emf=0.1, resistance=1.0) | {field: value}
    with pytest.raises(ModelError, match=f"{field}.*{rule}" if rule != "finite" else field):
        DCMotors(**kwargs)


def test_mismatched_lengths_are_rejected():
    with pytest.raises(ModelError, match="back_emf has 2 entries, expected 1 or 3"):
        DCMotors(torque_constant=[1.0, 1.0, 1.0], back_emf=[0.1, 0.2], resistance=1.0)


def test_electrical_equation_and_its_slow_limit():
    m = DCMotors(
        torque_constant=[2.0, 1.0],
        back_emf=[0.5, 0.2],
        resistance=[5.0, 2.0],
        inductance=[0.5, 0.1],
    )
    v, w = np.array([3.0, -1.0]), np.array([0.7, 4.0])
    i_slow = m.steady_current(v, w)
    # (3.266): L İ + R I + K_b q̇_M = v, so İ = 0 exactly at the steady current
    np.testing.assert_allclose(m.current_rate(i_slow, v, w), 0.0, atol=1e-14)
    np.testing.assert_allclose(m.current_rate(i_slow + 1.0, v, w), -m.resistance / m.inductance)
    np.testing.assert_allclose(
        m.torque_at_steady_current(v, w), m.motor_gain * v - m.back_emf_damping * w
    )
    np.testing.assert_allclose(m.electrical_time_constant, [0.1, 0.05])


def test_current_rate_needs_inductance():
    m = DCMotors(torque_constant=1.0, back_emf=0.1, resistance=1.0)
    with pytest.raises(ModelError, match="inductance > 0"):
        m.current_rate(np.zeros(1), np.zeros(1), np.zeros(1))


def test_torque_source_passes_voltage_through_as_torque():
    m = DCMotors.torque_source(3)
    v = np.array([1.0, -2.0, 0.5])
    np.testing.assert_allclose(m.torque_at_steady_current(v, np.array([9.0, -3.0, 1.0])), v)


def test_gear_convention_conserves_power_and_rotor_energy():
    """q_M = N q (the book's q = R q_M, R = N⁻¹); the rotor's kinetic energy seen at the joint
    is ½ q̇ᵀ(N²J_M)q̇: the reflected inertia is R⁻²J_M, not the printed R²J_M of (3.262)."""
    robot = Robot(
        links=(
            Link(a=1.0, mass=1.0, motor_inertia=0.02, gear_ratio=50.0),
            Link(a=1.0, mass=1.0, motor_inertia=0.01, gear_ratio=-20.0),
        )
    )
    qd = np.array([0.3, -1.2])
    qd_motor = motor_coordinates(robot, qd)
    np.testing.assert_allclose(joint_coordinates(robot, qd_motor), qd)
    rotor_energy = 0.5 * np.sum(robot.motor_inertia * qd_motor**2)
    np.testing.assert_allclose(0.5 * np.sum(reflected_inertia(robot) * qd**2), rotor_energy)
    r = 1.0 / robot.gear_ratio
    printed = 0.5 * np.sum(r**2 * robot.motor_inertia * qd**2)
    assert printed < 1e-3 * rotor_energy  # off by r⁴ ≈ 1e-5 for these gears
