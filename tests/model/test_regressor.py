"""Linearity in the parameters (3.158): Y φ equals the two-velocity form; base parameters."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from armcontrol.model import (
    ModelError,
    base_parameters,
    parameter_names,
    parameters,
    regressor,
    regressor_desired,
    robot_from_parameters,
    two_velocity,
)
from armcontrol.model.arms import puma560

from arms_for_tests import random_arm, random_state


def _arm(seed, n):
    joints = "".join(np.random.default_rng(seed).choice(["R", "P"], size=n))
    robot = random_arm(seed, n=n, joints=joints, friction=True)
    return robot.replace_link(0, armature=0.2)


@given(
    st.integers(0, 10_000),
    st.integers(1, 7),
    st.integers(0, 10_000),
    st.sampled_from(["standard", "modified"]),
)
def test_regressor_times_parameters_is_the_two_velocity_form(seed, n, s, convention):
    robot = _arm(seed, n).replace(convention=convention)
    q, qd, a = random_state(robot, s)
    v = np.sin(np.arange(n) * 1.3 + s)
    Y = regressor(robot, q, qd, v, a)
    assert Y.shape == (n, 13 * n)
    np.testing.assert_allclose(
        Y @ parameters(robot), two_velocity(robot, q, qd, v, a), rtol=1e-10, atol=1e-10
    )


@given(st.integers(0, 10_000), st.integers(1, 6))
def test_regressor_does_not_depend_on_parameters(seed, n):
    """The same Y serves any parameter values: Y(robot) φ' = two_velocity(robot with φ')."""
    robot = _arm(seed, n)
    other = robot.perturbed(0.5, seed=seed)
    q, qd, a = random_state(robot, seed + 1)
    np.testing.assert_allclose(
        regressor(robot, q, qd, qd, a) @ parameters(other),
        two_velocity(other, q, qd, qd, a),
        rtol=1e-10,
        atol=1e-10,
    )


def test_desired_regressor_is_the_regressor_on_the_reference():
    robot = _arm(5, 4)
    qd_, qdd_, qddd_ = random_state(robot, 9)
    np.testing.assert_array_equal(
        regressor_desired(robot, qd_, qdd_, qddd_), regressor(robot, qd_, qdd_, qdd_, qddd_)
    )


def test_parameters_round_trip_through_a_robot():
    robot = _arm(8, 6)
    phi = parameters(robot)
    back = robot_from_parameters(robot, phi)
    np.testing.assert_allclose(parameters(back), phi, rtol=1e-12, atol=1e-14)
    assert len(parameter_names(robot)) == phi.size
    assert parameter_names(robot)[:3] == ["m_1", "mcx_1", "mcy_1"]


def test_non_physical_parameters_are_refused():
    robot = _arm(8, 3)
    phi = parameters(robot)
    bad = phi.copy()
    bad[13] = -1.0  # mass of link 2
    with pytest.raises(ModelError, match="link 2: .*mass must be >= 0"):
        robot_from_parameters(robot, bad)
    bad = phi.copy()
    bad[13 * 2 + 9] += 50.0  # Izz of link 3 far too large: triangle inequality
    with pytest.raises(ModelError, match="link 3"):
        robot_from_parameters(robot, bad)
    with pytest.raises(ModelError, match="length 13"):
        robot_from_parameters(robot, phi[:-1])


@pytest.mark.parametrize("make", [lambda: puma560(), lambda: _arm(3, 7)])
def test_base_parameters_reproduce_the_dynamics(make):
    robot = make()
    bp = base_parameters(robot)
    rng = np.random.default_rng(42)
    phi = parameters(robot)
    for _ in range(10):
        q, qd, v, a = rng.uniform(-2, 2, size=(4, robot.n))
        Y = regressor(robot, q, qd, v, a)
        np.testing.assert_allclose(bp.reduce(Y) @ bp.of(phi), Y @ phi, rtol=1e-9, atol=1e-9)
    # the reduced regressor has full column rank over many samples
    W = np.vstack(
        [bp.reduce(regressor(robot, *rng.uniform(-2, 2, size=(4, robot.n)))) for _ in range(60)]
    )
    assert np.linalg.matrix_rank(W) == bp.rank < 13 * robot.n


def test_puma_base_parameters_drop_what_cannot_move():
    """Link 1 turns about a fixed axis: of its 10 inertial parameters only one combination acts."""
    bp = base_parameters(puma560())
    link1 = [name for name in bp.names if name.endswith("_1") and not name.startswith("f")]
    assert len(link1) <= 2  # one rotational inertia (+ its armature at most)
