"""Elastic-joint arm (3.271)–(3.273) with the motor-equation sign corrected (notes T3.19)."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

from armcontrol.model import Link, ModelError, Robot, coriolis_vector, friction, gravity, inertia
from armcontrol.model.actuators import DCMotors, FlexibleJointArm, MotorWithFlexibleShaft


def two_link(gears=(1.0, 1.0), viscous=0.0, coulomb=0.0) -> Robot:
    """Planar elbow arm in a vertical plane, point masses at the link ends."""
    return Robot(
        links=(
            Link(
                a=1.0,
                mass=1.0,
                motor_inertia=0.05,
                gear_ratio=gears[0],
                viscous=viscous,
                coulomb=coulomb,
            ),
            Link(
                a=0.8,
                mass=0.5,
                motor_inertia=0.02,
                gear_ratio=gears[1],
                viscous=viscous,
                coulomb=coulomb,
            ),
        ),
        gravity=(0.0, -9.81, 0.0),
        name="two-link point masses",
    )


def damped_model(gears=(1.0, 1.0)) -> FlexibleJointArm:
    motors = DCMotors(
        torque_constant=[0.5, 0.3],
        back_emf=[0.5, 0.3],
        resistance=[2.0, 3.0],
        damping=[0.01, 0.005],
        coulomb=[0.02, 0.01],
    )
    return FlexibleJointArm(
        two_link(gears, viscous=0.1, coulomb=0.05),
        motors,
        stiffness=[40.0, 25.0],
        shaft_damping=[0.05, 0.02],
    )


def lossless_model() -> FlexibleJointArm:
    motors = DCMotors(torque_constant=1.0, back_emf=0.0, resistance=1.0)  # no back-emf damping
    return FlexibleJointArm(two_link(), motors, stiffness=[40.0, 25.0])


X0 = np.array([0.4, -0.9, 0.9, -0.2, 0.5, -1.0, 0.0, 2.0])  # [q, q_M, q̇, q̇_M]


def printed_sign_derivative(model: FlexibleJointArm, x):
    """(3.272) with the printed (3.273):
    J_M q̈_M + B_M q̇_M + F_M − B_s(q̇_M − q̇) − K_s(q_M − q) = K_M v, here with v = 0."""
    robot, n = model.robot, model.robot.n
    q, qm, qd, qdm = x[:n], x[n : 2 * n], x[2 * n : 3 * n], x[3 * n :]
    tau_s = model.stiffness * (qm - q) + model.shaft_damping * (qdm - qd)
    qdd = np.linalg.solve(
        inertia(robot, q),
        tau_s - coriolis_vector(robot, q, qd) - gravity(robot, q) - friction(robot, qd),
    )
    rotor = -model.motors.rotor_friction(qdm) - model.motors.back_emf_damping * qdm
    qddm = (rotor + tau_s) / model.motor_inertia
    return np.concatenate([qd, qdm, qdd, qddm])


def _energy_along(model, rhs, t_end=3.0):
    """E(t) on 301 samples; the run stops early (and fails the test) if the state blows up."""
    t = np.linspace(0.0, t_end, 301)
    blow_up = lambda _, x: 1e4 - np.abs(x).max()
    blow_up.terminal = True
    sol = solve_ivp(
        lambda _, x: rhs(x),
        (0.0, t_end),
        X0,
        method="LSODA",
        rtol=1e-10,
        atol=1e-12,
        t_eval=t,
        events=blow_up,
    )
    assert sol.status == 0, f"stopped at t = {sol.t[-1]}: {sol.message}"
    return np.array([model.energy(x) for x in sol.y.T])


@pytest.mark.slow
@pytest.mark.parametrize("gears", [(1.0, 1.0), (3.0, -2.0)])
def test_energy_never_increases_with_zero_voltage(gears):
    """Notes §4 item 15: E = K_link + ½q̇_MᵀJ_Mq̇_M + ½ΔᵀK_sΔ + P is non-increasing for v = 0."""
    model = damped_model(gears)
    E = _energy_along(model, lambda x: model.state_derivative(x, np.zeros(2)))
    assert np.diff(E).max() <= 1e-7 * abs(E[0])
    assert E[0] - E[-1] > 10.0  # and it does dissipate (≈ 23 J and 30 J of ≈ 16 J + P_min)


@pytest.mark.slow
def test_energy_is_conserved_without_damping():
    model = lossless_model()
    E = _energy_along(model, lambda x: model.state_derivative(x, np.zeros(2)))
    np.testing.assert_allclose(E, E[0], rtol=0, atol=1e-6 * abs(E[0]))


def test_printed_sign_of_3_273_creates_energy():
    """With the printed signs, the same arm, damping and all, gains energy with v = 0: the
    deflection grows like exp(t·√(K_s/J_M)) ≈ exp(28 t), so 0.1 s suffices (E grows ~250×)."""
    for model in (lossless_model(), damped_model()):
        E = _energy_along(model, lambda x, m=model: printed_sign_derivative(m, x), t_end=0.1)
        assert E[-1] > 100 * abs(E[0])


def test_printed_sign_breaks_action_and_reaction():
    """A deflected spring at rest must push link and rotor apart; the printed (3.273) pushes the
    rotor the same way as the link. (No gravity, so only the spring acts.)"""
    model = FlexibleJointArm(
        two_link().replace(gravity=np.zeros(3)), DCMotors.torque_source(2), stiffness=[40.0, 25.0]
    )
    x = np.array([0.0, 0.5, 0.2, 0.5, 0.0, 0.0, 0.0, 0.0])  # q_M − q = (0.2, 0)
    corrected = model.state_derivative(x, np.zeros(2))
    printed = printed_sign_derivative(model, x)
    link_torque = inertia(model.robot, x[:2]) @ corrected[4:6]
    np.testing.assert_allclose(link_torque, [8.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(model.motor_inertia * corrected[6:], [-8.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(model.motor_inertia * printed[6:], [8.0, 0.0], atol=1e-12)


@given(st.integers(0, 10_000), st.sampled_from([(1.0, 1.0), (3.0, -2.0)]))
def test_power_balance(seed, gears):
    """Ė = q̇_MᵀK_M v − dissipated_power, the latter ≥ 0 (exact identity, checked by differences)."""
    rng = np.random.default_rng(seed)
    model = damped_model(gears)
    x = rng.uniform(-2, 2, 8)
    v = rng.uniform(-5, 5, 2)
    xdot = model.state_derivative(x, v)
    h = 1e-6
    E_dot = (model.energy(x + h * xdot) - model.energy(x - h * xdot)) / (2 * h)
    supplied = x[6:] @ (model.motors.motor_gain * v)
    assert model.dissipated_power(x) >= 0
    np.testing.assert_allclose(E_dot, supplied - model.dissipated_power(x), rtol=1e-6, atol=1e-6)


@pytest.mark.book
def test_single_joint_is_example_3_6_1_with_inductance_neglected():
    """1 link (J_L = m a² = 0.1, axis ∥ g): A, B equal (3.278) with i = (u − K_b ω_m)/R."""
    ex = MotorWithFlexibleShaft.book_example()
    robot = Robot(links=(Link(a=0.5, mass=0.4, motor_inertia=ex.motor_inertia),))
    model = FlexibleJointArm(
        robot,
        DCMotors(
            torque_constant=ex.torque_constant,
            back_emf=ex.back_emf,
            resistance=ex.resistance,
            damping=ex.motor_damping,
        ),
        stiffness=ex.shaft_stiffness,
        shaft_damping=ex.shaft_damping,
    )
    A = np.column_stack([model.state_derivative(e, [0.0]) for e in np.eye(4)])
    B = model.state_derivative(np.zeros(4), [1.0])
    A5, B5 = ex.state_space()
    gain = ex.torque_constant / (ex.resistance * ex.motor_inertia)
    A4 = A5[:4, :4].copy()
    A4[3, 3] -= gain * ex.back_emf
    np.testing.assert_allclose(A, A4, atol=1e-12)  # states [θ_L, θ_m, ω_L, ω_m] = [q, q_M, q̇, q̇_M]
    np.testing.assert_allclose(B, [0, 0, 0, gain], atol=1e-12)
    assert B5[4, 0] > 0


def test_bad_parameters_are_rejected():
    motors = DCMotors.torque_source(2)
    with pytest.raises(ModelError, match="stiffness must be finite and > 0"):
        FlexibleJointArm(two_link(), motors, stiffness=[1.0, 0.0])
    with pytest.raises(ModelError, match="shaft_damping must be finite and >= 0"):
        FlexibleJointArm(two_link(), motors, stiffness=1.0, shaft_damping=-1.0)
    with pytest.raises(ModelError, match="neglects inductance"):
        FlexibleJointArm(
            two_link(),
            DCMotors(torque_constant=1.0, back_emf=0.0, resistance=1.0, inductance=[0.1, 0.1]),
            stiffness=1.0,
        )
    robot = two_link().replace_link(1, motor_inertia=0.0)
    with pytest.raises(ModelError, match="motor_inertia > 0"):
        FlexibleJointArm(robot, motors, stiffness=1.0)
    with pytest.raises(ValueError, match=r"x must have shape \(8,\)"):
        FlexibleJointArm(two_link(), motors, stiffness=1.0).state_derivative(np.zeros(4), [0, 0])
