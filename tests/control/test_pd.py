"""Independent-joint PD control τ = K_p e + K_v ė (book §4.4, e = q_d − q)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.optimize import fsolve

from armcontrol.control import PD, Measurement, Reference
from armcontrol.model import gravity
from armcontrol.model.arms import get
from armcontrol.sim import RigidArm, simulate
from armcontrol.trajectory import Sinusoid

vectors = st.lists(st.floats(-10, 10, allow_nan=False), min_size=3, max_size=3).map(np.array)


@given(vectors, vectors, vectors, vectors)
def test_torque_is_kp_e_plus_kv_edot(q, qd, q_ref, qd_ref):
    kp = np.array([[50.0, 1.0, 0.0], [1.0, 40.0, 2.0], [0.0, 2.0, 30.0]])
    kv = np.array([5.0, 6.0, 7.0])
    ctl = PD.create(3, kp, kv)
    tau = ctl.torque(0.0, Measurement(q, qd), Reference(q_ref, qd_ref, np.zeros(3)), np.zeros(0))
    np.testing.assert_allclose(tau, kp @ (q_ref - q) + kv * (qd_ref - qd), rtol=1e-12, atol=1e-9)


def test_scalar_vector_and_matrix_gains_agree():
    a = PD.create(2, 7.0, 3.0)
    b = PD.create(2, [7.0, 7.0], [3.0, 3.0])
    c = PD.create(2, 7.0 * np.eye(2), 3.0 * np.eye(2))
    for ctl in (b, c):
        np.testing.assert_array_equal(ctl.kp, a.kp)
        np.testing.assert_array_equal(ctl.kv, a.kv)
    assert a.state_size() == 0 and a.initial_state(0.0, None, None).shape == (0,)


@pytest.mark.parametrize(
    "kp, kv, message",
    [
        ([1.0, 2.0, 3.0], 1.0, "gain kp must be a scalar, 2 numbers or an 2×2 matrix; got 3"),
        (1.0, [1.0], "gain kv must be a scalar, 2 numbers or an 2×2 matrix; got 1 numbers"),
        (np.eye(3), 1.0, r"gain kp .* got shape \(3, 3\)"),
        (1.0, np.ones((2, 3)), r"gain kv .* got shape \(2, 3\)"),
        (np.ones((2, 2, 2)), 1.0, r"gain kp .* got shape \(2, 2, 2\)"),
        ([1.0, np.nan], 1.0, "gain kp must be finite"),
        (1.0, np.inf, "gain kv must be finite"),
    ],
)
def test_wrong_gains_are_refused(kp, kv, message):
    with pytest.raises(ValueError, match=message):
        PD.create(2, kp, kv)


def test_gains_are_read_only():
    ctl = PD.create(2, 1.0, 1.0)
    with pytest.raises(ValueError):
        ctl.kp[0, 0] = 5.0


@pytest.mark.slow
@pytest.mark.book
def test_pd_leaves_a_gravity_offset_that_shrinks_with_kp():
    """Ex. 4.4-4a / §4.4: PD without gravity compensation settles where K_p e = G(q), so the
    offset e_ss ≈ K_p⁻¹ G(q_d) falls as 1/k_p (two-link arm, set point q_d)."""
    robot = get("two_link")
    q_d = np.array([0.5, 0.3])
    reference = Sinusoid.create(q_d, amplitude=0.0)
    offsets = []
    for kp in (200.0, 800.0, 3200.0):
        kv = 2.0 * np.sqrt(kp * np.array([6.0, 1.0]))  # ≈ critically damped per joint
        result = simulate(
            RigidArm(robot), PD.create(2, kp, kv), reference, 4.0, output_interval=0.1,
            method="DOP853", q0=q_d, rtol=1e-10, atol=1e-10,
        )  # fmt: skip
        # the equilibrium, found independently: K_p (q_d − q) = G(q)
        q_eq = fsolve(lambda q, kp=kp: kp * (q_d - q) - gravity(robot, q), q_d, xtol=1e-13)
        np.testing.assert_allclose(result.q[-1], q_eq, rtol=0, atol=1e-6)
        np.testing.assert_allclose(result.qd[-1], 0.0, atol=1e-5)
        offsets.append(result.error[-1])
    offsets = np.array(offsets)
    assert np.all(np.abs(offsets[0]) > 0.01)  # a real offset, on both joints
    np.testing.assert_array_less(np.abs(offsets[1:]), np.abs(offsets[:-1]))
    # e_ss → K_p⁻¹ G(q_d): quadrupling k_p divides it by ≈ 4
    np.testing.assert_allclose(offsets[1] / offsets[2], 4.0, rtol=0.05)
    np.testing.assert_allclose(offsets[2] * 3200.0, gravity(robot, q_d), rtol=0.05)
