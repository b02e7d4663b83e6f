"""The trajectory generator and the swaps while the arm moves.

Swap bound (loop.py): during a controller swap τ_k = (1 − s_k) τ_old,k + s_k τ_new,k and the
swap's own part of a sample's torque change, (s_k − s_{k−1})(τ_new,k − τ_old,k), is at most
``max_step`` on every joint. The test recomputes τ_old and τ_new of every logged sample with
each controller's Python methods and checks both identities.
"""

from __future__ import annotations

import numpy as np
import pytest
from core_helpers import servo_time, two_link, wait_for

from armcontrol.control.base import Measurement
from armcontrol.control.computed_torque import ComputedTorquePD
from armcontrol.control.pd import PD
from armcontrol.model.arms import get
from armcontrol.model.kinematics import fkine
from armcontrol.platform.config import build_platform
from armcontrol.platform.motion import TrajectoryGenerator, sample_block
from armcontrol.platform.objects import CommandError
from armcontrol.trajectory import LSPB, QuinticViaPoints, Sinusoid
from armcontrol.trajectory.reference import Reference

ROBOT = get("two_link")


@pytest.mark.parametrize(
    "traj",
    [
        QuinticViaPoints.create([0.0, 0.5, 1.2], [[0.1, 0.2], [0.7, -0.3], [0.2, 0.4]]),
        LSPB.create([0.0, 0.5], [1.0, -0.5], 1.0, 0.3),
        Sinusoid.create([0.1, 0.2], 0.3, 1.0),
    ],
    ids=["quintic", "lspb", "sinusoid"],
)
def test_sampled_block_equals_the_trajectory(traj):
    times = np.linspace(-0.1, 1.5, 161)
    block = sample_block(traj, times)
    for r, t in enumerate(times):
        for k in range(3):
            assert np.allclose(block[r, k], traj.derivative(t, k), rtol=1e-12, atol=1e-12)


def rows_of(arm):
    first, rows = arm.loop.log.read(0)
    return {
        name: arm.loop.log.field(rows, name)
        for name in ("t", "q", "q_ref", "qd_ref", "qdd_ref", "torque", "blend")
    }


@pytest.mark.slow
def test_moves_to_joint_and_cartesian_goals_with_continuous_references():
    plat = build_platform(two_link())
    arm = plat.manager.get("arm")
    with plat:
        goal = arm.move_to([0.7, -0.4])
        assert arm.wait(30.0)
        target = np.array([1.2, 0.9, 0.0])
        q_goal = arm.move_to(position=target)
        assert arm.wait(30.0)
        r = rows_of(arm)
    assert plat.fault is None
    assert np.allclose(goal, [0.7, -0.4])
    assert np.linalg.norm(fkine(ROBOT, q_goal)[:3, 3] - target) < 1e-8
    assert np.allclose(r["q_ref"][-1], q_goal, atol=1e-9)
    assert np.allclose(r["q"][-1], q_goal, atol=2e-3)
    # C²: no jump in q̇_d or q̈_d from one sample to the next beyond what q⃛_d allows
    T = arm.loop.T
    assert np.max(np.abs(np.diff(r["qd_ref"], axis=0))) < 50.0 * T
    assert np.max(np.abs(np.diff(r["q_ref"], axis=0))) < 2.0 * T


@pytest.mark.slow
def test_blending_passes_a_via_goal_without_stopping():
    plat = build_platform(two_link())
    arm = plat.manager.get("arm")
    tg: TrajectoryGenerator = arm.tragen
    with plat:
        with tg.group():  # one group: one blended motion, whenever the generator plans it
            tg.move_to([0.6, -0.2])
            tg.move_to([1.0, 0.3])
        assert arm.wait(30.0)
        r = rows_of(arm)
    speed = np.linalg.norm(r["qd_ref"], axis=1)
    near = np.argmin(np.linalg.norm(r["q_ref"] - [0.6, -0.2], axis=1))
    # the via point lies between two samples: within one sample's travel
    assert np.linalg.norm(r["q_ref"][near] - [0.6, -0.2]) <= speed[near] * arm.loop.T
    assert speed[near] > 0.05
    assert tg.moves_done == 1


