"""The MJCF of every named arm is the same arm in MuJoCo: M(q) and the bias forces V_m q̇ + G
of MuJoCo's own algorithms (independent of armcontrol's) equal armcontrol's at random states."""

from __future__ import annotations

import numpy as np
import pytest

from armcontrol.model.arms import ARMS, get
from armcontrol.model.dynamics import coriolis, gravity, inertia
from armcontrol.model.kinematics import fkine
from armcontrol.model.mjcf import mujoco_model, quaternion

mujoco = pytest.importorskip("mujoco")  # a test dependency (pyproject [test])


def full_inertia(model, data, out):
    """mj_fullM across MuJoCo versions (3.x takes data.qM, 4.x takes data)."""
    if hasattr(data, "qM"):
        mujoco.mj_fullM(model, out, data.qM)
    else:
        mujoco.mj_fullM(model, data, out)


@pytest.mark.parametrize("name", sorted(ARMS))
def test_mujoco_dynamics_equal_armcontrol(name):
    robot = get(name)
    model = mujoco_model(robot, friction=False)
    data = mujoco.MjData(model)
    rng = np.random.default_rng(0)
    M_mj = np.zeros((robot.n, robot.n))
    for _ in range(5):
        q = rng.uniform(-1.5, 1.5, robot.n)
        qd = rng.uniform(-1.0, 1.0, robot.n)
        data.qpos[:], data.qvel[:] = q, qd
        mujoco.mj_forward(model, data)
        full_inertia(model, data, M_mj)
        M = inertia(robot, q)
        assert np.allclose(M_mj, M, rtol=1e-9, atol=1e-9 * np.abs(M).max())
        bias = coriolis(robot, q, qd) @ qd + gravity(robot, q)
        assert np.allclose(data.qfrc_bias, bias, rtol=1e-9, atol=1e-9 * (1 + np.abs(bias).max()))
        tool = data.site("tool")
        T = fkine(robot, q)
        assert np.allclose(tool.xpos, T[:3, 3], atol=1e-12)
        assert np.allclose(tool.xmat.reshape(3, 3), T[:3, :3], atol=1e-12)


def test_quaternion_of_random_rotations():
    rng = np.random.default_rng(1)
    for _ in range(50):
        A = np.linalg.qr(rng.normal(size=(3, 3)))[0]
        R = A * np.sign(np.linalg.det(A))
        q = quaternion(R)
        out = np.zeros(9)
        mujoco.mju_quat2Mat(out, q)
        assert np.allclose(out.reshape(3, 3), R, atol=1e-14)
