"""The servo loop runs any controller unchanged: the same trajectory as ``armcontrol.sim``.

Backend (a) advances the plant one period per write, with the plant's own kernels, and the loop
calls the law exactly as the simulator's digital loop does; so the same controller object and
the same reference give the simulator's run. Tolerance: 1e-9 rad (the reference is sampled by
the trajectory generator's vectorised evaluation, the simulator's by ``derivative``: rounding
only; measured 0.0 on these runs).
"""

from __future__ import annotations

import numpy as np
import pytest
from core_helpers import servo_time, two_link, wait_for

from armcontrol.control.base import Controller
from armcontrol.control.computed_torque import ComputedTorquePD
from armcontrol.control.computed_torque_pid import ComputedTorquePID
from armcontrol.control.law import pack
from armcontrol.control.law_controller import LawController
from armcontrol.control.reduced_computation import RepetitiveControl
from armcontrol.jit import kernel
from armcontrol.model.arms import get
from armcontrol.platform.config import build_platform
from armcontrol.platform.loop import LATENESS_BINS, log_fields
from armcontrol.sim import RigidArm, simulate
from armcontrol.trajectory import QuinticViaPoints

TOL = 1e-9
ROBOT = get("two_link")
TRAJ = QuinticViaPoints.create([0.0, 0.4, 0.8], [[0.1, 0.2], [0.5, -0.3], [0.8, -0.5]])


def platform_run(controller, duration: float, traj=TRAJ):
    """The controller on the platform's backend (a) following ``traj`` from t = 0; the rows."""
    plat = build_platform(two_link())
    arm = plat.manager.get("arm")
    arm.set_servo_control(controller)
    arm.tragen.follow(traj)
    with plat:
        assert wait_for(lambda: servo_time(arm) > duration + 0.01 or arm.loop.done.is_set(), 60)
    assert plat.fault is None, plat.fault
    first, rows = arm.loop.log.read(0)
    assert first == 0
    return arm, rows


def field(arm, rows, name):
    return arm.loop.log.field(rows, name)


@pytest.mark.parametrize(
    "controller",
    [
        ComputedTorquePD.create(ROBOT, 100.0, 20.0),
        ComputedTorquePID.create(ROBOT, 100.0, 20.0, 50.0),
        RepetitiveControl.create(2, 0.2, 1e-3, 20.0, 100.0, 10.0, 20.0, lam=5.0),
    ],
    ids=["computed torque", "computed torque PID (state)", "repetitive (in-place state)"],
)
def test_same_trajectory_as_the_simulator(controller):
    duration = 0.8
    arm, rows = platform_run(controller, duration)
    N = int(round(duration / arm.loop.T))
    sim = simulate(RigidArm(ROBOT), controller, TRAJ, duration, period=arm.loop.T)
    q = field(arm, rows, "q")[: N + 1]
    assert q.shape == sim.q.shape
    assert np.max(np.abs(q - sim.q)) <= TOL
    assert np.max(np.abs(field(arm, rows, "torque")[:N] - sim.torque[:N])) <= 1e-6
    p = sim.controller_state.shape[1]  # the law's logged entries
    if p:
        z = field(arm, rows, "state")[: N + 1, :p]
        assert np.max(np.abs(z - sim.controller_state)) <= 1e-9
    assert arm.loop.status()["loop"] == "compiled"


class PythonPD(Controller):
    """A plain-Python controller (no compiled law) with an integral state."""

    reference_order = 0
    continuous = False

    def state_size(self):
        return 2

    def torque(self, t, measurement, reference, state):
        e = reference.q - measurement.q
        ed = reference.qd - measurement.qd
        return 400.0 * e + 40.0 * ed + 20.0 * state + np.array([30.0, 10.0])

    def discrete_update(self, t, measurement, reference, state, period):
        return state + period * (reference.q - measurement.q)


def test_a_plain_python_controller_runs_through_its_python_methods():
    controller = PythonPD()
    duration = 0.4
    arm, rows = platform_run(controller, duration)
    assert arm.loop.status()["loop"] == "python"
    N = int(round(duration / arm.loop.T))
    sim = simulate(RigidArm(ROBOT), controller, TRAJ, duration, period=arm.loop.T)
    assert sim.info["loop"] == "python"
    assert np.max(np.abs(field(arm, rows, "q")[: N + 1] - sim.q)) <= TOL
    z = field(arm, rows, "state")[: N + 1, :2]
    assert np.max(np.abs(z - sim.controller_state)) <= 1e-9


@kernel
def _user_pd(t, period, measured, reference, state, params, work):
    n = measured.q.shape[0]
    tau = work[:n]
    for i in range(n):
        e = reference[0, i] - measured.q[i]
        tau[i] = params[0] * e + params[1] * (reference[1, i] - measured.qd[i]) + params[2 + i]
    return tau, state


@pytest.mark.slow
def test_a_users_own_kernel_runs_compiled():
    controller = LawController.create(_user_pd, pack(400.0, 40.0, [30.0, 10.0]), n=2,
                                      work_size=2)  # fmt: skip
    duration = 0.3
    arm, rows = platform_run(controller, duration)
    assert arm.loop.status()["loop"] == "compiled"
    N = int(round(duration / arm.loop.T))
    sim = simulate(RigidArm(ROBOT), controller, TRAJ, duration, period=arm.loop.T)
    assert np.max(np.abs(field(arm, rows, "q")[: N + 1] - sim.q)) <= TOL


def test_deadline_monitor_accounts_for_every_cycle():
    arm, rows = platform_run(ComputedTorquePD.create(ROBOT, 100.0, 20.0), 0.2)
    summary = arm.loop.monitor.summary(window=None)
    assert summary["cycles"] == arm.loop.monitor.cycles >= rows.shape[0] - 1
    assert sum(summary["histogram"]["counts"]) == summary["cycles"]
    assert len(summary["histogram"]["counts"]) == len(LATENESS_BINS) - 1
    assert summary["late"] <= summary["cycles"]
    lat = field(arm, rows, "lateness")
    assert np.all(np.isfinite(lat[:-1]))
    assert summary["max"] >= np.max(lat[: summary["cycles"]]) - 1e-12
    names = [f for f, _, _ in log_fields(2, arm.loop.p_cap)]
    assert names[:4] == ["t", "t_robot", "seq", "lateness"] and "state" in names
