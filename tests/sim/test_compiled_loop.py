"""The compiled digital loop gives the Python loop's results, errors and partial results."""

import numpy as np
import pytest

from armcontrol.control import PD, ComputedTorquePD
from armcontrol.model.arms.puma560 import nominal_configuration, puma560
from armcontrol.sim import Actuation, RigidArm, Sensors, SimulationError, compiled_loop, simulate
from armcontrol.sim.result import ARRAYS
from armcontrol.trajectory import Sinusoid, Trajectory

ROBOT = puma560(friction=False)
REF = Sinusoid.create(nominal_configuration(), 0.5, 5.0)
CT = ComputedTorquePD.create(ROBOT, 100, 20)


@pytest.fixture
def calls(monkeypatch):
    """Counts the runs that went through the compiled loop."""
    count = []
    real = compiled_loop.run_compiled

    def spy(*args, **kwargs):
        count.append(1)
        return real(*args, **kwargs)

    monkeypatch.setattr(compiled_loop, "run_compiled", spy)
    return count


def both(plant, controller, reference, duration, calls, **kw):
    """(Python-loop result, compiled-loop result) of one job; checks which loop ran."""
    before = len(calls)
    a = simulate(plant, controller, reference, duration, compiled=False, **kw)
    assert len(calls) == before
    b = simulate(plant, controller, reference, duration, **kw)
    assert len(calls) == before + 1
    assert (a.info["loop"], b.info["loop"]) == ("python", "compiled")
    return a, b


def assert_same(a, b, tol=1e-12):
    assert len(a) == len(b)
    for name in ARRAYS:
        x, y = getattr(a, name), getattr(b, name)
        assert x.shape == y.shape, name
        if x.size:
            scale = max(1.0, float(np.nanmax(np.abs(x), initial=0.0)))
            np.testing.assert_allclose(x, y, rtol=0, atol=tol * scale, equal_nan=True, err_msg=name)
    assert {k: v for k, v in a.info.items() if k != "loop"} == {
        k: v for k, v in b.info.items() if k != "loop"
    }
    assert a.state_names == b.state_names


def test_puma_demo_job_2s(calls):
    a, b = both(RigidArm(ROBOT), CT, REF, 2.0, calls, period=1e-3, substeps=5)
    assert_same(a, b)
    assert len(b) == 2001 and b.completed
    # it moves and tracks (not a trivially equal pair of zeros): the start transient decays
    assert np.max(np.abs(b.error[:100])) > 1e-2
    assert 0 < np.max(np.abs(b.error[-1000:])) < 1e-3


def test_saturation_delay_and_rate_limit(calls):
    for act in (
        Actuation(torque_limit=[20, 40, 10, 5e-3, 5e-2, 5e-4]),
        Actuation(delay=1),
        Actuation(delay=2, torque_limit=[20, 40, 10, 5e-3, 5e-2, 5e-4], rate_limit=2e3),
    ):
        a, b = both(RigidArm(ROBOT), CT, REF, 1.0, calls, period=1e-3, actuation=act)
        assert_same(a, b)
        if act.torque_limit is not None:
            assert np.any(np.abs(b.torque_commanded) > np.asarray(act.torque_limit))
        if act.delay:
            np.testing.assert_array_equal(b.torque[: act.delay], 0.0)


def test_sensors_quantization_noise_and_velocity_filter(calls):
    for sens in (
        Sensors(counts_per_revolution=2**14, velocity="difference", filter_alpha=3.0),
        Sensors(position_noise=1e-4, velocity_noise=1e-3, seed=7),
        Sensors(resolution=1e-4, position_noise=2e-5, velocity="difference", seed=8),
    ):
        a, b = both(RigidArm(ROBOT), CT, REF, 1.0, calls, period=1e-3, sensors=sens)
        assert_same(a, b)
        assert np.any(b.q_measured != b.q)


