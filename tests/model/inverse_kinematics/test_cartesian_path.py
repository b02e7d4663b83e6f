"""Cartesian path → joint space: q = IK(p), q̇ = J⁻¹ṗ, q̈ = J⁻¹(p̈ − J̇q̇).

Book ex. 4.2-1, (A.3.3), (A.3.7).
"""

from __future__ import annotations

import numpy as np
import pytest

from armcontrol.model import Link, Robot, fkine, jacobian, jacobian_dot
from armcontrol.model.arms.puma560 import puma560
from armcontrol.model.inverse_kinematics import TwoLinkPlanarIK, cartesian_to_joint, two_link_ik

from arms_for_tests import random_arm

TWO_LINK = Robot(links=(Link(a=2.0), Link(a=2.0)), name="ex. 4.2-1 arm")


def circle(t):
    """Ex. 4.2-1 (4.7)–(4.8): x = 2 + ½cos t, y = 1 + ½sin t, and its derivatives."""
    c, s = np.cos(t), np.sin(t)
    p = np.stack([2 + 0.5 * c, 1 + 0.5 * s], axis=1)
    pd = np.stack([-0.5 * s, 0.5 * c], axis=1)
    pdd = np.stack([-0.5 * c, -0.5 * s], axis=1)
    return p, pd, pdd


def derivative(f, t):
    """Fourth-order central differences in the interior (uniform t)."""
    h = t[1] - t[0]
    return (f[:-4] - 8 * f[1:-3] + 8 * f[3:-1] - f[4:]) / (12 * h)


@pytest.mark.slow
@pytest.mark.book
@pytest.mark.parametrize("elbow", ["down", "up"])
def test_circle_of_ex_4_2_1_agrees_with_numerical_differentiation(elbow):
    t = np.linspace(0.0, 2 * np.pi, 1001)
    p, pd, pdd = circle(t)
    ik = TwoLinkPlanarIK.from_robot(TWO_LINK, elbow)
    path = cartesian_to_joint(TWO_LINK, p, pd, pdd, q0=ik(p[0]), ik=ik, rows=(0, 1))
    np.testing.assert_allclose(path.q, two_link_ik(p[:, 0], p[:, 1], 2.0, 2.0, elbow), atol=1e-12)
    # q̇, q̈ against differentiation of the IK solution itself (error O(h⁴) ≈ 1e-9 here)
    np.testing.assert_allclose(path.qd[2:-2], derivative(path.q, t), atol=1e-7)
    np.testing.assert_allclose(path.qdd[2:-2], derivative(path.qd, t), atol=1e-7)
    np.testing.assert_allclose(path.manipulability, 4.0 * np.abs(np.sin(path.q[:, 1])), atol=1e-12)
    # values of notes-ch4 §2 at t = 0 (elbow down) and the mirrored branch
    expected = [-0.45184, 1.66468] if elbow == "down" else [1.21285, -1.66468]
    np.testing.assert_allclose(path.q[0], expected, atol=6e-6)


@pytest.mark.book
def test_circle_with_the_default_dls_ik_follows_the_branch_of_q0():
    t = np.linspace(0.0, 2 * np.pi, 201)
    p, pd, pdd = circle(t)
    path = cartesian_to_joint(TWO_LINK, p, pd, pdd, q0=[-0.4, 1.6], rows=(0, 1))
    np.testing.assert_allclose(path.q, two_link_ik(p[:, 0], p[:, 1], 2.0, 2.0, "down"), atol=1e-9)
    closed = cartesian_to_joint(
        TWO_LINK, p, pd, pdd, q0=[0, 0], rows=(0, 1), ik=TwoLinkPlanarIK.from_robot(TWO_LINK)
    )
    np.testing.assert_allclose(path.qd, closed.qd, atol=1e-8)
    np.testing.assert_allclose(path.qdd, closed.qdd, atol=1e-8)


def test_pose_path_on_the_puma_recovers_the_joint_trajectory():
    """Build p, [v; ω], [v̇; ω̇] from a known q(t) by fkine, J q̇, J q̈ + J̇ q̇; convert back."""
    robot = puma560()
    t = np.linspace(0.0, 1.0, 41)
    q0 = np.array([0.2, 0.8, -2.5, 0.4, 0.9, -0.3])
    amp = np.array([0.3, -0.2, 0.25, 0.5, -0.4, 0.6])
    q_t = q0 + amp * np.sin(2.0 * t)[:, None]
    qd_t = amp * 2.0 * np.cos(2.0 * t)[:, None]
    qdd_t = -amp * 4.0 * np.sin(2.0 * t)[:, None]
    T = np.stack([fkine(robot, q) for q in q_t])
    v = np.stack([jacobian(robot, q) @ qd for q, qd in zip(q_t, qd_t, strict=True)])
    a = np.stack(
        [
            jacobian(robot, q) @ qdd + jacobian_dot(robot, q, qd) @ qd
            for q, qd, qdd in zip(q_t, qd_t, qdd_t, strict=True)
        ]
    )
    path = cartesian_to_joint(robot, T, v, a, q0=q0 + 0.05)
    np.testing.assert_allclose(path.q, q_t, atol=1e-9)
    np.testing.assert_allclose(path.qd, qd_t, atol=1e-7)
    np.testing.assert_allclose(path.qdd, qdd_t, atol=1e-6)


