"""Fault injection against the robot in another process (backend c).

Each case runs the platform against a robot server (two-link arm, 1 kHz, its own clock),
moves the arm, injects the fault and checks: the fault of the expected kind, the servo loop
ended braked (zero torque, brakes, power off), every object shut down, and a log readable up to
the fault with the fault's event in it. The timing tolerances are relaxed (core_helpers.RELAXED)
so that a loaded machine does not fault a run by itself; the robot's own watchdog is 0.5 s.
Every wait is bounded; the servers are killed at teardown (conftest's ``start_server``).
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
import tomli_w
from core_helpers import Failing, fifo, servo_time, two_link, wait_for, with_log

from armcontrol.control.computed_torque import ComputedTorquePD
from armcontrol.model.arms import get
from armcontrol.platform import rtclock
from armcontrol.platform.config import build_platform
from armcontrol.platform.hardware.remote import RemoteRobot
from armcontrol.platform.log import read_log
from armcontrol.platform.loop import BRAKED
from armcontrol.platform.objects import State

ROBOT = get("two_link")


@pytest.fixture
def server(start_server):
    srv = start_server(arm="two_link", rate=1000.0, q0=[0.1, 0.2], watchdog=0.5)
    fifo(srv.pid)
    return srv


def remote(server, **arm) -> dict:
    host, port = server.address
    return two_link(backend="remote", address=f"{host}:{port}", **arm)


def run_and_inject(data, log, inject=None, controller=None, when=0.3, duration=1.5):
    plat = build_platform(with_log(data, log))
    arm = plat.manager.get("arm")
    if controller is not None:
        arm.set_servo_control(controller)
    with plat:
        arm.move_to([1.2, -0.8], duration=duration)
        assert wait_for(lambda: servo_time(arm) > when or arm.loop.done.is_set(), 60)
        if inject is not None:
            assert not arm.loop.done.is_set(), f"the run ended before the injection: {plat.fault}"
            inject(arm)
        assert plat.manager.wait_shutdown(60.0), "the platform did not shut down"
    return plat, arm


def check(plat, arm, kinds, log):
    assert plat.fault is not None and plat.fault["kind"] in kinds, plat.fault
    assert arm.loop.done.is_set() and arm.loop.mode == BRAKED
    if rtclock.AVAILABLE and not arm.loop.slot.python:  # the run was compiled until the fault
        assert arm.loop.batched_cycles > 0
    assert all(o.state is State.SHUTDOWN_COMPLETE for o in plat.manager.objects.values())
    data = read_log(log)
    assert data.complete, data.problem
    assert any(e["kind"].startswith("fault.") for e in data.events)
    s = data.servo("arm")
    # the samples answered before the fault (a cycle without a new sample logs no row: a
    # slow first cycle on a loaded machine may leave fewer than 0.3 s of them before the
    # injection at servo time 0.3 s)
    assert s["t"].size > 50
    q = s["q"][np.all(np.isfinite(s["q"]), axis=1)]
    moved = np.abs(q[-1] - q[0]).max()
    assert moved > 1e-3, "the arm never moved before the fault"
    return data


@pytest.mark.slow
def test_sensor_dropout(server, tmp_path):
    log = tmp_path / "dropout.mcap"
    plat, arm = run_and_inject(remote(server), log, lambda a: a.inject("dropout", duration=2.0))
    check(plat, arm, {"link", "dropped"}, log)


@pytest.mark.slow
def test_stuck_encoder(server, tmp_path):
    log = tmp_path / "stuck.mcap"
    plat, arm = run_and_inject(remote(server), log, lambda a: a.inject("stuck", duration=2.0))
    check(plat, arm, {"stuck"}, log)
    assert "stuck" in plat.fault["message"]


@pytest.mark.slow
def test_nan_measurement(server, tmp_path):
    log = tmp_path / "nan.mcap"
    plat, arm = run_and_inject(remote(server), log, lambda a: a.inject("nan", count=3))
    data = check(plat, arm, {"nan"}, log)
    assert np.any(data.servo("arm")["fault"] == 1)  # the row of the NaN sample is logged


@pytest.mark.slow
def test_late_packets(server, tmp_path):
    log = tmp_path / "late.mcap"
    data = remote(server, safety={"late_tolerance": 0.02})
    plat, arm = run_and_inject(data, log, lambda a: a.inject("late", delay=0.06, duration=2.0))
    check(plat, arm, {"late", "dropped", "link"}, log)


@pytest.mark.slow
def test_a_controller_that_raises(server, tmp_path):
    log = tmp_path / "raise.mcap"
    failing = Failing(ComputedTorquePD.create(ROBOT, 100.0, 20.0), at=0.3)
    plat, arm = run_and_inject(remote(server), log, controller=failing, when=0.5)
    check(plat, arm, {"controller"}, log)


@pytest.mark.slow
def test_a_deadline_overrun(server, tmp_path):
    log = tmp_path / "slow.mcap"
    slow = Failing(ComputedTorquePD.create(ROBOT, 100.0, 20.0), at=0.3, mode="sleep", sleep=0.3)
    data = remote(server, safety={"deadline_tolerance": 0.1})
    plat, arm = run_and_inject(data, log, controller=slow, when=0.5)
    check(plat, arm, {"deadline"}, log)


@pytest.mark.slow
def test_a_torque_over_its_limit(server, tmp_path):
    log = tmp_path / "torque.mcap"
    data = remote(server, safety={"torque_limit": 40.0})
    plat, arm = run_and_inject(data, log, when=0.0, duration=1.0)
    check(plat, arm, {"torque"}, log)


@pytest.mark.slow
def test_the_robot_process_killed(server, tmp_path):
    log = tmp_path / "robot_killed.mcap"
    plat, arm = run_and_inject(remote(server), log, lambda a: server.kill())
    check(plat, arm, {"link", "dropped", "hardware"}, log)


@pytest.mark.slow
def test_the_platform_process_killed(server, tmp_path):
    """SIGKILL of the platform: its log is readable up to the last flush (the writer process
    closes it), and the robot's own watchdog switches the robot off."""
    host, port = server.address
    data = remote(server)
    data["arm"]["controller"] = {"type": "computed_torque", "kp": 100.0, "kv": 20.0}
    data["program"] = {"steps": [{"object": "arm", "command": "move_to",
                                  "args": {"q": [1.2, -0.8], "duration": 30.0}}]}  # fmt: skip
    cfg = tmp_path / "kill.toml"
    cfg.write_text(tomli_w.dumps(data))
    log = tmp_path / "killed.mcap"
    proc = subprocess.Popen(
        [sys.executable, "-m", "armcontrol", "platform", "--config", str(cfg), "--log", str(log)],
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
    )  # fmt: skip
    try:
        assert wait_for(lambda: log.exists() and log.stat().st_size > 60_000
                        or proc.poll() is not None, 180, 0.05)  # fmt: skip
        assert proc.poll() is None, proc.stdout.read()
        time.sleep(0.35)  # a few more flushes
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(10)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait(10)
    # the writer process sees the pipe close and closes the file: wait for it (bounded)
    wait_for(lambda: read_log(log).complete, 20, 0.2)
    data = read_log(log)
    s = data.servo("arm")
    assert s["t"].size > 200 and np.all(np.diff(s["t"]) > 0)
    assert any(e["kind"] == "platform.start" for e in data.events)
    # the robot, alone: its watchdog has switched the power off (a new client may connect
    # once the dead one has been silent for the server's client timeout)
    robot = RemoteRobot((host, port), 2, timeout=1.0)
    end = time.monotonic() + 20
    while True:
        try:
            robot.connect()
            break
        except Exception:
            if time.monotonic() > end:
                raise
            time.sleep(0.2)
    try:
        robot.read(0.5)
        flags = robot.robot_flags
        assert not flags["powered"] and flags["braked"]
    finally:
        robot.disconnect()