def test_refuses_unreachable_and_out_of_limit_goals():
    plat = build_platform(two_link(), simulation=True)
    arm = plat.manager.get("arm")
    with pytest.raises(CommandError, match="not reachable"):
        arm.tragen.move_to(position=[3.5, 0.0, 0.0])
    puma = build_platform({"p": {"class": "Puma560"}}).manager.get("p")
    with pytest.raises(CommandError, match="outside joint 2's limits"):
        puma.tragen.move_to([0, 5.0, 0, 0, 0, 0])
    with pytest.raises(CommandError, match="exactly one"):
        arm.tragen.move_to()


@pytest.mark.slow
def test_trajectory_generator_swapped_while_moving_keeps_the_reference_smooth():
    plat = build_platform(two_link())
    arm = plat.manager.get("arm")
    old = arm.tragen
    with plat:
        old.move_to([1.2, -0.8], duration=1.5)
        assert wait_for(lambda: servo_time(arm) > 0.6, 30)
        new = TrajectoryGenerator("second", plat.manager)
        new.configure({})
        plat.manager.add(new)
        arm.set_trajectory_generator(new)
        assert wait_for(lambda: new.idle and servo_time(arm) > 1.0, 30)
        new.move_to([0.2, 0.3])
        assert arm.wait(30.0)
        r = rows_of(arm)
    assert plat.fault is None
    T = arm.loop.T
    assert np.max(np.abs(np.diff(r["qd_ref"], axis=0))) < 50.0 * T
    assert np.max(np.abs(np.diff(r["q_ref"], axis=0))) < 2.0 * T
    assert np.allclose(r["q_ref"][-1], [0.2, 0.3], atol=1e-9)


def _torques(controller, rows, k):
    meas = Measurement(q=rows["q"][k], qd=rows["qd"][k])
    ref = Reference(rows["q_ref"][k], rows["qd_ref"][k], rows["qdd_ref"][k])
    return controller.torque(rows["t"][k], meas, ref, np.zeros(0))


@pytest.mark.slow
@pytest.mark.parametrize("max_step", [0.05, 0.5])
def test_controller_swap_while_moving_respects_the_torque_bound(max_step):
    weak = PD.create(2, 60.0, 10.0)
    strong = ComputedTorquePD.create(ROBOT, 100.0, 20.0)
    plat = build_platform(two_link())
    arm = plat.manager.get("arm")
    arm.set_servo_control(weak)
    with plat:
        arm.move_to([1.0, -0.6], duration=1.5)
        assert wait_for(lambda: servo_time(arm) > 0.5, 30)
        arm.set_servo_control(strong, max_step=max_step, blend_time=0.02)
        assert wait_for(lambda: arm.loop.slot.controller is strong, 30)
        assert arm.wait(30.0)
        first, raw = arm.loop.log.read(0)
        rows = {
            n: arm.loop.log.field(raw, n)
            for n in ("t", "q", "qd", "q_ref", "qd_ref", "qdd_ref", "torque", "blend")
        }
    assert plat.fault is None
    s = rows["blend"]
    blended = np.flatnonzero(s > 0)
    assert blended.size > 2
    prev = 0.0
    worst = 0.0
    for k in blended:
        ta, tb = _torques(weak, rows, k), _torques(strong, rows, k)
        assert np.allclose(rows["torque"][k], (1 - s[k]) * ta + s[k] * tb, atol=1e-8)
        worst = max(worst, (s[k] - prev) * np.max(np.abs(tb - ta)))
        prev = s[k]
        if s[k] >= 1.0:
            break
    assert worst <= max_step * (1 + 1e-9)
    # the same swap without the bound would have jumped by the whole difference at once
    k0 = blended[0]
    jump = np.max(np.abs(_torques(strong, rows, k0) - _torques(weak, rows, k0)))
    assert jump > 2 * max_step