def test_pd_with_friction_and_a_disturbance(calls):
    robot = ROBOT
    for i in range(3):  # viscous and Coulomb friction on the heavy joints
        robot = robot.replace_link(i, viscous=2.0, coulomb=0.5)
    scale = np.array([1.0, 1.0, 1.0, 1e-3, 1e-3, 1e-3])
    plant = RigidArm(robot, disturbance=lambda t: np.outer(np.sin(3 * t), scale))
    controller = PD.create(6, [400, 600, 300, 0.5, 0.5, 0.5], [40, 60, 30, 5e-3, 5e-3, 5e-3])
    a, b = both(plant, controller, REF, 1.0, calls, period=1e-3, substeps=3)
    assert_same(a, b)


def test_divergence_gives_the_same_error_and_partial_result(calls):
    controller = PD.create(6, -50.0, 0.0)
    kw = dict(period=1e-3, state_bound=50.0)
    with pytest.raises(SimulationError) as python_run:
        simulate(RigidArm(ROBOT), controller, REF, 5.0, compiled=False, **kw)
    with pytest.raises(SimulationError) as compiled_run:
        simulate(RigidArm(ROBOT), controller, REF, 5.0, **kw)
    assert len(calls) == 1
    assert str(python_run.value) == str(compiled_run.value)
    a, b = python_run.value.result, compiled_run.value.result
    assert 1 < len(a) < 5001
    assert_same(a, b)


class _GoesBad(Trajectory):
    """The sinusoid until 0.1 s, NaN after (a torque that is not finite)."""

    n = 6

    def derivative(self, t, k):
        return REF.derivative(t, k) if t < 0.1 else np.full(6, np.nan)


def test_non_finite_torque_and_a_general_trajectory(calls):
    ref = _GoesBad()
    with pytest.raises(SimulationError) as python_run:
        simulate(RigidArm(ROBOT), CT, ref, 1.0, period=1e-3, compiled=False)
    with pytest.raises(SimulationError) as compiled_run:
        simulate(RigidArm(ROBOT), CT, ref, 1.0, period=1e-3)
    assert len(calls) == 1
    assert "not finite" in compiled_run.value.result.info["status"]
    assert str(python_run.value) == str(compiled_run.value)
    assert len(compiled_run.value.result) == 101
    assert_same(python_run.value.result, compiled_run.value.result)


def test_progress_is_called_for_every_sample(calls):
    seen_a, seen_b = [], []
    simulate(
        RigidArm(ROBOT),
        CT,
        REF,
        1.5,
        period=1e-3,
        compiled=False,
        progress=lambda *a: seen_a.append(a),
    )
    simulate(RigidArm(ROBOT), CT, REF, 1.5, period=1e-3, progress=lambda *a: seen_b.append(a))
    assert seen_a == seen_b == [(k, 1500) for k in range(1501)]


class _CTPlusABit(ComputedTorquePD):
    def torque(self, t, measurement, reference, state):
        return super().torque(t, measurement, reference, state) + 1e-6


def test_what_the_compiled_loop_refuses(calls):
    plant = RigidArm(ROBOT)
    # a subclass that changes the law, a plant with a Python force, a scipy solver: Python loop
    sub = _CTPlusABit.create(ROBOT, 100.0, 20.0)
    assert sub.compiled_law() is None
    r = simulate(plant, sub, REF, 0.05, period=1e-3)
    assert len(calls) == 0
    np.testing.assert_allclose(
        r.torque_commanded[0],
        CT.torque(0.0, _meas(r, 0), REF(0.0), None) + 1e-6,
        rtol=1e-13,
    )
    extra = RigidArm(ROBOT, extra_torque=lambda t, q, qd: 0.0 * q)
    simulate(extra, CT, REF, 0.01, period=1e-3)
    simulate(plant, CT, REF, 0.01, period=1e-3, method="RK45")
    assert len(calls) == 0
    with pytest.raises(ValueError, match="extra_torque"):
        simulate(extra, CT, REF, 0.01, period=1e-3, compiled=True)
    with pytest.raises(ValueError, match="offers no compiled law"):
        simulate(plant, sub, REF, 0.01, period=1e-3, compiled=True)
    with pytest.raises(ValueError, match="not a whole number"):
        simulate(plant, CT, REF, 0.0105, period=1e-3, compiled=True)


def _meas(result, k):
    from armcontrol.control import Measurement

    return Measurement(q=result.q_measured[k], qd=result.qd_measured[k])
