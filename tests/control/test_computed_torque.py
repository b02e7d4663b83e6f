"""Computed-torque PD τ = M̂(q̈_d + K_v ė + K_p e) + N̂ (book (4.32)–(4.37)).

With the exact model the closed loop is ë + K_v ė + K_p e = 0 (4.37): here as an algebraic
identity at random states (the simulated error against the analytic solution is in
tests/sim/test_simulate.py).
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from armcontrol.control import ComputedTorquePD, Measurement, Reference
from armcontrol.model import coriolis, forward_dynamics, friction, gravity, inertia
from armcontrol.model.arms import get
from armcontrol.sim import RigidArm, simulate
from armcontrol.trajectory import Sinusoid

from arms_for_tests import random_arm, random_state

ARM = random_arm(11, n=4, friction=True)
KP = np.diag([100.0, 80.0, 60.0, 40.0])
KV = np.array([20.0, 18.0, 15.0, 12.0])


def random_reference(seed: int, n: int) -> Reference:
    rng = np.random.default_rng(seed + 1000)
    return Reference(rng.uniform(-2, 2, n), rng.uniform(-2, 2, n), rng.uniform(-3, 3, n))


@pytest.mark.slow
@given(st.integers(0, 10_000))
def test_torque_is_the_model_inverse_dynamics_of_the_outer_loop(seed):
    """τ = M(q) a + V_m(q, q̇) q̇ + G(q) + F(q̇), a = q̈_d + K_v ė + K_p e, from the model's
    separate terms (the controller uses one Newton–Euler pass)."""
    q, qd, _ = random_state(ARM, seed)
    ref = random_reference(seed, ARM.n)
    ctl = ComputedTorquePD.create(ARM, KP, KV)
    tau = ctl.torque(0.0, Measurement(q, qd), ref, np.zeros(0))
    a = ref.qdd + KV * (ref.qd - qd) + KP @ (ref.q - q)
    expected = inertia(ARM, q) @ a + coriolis(ARM, q, qd) @ qd + gravity(ARM, q) + friction(ARM, qd)
    np.testing.assert_allclose(tau, expected, rtol=1e-10, atol=1e-9)


@pytest.mark.slow
@given(st.integers(0, 10_000))
def test_exact_model_closes_the_loop_to_the_linear_error_dynamics(seed):
    """Plant = model: q̈ = forward_dynamics(τ) gives ë + K_v ė + K_p e = 0 at any state (4.37)."""
    q, qd, _ = random_state(ARM, seed)
    ref = random_reference(seed, ARM.n)
    tau = ComputedTorquePD.create(ARM, KP, KV).torque(0.0, Measurement(q, qd), ref, np.zeros(0))
    qdd = forward_dynamics(ARM, q, qd, tau)
    e, ed, edd = ref.q - q, ref.qd - qd, ref.qdd - qdd
    np.testing.assert_allclose(edd + KV * ed + KP @ e, 0.0, atol=1e-8)


@pytest.mark.slow
def test_model_errors_break_the_linear_error_dynamics():
    """Approximate computed torque: the plant carries a payload the controller does not know, so
    the simulated error leaves the solution of ë + K_v ė + K_p e = 0 (which from e(0) = ė(0) = 0
    is e ≡ 0)."""
    robot = get("two_link")
    reference = Sinusoid.create([0.3, -0.4], amplitude=0.5, period=2.0)
    ctl = ComputedTorquePD.create(robot, 100, 20)
    q0 = reference(0.0).q
    qd0 = reference(0.0).qd
    kw = dict(output_interval=0.01, method="DOP853", rtol=1e-11, atol=1e-11, q0=q0, qd0=qd0)
    exact = simulate(RigidArm(robot), ctl, reference, 1.0, **kw)
    loaded = RigidArm(robot.with_payload(1.0, np.zeros(3), np.zeros((3, 3))))
    approximate = simulate(loaded, ctl, reference, 1.0, **kw)
    assert np.max(np.abs(exact.error)) < 1e-8
    assert np.max(np.abs(approximate.error)) > 1e-3


def test_gains_accept_scalars_vectors_and_matrices():
    robot = get("two_link")
    a = ComputedTorquePD.create(robot, 100.0, 20.0)
    b = ComputedTorquePD.create(robot, [100.0, 100.0], 20.0 * np.eye(2))
    np.testing.assert_array_equal(a.kp, b.kp)
    np.testing.assert_array_equal(a.kv, b.kv)
    assert a.n == 2 and a.state_size() == 0


@pytest.mark.parametrize(
    "kp, kv, message",
    [
        ([100.0, 100.0, 100.0], 20.0, "gain kp must be a scalar, 2 numbers or an 2×2 matrix"),
        (100.0, np.eye(3), r"gain kv .* got shape \(3, 3\)"),
        (np.ones((2, 1)), 20.0, r"gain kp .* got shape \(2, 1\)"),
        (100.0, [20.0, np.nan], "gain kv must be finite"),
    ],
)
def test_wrong_gains_are_refused(kp, kv, message):
    with pytest.raises(ValueError, match=message):
        ComputedTorquePD.create(get("two_link"), kp, kv)
