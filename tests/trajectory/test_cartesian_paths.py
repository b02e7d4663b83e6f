"""Cartesian line and circle, and their conversion to joint space (book §4.2.1, ex. 4.2-1)."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from armcontrol.model import fkine
from armcontrol.model.arms import get
from armcontrol.model.arms.puma560 import nominal_configuration
from armcontrol.trajectory import CirclePath, JointSpacePath, LinePath, example_4_2_1


def fd(f, t, h=1e-6):
    return (f(t + h) - f(t - h)) / (2 * h)


@given(st.floats(0, 1))
def test_path_derivatives_equal_finite_differences(frac):
    line = LinePath.create([0.0, 1.0, 2.0], [1.0, -1.0, 0.5], duration=2.0, t0=1.0)
    circle = CirclePath.create([0.0, 0.0, 1.0], 0.3, 1.5, u=[0, 1, 0], v=[0, 0, 1], phase=0.4)
    for path in (line, circle):
        t = path.t0 + 1e-5 + frac * (path.tf - path.t0 - 2e-5)
        for k in range(3):
            assert path.derivative(t, k + 1) == pytest.approx(
                fd(lambda x, k=k, path=path: path.derivative(x, k), t), abs=1e-6
            )


def test_line_and_circle_end_conditions():
    line = LinePath.create([0.0, 1.0], [2.0, 3.0], duration=2.0)
    assert line.derivative(0, 0).tolist() == [0.0, 1.0] and line.derivative(2, 0) == pytest.approx(
        [2.0, 3.0]
    )
    for t in (0.0, 2.0):
        assert line.derivative(t, 1) == pytest.approx(0) and line.derivative(t, 2) == pytest.approx(
            0
        )
    assert line.derivative(1.0, 0) == pytest.approx([1.0, 2.0])
    assert line.derivative(5.0, 0) == pytest.approx([2.0, 3.0]) and not np.any(
        line.derivative(5.0, 1)
    )
    circle = CirclePath.create((2.0, 1.0), 0.5)
    for t in np.linspace(0, 2 * math.pi, 9):
        p = circle.derivative(t, 0)
        assert np.hypot(*(p - [2.0, 1.0])) == pytest.approx(0.5)
        assert p == pytest.approx([2 + 0.5 * math.cos(t), 1 + 0.5 * math.sin(t)])  # (4.7)–(4.8)


@pytest.mark.book
def test_example_4_2_1_joint_values_and_round_trip():
    """Ex. 4.2-1, elbow down (D > 0): notes-ch4 §2 values [computed there; the book gives none]."""
    traj = example_4_2_1()
    expected = {
        0.0: (-0.45184, 1.66468),
        math.pi / 2: (-0.25216, 1.79133),
        math.pi: (-0.51525, 2.20651),
        3 * math.pi / 2: (-0.78436, 2.05867),
    }
    for t, q in expected.items():
        assert traj(t).q == pytest.approx(q, abs=1e-5)
    q = traj.grid_q
    assert q[:, 0].min() == pytest.approx(-0.7946, abs=2e-4) and q[:, 0].max() == pytest.approx(
        -0.2520, abs=2e-4
    )
    assert q[:, 1].min() == pytest.approx(1.6351, abs=2e-4) and q[:, 1].max() == pytest.approx(
        2.2437, abs=2e-4
    )
    robot = get("two_link", a1=2.0, a2=2.0)
    for t in np.linspace(0, 2 * math.pi, 13):
        p = fkine(robot, traj(t).q)[:2, 3]
        assert p == pytest.approx([2 + 0.5 * math.cos(t), 1 + 0.5 * math.sin(t)], abs=1e-12)
    up = example_4_2_1(elbow="up", samples=21)
    assert up(0.0).q == pytest.approx((1.21285, -1.66468), abs=1e-5)


@pytest.mark.slow
@settings(max_examples=15)
@given(st.floats(0.01, 2 * math.pi - 0.01))
def test_joint_rates_are_the_derivatives_of_the_joint_positions(t):
    traj = example_4_2_1(samples=41)
    r = traj(t)
    assert r.qd == pytest.approx(fd(lambda x: traj.derivative(x, 0), t), abs=1e-7)
    assert r.qdd == pytest.approx(fd(lambda x: traj.derivative(x, 1), t), abs=1e-6)
    # and they reproduce the Cartesian velocity: J q̇ = ṗ
    robot = traj.robot
    h = 1e-6
    pdot = (fkine(robot, r.q + h * r.qd)[:2, 3] - fkine(robot, r.q - h * r.qd)[:2, 3]) / (2 * h)
    assert pdot == pytest.approx(traj.path.derivative(t, 1), abs=1e-7)


def test_numerical_ik_path_on_a_three_dimensional_arm():
    robot = get("puma560")
    q0 = nominal_configuration()
    p0 = fkine(robot, q0)[:3, 3]
    line = LinePath.create(p0, p0 + [0.05, -0.05, 0.05], duration=1.0)
    traj = JointSpacePath.create(robot, line, q0=q0, rows=(0, 1, 2), samples=11)
    for t in (0.0, 0.37, 1.0):
        assert fkine(robot, traj(t).q)[:3, 3] == pytest.approx(line.derivative(t, 0), abs=1e-8)


def test_impossible_input_is_refused():
    with pytest.raises(
        ValueError, match=r"point \(x, y\) = \(4.5, 0\).* unreachable.*a1 \+ a2 = 4"
    ):
        JointSpacePath.two_link(CirclePath.create((4.0, 0.0), 0.5), 2.0, 2.0)
    with pytest.raises(ValueError, match="radius must be > 0, got -0.5"):
        CirclePath.create((2.0, 1.0), -0.5)
    with pytest.raises(ValueError, match="u and v must be orthonormal"):
        CirclePath.create((0.0, 0.0, 0.0), 1.0, u=[1, 0, 0], v=[1, 1, 0])
    with pytest.raises(ValueError, match="duration must be > 0, got 0"):
        LinePath.create([0, 0], [1, 1], duration=0)
    with pytest.raises(ValueError, match=r"end must have shape \(2,\)"):
        LinePath.create([0, 0], [1, 1, 1], duration=1)
    with pytest.raises(ValueError, match="order 0, 1, 2 only"):
        example_4_2_1(samples=5).derivative(1.0, 3)
