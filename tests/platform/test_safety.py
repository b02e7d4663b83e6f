"""Limits and safe actions on backend (a): each fault ends braked, every object shut down,
the fault an event of the log (the separate-process faults are test_faults.py)."""

from __future__ import annotations

import numpy as np
import pytest
from core_helpers import Failing, servo_time, two_link, wait_for, with_log

from armcontrol.control.computed_torque import ComputedTorquePD
from armcontrol.model.arms import get
from armcontrol.platform.config import build_platform
from armcontrol.platform.log import read_log
from armcontrol.platform.loop import BRAKED
from armcontrol.platform.objects import State
from armcontrol.platform.safety import SafetyConfig

ROBOT = get("two_link")


def run_to_fault(data, *, controller=None, move=(1.2, -0.8), timeout=60.0, after=None):
    plat = build_platform(data)
    arm = plat.manager.get("arm")
    if controller is not None:
        arm.set_servo_control(controller)
    with plat:
        if move is not None:
            arm.move_to(list(move), duration=1.0)
        if after is not None:
            assert wait_for(lambda: servo_time(arm) > 0.2, 30)
            after(arm)
        assert plat.manager.shutdown_complete.wait(timeout) or arm.loop.done.wait(timeout)
        assert plat.manager.wait_shutdown(timeout)
    return plat, arm


def check_safe(plat, arm, kind, log_path=None):
    assert plat.fault is not None, "no fault"
    assert plat.fault["kind"] == kind, plat.fault
    assert arm.loop.done.is_set() and arm.loop.mode == BRAKED
    assert all(o.state is State.SHUTDOWN_COMPLETE for o in plat.manager.objects.values())
    kinds = [e["kind"] for e in plat.manager.events]
    assert f"fault.{kind}" in kinds and "safe" in kinds and "platform.shutdown" in kinds
    if log_path is not None:
        data = read_log(log_path)
        assert data.complete
        assert any(e["kind"] == f"fault.{kind}" for e in data.events)
        s = data.servo("arm")
        assert s["t"].size > 10 and np.any(s["fault"] > 0)


@pytest.mark.slow
def test_torque_over_its_limit_is_a_fatal_error(tmp_path):
    log = tmp_path / "torque.mcap"
    plat, arm = run_to_fault(with_log(two_link(safety={"torque_limit": 40.0}), log))
    check_safe(plat, arm, "torque", log)
    assert "over its limit" in plat.fault["message"]


def test_torque_limit_can_saturate_instead():
    data = two_link(safety={"torque_limit": 40.0, "torque_action": "saturate"})
    plat = build_platform(data)
    arm = plat.manager.get("arm")
    with plat:
        arm.move_to([1.2, -0.8], duration=1.0)
        assert arm.wait(30.0)
        first, rows = arm.loop.log.read(0)
    assert plat.fault is None
    assert np.max(np.abs(arm.loop.log.field(rows, "torque"))) <= 40.0


def test_velocity_limit():
    plat, arm = run_to_fault(two_link(safety={"velocity_limit": 0.5}))
    check_safe(plat, arm, "velocity")


def test_position_limit():
    data = two_link(safety={"position_limits": True})
    plat = build_platform(data)
    arm = plat.manager.get("arm")
    arm.robot = arm.robot.replace_link(0, qlim=(-0.5, 0.5))  # the arm's own limit, tightened
    arm.safety = SafetyConfig.build(dict(data["arm"]["safety"]), arm.robot, [])
    with plat:
        arm.tragen.follow(_ramp(1.0))
        assert plat.manager.wait_shutdown(60)
    check_safe(plat, arm, "position")


def _ramp(q1_end: float):
    from armcontrol.trajectory import QuinticViaPoints

    return QuinticViaPoints.create([0.0, 1.0], [[0.1, 0.2], [q1_end, 0.2]])


