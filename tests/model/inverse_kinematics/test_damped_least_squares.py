"""Damped least squares IK: convergence on the PUMA 560 and random arms, limits, result fields."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from armcontrol.model import Link, Robot, fkine
from armcontrol.model.arms.puma560 import nominal_configuration, puma560
from armcontrol.model.inverse_kinematics import IKResult, damped_least_squares_ik, pose_error

from arms_for_tests import random_arm

PUMA = puma560()
LO, HI = PUMA.qlim.T
seeds = st.integers(0, 10_000)


def assert_solves_pose(robot, result: IKResult, T, tol=1e-9):
    assert result.converged, result
    assert result.residual <= 1e-10
    Tq = fkine(robot, result.q)
    np.testing.assert_allclose(Tq[:3, 3], T[:3, 3], atol=tol)
    angle = Rotation.from_matrix(Tq[:3, :3] @ T[:3, :3].T).magnitude()
    assert angle < tol


@pytest.mark.slow
@pytest.mark.parametrize("orientation", ["log", "cross"])
def test_converges_on_the_puma_560_for_random_reachable_poses(orientation):
    """Poses reached by a q inside the limits, solved from a guess 0.3 rad (σ) away.

    DLS is a local method: from such a guess it can stall (on a joint limit, or in a local
    minimum of the pose error), measured here for 17 of 1200 seeded trials. So: at least 90 of
    100 fixed seeds converge within 50 iterations, inside the limits, and every converged
    answer reaches the pose.
    """
    hits = 0
    for seed in range(100):
        rng = np.random.default_rng(seed)
        q_true = rng.uniform(LO, HI)
        T = fkine(PUMA, q_true)
        result = damped_least_squares_ik(
            PUMA, T, q_true + rng.normal(0, 0.3, 6), orientation=orientation
        )
        assert np.all((LO <= result.q) & (result.q <= HI))
        if result.converged and result.iterations <= 50:
            assert_solves_pose(PUMA, result, T)
            hits += 1
    assert hits >= 90


@pytest.mark.slow
def test_converges_from_the_nominal_pose_for_most_puma_poses():
    """A local method from one fixed guess: most poses (measured: 30 of 40 here), not all."""
    rng = np.random.default_rng(7)
    hits = 0
    for _ in range(40):
        T = fkine(PUMA, rng.uniform(LO, HI))
        result = damped_least_squares_ik(PUMA, T, nominal_configuration(), max_iterations=200)
        if result.converged:
            assert_solves_pose(PUMA, result, T)
            hits += 1
    assert hits >= 24


@pytest.mark.slow
@given(seed=seeds)
def test_converges_on_a_random_7_joint_arm_position_only(seed):
    robot = random_arm(seed, n=7)
    rng = np.random.default_rng(seed)
    q_true = rng.uniform(-2, 2, 7)
    p = fkine(robot, q_true)[:3, 3]
    result = damped_least_squares_ik(robot, p, q_true + rng.normal(0, 0.5, 7))
    assert result.converged and result.residual <= 1e-10
    np.testing.assert_allclose(fkine(robot, result.q)[:3, 3], p, atol=1e-10)


@pytest.mark.slow
@given(seed=seeds)
def test_converges_on_a_random_7_joint_arm_full_pose(seed):
    robot = random_arm(seed, n=7)
    rng = np.random.default_rng(seed)
    q_true = rng.uniform(-2, 2, 7)
    T = fkine(robot, q_true)
    assert_solves_pose(robot, damped_least_squares_ik(robot, T, q_true + rng.normal(0, 0.2, 7)), T)


def test_planar_position_rows():
    robot = Robot(links=(Link(a=2.0), Link(a=2.0)))
    result = damped_least_squares_ik(robot, [2.5, 1.0], [-0.3, 1.5], rows=(0, 1))
    assert result.converged
    np.testing.assert_allclose(
        result.q, [-0.45183572, 1.6646842], atol=1e-7
    )  # the elbow-down branch


def test_fixed_damping_also_converges():
    rng = np.random.default_rng(3)
    q_true = rng.uniform(LO, HI)
    T = fkine(PUMA, q_true)
    result = damped_least_squares_ik(PUMA, T, q_true + 0.2, adaptive=False, damping=1e-2)
    assert_solves_pose(PUMA, result, T)


def test_a_target_beyond_a_joint_limit_is_not_reached_and_limits_hold():
    """Joint 1 limited to |q1| ≤ 0.1; a nearly stretched target at 1 rad needs q1 ≈ 1."""
    robot = Robot(links=(Link(a=1.0, qlim=(-0.1, 0.1)), Link(a=1.0, qlim=(-0.5, 0.5))))
    target = 1.99 * np.array([np.cos(1.0), np.sin(1.0)])
    result = damped_least_squares_ik(robot, target, [0.05, 0.0], rows=(0, 1))
    assert not result.converged
    assert result.q[0] == pytest.approx(0.1)  # pressed against its limit
    assert -0.5 <= result.q[1] <= 0.5
    assert result.residual == pytest.approx(
        np.linalg.norm(pose_error(robot, result.q, target, (0, 1)))
    )


@pytest.mark.slow
@given(seed=seeds)
def test_result_stays_within_the_puma_limits_for_any_start(seed):
    rng = np.random.default_rng(seed)
    T = fkine(PUMA, rng.uniform(LO, HI))
    result = damped_least_squares_ik(PUMA, T, rng.uniform(-6, 6, 6), max_iterations=60)
    assert np.all((LO <= result.q) & (result.q <= HI))
    assert result.converged == (result.residual <= 1e-10)
    assert result.iterations <= 60


def test_a_half_turn_orientation_error_is_not_mistaken_for_convergence():
    """k sin φ vanishes at φ = π; the residual (log map) does not."""
    robot = Robot(links=(Link(), Link(joint="P")))  # a turntable with a vertical slide
    T = fkine(robot, [np.pi, 0.0])
    result = damped_least_squares_ik(robot, T, [0.0, 0.0], orientation="cross", max_iterations=20)
    assert not result.converged
    assert result.residual == pytest.approx(np.pi)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"target": np.zeros(5)}, "needs rows"),
        ({"target": np.zeros(2), "rows": (0, 1, 2)}, "one entry per target component"),
        ({"target": np.zeros(2), "rows": (0, 4)}, "distinct indices"),
        ({"target": np.eye(4), "rows": (0, 0)}, "distinct indices"),
        ({"target": np.zeros((3, 3))}, "4x4 pose or a position"),
        ({"orientation": "euler"}, "orientation"),
        ({"damping": -1.0}, "damping"),
        ({"tolerance": 0.0}, "tolerance"),
        ({"max_iterations": 2.5}, "max_iterations"),
        ({"q0": np.zeros(5)}, "q0"),
    ],
)
def test_bad_input_is_refused_naming_the_field(kwargs, match):
    args = {"target": np.eye(4), "q0": np.zeros(6)} | kwargs
    with pytest.raises(ValueError, match=match):
        damped_least_squares_ik(PUMA, args.pop("target"), args.pop("q0"), **args)
