"""Core kinematics (book app. A) against independent formulations.

Oracles: central finite differences of fkine (linear rows, angular velocity from Ṙ Rᵀ, J̇),
complex-step differentiation of the book's A-matrix product (∂p/∂q, (A.3.34)), the A matrices of
spatial.dh_standard / dh_modified multiplied out (A.2.7), a potential-energy virtual-work check
of τ = JᵀF (A.3.10), and closed forms (two-link manipulability, k sin φ).
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from armcontrol.model import (
    Link,
    Robot,
    fkine,
    jacobian,
    jacobian_dot,
    jacobian_dot_qd,
    kinematics,
    link_frames,
    manipulability,
    spatial,
)

from arms_for_tests import random_arm

H = 1e-6  # central-difference step: truncation ~1e-12, rounding ~1e-10

seeds = st.integers(0, 10_000)
joint_types = st.text(alphabet="RP", min_size=1, max_size=7)
conventions = st.sampled_from(["standard", "modified"])


def arm_and_state(seed: int, joints: str, convention: str):
    """A random DH arm with a random tool, and a random (q, q̇)."""
    rng = np.random.default_rng(seed + 1)
    tool = spatial.homogeneous(
        Rotation.random(random_state=seed).as_matrix(), rng.uniform(-0.3, 0.3, 3)
    )
    n = len(joints)
    robot = random_arm(seed, n=n, joints=joints, convention=convention).replace(tool=tool)
    return robot, rng.uniform(-np.pi, np.pi, n), rng.uniform(-2.0, 2.0, n)


def vee(S: np.ndarray) -> np.ndarray:
    """The vector of the skew-symmetric part of S."""
    A = 0.5 * (S - S.T)
    return np.array([A[2, 1], A[0, 2], A[1, 0]])


def a_matrix(link: Link, qi, convention: str) -> np.ndarray:
    """A_i of the book (A.2.1), or the modified-DH one, with the joint variable qi applied."""
    theta = link.theta + (qi if link.joint == "R" else 0.0)
    d = link.d + (qi if link.joint == "P" else 0.0)
    A = spatial.dh_standard if convention == "standard" else spatial.dh_modified
    return A(link.a, link.alpha, d, theta)


def chain(robot: Robot, q) -> list[np.ndarray]:
    """[base, base·A_1, …, base·A_1⋯A_n] by (A.2.7) (works for complex q)."""
    T = [np.asarray(robot.base, dtype=complex if np.iscomplexobj(q) else float)]
    for link, qi in zip(robot.links, q, strict=True):
        T.append(T[-1] @ a_matrix(link, qi, robot.convention))
    return T


@given(seed=seeds, joints=joint_types, convention=conventions)
def test_linear_rows_are_finite_differences_of_position(seed, joints, convention):
    robot, q, _ = arm_and_state(seed, joints, convention)
    n = robot.n
    J = jacobian(robot, q)
    for i in range(n):
        dq = np.zeros(n)
        dq[i] = H
        fd = (fkine(robot, q + dq)[:3, 3] - fkine(robot, q - dq)[:3, 3]) / (2 * H)
        np.testing.assert_allclose(J[:3, i], fd, atol=1e-7)


@given(seed=seeds, joints=joint_types, convention=conventions)
def test_angular_rows_are_the_angular_velocity_from_rdot_rt(seed, joints, convention):
    robot, q, _ = arm_and_state(seed, joints, convention)
    n = robot.n
    J = jacobian(robot, q)
    R = fkine(robot, q)[:3, :3]
    for i in range(n):
        dq = np.zeros(n)
        dq[i] = H
        Rdot = (fkine(robot, q + dq)[:3, :3] - fkine(robot, q - dq)[:3, :3]) / (2 * H)
        np.testing.assert_allclose(J[3:, i], vee(Rdot @ R.T), atol=1e-7)
        if robot.links[i].joint == "P":
            np.testing.assert_array_equal(J[3:, i], 0.0)  # σ_i = 0 (A.3.36)


@given(seed=seeds, joints=joint_types, convention=conventions)
def test_jacobian_dot_is_the_derivative_of_j_along_qd(seed, joints, convention):
    robot, q, qd = arm_and_state(seed, joints, convention)
    fd = (jacobian(robot, q + H * qd) - jacobian(robot, q - H * qd)) / (2 * H)
    np.testing.assert_allclose(jacobian_dot(robot, q, qd), fd, atol=1e-6)
    np.testing.assert_allclose(jacobian_dot_qd(robot, q, qd), fd @ qd, atol=1e-6)


@given(seed=seeds, joints=joint_types, convention=conventions)
def test_books_dp_dq_equals_the_cross_product_form(seed, joints, convention):
    """(A.3.34) J_p = ∂p/∂q (complex step) = z_{i−1} × (p − p_{i−1}) or z_{i−1}; J_o (A.3.35)."""
    robot, q, _ = arm_and_state(seed, joints, convention)
    n = robot.n
    tool_point = np.append(robot.tool[:3, 3], 1.0)
    dp_dq = np.empty((3, n))
    for i in range(n):
        qc = q.astype(complex)
        qc[i] += 1e-30j
        dp_dq[:, i] = (chain(robot, qc)[-1] @ tool_point)[:3].imag / 1e-30
    T = chain(robot, q)
    p = (T[-1] @ tool_point)[:3]
    cross_form = np.empty((6, n))
    for i, link in enumerate(robot.links):
        # the joint-i axis: z_{i−1} (standard DH) or z_i (modified DH, the frame the joint moves)
        F = T[i] if convention == "standard" else T[i + 1]
        z, o = F[:3, 2], F[:3, 3]
        revolute = link.joint == "R"
        cross_form[:3, i] = np.cross(z, p - o) if revolute else z
        cross_form[3:, i] = z if revolute else 0.0  # σ_i z_{i−1} (A.3.35)
    np.testing.assert_allclose(dp_dq, cross_form[:3], atol=1e-12)
    np.testing.assert_allclose(jacobian(robot, q), cross_form, atol=1e-12)


@given(seed=seeds, joints=joint_types, convention=conventions)
def test_link_frames_are_products_of_a_matrices(seed, joints, convention):
    """T_i = base · A_1 ⋯ A_i (A.2.7), tool pose T = T_n · tool (A.2.9)–(A.2.11)."""
    robot, q, _ = arm_and_state(seed, joints, convention)
    T = chain(robot, q)
    np.testing.assert_allclose(link_frames(robot, q), np.stack(T[1:]), atol=1e-12)
    np.testing.assert_allclose(fkine(robot, q), T[-1] @ robot.tool, atol=1e-12)
    A = kinematics.link_transforms(robot, q)
    for i, link in enumerate(robot.links):
        np.testing.assert_allclose(A[i], a_matrix(link, q[i], convention), atol=1e-12)


@pytest.mark.slow
@given(seed=seeds, joints=joint_types, convention=conventions)
def test_joint_torque_jt_f_passes_a_virtual_work_check(seed, joints, convention):
    """τ = JᵀF (A.3.10): for a tool spring U = ½k_p|p − p₀|² + ½k_o φ² (φ the angle of R R₀ᵀ),
    the spring's wrench F = [−k_p(p − p₀); −k_o φ k] does virtual work τᵀdq = −dU, so
    JᵀF = −∂U/∂q."""
    robot, q, _ = arm_and_state(seed, joints, convention)
    n = robot.n
    rng = np.random.default_rng(seed)
    T = fkine(robot, q)
    p0 = T[:3, 3] + rng.uniform(-0.5, 0.5, 3)
    R0 = Rotation.from_rotvec(rng.uniform(-1.0, 1.0, 3)).as_matrix() @ T[:3, :3]
    kp, ko = 3.0, 2.0

    def spring_energy(qq):
        Tq = fkine(robot, qq)
        phi = Rotation.from_matrix(Tq[:3, :3] @ R0.T).as_rotvec()  # φ k, |φ| < π here
        return 0.5 * kp * np.sum((Tq[:3, 3] - p0) ** 2) + 0.5 * ko * phi @ phi

    rotvec = Rotation.from_matrix(T[:3, :3] @ R0.T).as_rotvec()
    F = np.concatenate([-kp * (T[:3, 3] - p0), -ko * rotvec])
    tau = jacobian(robot, q).T @ F
    grad = np.empty(n)
    for i in range(n):
        dq = np.zeros(n)
        dq[i] = H
        grad[i] = (spring_energy(q + dq) - spring_energy(q - dq)) / (2 * H)
    np.testing.assert_allclose(tau, -grad, atol=1e-6)


@pytest.mark.slow
@given(seed=seeds, convention=conventions)
def test_manipulability_is_abs_det_j_for_a_square_jacobian(seed, convention):
    robot, q, _ = arm_and_state(seed, "RRPRRR", convention)
    J = jacobian(robot, q)
    w = manipulability(robot, q)
    assert w == pytest.approx(abs(np.linalg.det(J)), rel=1e-9, abs=1e-12)
    sub = manipulability(robot, q, rows=(0, 1, 2))
    assert sub == pytest.approx(np.sqrt(np.linalg.det(J[:3] @ J[:3].T)), rel=1e-9, abs=1e-12)


def two_link(a1: float = 2.0, a2: float = 2.0) -> Robot:
    return Robot(links=(Link(a=a1), Link(a=a2)), name="two-link")


@given(
    theta1=st.floats(-np.pi, np.pi),
    theta2=st.floats(-np.pi, np.pi),
    a1=st.floats(0.2, 3.0),
    a2=st.floats(0.2, 3.0),
)
def test_two_link_manipulability_is_a1_a2_abs_sin_theta2(theta1, theta2, a1, a2):
    w = manipulability(two_link(a1, a2), [theta1, theta2], rows=(0, 1))
    # abs: √det(JJᵀ) carries a rounding floor of about √ε·‖J‖² (~1e-8 here) at the singularity
    assert w == pytest.approx(a1 * a2 * abs(np.sin(theta2)), rel=1e-9, abs=1e-7)


@pytest.mark.parametrize("theta2", [0.0, np.pi])
def test_two_link_manipulability_vanishes_at_the_straight_and_folded_elbow(theta2):
    robot = two_link(2.0, 1.5)
    assert manipulability(robot, [0.7, theta2], rows=(0, 1)) < 1e-7  # √det rounding floor
    assert manipulability(robot, [0.7, theta2 + 0.3], rows=(0, 1)) > 0.1
    assert kinematics.condition_number(robot, [0.7, theta2 + 1e-9], rows=(0, 1)) > 1e8


@given(seed=seeds, angle=st.floats(1e-3, np.pi - 1e-3))
def test_orientation_error_is_k_sin_phi(seed, angle):
    """(4.149)–(4.150): for R_d = Rot(k, φ) R, ½(n × n_d + o × o_d + a × a_d) = k sin φ, any φ."""
    rng = np.random.default_rng(seed)
    k = rng.normal(size=3)
    k /= np.linalg.norm(k)
    R = Rotation.random(random_state=seed).as_matrix()
    Rd = Rotation.from_rotvec(angle * k).as_matrix() @ R
    np.testing.assert_allclose(kinematics.orientation_error(R, Rd), k * np.sin(angle), atol=1e-12)
    np.testing.assert_allclose(kinematics.orientation_error(R, R), 0.0, atol=1e-15)


def test_fkine_path_equals_fkine_at_every_row():
    from armcontrol.model.arms.puma560 import puma560
    from armcontrol.model.kinematics import fkine_path

    robot = puma560()
    Q = np.random.default_rng(7).uniform(-3, 3, (40, 6))
    expected = np.array([fkine(robot, q) for q in Q])
    np.testing.assert_allclose(fkine_path(robot, Q), expected, rtol=0, atol=1e-14)
    with pytest.raises(ValueError, match=r"Q must have shape \(N, 6\)"):
        fkine_path(robot, Q[:, :5])
