"""The Cartesian PP arm of ch. 9: printed (9.22)/(9.52)–(9.54) against the general engine."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from armcontrol.model import (
    ModelError,
    coriolis,
    fkine,
    friction,
    gravity,
    inertia,
    inverse_dynamics,
    jacobian,
)
from armcontrol.model.arms import get
from armcontrol.model.arms.cartesian_pp import cartesian_pp

G_BOOK = 9.8
pos = st.floats(-3.0, 3.0, allow_nan=False)
rate = st.floats(-3.0, 3.0, allow_nan=False)
mass = st.floats(0.1, 5.0, allow_nan=False)
damping = st.floats(0.0, 3.0, allow_nan=False)
vec2 = lambda s: st.tuples(s, s).map(np.array)


@pytest.mark.book
@given(m1=mass, m2=mass, v1=damping, v2=damping, q=vec2(pos), qd=vec2(rate), qdd=vec2(rate))
def test_printed_model_equals_engine(m1, m2, v1, v2, q, qd, qdd):
    """M = diag(m1, m2), V = 0, G = [m1 g, 0], F = [v1 q̇1, v2 q̇2], for m1 ≷ m2."""
    robot = cartesian_pp(m1=m1, m2=m2, v1=v1, v2=v2)
    np.testing.assert_allclose(inertia(robot, q), np.diag([m1, m2]), rtol=0, atol=1e-10)
    np.testing.assert_allclose(coriolis(robot, q, qd), np.zeros((2, 2)), rtol=0, atol=1e-10)
    np.testing.assert_allclose(gravity(robot, q), [m1 * G_BOOK, 0.0], rtol=0, atol=1e-10)
    np.testing.assert_allclose(friction(robot, qd), [v1 * qd[0], v2 * qd[1]], rtol=0, atol=1e-12)
    tau = np.array(
        [m1 * qdd[0] + m1 * G_BOOK + v1 * qd[0], m2 * qdd[1] + v2 * qd[1]]
    )  # (9.53)–(9.54)
    np.testing.assert_allclose(inverse_dynamics(robot, q, qd, qdd), tau, rtol=0, atol=1e-10)


@pytest.mark.book
@given(q=vec2(pos))
def test_joint1_is_vertical_joint2_horizontal(q):
    robot = cartesian_pp()
    np.testing.assert_allclose(fkine(robot, q)[:3, 3], [q[1], q[0], 0.0], rtol=0, atol=1e-12)
    np.testing.assert_allclose(jacobian(robot, q)[:3], [[0, 1], [1, 0], [0, 0]], rtol=0, atol=1e-12)
    np.testing.assert_allclose(robot.gravity, [0.0, -G_BOOK, 0.0])


@pytest.mark.book
def test_ex921_unit_friction():
    robot = cartesian_pp(v1=1.0, v2=1.0)
    np.testing.assert_allclose(friction(robot, np.array([0.3, -2.0])), [0.3, -2.0])


def test_registry_and_validation():
    robot = get("cartesian_pp")
    assert robot.name == "cartesian_pp" and robot.joint_types == "PP"
    assert math.isclose(robot.links[0].mass + robot.links[1].mass, 1.0)
    with pytest.raises(ModelError, match="v2"):
        cartesian_pp(v2=-1.0)
    with pytest.raises(ModelError, match="m1"):
        cartesian_pp(m1=float("inf"))
