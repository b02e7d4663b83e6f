"""The compiled run against the robot process (remote_run.py): the loop's cycles against
backend (c) served in machine code, each cycle's torque the controller's own for the state it
logged, the link's bookkeeping (round trips, on-time commands) kept as the Python client's.

The torque check recomputes τ with the controller's Python ``torque`` from each logged row's
q, q̇ and reference: the compiled cycle calls the same law on the same numbers, so they agree
to rounding (1e-9 N m). The fault handling of the compiled run is the fault-injection suite's
(test_faults.py: every case starts in the compiled run and returns to Python for it).
"""

from __future__ import annotations

import numpy as np
import pytest
from core_helpers import fifo, servo_time, two_link, wait_for

from armcontrol.control.base import Measurement
from armcontrol.control.computed_torque import ComputedTorquePD
from armcontrol.model.arms import get
from armcontrol.platform import rtclock
from armcontrol.platform.config import build_platform
from armcontrol.trajectory.reference import Reference

ROBOT = get("two_link")
pytestmark = pytest.mark.skipif(not rtclock.AVAILABLE, reason="the compiled clock is Linux's")


@pytest.mark.slow
def test_cycles_against_the_robot_process_run_compiled_with_the_laws_torque(start_server):
    server = start_server(arm="two_link", rate=1000.0, q0=[0.1, 0.2], watchdog=0.5)
    fifo(server.pid)
    host, port = server.address
    plat = build_platform(two_link(backend="remote", address=f"{host}:{port}"))
    arm = plat.manager.get("arm")
    ctrl = ComputedTorquePD.create(ROBOT, 100.0, 20.0)
    arm.set_servo_control(ctrl)
    with plat:
        arm.move_to([0.9, -0.6], duration=0.8)
        assert wait_for(lambda: servo_time(arm) > 1.0 or arm.loop.done.is_set(), 60)
        status = arm.loop.status()
        rt = arm.hw.round_trip()
    assert plat.fault is None, plat.fault
    assert status["compiled_run"] >= 0.5 * status["cycle"], status
    assert rt.states >= 0.5 * status["cycle"] and rt.on_time > 0
    assert rt.wire.count > 0 and rt.wire.median > 0
    log = arm.loop.log
    _, rows = log.read(0)
    rows = rows[np.isfinite(log.field(rows, "lateness"))]
    f = lambda name: log.field(rows, name)  # noqa: E731
    q, qd, tau = f("q"), f("qd"), f("torque")
    qr, qdr, qddr = f("q_ref"), f("qd_ref"), f("qdd_ref")
    seq, fresh = f("seq"), f("fresh")
    assert np.all(np.diff(seq[fresh > 0]) > 0)  # every new sample newer than the last
    running = f("mode") == 0
    assert running.sum() > 500
    worst = 0.0
    for k in np.nonzero(running)[0]:
        ref = Reference(qr[k], qdr[k], qddr[k], ())
        expect = ctrl.torque(f("t")[k], Measurement(q=q[k], qd=qd[k]), ref, np.zeros(0))
        worst = max(worst, float(np.max(np.abs(np.asarray(expect) - tau[k]))))
    assert worst <= 1e-9
