"""Inverse kinematics of the triple-step paper's arm (§2): four solutions and the branch rule.

Oracle: ``model.fkine`` of the DH Robot ``arms.triple_step`` (it knows nothing of the IK).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from armcontrol.model import fkine
from armcontrol.model.arms.triple_step import triple_step_arm, triple_step_position
from armcontrol.model.inverse_kinematics.triple_step import (
    UnreachableError,
    triple_step_ik,
    triple_step_ik_solutions,
)

angle = st.floats(-math.pi, math.pi, allow_nan=False)
joint_vec = st.tuples(angle, angle, angle).map(np.array)
LENGTHS = [(0.5, 0.5), (0.6, 0.4), (0.3, 0.7)]


def _wrap(a):
    return (np.asarray(a) + math.pi) % (2 * math.pi) - math.pi


def _same_angles(a, b, atol=1e-9) -> bool:
    return bool(np.all(np.abs(_wrap(np.asarray(a) - np.asarray(b))) < atol))


def _lemniscate(t):
    """Paper §4.1: x = 0.4 + 0.3 sin t, y = 0.3 + 0.2 sin 2t, z = 0."""
    return np.stack([0.4 + 0.3 * np.sin(t), 0.3 + 0.2 * np.sin(2 * t), np.zeros_like(t)], axis=-1)


@pytest.mark.book
@pytest.mark.parametrize(("l2", "l3"), LENGTHS)
@given(q=joint_vec)
def test_all_four_solutions_satisfy_fk(l2, l3, q):
    robot = triple_step_arm(l2=l2, l3=l3)
    p = fkine(robot, q)[:3, 3]
    solutions = triple_step_ik_solutions(p, l2, l3)
    assert solutions.shape == (4, 3)
    for k, s in enumerate(solutions):
        np.testing.assert_allclose(
            fkine(robot, s)[:3, 3], p, rtol=0, atol=1e-12, err_msg=f"θ'_{k + 1}"
        )
    # away from the degenerate poses (tip on the base axis, arm straight or folded) the joint
    # angles that produced p are one of the four (modulo 2π)
    if math.hypot(p[0], p[1]) > 1e-3 and abs(math.sin(q[2])) > 1e-3:
        assert any(_same_angles(s, q, atol=1e-6) for s in solutions)


@pytest.mark.book
def test_solutions_batched_over_random_reachable_points():
    rng = np.random.default_rng(7)
    for l2, l3 in LENGTHS:
        q = rng.uniform(-math.pi, math.pi, size=(2000, 3))
        p = triple_step_position(q, l2, l3)
        S = triple_step_ik_solutions(p, l2, l3)
        assert S.shape == (2000, 4, 3)
        assert np.abs(triple_step_position(S, l2, l3) - p[:, None, :]).max() < 1e-12
        # elbow pairs differ in θ3's sign; shoulder pairs in θ1 by π
        np.testing.assert_allclose(S[:, 1, 2], -S[:, 0, 2], atol=1e-15)
        np.testing.assert_allclose(np.abs(_wrap(S[:, 2, 0] - S[:, 0, 0])), math.pi, atol=1e-12)


def _printed_theta23(p, l2=0.5, l3=0.5):
    """θ'23 exactly as printed: second argument (l2 + l3c3)ρ + z l3 s31 (notes row 7)."""
    x, y, z = p
    rho = math.hypot(x, y)
    c3 = (x * x + y * y + z * z - l2 * l2 - l3 * l3) / (2 * l2 * l3)
    s31 = math.sqrt(1 - c3 * c3)
    s32 = -s31
    k1 = l2 + l3 * c3
    return math.atan2(z * k1 - l3 * s32 * rho, k1 * rho + z * l3 * s31)


@pytest.mark.book
@given(q=st.tuples(angle, st.floats(0.2, 1.2), st.floats(0.3, 2.5)).map(np.array))
def test_printed_theta23_fails_fk(q):
    """With s31 in θ'23, θ'_2 = (θ'11, θ'23, θ'32) misses p (here z > 0, elbow bent)."""
    robot = triple_step_arm()
    p = fkine(robot, q)[:3, 3]
    corrected = triple_step_ik_solutions(p)[1]
    printed = corrected.copy()
    printed[1] = _printed_theta23(p)
    np.testing.assert_allclose(fkine(robot, corrected)[:3, 3], p, atol=1e-12)
    assert np.linalg.norm(fkine(robot, printed)[:3, 3] - p) > 1e-3


@pytest.mark.slow
@pytest.mark.book
@pytest.mark.parametrize("branch", [0, 1, 2, 3])
def test_closest_rule_follows_the_lemniscate_without_jumps(branch):
    """Paper §4.1 path, two laps at dt = 1 ms, started on each branch: the rule keeps that
    branch (no switch), q is continuous (every step ≤ 6 mrad, i.e. ≤ 6 rad/s) and on the path."""
    dt = 1e-3
    t = np.arange(0.0, 4 * math.pi, dt)
    path = _lemniscate(t)
    all_solutions = triple_step_ik_solutions(path)
    q = all_solutions[0, branch]
    qs = np.empty((t.size, 3))
    for i, p in enumerate(path):
        q = triple_step_ik(p, q)
        qs[i] = q
    steps = np.abs(np.diff(qs, axis=0))
    assert steps.max() < 6e-3
    np.testing.assert_allclose(triple_step_position(qs), path, atol=1e-12)
    assert np.all(np.abs(_wrap(qs - all_solutions[:, branch])) < 1e-9)
    # after two laps the joints are back where they started (no 2π drift)
    np.testing.assert_allclose(qs[-1], qs[0], atol=2e-2)


