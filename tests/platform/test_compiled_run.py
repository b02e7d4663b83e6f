"""The compiled run of backend (a) (stepped_run.py) is the Python path's run, cycle for cycle.

The compiled run and the Python path call the same cycle kernel, the same law and the same
plant kernels on the same arrays, so the two runs of one job must agree to rounding: 1e-12 rad
and 1e-9 N m (the two are compiled separately; measured 0.0). The clock it waits on is
``time.perf_counter``'s.
"""

from __future__ import annotations

import time

import numpy as np
import pytest
from core_helpers import servo_time, two_link, wait_for

from armcontrol.control.computed_torque import ComputedTorquePD
from armcontrol.model.arms import get
from armcontrol.platform import rtclock
from armcontrol.platform.config import build_platform
from armcontrol.platform.loop import ServoLoop
from armcontrol.trajectory import QuinticViaPoints

ROBOT = get("two_link")
TRAJ = QuinticViaPoints.create([0.0, 0.4, 0.8], [[0.1, 0.2], [0.5, -0.3], [0.8, -0.5]])
pytestmark = pytest.mark.skipif(not rtclock.AVAILABLE, reason="the compiled clock is Linux's")


def test_the_compiled_clock_is_perf_counter():
    a = time.perf_counter()
    b = rtclock.now()
    c = time.perf_counter()
    assert a <= b <= c
    deadline = time.perf_counter() + 2e-3
    assert rtclock.wait(deadline, 5e-4) >= deadline
    assert time.perf_counter() >= deadline


def run(duration: float = 0.6):
    plat = build_platform(two_link())
    arm = plat.manager.get("arm")
    arm.set_servo_control(ComputedTorquePD.create(ROBOT, 100.0, 20.0))
    arm.tragen.follow(TRAJ)
    with plat:
        assert wait_for(lambda: servo_time(arm) > duration + 0.01 or arm.loop.done.is_set(), 60)
        status = arm.loop.status()
    assert plat.fault is None, plat.fault
    first, rows = arm.loop.log.read(0)
    assert first == 0
    n = int(round(duration / arm.loop.T))
    log = arm.loop.log
    return status, log.field(rows, "q")[:n], log.field(rows, "torque")[:n]


@pytest.mark.slow
def test_the_compiled_run_is_the_python_paths_run(monkeypatch):
    status, q, tau = run()
    # all but the Python cycles (the first, the returns every 0.25 s, the trajectory's ends)
    assert status["compiled_run"] >= 0.8 * status["cycle"], status
    monkeypatch.setattr(ServoLoop, "_batchable", lambda self: False)
    status_py, q_py, tau_py = run()
    assert status_py["compiled_run"] == 0
    assert np.max(np.abs(q - q_py)) <= 1e-12
    assert np.max(np.abs(tau - tau_py)) <= 1e-9
