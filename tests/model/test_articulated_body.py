"""The articulated-body algorithm against CRBA + Cholesky, Pinocchio's aba, and inverse dynamics."""

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given
from hypothesis import strategies as st

from armcontrol.model import forward_dynamics, friction, inverse_dynamics
from armcontrol.model import kernels as _k
from armcontrol.model.arms.puma560 import nominal_configuration, puma560
from armcontrol.model.articulated_body import (
    aba,
    aba_in,
    workspace,
)
from armcontrol.model.dynamics import forward_dynamics_crba

from arms_for_tests import random_arm, random_state
from oracles import to_pinocchio

RTOL = 1e-10


def rel_err(a, b):
    return np.max(np.abs(np.asarray(a) - np.asarray(b))) / max(1.0, np.max(np.abs(b)))


def _with_armature(robot, seed):
    rng = np.random.default_rng(seed)
    links = tuple(L.replace(armature=float(rng.uniform(0.0, 0.5))) for L in robot.links)
    return robot.replace(links=links)


ARMS = {
    "puma560": lambda: puma560(),  # with its viscous and Coulomb friction
    "random7-standard": lambda: random_arm(11, friction=True),
    "random7-modified": lambda: random_arm(12, convention="modified", friction=True),
    "random7-RPRPRPR-modified": lambda: random_arm(
        13, joints="RPRPRPR", convention="modified", friction=True
    ),
    "random7-PPRRRPR-standard": lambda: random_arm(14, joints="PPRRRPR", friction=True),
}


@pytest.mark.slow
@pytest.mark.oracle
@pytest.mark.parametrize("name", ARMS)
@pytest.mark.parametrize("seed", range(4))
def test_equals_crba_cholesky_and_pinocchio_aba(name, seed):
    robot = _with_armature(ARMS[name](), seed)
    assert all(L.armature > 0 for L in robot.links)
    assert any(L.viscous > 0 and L.coulomb > 0 for L in robot.links)
    q, qd, _ = random_state(robot, seed)
    tau = np.random.default_rng(100 + seed).uniform(-20, 20, robot.n)
    qdd = forward_dynamics(robot, q, qd, tau)
    assert rel_err(qdd, forward_dynamics_crba(robot, q, qd, tau)) < RTOL
    model = to_pinocchio(robot)
    model.armature = np.array([L.armature for L in robot.links])
    data = model.createData()
    # Pinocchio knows no friction: it is a joint torque, subtracted from τ
    expected = pin.aba(model, data, q, qd, tau - friction(robot, qd))
    assert rel_err(qdd, expected) < RTOL


def test_puma_at_the_nominal_pose_at_rest_falls_as_crba_says():
    robot = puma560(friction=False)
    q = nominal_configuration()
    z = np.zeros(6)
    qdd = forward_dynamics(robot, q, z, z)
    assert np.max(np.abs(qdd)) > 1.0  # gravity acts: not a trivially zero answer
    assert rel_err(qdd, forward_dynamics_crba(robot, q, z, z)) < RTOL


@given(st.integers(0, 10_000), st.integers(1, 7), st.integers(0, 10_000))
def test_inverts_inverse_dynamics(arm_seed, n, state_seed):
    joints = "".join(np.random.default_rng(arm_seed).choice(["R", "P"], size=n))
    robot = _with_armature(random_arm(arm_seed, n=n, joints=joints, friction=True), arm_seed)
    q, qd, qdd = random_state(robot, state_seed)
    tau = inverse_dynamics(robot, q, qd, qdd)
    assert rel_err(forward_dynamics(robot, q, qd, tau), qdd) < 1e-8


def test_workspace_contents_do_not_matter():
    robot = _with_armature(random_arm(5, friction=True), 5)
    q, qd, _ = random_state(robot, 5)
    tau = np.linspace(-3, 3, robot.n)
    expected = np.empty(robot.n)  # the same compiled aba_in, on a fresh workspace
    aba_in(robot.kin.chain, q, qd, tau, expected, workspace(robot.n))
    W = workspace(robot.n)
    for fill in (np.nan, 1e300, -7.0):
        W.fill(fill)
        out = np.empty(robot.n)
        aba_in(robot.kin.chain, q, qd, tau, out, W)
        np.testing.assert_array_equal(out, expected)


def test_single_joint_pendulum_by_hand():
    """A revolute pendulum: (I_zz,origin + armature) q̈ = τ − m g l cos q  (link along x)."""
    from armcontrol.model import Link, Robot

    m, l, izz, arm = 2.0, 0.7, 0.05, 0.3
    link = Link(
        joint="R",
        a=0.0,
        alpha=0.0,
        d=0.0,
        theta=0.0,
        mass=m,
        com=np.array([l, 0.0, 0.0]),
        inertia=np.diag([0.01, izz, izz]),
        armature=arm,
    )
    robot = Robot(links=(link,), convention="modified", gravity=(0.0, -9.81, 0.0))
    q = np.array([0.4])
    tau = np.array([1.5])
    qdd = forward_dynamics(robot, q, np.zeros(1), tau)
    expected = (tau[0] - m * 9.81 * l * np.cos(q[0])) / (izz + m * l * l + arm)
    assert qdd[0] == pytest.approx(expected, rel=1e-13)


def test_wrong_lengths_are_refused():
    robot = puma560()
    with pytest.raises(ValueError, match="qd must have shape"):
        forward_dynamics(robot, np.zeros(6), np.zeros(5), np.zeros(6))
    with pytest.raises(ValueError, match="wrong length"):
        aba(robot.kin.chain, np.zeros(6), np.zeros(6), np.zeros(7), np.empty(6))


def test_compiled_plant_step_matches_rk4_on_crba_cholesky():
    """The plant's compiled RK4 (now on ABA) and one on CRBA + Cholesky agree to rounding."""
    from armcontrol.sim import RigidArm

    robot = puma560()
    chain = robot.kin.chain
    x0 = np.concatenate([nominal_configuration(), np.full(6, 0.2)])
    u = np.linspace(-5, 5, 6)
    out = RigidArm(robot).advance(0.0, x0, u, 1e-3, 5)
    # reference: the same RK4 on kernels.forward_dynamics, in Python
    x = x0.copy()
    h = 2e-4

    def f(x):
        qdd = np.empty(6)
        _k.forward_dynamics(chain, x[:6], x[6:], u, qdd)
        return np.concatenate([x[6:], qdd])

    for _ in range(5):
        k1 = f(x)
        k2 = f(x + 0.5 * h * k1)
        k3 = f(x + 0.5 * h * k2)
        k4 = f(x + h * k3)
        x = x + (h / 6.0) * (k1 + 2 * k2 + 2 * k3 + k4)
    assert rel_err(out, x) < 1e-12


def test_nan_and_inf_propagate_despite_fast_math():
    """The kernel allows reassociation and FMA but keeps NaN/Inf semantics, so a diverging
    state still turns the acceleration non-finite (the simulator's stop test relies on it)."""
    robot = puma560()
    q = nominal_configuration()
    for bad in (np.nan, np.inf):
        tau = np.zeros(6)
        tau[2] = bad
        assert not np.all(np.isfinite(forward_dynamics(robot, q, np.zeros(6), tau)))
        qd = np.zeros(6)
        qd[4] = bad
        assert not np.all(np.isfinite(forward_dynamics(robot, q, qd, np.zeros(6))))
