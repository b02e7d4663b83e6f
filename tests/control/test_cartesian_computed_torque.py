"""Cartesian computed torque (book §4.7, (4.142) with the §3.5 task-space dynamics).

Proves: the law Jᵀ(M'a + N') equals the joint-space form M J⁻¹(a − J̇q̇) + N of (4.142) at
random states; with an exact model the Cartesian error of the ex. 4.4-1 two-link arm (rows x, y)
tracking a circle follows the analytic solution of ë_y + K_v ė_y + K_p e_y = 0; on the PUMA 560
(all six rows, 4×4 pose reference) a small static orientation offset is removed (the error,
computed as ½(n×n_d + o×o_d + a×a_d) = k sin φ, decays) while the position stays put; the
controller's orientation error is k sin φ for that offset at t = 0.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from armcontrol.control import CartesianComputedTorque, Measurement
from armcontrol.model import fkine, jacobian, jacobian_dot, two_velocity
from armcontrol.model.arms import get
from armcontrol.model.arms.puma560 import nominal_configuration, puma560
from armcontrol.model.spatial import rotx, roty, rotz
from armcontrol.sim import RigidArm, simulate
from armcontrol.trajectory import Reference

TWO_LINK = get("two_link", parameter_set="ex4.4-1")
KP, KV = 100.0, 20.0  # ω_n = 10, critical damping
CENTER, RADIUS, OMEGA = np.array([1.2, 0.6]), 0.3, 2.0


def circle(t):
    c, s = np.cos(OMEGA * t), np.sin(OMEGA * t)
    y = CENTER + RADIUS * np.array([c, s])
    yd = RADIUS * OMEGA * np.array([-s, c])
    ydd = -(OMEGA**2) * RADIUS * np.array([c, s])
    return y, yd, ydd


def joint_dummy(n):
    zero = np.zeros(n)

    def ref(t, order=0):
        return Reference(zero, zero, zero)

    return ref


@pytest.mark.slow
@settings(max_examples=25)
@given(seed=st.integers(0, 10_000))
def test_task_space_form_equals_joint_space_form_4_142(seed):
    rng = np.random.default_rng(seed)
    q = rng.uniform(-1.0, 1.0, 2) + np.array([0.0, 1.2])  # keep away from q2 = 0 (singular)
    qd = rng.normal(size=2)
    ctl = CartesianComputedTorque.create(TWO_LINK, KP, KV, circle, rows=(0, 1))
    t = rng.uniform(0, 3)
    tau = ctl.torque(t, Measurement(q, qd), joint_dummy(2)(t), np.zeros(0))
    y_d, yd_d, ydd_d = circle(t)
    J = jacobian(TWO_LINK, q)[:2]
    Jd = jacobian_dot(TWO_LINK, q, qd)[:2]
    e = y_d - fkine(TWO_LINK, q)[:2, 3]
    a = ydd_d + KV * (yd_d - J @ qd) + KP * e
    expected = two_velocity(TWO_LINK, q, qd, qd, np.linalg.solve(J, a - Jd @ qd))
    assert np.allclose(tau, expected, rtol=1e-9, atol=1e-9)


@pytest.mark.slow
def test_exact_model_gives_the_cartesian_error_system():
    q0, qd0 = np.array([0.2, 1.3]), np.zeros(2)
    ctl = CartesianComputedTorque.create(TWO_LINK, KP, KV, circle, rows=(0, 1))
    res = simulate(RigidArm(TWO_LINK), ctl, joint_dummy(2), 1.0, q0=q0, qd0=qd0,
                   method="DOP853", rtol=1e-10, atol=1e-10, output_interval=0.01)  # fmt: skip
    p = np.array([fkine(TWO_LINK, q)[:2, 3] for q in res.q])
    e = np.array([circle(t)[0] for t in res.t]) - p
    e0 = circle(0.0)[0] - fkine(TWO_LINK, q0)[:2, 3]
    ed0 = circle(0.0)[1] - jacobian(TWO_LINK, q0)[:2] @ qd0
    w = np.sqrt(KP)  # critically damped: e(t) = (e0 + (ė0 + ω e0) t) e^{−ωt}
    t = res.t[:, None]
    analytic = (e0 + (ed0 + w * e0) * t) * np.exp(-w * t)
    assert np.max(np.abs(e0)) > 0.05  # a real initial error
    assert np.max(np.abs(e - analytic)) < 1e-6


@pytest.mark.slow
def test_orientation_offset_on_puma_decays():
    robot = puma560(friction=False)
    q0 = nominal_configuration() + np.array([0.1, -0.2, 0.3, 0.2, -0.3, 0.1])
    T0 = fkine(robot, q0)
    axis, phi = np.array([1.0, 2.0, -1.0]) / np.sqrt(6.0), 0.1
    # Rot(k, φ) by Rodrigues' formula
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    Rk = np.eye(3) + np.sin(phi) * K + (1 - np.cos(phi)) * K @ K
    Td = T0.copy()
    Td[:3, :3] = Rk @ T0[:3, :3]  # R_d = Rot(k, φ) R in the base frame

    def static_pose(t):
        return Td, np.zeros(6), np.zeros(6)

    ctl = CartesianComputedTorque.create(robot, KP, KV, static_pose)
    e_start = ctl.task_error(q0, Td)
    assert np.allclose(e_start[3:], np.sin(phi) * axis, atol=1e-12)  # e_o = k sin φ
    assert np.allclose(e_start[:3], 0.0, atol=1e-12)
    res = simulate(RigidArm(robot), ctl, joint_dummy(6), 1.5, q0=q0, period=1e-3, substeps=2)
    errs = np.array([ctl.task_error(q, Td) for q in res.q[::100]])
    norms = np.linalg.norm(errs[:, 3:], axis=1)
    assert norms[-1] < 1e-3 * norms[0]
    # small φ: close to the linear error system's (1 + ω_n t) e^{−ω_n t} (measured within 0.3 %)
    t = res.t[::100][:11]
    assert np.allclose(norms[:11] / norms[0], (1 + 10 * t) * np.exp(-10 * t), rtol=0.02, atol=1e-4)
    assert np.all(np.diff(norms) <= 1e-12)  # decays monotonically (critical damping, small φ)
    assert np.max(np.abs(errs[:, :3])) < 1e-3  # the tool point stays where it was


def test_uses_the_orientation_error_of_4_150():
    """The error the controller uses is ½(n×n_d + o×o_d + a×a_d), not e.g. its negative."""
    robot = puma560(friction=False)
    q = nominal_configuration() + 0.2
    T = fkine(robot, q)
    Td = T.copy()
    Td[:3, :3] = rotz(0.3) @ roty(-0.2) @ rotx(0.1) @ T[:3, :3]
    ctl = CartesianComputedTorque.create(robot, KP, KV, lambda t: (Td, np.zeros(6), np.zeros(6)))
    R, Rd = T[:3, :3], Td[:3, :3]
    expected = 0.5 * sum(np.cross(R[:, i], Rd[:, i]) for i in range(3))
    assert np.allclose(ctl.task_error(q, Td)[3:], expected, atol=1e-14)


def test_refuses_bad_input():
    with pytest.raises(ValueError, match="square"):
        CartesianComputedTorque.create(TWO_LINK, KP, KV, circle, rows=(0, 1, 2))
    with pytest.raises(ValueError, match="rows"):
        CartesianComputedTorque.create(TWO_LINK, KP, KV, circle, rows=(0, 7))
    ctl = CartesianComputedTorque.create(TWO_LINK, KP, KV, circle, rows=(0, 5))
    with pytest.raises(ValueError, match="pose"):
        ctl.task_error(np.array([0.2, 1.0]), np.zeros(2))
    bad = CartesianComputedTorque.create(
        TWO_LINK, KP, KV, lambda t: (np.zeros(2),) * 3, rows=(0, 1)
    )
    with pytest.raises(ValueError, match="singular"):
        bad.torque(0.0, Measurement(np.zeros(2), np.zeros(2)), joint_dummy(2)(0.0), np.zeros(0))