def test_virtual_wall_of_the_workspace():
    # the tool starts at x = 1.95 m and the move takes it to x = 1.28 m: the wall x = 1.5 m
    # (n = (1, 0, 0), d0 = -1.5; allowed nᵀx + d0 ≥ 0) is crossed on the way
    data = two_link(safety={"walls": [{"normal": [1, 0, 0], "offset": -1.5}]})
    plat, arm = run_to_fault(data)
    check_safe(plat, arm, "workspace")
    assert "virtual wall 1" in plat.fault["message"]


def test_workspace_box():
    # y goes from 0.40 m to 1.32 m: the box's y ≤ 1.0 is left on the way
    data = two_link(safety={"workspace": {"min": [-3, -0.3, -1], "max": [3, 1.0, 1]}})
    plat, arm = run_to_fault(data)
    check_safe(plat, arm, "workspace")


@pytest.mark.slow
def test_a_controller_that_raises_leads_to_the_damped_stop(tmp_path):
    log = tmp_path / "raise.mcap"
    failing = Failing(ComputedTorquePD.create(ROBOT, 100.0, 20.0), at=0.3)
    plat, arm = run_to_fault(with_log(two_link(), log), controller=failing)
    check_safe(plat, arm, "controller", log)
    assert "broke on purpose" in plat.fault["message"]
    assert any(e["kind"] == "safe" and "damped stop" in e["message"] for e in plat.manager.events)


def test_a_nan_torque_is_refused():
    failing = Failing(ComputedTorquePD.create(ROBOT, 100.0, 20.0), at=0.3, mode="nan")
    plat, arm = run_to_fault(two_link(safety={"action": "hold", "hold_time": 0.2}),
                             controller=failing)  # fmt: skip
    check_safe(plat, arm, "torque")
    assert any(e["kind"] == "safe" and "hold" in e["message"] for e in plat.manager.events)


def test_a_slow_cycle_is_a_deadline_overrun():
    failing = Failing(ComputedTorquePD.create(ROBOT, 100.0, 20.0), at=0.3, mode="sleep",
                      sleep=0.3)  # fmt: skip
    data = two_link(safety={"deadline_tolerance": 0.1, "action": "zero_torque"})
    plat, arm = run_to_fault(data, controller=failing)
    check_safe(plat, arm, "deadline")
    assert "zero torque" in " ".join(e["message"] for e in plat.manager.events)


def test_estop_from_a_client():
    plat, arm = run_to_fault(two_link(), after=lambda a: a.call("estop", {"reason": "test"}))
    check_safe(plat, arm, "estop")


def test_safe_gains_scale_with_the_inertia():
    cfg = SafetyConfig.default(get("puma560"))
    kp, kv, kd = cfg.safe_gains(np.array([2.0, 1.0, 0.3, 1e-3, 1e-3, 4e-5]))
    T = 1e-3
    assert np.all(kv * T / np.array([2.0, 1.0, 0.3, 1e-3, 1e-3, 4e-5]) < 0.1)
    assert np.allclose(kp, np.array([2.0, 1.0, 0.3, 1e-3, 1e-3, 4e-5]) * 400.0)
    fixed = SafetyConfig.default(get("puma560"), damping=3.0)
    assert np.allclose(fixed.safe_gains(np.ones(6))[2], 3.0)


@pytest.mark.parametrize(
    "table, message",
    [
        ({"action": "explode"}, "arm.safety.action"),
        ({"walls": [{"normal": [0, 0, 0]}]}, "must not be the zero vector"),
        ({"workspace": {"min": [1, 1, 1], "max": [0, 2, 2]}}, "min must be below max"),
        ({"torque_limit": [1.0, 2.0, 3.0]}, "must be a number or 2 numbers"),
    ],
)
def test_bad_safety_tables_are_refused(table, message):
    from armcontrol.config.issues import ConfigError

    with pytest.raises(ConfigError, match=message):
        build_platform(two_link(safety=table))