@pytest.mark.slow
def test_redundant_position_path_gives_minimum_norm_rates_and_their_derivative():
    """7 joints, 3 task rows: J q̇ = ṗ, J q̈ + J̇ q̇ = p̈, q̇ ⊥ null(J), and q̈ = d(q̇)/dt."""
    robot = random_arm(11, n=7, joints="RRRRRRR")
    t = np.linspace(0.0, 1.0, 801)
    centre = fkine(robot, np.full(7, 0.4))[:3, 3]
    w = 1.5
    p = centre + 0.05 * np.stack([np.cos(w * t), np.sin(w * t), np.sin(2 * w * t)], axis=1)
    pd = 0.05 * np.stack([-w * np.sin(w * t), w * np.cos(w * t), 2 * w * np.cos(2 * w * t)], axis=1)
    pdd = 0.05 * np.stack(
        [-w * w * np.cos(w * t), -w * w * np.sin(w * t), -4 * w * w * np.sin(2 * w * t)], axis=1
    )
    path = cartesian_to_joint(robot, p, pd, pdd, q0=np.full(7, 0.4))
    for k in range(0, len(t), 100):
        J = jacobian(robot, path.q[k])[:3]
        Jd = jacobian_dot(robot, path.q[k], path.qd[k])[:3]
        np.testing.assert_allclose(fkine(robot, path.q[k])[:3, 3], p[k], atol=1e-9)
        np.testing.assert_allclose(J @ path.qd[k], pd[k], atol=1e-10)
        np.testing.assert_allclose(J @ path.qdd[k] + Jd @ path.qd[k], pdd[k], atol=1e-9)
        np.testing.assert_allclose(path.qd[k], np.linalg.pinv(J) @ pd[k], atol=1e-10)
    # the null-space term makes q̈ the time derivative of the sampled minimum-norm q̇
    np.testing.assert_allclose(path.qdd[2:-2], derivative(path.qd, t), atol=5e-5)
    # and the IK positions, seeded by the previous sample, move with that q̇
    np.testing.assert_allclose(path.qd[2:-2], derivative(path.q, t), atol=2e-4)


def test_a_path_through_the_straight_elbow_is_refused_naming_sample_and_manipulability():
    x = np.linspace(3.0, 4.0, 11)  # reaches r = a1 + a2 at the last sample
    p = np.stack([x, np.zeros_like(x)], axis=1)
    pd = np.tile([1.0, 0.0], (11, 1))
    with pytest.raises(ValueError, match=r"sample 10: manipulability .* < min_manipulability"):
        cartesian_to_joint(
            TWO_LINK,
            p,
            pd,
            np.zeros_like(p),
            q0=[-0.5, 1.0],
            rows=(0, 1),
            ik=TwoLinkPlanarIK.from_robot(TWO_LINK),
        )


def test_an_unreachable_sample_is_reported():
    p = np.array([[2.0, 1.0], [5.0, 0.0]])
    with pytest.raises(ValueError, match=r"sample 1: IK did not converge"):
        cartesian_to_joint(
            TWO_LINK, p, np.zeros_like(p), np.zeros_like(p), q0=[0.0, 1.0], rows=(0, 1)
        )


def test_a_wrong_ik_answer_is_caught():
    p = np.array([[2.0, 1.0]])
    with pytest.raises(ValueError, match="misses the target"):
        cartesian_to_joint(
            TWO_LINK,
            p,
            p * 0,
            p * 0,
            q0=[0.0, 1.0],
            rows=(0, 1),
            ik=lambda target, guess: np.zeros(2),
        )


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        (
            {
                "rows": (0, 1, 2),
                "p": np.ones((3, 3)),
                "pd": np.ones((3, 3)),
                "pdd": np.ones((3, 3)),
            },
            "at most 2 rows",
        ),
        ({"pd": np.ones((4, 2))}, r"pd must have shape \(3, 2\)"),
        ({"pdd": np.ones((3, 3))}, r"pdd must have shape \(3, 2\)"),
        ({"p": np.ones((3, 2, 2))}, "positions or"),
        ({"rows": None}, "needs rows"),
        ({"min_manipulability": -1.0}, "min_manipulability"),
    ],
)
def test_bad_input_is_refused_naming_the_field(kwargs, match):
    args = {
        "p": np.tile([2.0, 1.0], (3, 1)),
        "pd": np.zeros((3, 2)),
        "pdd": np.zeros((3, 2)),
        "rows": (0, 1),
    } | kwargs
    with pytest.raises(ValueError, match=match):
        cartesian_to_joint(
            TWO_LINK, args.pop("p"), args.pop("pd"), args.pop("pdd"), [0.0, 1.0], **args
        )