def test_closest_rule_picks_the_nearest_branch():
    p = np.array([0.45, 0.3, 0.2])
    solutions = triple_step_ik_solutions(p)
    rng = np.random.default_rng(3)
    for k, s in enumerate(solutions):
        for _ in range(5):
            q_previous = s + rng.uniform(-0.05, 0.05, 3) + 2 * math.pi * rng.integers(-2, 3, 3)
            chosen = triple_step_ik(p, q_previous)
            assert _same_angles(chosen, s), k
            assert np.all(np.abs(chosen - q_previous) < 0.06)  # unwrapped next to q_previous


@pytest.mark.slow
def test_unwrapping_keeps_joint1_continuous_around_the_base():
    """A circle about the base axis crosses atan2's cut at ±π: with unwrapping q1 grows past
    π and reaches 4π after two turns on one branch. The paper's rule read literally (no
    unwrapping) instead flips the shoulder there (θ'_1 → θ'_3: q1 jumps by π, q2 by ~2.5 rad),
    because that costs less than the 2π wrap of q1."""
    t = np.linspace(0.0, 4 * math.pi, 4001)
    path = np.stack([0.6 * np.cos(t), 0.6 * np.sin(t), np.full_like(t, 0.2)], axis=-1)
    for unwrap in (True, False):
        q = triple_step_ik_solutions(path[0])[0]
        qs = []
        for p in path:
            q = triple_step_ik(p, q, unwrap=unwrap)
            qs.append(q)
        qs = np.array(qs)
        steps = np.abs(np.diff(qs, axis=0))
        if unwrap:
            assert steps.max() < 1e-2
            assert qs[-1, 0] == pytest.approx(4 * math.pi, abs=1e-9)
        else:
            assert steps[:, 0].max() == pytest.approx(math.pi, abs=1e-2)
            assert steps[:, 1].max() > 2.0


def test_on_the_base_axis_joint1_is_kept():
    q_previous = np.array([0.3, 1.0, 0.2])
    q = triple_step_ik([0.0, 0.0, 0.7], q_previous)
    assert q[0] == pytest.approx(0.3)
    np.testing.assert_allclose(triple_step_position(q), [0.0, 0.0, 0.7], atol=1e-14)


@pytest.mark.parametrize("p", [[1.2, 0.0, 0.0], [0.6, 0.6, 0.6], [0.0, 0.0, -1.0 - 1e-6]])
def test_unreachable_points_are_refused(p):
    with pytest.raises(UnreachableError, match=r"unreachable.*\[0, 1\] m"):
        triple_step_ik_solutions(p)
    with pytest.raises(ValueError, match="unreachable"):
        triple_step_ik(p, np.zeros(3))


def test_unreachable_inside_the_inner_hole_and_in_a_batch():
    with pytest.raises(UnreachableError, match=r"\[0.3, 0.9\]"):
        triple_step_ik_solutions([0.1, 0.1, 0.0], 0.6, 0.3)
    with pytest.raises(UnreachableError, match=r"index \(1,\)"):
        triple_step_ik_solutions([[0.5, 0.0, 0.0], [2.0, 0.0, 0.0]])


def test_workspace_boundary_is_accepted():
    stretched = triple_step_ik_solutions([0.0, 0.6, 0.8])  # |p| = l2 + l3
    np.testing.assert_allclose(stretched[:, 2], 0.0, atol=1e-7)
    np.testing.assert_allclose(triple_step_position(stretched), [[0.0, 0.6, 0.8]] * 4, atol=1e-12)


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda: triple_step_ik_solutions([0.5, 0.0]), "length 3"),
        (lambda: triple_step_ik_solutions([0.5, float("nan"), 0.0]), "finite"),
        (lambda: triple_step_ik_solutions([0.5, 0.0, 0.0], l2=-0.5), "l2"),
        (lambda: triple_step_ik([0.5, 0.0, 0.0], [0.0, 0.0]), "q_previous"),
        (lambda: triple_step_ik([[0.5, 0.0, 0.0]], np.zeros(3)), "shape"),
    ],
)
def test_bad_input_is_named(call, match):
    with pytest.raises(ValueError, match=match):
        call()


@pytest.mark.book
def test_paper_initial_points_map_to_round_joint_angles():
    """Notes §3: branch θ'_1 maps the printed starts to round joint values (≤ 2 mrad); the start
    (0.465, 0.264, 0.107) fits FK(0.5, −0.8, 2.0) in x and z but not in y (0.254)."""
    for p, q in [
        ((0.373, 0.384, 0.4987), (0.8, 0.0, 1.5)),
        ((0.597, 0.408, 0.109), (0.6, -0.6, 1.5)),
        ((0.234, 0.365, -0.134), (1.0, -1.4, 2.2)),
    ]:
        np.testing.assert_allclose(triple_step_ik_solutions(p)[0], q, atol=2e-3)
    x, y, z = triple_step_position([0.5, -0.8, 2.0])
    assert (x, z) == pytest.approx((0.465, 0.107), abs=1e-3)
    assert y == pytest.approx(0.254, abs=1e-3)
