"""Virtual-robot task-space controller (thm 5.4-1, table 5.4.1 with the J⁻¹(ν − J̇q̇) mapping)."""

import numpy as np
import pytest
from scipy.linalg import expm

from armcontrol.control.robust.virtual_robot import TaskMap, VirtualRobot, virtual_robot_condition
from armcontrol.model.arms.two_link import two_link_planar
from armcontrol.sim import RigidArm, simulate
from armcontrol.trajectory import Sinusoid

CENTER, RADIUS = np.array([1.2, 0.6]), 0.3


def circle(t):
    """y_d = c + r[cos t, sin t] in the arm's x–y plane, with ẏ_d, ÿ_d."""
    c, s = np.cos(t), np.sin(t)
    return (
        CENTER + RADIUS * np.array([c, s]),
        RADIUS * np.array([-s, c]),
        -RADIUS * np.array([c, s]),
    )


@pytest.fixture(scope="module")
def arm():
    return two_link_planar("ex5.2-1")


def test_task_jacobian_matches_finite_differences(arm):
    task = TaskMap.tool_position(arm, (0, 1))
    q, h = np.array([0.3, 1.1]), 1e-6
    fd = np.column_stack([(task.position(q + h * d) - task.position(q - h * d)) / (2 * h)
                          for d in np.eye(2)])  # fmt: skip
    assert np.allclose(task.jacobian(q), fd, atol=1e-8)
    with pytest.raises(ValueError, match="rows"):
        TaskMap.tool_position(arm, (0, 1, 2))


def _run(arm, nominal, duration=2.0):
    task = TaskMap.tool_position(arm, (0, 1))
    ctrl = VirtualRobot.create(nominal, arm, task, 64.0, 16.0, circle)
    q0, qd0 = np.array([0.2, 1.0]), np.array([0.0, 0.0])
    dummy = Sinusoid.create([0.0, 0.0], 0.0, 1.0)  # the joint reference is not used
    res = simulate(RigidArm(arm), ctrl, dummy, duration, q0=q0, qd0=qd0,
                   output_interval=2e-3, substeps=1)  # fmt: skip
    ey = np.array(
        [ctrl.task_error(t, q, qd)[0] for t, q, qd in zip(res.t, res.q, res.qd, strict=True)]
    )
    return ctrl, ey, q0, qd0


@pytest.mark.slow
def test_exact_model_gives_linear_task_error(arm):
    """M̂ = M: ë_y + K_v ė_y + K_p e_y = 0 exactly (compared with expm)."""
    ctrl, ey, q0, qd0 = _run(arm, arm)
    e0, ed0 = ctrl.task_error(0.0, q0, qd0)
    a = np.block([[np.zeros((2, 2)), np.eye(2)], [-ctrl.kp, -ctrl.kv]])
    t = np.arange(len(ey)) * 2e-3
    expected = np.array([expm(a * s) @ np.concatenate([e0, ed0]) for s in t])[:, :2]
    assert np.max(np.abs(ey - expected)) < 1e-6
    assert np.abs(ey[0]).max() > 0.1  # a real initial error was removed


@pytest.mark.slow
def test_constant_nominal_inertia_still_tracks(arm):
    """M̂ = 3I (N exact): not exact any more, but the task error becomes small."""
    _, ey, _, _ = _run(arm, 3.0 * np.eye(2), duration=2.5)
    assert np.abs(ey[-200:]).max() < 0.05


def test_condition_of_theorem_5_4_1():
    assert virtual_robot_condition(0.5, 10.0, 25.0 * np.eye(2))
    assert not virtual_robot_condition(0.5, 10.0, 15.0 * np.eye(2))
    assert not virtual_robot_condition(1.0, 0.0, 100.0)
