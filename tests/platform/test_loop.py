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
from armcontrol.platform.loop import LATENESS_BINS, DeadlineMonitor, log_fields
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


@pytest.mark.parametrize("capacity", [1 << 12, 1 << 16])
def test_deadline_monitor_summary_is_numpy_over_its_window(capacity):
    """The incremental summary (counts and histogram kept per cycle, percentiles by a partial
    sort) equals numpy recomputing it: np.histogram over every cycle, np.percentile and
    np.median over the last ``window`` values kept, also after the ring wrapped."""
    T = 1e-3
    m = DeadlineMonitor(T, capacity=capacity)
    rng = np.random.default_rng(7)
    lat = np.concatenate([rng.exponential(5e-6, 9000), [0.0, 1e-6, 2e-3, 0.5, 5e-3]])
    lat = rng.permutation(lat)
    busy = rng.uniform(1e-6, 5e-5, lat.size)
    for a, b in zip(lat, busy, strict=True):
        m.record(float(a), float(b))
    for window in (1000, 10000, None):
        s = m.summary(window=window)
        kept = lat[-min(capacity, lat.size) :]
        v = kept if window is None else kept[-window:]
        bv = busy[-v.size :]
        assert np.allclose([s["median"], s["p99"], s["p999"]],
                           np.percentile(v, [50, 99, 99.9]), rtol=0, atol=1e-15)  # fmt: skip
        assert s["busy_median"] == pytest.approx(np.median(bv), abs=1e-15)
        assert s["busy_max"] == np.max(busy)
        assert s["histogram"]["counts"] == np.histogram(lat, LATENESS_BINS)[0].tolist()
        assert s["cycles"] == lat.size and s["max"] == np.max(lat)
        assert s["late"] == int(np.sum(lat > 0.1 * T))
        assert s["missed"] == int(np.sum(np.floor(lat[lat > T] / T)))


@kernel
def _pd_remembering_acceleration(t, period, measured, reference, state, params, work):
    """PD + constant feedforward; its next state is the q̈ the loop measured (update "next")."""
    n = measured.q.shape[0]
    tau = work[:n]
    out = work[n : 2 * n]
    for i in range(n):
        e = reference[0, i] - measured.q[i]
        tau[i] = params[0] * e + params[1] * (reference[1, i] - measured.qd[i]) + params[2 + i]
        out[i] = measured.qdd[i] if np.isfinite(measured.qdd[i]) else state[i]
    return tau, out


@pytest.mark.slow
def test_the_loops_acceleration_is_the_backward_difference_of_the_exact_one():
    """A law with ``needs_acceleration`` gets q̈_j = (q̇_j − q̇_{j−1})/T in the servo loop (no
    accelerometer), while the simulator gives it the plant's exact q̈(t_j⁺). The backward
    difference is the mean of the exact q̈ over period j − 1, where the torque u_{j−1} is held
    and q̈ runs smoothly from a = q̈(t_{j−1}⁺) (the simulator's) to b = q̈(t_j⁻) = f(x_j, u_{j−1})
    (the plant's derivative): by the trapezoid rule it is (a + b)/2 up to T²/12·max|q⁗|, an
    O(T²) term; bounded here by T·max|b − a| (|b − a| = O(T)), and so within |b − a|/2 + that
    of the exact a."""
    controller = LawController.create(
        _pd_remembering_acceleration, pack(400.0, 40.0, [30.0, 10.0]), n=2, state_size=2,
        update="next", work_size=4, needs_acceleration=True,
    )  # fmt: skip
    duration = 0.5
    arm, rows = platform_run(controller, duration)
    T = arm.loop.T
    N = int(round(duration / T))
    sim = simulate(RigidArm(ROBOT), controller, TRAJ, duration, period=T)
    q, qd = field(arm, rows, "q")[: N + 1], field(arm, rows, "qd")[: N + 1]
    u = field(arm, rows, "torque")[:N]
    z = field(arm, rows, "state")[: N + 1, :2]
    assert np.max(np.abs(q - sim.q)) <= TOL  # the same run (the torque does not read z)
    j = np.arange(2, N)
    backward = (qd[j - 1] - qd[j - 2]) / T  # what cycle j − 1 computed
    assert np.max(np.abs(z[j] - backward)) <= 1e-9  # the loop logged z_j = q̈_{j−1}
    a = sim.controller_state[j - 1]  # the simulator's exact q̈(t_{j−2}⁺)
    plant = RigidArm(ROBOT)
    b = np.array([plant.derivative(0.0, np.r_[q[k - 1], qd[k - 1]], u[k - 2])[2:] for k in j])
    spread = np.abs(b - a)
    o_t2 = T * np.max(spread)
    assert np.max(np.abs(z[j] - 0.5 * (a + b)) - o_t2) <= 0.0
    assert np.all(np.abs(z[j] - a) <= 0.5 * spread + o_t2)
    assert np.max(spread) > 0.0  # the test can tell the two apart
