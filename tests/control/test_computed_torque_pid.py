"""Computed torque with a PID outer loop (book §4.4.3, (4.68)–(4.72)).

By simulation of the ex. 4.4-1 two-link arm: a constant disturbance τ_d at a set point is
rejected with zero steady-state error, where the PD loop keeps e = K_p⁻¹ M(q)⁻¹ τ_d; with an
exact model the error follows the third-order system (4.72) exactly; the digital form (forward
Euler integral, ZOH) also rejects the disturbance.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.linalg import expm

from armcontrol.control import ComputedTorquePD, ComputedTorquePID, Measurement
from armcontrol.model import forward_dynamics, inertia
from armcontrol.model.arms import get
from armcontrol.sim import RigidArm, simulate
from armcontrol.trajectory import Reference, Sinusoid

ROBOT = get("two_link", parameter_set="ex4.4-1")
# triple pole at s = −10: s³ + 30 s² + 300 s + 1000
KP, KV, KI = 300.0, 30.0, 1000.0
SET_POINT = np.array([0.5, -0.3])
TAU_D = np.array([5.0, -3.0])
TIGHT = dict(method="DOP853", rtol=1e-10, atol=1e-10, output_interval=0.01)


def set_point(t, order=0):
    return Reference(SET_POINT, np.zeros(2), np.zeros(2))


def constant_disturbance(t):
    return np.tile(TAU_D, (np.size(t), 1))


def pd_offset() -> np.ndarray:
    """At rest M(q) K_p e = τ_d with q = q_d − e: the fixed point e = K_p⁻¹ M(q_d − e)⁻¹ τ_d."""
    e = np.zeros(2)
    for _ in range(100):
        e = np.linalg.solve(inertia(ROBOT, SET_POINT - e), TAU_D) / KP
    return e


@pytest.mark.slow
def test_pid_rejects_a_constant_disturbance_where_pd_leaves_an_offset():
    plant = RigidArm(ROBOT, disturbance=constant_disturbance)
    pd = simulate(plant, ComputedTorquePD.create(ROBOT, KP, KV), set_point, 3.0, **TIGHT)
    pid = simulate(plant, ComputedTorquePID.create(ROBOT, KP, KV, KI), set_point, 3.0, **TIGHT)
    offset = pd_offset()
    assert np.min(np.abs(offset)) > 0.03
    np.testing.assert_allclose(pd.error[-1], offset, rtol=1e-6)
    assert np.max(np.abs(pid.error[-1])) < 1e-7
    # the integral settles where K_i ε = M⁻¹ τ_d cancels the disturbance
    w = np.linalg.solve(inertia(ROBOT, SET_POINT), TAU_D)
    np.testing.assert_allclose(KI * pid.controller_state[-1], w, rtol=1e-6)
    # the disturbance did move the arm (the test is not trivially at rest)
    assert np.max(np.abs(pid.error)) > 0.01


@pytest.mark.slow
def test_digital_pid_rejects_the_disturbance_too():
    """Sampled at T = 1 ms: ε_{k+1} = ε_k + T e_k (the base class' Euler update), ZOH torque."""
    plant = RigidArm(ROBOT, disturbance=constant_disturbance)
    ctl = ComputedTorquePID.create(ROBOT, KP, KV, KI)
    r = simulate(plant, ctl, set_point, 3.0, period=1e-3)
    assert np.max(np.abs(r.error[-1])) < 1e-6
    assert np.max(np.abs(r.error)) > 0.01


@pytest.mark.slow
def test_exact_model_error_is_the_third_order_solution():
    """Plant = model, no disturbance, e(0) ≠ 0, ε(0) = 0 on a sinusoid: the simulated
    [ε; e; ė](t) equals expm(A t) [ε; e; ė](0) with A from (4.72)."""
    reference = Sinusoid.create([0.3, -0.4], amplitude=0.5, period=2.0)
    ctl = ComputedTorquePID.create(ROBOT, [KP, 100.0], [KV, 20.0], [KI, 200.0])
    e0, ed0 = np.array([0.1, -0.05]), np.array([0.0, 0.2])
    ref0 = reference(0.0)
    r = simulate(RigidArm(ROBOT), ctl, reference, 1.0, q0=ref0.q - e0, qd0=ref0.qd - ed0, **TIGHT)
    A = ctl.error_system_matrix()
    x0 = np.concatenate([np.zeros(2), e0, ed0])
    expected = np.array([expm(A * t) @ x0 for t in r.t])
    ed = r.qd_ref - r.qd
    np.testing.assert_allclose(r.controller_state, expected[:, :2], atol=1e-8)
    np.testing.assert_allclose(r.error, expected[:, 2:4], atol=1e-8)
    np.testing.assert_allclose(ed, expected[:, 4:], atol=1e-7)
    assert np.max(np.abs(r.error)) > 0.05  # a real transient was compared


@given(st.integers(0, 10_000))
def test_exact_model_closes_the_loop_to_the_pid_error_equation(seed):
    """At any state: ë + K_v ė + K_p e + K_i ε = 0 (4.70, w = 0), and ε̇ = e (4.71)."""
    rng = np.random.default_rng(seed)
    q, qd, eps = rng.uniform(-2, 2, (3, 2))
    ref = Reference(*rng.uniform(-2, 2, (3, 2)))
    kp, kv, ki = np.diag([80.0, 50.0]), np.diag([15.0, 9.0]), np.diag([90.0, 40.0])
    ctl = ComputedTorquePID.create(ROBOT, kp, kv, ki)
    meas = Measurement(q, qd)
    qdd = forward_dynamics(ROBOT, q, qd, ctl.torque(0.0, meas, ref, eps))
    e, ed, edd = ref.q - q, ref.qd - qd, ref.qdd - qdd
    np.testing.assert_allclose(edd + kv @ ed + kp @ e + ki @ eps, 0.0, atol=1e-8)
    np.testing.assert_allclose(ctl.state_rate(0.0, meas, ref, eps), e)
    np.testing.assert_allclose(ctl.discrete_update(0.0, meas, ref, eps, 0.01), eps + 0.01 * e)


def test_error_system_poles_are_the_roots_of_the_per_joint_cubic():
    """Eigenvalues of (4.72) = roots of s³ + k_v s² + k_p s + k_i for each joint (notes §4 #6)."""
    ctl = ComputedTorquePID.create(ROBOT, [KP, 100.0], [KV, 20.0], [KI, 200.0])
    roots = np.concatenate([np.roots([1, KV, KP, KI]), np.roots([1, 20.0, 100.0, 200.0])])
    eig = np.linalg.eigvals(ctl.error_system_matrix())
    np.testing.assert_allclose(np.sort_complex(eig), np.sort_complex(roots), atol=1e-3)
    assert np.all(eig.real < 0)


def test_bad_input_is_refused_with_the_field_named():
    with pytest.raises(ValueError, match="ki"):
        ComputedTorquePID.create(ROBOT, KP, KV, [1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match="integral0"):
        ComputedTorquePID.create(ROBOT, KP, KV, KI, integral0=[0.0])
    ctl = ComputedTorquePID.create(ROBOT, KP, KV, KI, integral0=[0.1, 0.2])
    assert ctl.state_size() == 2 and ctl.state_names() == ["integral_e1", "integral_e2"]
    np.testing.assert_array_equal(ctl.initial_state(0.0, None, None), [0.1, 0.2])
