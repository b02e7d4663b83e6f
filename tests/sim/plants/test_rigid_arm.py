"""The plant and its integrators: 4th-order convergence of RK4 on ODEs with known solutions.

``rk4_python`` is checked on a forced linear oscillator (closed-form solution), the compiled
:meth:`RigidArm.advance` on one-link arms: under constant torque without gravity (q = τt²/(2I),
which RK4 integrates exactly), with viscous friction (q̇ = (τ/b)(1 − e^{−bt/I}), closed form),
with a time-varying disturbance (closed form) and as a pendulum against scipy's DOP853 at tight
tolerances. Halving the step must divide the error by ≈ 16.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from armcontrol.model import Link, Robot, forward_dynamics
from armcontrol.model.arms import get
from armcontrol.sim.plants import RigidArm
from armcontrol.sim.plants.base import rk4_python

I_ZZ = 0.4  # joint inertia of the one-link arms below [kg m²]


def one_link(gravity=(0.0, 0.0, 0.0), viscous=0.0, a=0.0, mass=1.0) -> Robot:
    """A revolute link about z: with a = 0 its joint inertia is I_zz = 0.4 kg m²."""
    link = Link(
        joint="R",
        a=a,
        mass=mass,
        com=np.zeros(3),
        inertia=np.diag([0.2, 0.2, I_ZZ]),
        viscous=viscous,
    )
    return Robot(links=(link,), gravity=gravity, name="one_link")


def ratio_of_errors(errors: list[float]) -> np.ndarray:
    return np.array(errors[:-1]) / np.array(errors[1:])


# --- rk4_python --------------------------------------------------------------------------------
OMEGA = 3.0


def forced_oscillator(t, x, u):
    """ẍ + ω²x = u·cos(2t); u is the held input (a scalar here)."""
    return np.array([x[1], -(OMEGA**2) * x[0] + u * math.cos(2.0 * t)])


def forced_oscillator_solution(t, u):
    """From x(0) = 1, ẋ(0) = 0: x = A cos ωt + u cos 2t/(ω² − 4), A = 1 − u/(ω² − 4)."""
    c = u / (OMEGA**2 - 4.0)
    a = 1.0 - c
    return np.array(
        [
            a * math.cos(OMEGA * t) + c * math.cos(2.0 * t),
            -a * OMEGA * math.sin(OMEGA * t) - 2.0 * c * math.sin(2.0 * t),
        ]
    )


def test_rk4_python_is_fourth_order_on_a_forced_oscillator():
    """Time-dependent forcing also checks the stage times t, t + h/2, t + h."""
    t_end, u = 2.0, 1.5
    exact = forced_oscillator_solution(t_end, u)
    x0 = np.array([1.0, 0.0])
    errors = [
        np.max(np.abs(rk4_python(forced_oscillator, 0.0, x0, u, t_end, m) - exact))
        for m in (20, 40, 80, 160)
    ]
    assert errors[-1] < 1e-6
    np.testing.assert_allclose(ratio_of_errors(errors), 16.0, rtol=0.08)


def test_rk4_python_starts_from_t():
    """Integrating [1, 3] in one call equals the exact solution on that interval (not [0, 2])."""
    x1 = forced_oscillator_solution(1.0, 0.7)
    x3 = rk4_python(forced_oscillator, 1.0, x1, 0.7, 2.0, 400)
    np.testing.assert_allclose(x3, forced_oscillator_solution(3.0, 0.7), atol=1e-9)


# --- the compiled RigidArm.advance ------------------------------------------------------------
def test_compiled_advance_is_exact_for_constant_torque_without_gravity():
    """q̈ = τ/I is constant, so q = q0 + q̇0 t + τt²/(2I) is a quadratic RK4 integrates exactly."""
    plant = RigidArm(one_link())
    assert plant.compiled
    tau, t_end = 0.8, 1.7
    x0 = np.array([0.3, -0.2])
    x = plant.advance(0.0, x0, np.array([tau]), t_end, 3)
    q = 0.3 - 0.2 * t_end + tau * t_end**2 / (2 * I_ZZ)
    np.testing.assert_allclose(x, [q, -0.2 + tau * t_end / I_ZZ], rtol=0, atol=1e-13)


def test_compiled_advance_is_fourth_order_with_viscous_friction():
    """I q̈ + b q̇ = τ from rest: q̇ = (τ/b)(1 − e^{−bt/I}), q = (τ/b)(t − (I/b)(1 − e^{−bt/I}))."""
    b, tau, t_end = 2.0, 1.0, 1.0
    plant = RigidArm(one_link(viscous=b))
    decay = math.exp(-b * t_end / I_ZZ)
    exact = np.array([(tau / b) * (t_end - (I_ZZ / b) * (1.0 - decay)), (tau / b) * (1.0 - decay)])
    errors = [
        np.max(np.abs(plant.advance(0.0, np.zeros(2), np.array([tau]), t_end, m) - exact))
        for m in (40, 80, 160, 320)
    ]
    assert errors[-1] < 1e-10
    np.testing.assert_allclose(ratio_of_errors(errors), 16.0, rtol=0.1)


def test_compiled_advance_is_fourth_order_with_a_time_varying_disturbance():
    """I q̈ = τ − τ_d(t), τ_d = sin(5t): q = τt²/(2I) + (sin 5t − 5t)/(25 I) from rest.

    The disturbance is sampled at the RK4 stage times; sampling it anywhere else (e.g. held at
    the start of the step) would give first-order convergence.
    """
    tau, t_start, t_end = 0.5, 0.3, 1.3

    def disturbance(t):
        return np.sin(5.0 * np.asarray(t))[:, None]

    def exact(t):
        return np.array(
            [
                tau * t**2 / (2 * I_ZZ) + (math.sin(5 * t) - 5 * t) / (25 * I_ZZ),
                tau * t / I_ZZ + (5 * math.cos(5 * t) - 5) / (25 * I_ZZ),
            ]
        )

    plant = RigidArm(one_link(), disturbance=disturbance)
    assert plant.compiled
    errors = [
        np.max(
            np.abs(
                plant.advance(t_start, exact(t_start), np.array([tau]), t_end - t_start, m)
                - exact(t_end)
            )
        )
        for m in (5, 10, 20, 40)
    ]
    assert errors[-1] < 1e-7
    np.testing.assert_allclose(ratio_of_errors(errors), 16.0, rtol=0.1)


def test_compiled_advance_is_fourth_order_on_a_pendulum():
    """A point mass on a 0.8 m link under gravity, against DOP853 at rtol = atol = 1e-13."""
    plant = RigidArm(one_link(gravity=(0.0, -9.81, 0.0), a=0.8, mass=2.0))
    u = np.array([1.0])
    x0 = np.array([0.4, 0.0])
    t_end = 1.0
    reference = solve_ivp(
        lambda t, x: plant.derivative(t, x, u), (0.0, t_end), x0, "DOP853", rtol=1e-13, atol=1e-13
    ).y[:, -1]
    errors = [
        np.max(np.abs(plant.advance(0.0, x0, u, t_end, m) - reference)) for m in (40, 80, 160, 320)
    ]
    assert errors[-1] < 1e-9
    np.testing.assert_allclose(ratio_of_errors(errors), 16.0, rtol=0.1)


def test_compiled_advance_equals_python_rk4_on_the_two_link_arm():
    """The compiled kernel is the same algorithm as rk4_python on ``derivative``."""
    robot = get("two_link").replace_link(0, viscous=0.3)
    plant = RigidArm(robot)
    x0 = np.array([0.3, -0.5, 0.7, 1.1])
    u = np.array([4.0, -2.0])
    compiled = plant.advance(0.2, x0, u, 1e-2, 5)
    python = rk4_python(plant.derivative, 0.2, x0, u, 1e-2, 5)
    np.testing.assert_allclose(compiled, python, rtol=1e-12, atol=1e-12)


# --- derivative, disturbance and extra torque ---------------------------------------------------
def test_derivative_is_forward_dynamics_with_the_books_disturbance_sign():
    """M q̈ + N + τ_d = u (3.92): the disturbance is subtracted from the applied torque."""
    robot = get("two_link")
    d = np.array([0.7, -1.3])
    plant = RigidArm(robot, disturbance=lambda t: np.tile(d, (np.size(t), 1)))
    q, qd, u = np.array([0.2, 0.4]), np.array([-0.3, 0.5]), np.array([10.0, 3.0])
    xdot = plant.derivative(0.0, np.concatenate([q, qd]), u)
    np.testing.assert_allclose(xdot[:2], qd)
    np.testing.assert_allclose(xdot[2:], forward_dynamics(robot, q, qd, u - d), rtol=1e-13)
    # the compiled kernel uses the same sign
    x1 = plant.advance(0.0, np.concatenate([q, qd]), u, 1e-2, 4)
    x1_py = rk4_python(plant.derivative, 0.0, np.concatenate([q, qd]), u, 1e-2, 4)
    np.testing.assert_allclose(x1, x1_py, rtol=1e-12, atol=1e-12)


def test_extra_torque_plant_matches_friction_in_the_robot():
    """extra_torque = b q̇ (integrated in Python) equals viscous friction b in the Robot."""
    b = np.array([0.5, 0.2])
    robot = get("two_link")
    with_friction = RigidArm(robot.replace_link(0, viscous=b[0]).replace_link(1, viscous=b[1]))
    with_extra = RigidArm(robot, extra_torque=lambda t, q, qd: b * qd)
    assert with_friction.compiled and not with_extra.compiled
    x0 = np.array([0.1, 0.2, 1.0, -1.0])
    u = np.array([2.0, 1.0])
    np.testing.assert_allclose(
        with_extra.advance(0.0, x0, u, 0.05, 10),
        with_friction.advance(0.0, x0, u, 0.05, 10),
        rtol=1e-12,
        atol=1e-12,
    )


def test_initial_state_and_disturbance_shapes_are_checked():
    plant = RigidArm(get("two_link"))
    np.testing.assert_array_equal(plant.initial_state([0.1, 0.2]), [0.1, 0.2, 0.0, 0.0])
    with pytest.raises(ValueError, match="q0 must have 2 entries"):
        plant.initial_state([0.1, 0.2, 0.3])
    with pytest.raises(ValueError, match="qd0 must have 2 entries"):
        plant.initial_state([0.1, 0.2], [1.0])
    bad = RigidArm(get("two_link"), disturbance=lambda t: np.zeros((np.size(t), 3)))
    with pytest.raises(ValueError, match=r"disturbance\(t\) must return shape"):
        bad.advance(0.0, np.zeros(4), np.zeros(2), 1e-3, 2)


def test_smooth_friction_is_integrated_in_compiled_code_like_its_python_form():
    """RigidArm(smooth_friction=c·atan(k q̇)) stays compiled and equals RK4 of its derivative."""
    from armcontrol.model.arms.triple_step import PAPER_FRICTION_LAW, triple_step_arm
    from armcontrol.sim.plants.base import rk4_python

    arm = RigidArm(triple_step_arm(), smooth_friction=PAPER_FRICTION_LAW)
    assert arm.compiled
    x0 = np.array([0.3, 0.2, 0.9, 0.02, -0.01, 0.005])  # slow joints: the arctan is steep here
    u = np.array([1.0, 60.0, 10.0])
    compiled = arm.advance(0.0, x0, u, 1e-3, 4)
    python = rk4_python(arm.derivative, 0.0, x0, u, 1e-3, 4)
    np.testing.assert_allclose(compiled, python, rtol=1e-12, atol=1e-14)
    without = RigidArm(triple_step_arm()).advance(0.0, x0, u, 1e-3, 4)
    assert np.abs(without - compiled).max() > 1e-5  # the friction is really applied


def test_smooth_friction_must_fit_the_arm():
    from armcontrol.model.smooth_friction import SmoothFriction

    with pytest.raises(ValueError, match="smooth_friction must be a SmoothFriction for the 2"):
        RigidArm(get("two_link"), smooth_friction=SmoothFriction([0.1, 0.2, 0.3]))
    with pytest.raises(ValueError, match="sharpness must be finite and > 0"):
        SmoothFriction([0.1], sharpness=0.0)


def test_a_disturbance_on_the_acceleration_is_the_joint_force_minus_M_d():
    """disturbance_on="acceleration" adds d to q̈ (compiled); the same as the Python joint
    force −M(q) d on the left side (integrated in Python)."""
    from armcontrol.model import inertia

    robot = get("two_link")

    def d(t):
        t = np.atleast_1d(t)
        return np.column_stack([3.0 * np.sin(2.0 * t), -np.cos(t)])

    on_acc = RigidArm(robot, disturbance=d, disturbance_on="acceleration")
    as_force = RigidArm(robot, extra_torque=lambda t, q, qd: -inertia(robot, q) @ d(t)[0])
    assert on_acc.compiled and not as_force.compiled
    x0 = np.array([0.3, -0.2, 0.5, 0.1])
    u = np.array([1.0, -2.0])
    np.testing.assert_allclose(
        on_acc.advance(0.4, x0, u, 0.05, 10), as_force.advance(0.4, x0, u, 0.05, 10),
        rtol=1e-12, atol=1e-12,
    )  # fmt: skip
    with pytest.raises(ValueError, match="disturbance_on must be one of"):
        RigidArm(robot, disturbance_on="joint")
