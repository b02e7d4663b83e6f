"""The compiled digital loop gives the Python loop's results, errors and partial results.

Both loops take the same steps with the same kernels (sensors, actuation, the plant's RK4); the
compiled one calls the law kernel itself, the Python one the controller's Python methods. Every
built-in controller is compared in ``tests/sim/test_every_law_in_both_loops.py``; here the
loop's own behaviour: sensors, delay, saturation, rate limit, disturbance, divergence of the
plant or of the controller state, a non-finite torque, progress, what runs in Python, the
integrator under both loops, a law that reads q̈.
"""

import numpy as np
import pytest

from armcontrol.control import PD, ComputedTorquePD, Measurement
from armcontrol.control.adaptive import LinearParametrisation, SlotineLi
from armcontrol.model import inertia
from armcontrol.model.arms.puma560 import nominal_configuration, puma560
from armcontrol.sim import Actuation, RigidArm, Sensors, SimulationError, simulate
from armcontrol.sim.result import ARRAYS
from armcontrol.trajectory import Sinusoid, Trajectory

ROBOT = puma560(friction=False)
REF = Sinusoid.create(nominal_configuration(), 0.5, 5.0)
CT = ComputedTorquePD.create(ROBOT, 100, 20)


def both(plant, controller, reference, duration, **kw):
    """(Python-loop result, compiled-loop result) of one job."""
    a = simulate(plant, controller, reference, duration, compiled=False, **kw)
    b = simulate(plant, controller, reference, duration, compiled=True, **kw)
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
    assert a.plant_state_names == b.plant_state_names


@pytest.mark.slow
def test_puma_demo_job_2s():
    a, b = both(RigidArm(ROBOT), CT, REF, 2.0, period=1e-3, substeps=5)
    assert_same(a, b)
    assert len(b) == 2001 and b.completed
    # it moves and tracks (not a trivially equal pair of zeros): the start transient decays
    assert np.max(np.abs(b.error[:100])) > 1e-2
    assert 0 < np.max(np.abs(b.error[-1000:])) < 1e-3
    assert b.plant_state_names == [f"q{i}" for i in range(1, 7)] + [f"qd{i}" for i in range(1, 7)]


@pytest.mark.slow
def test_saturation_delay_and_rate_limit():
    for act in (
        Actuation(torque_limit=[20, 40, 10, 5e-3, 5e-2, 5e-4]),
        Actuation(delay=1),
        Actuation(delay=2, torque_limit=[20, 40, 10, 5e-3, 5e-2, 5e-4], rate_limit=2e3),
    ):
        a, b = both(RigidArm(ROBOT), CT, REF, 1.0, period=1e-3, actuation=act)
        assert_same(a, b)
        if act.torque_limit is not None:
            assert np.any(np.abs(b.torque_commanded) > np.asarray(act.torque_limit))
        if act.delay:
            np.testing.assert_array_equal(b.torque[: act.delay], 0.0)


@pytest.mark.slow
def test_sensors_quantization_noise_and_velocity_filter():
    for sens in (
        Sensors(counts_per_revolution=2**14, velocity="difference", filter_alpha=3.0),
        Sensors(position_noise=1e-4, velocity_noise=1e-3, seed=7),
        Sensors(resolution=1e-4, position_noise=2e-5, velocity="difference", seed=8),
        Sensors(velocity="difference", filter_alpha=1 / 9, error_filter=True),
    ):
        a, b = both(RigidArm(ROBOT), CT, REF, 1.0, period=1e-3, sensors=sens)
        assert_same(a, b)
        assert np.any(b.qd_measured != b.qd)


def test_pd_with_friction_and_a_disturbance():
    robot = ROBOT
    for i in range(3):  # viscous and Coulomb friction on the heavy joints
        robot = robot.replace_link(i, viscous=2.0, coulomb=0.5)
    scale = np.array([1.0, 1.0, 1.0, 1e-3, 1e-3, 1e-3])
    plant = RigidArm(robot, disturbance=lambda t: np.outer(np.sin(3 * t), scale))
    controller = PD.create(6, [400, 600, 300, 0.5, 0.5, 0.5], [40, 60, 30, 5e-3, 5e-3, 5e-3])
    a, b = both(plant, controller, REF, 1.0, period=1e-3, substeps=3)
    assert_same(a, b)


def test_divergence_gives_the_same_error_and_partial_result():
    controller = PD.create(6, -50.0, 0.0, allow_unstable=True)
    kw = dict(period=1e-3, state_bound=50.0)
    with pytest.raises(SimulationError) as python_run:
        simulate(RigidArm(ROBOT), controller, REF, 5.0, compiled=False, **kw)
    with pytest.raises(SimulationError) as compiled_run:
        simulate(RigidArm(ROBOT), controller, REF, 5.0, **kw)
    assert compiled_run.value.result.info["loop"] == "compiled"
    assert str(python_run.value) == str(compiled_run.value)
    a, b = python_run.value.result, compiled_run.value.result
    assert 1 < len(a) < 5001
    assert_same(a, b)


class _GoesBad(Trajectory):
    """The sinusoid until 0.1 s, NaN after (a torque that is not finite)."""

    n = 6

    def derivative(self, t, k):
        return REF.derivative(t, k) if t < 0.1 else np.full(6, np.nan)


def test_non_finite_torque_and_a_general_trajectory():
    ref = _GoesBad()
    with pytest.raises(SimulationError) as python_run:
        simulate(RigidArm(ROBOT), CT, ref, 1.0, period=1e-3, compiled=False)
    with pytest.raises(SimulationError) as compiled_run:
        simulate(RigidArm(ROBOT), CT, ref, 1.0, period=1e-3)
    assert "not finite" in compiled_run.value.result.info["status"]
    assert str(python_run.value) == str(compiled_run.value)
    assert len(compiled_run.value.result) == 101
    assert_same(python_run.value.result, compiled_run.value.result)


def test_progress_is_called_for_every_sample():
    seen_a, seen_b = [], []
    simulate(RigidArm(ROBOT), CT, REF, 1.5, period=1e-3, compiled=False,
             progress=lambda *a: seen_a.append(a))  # fmt: skip
    simulate(RigidArm(ROBOT), CT, REF, 1.5, period=1e-3, progress=lambda *a: seen_b.append(a))
    assert seen_a == seen_b == [(k, 1500) for k in range(1501)]


class _CTPlusABit(ComputedTorquePD):
    def torque(self, t, measurement, reference, state):
        return super().torque(t, measurement, reference, state) + 1e-6


def test_what_runs_in_python():
    """A subclass that overrides a law's Python method, a plant with a Python force, a scipy
    solver: the Python loop; compiled=True refuses them, saying why."""
    plant = RigidArm(ROBOT)
    sub = _CTPlusABit.create(ROBOT, 100.0, 20.0)
    assert sub.compiled() is None
    r = simulate(plant, sub, REF, 0.05, period=1e-3)
    assert r.info["loop"] == "python"
    m = Measurement(q=r.q_measured[0], qd=r.qd_measured[0])
    np.testing.assert_allclose(
        r.torque_commanded[0], CT.torque(0.0, m, REF(0.0), np.zeros(0)) + 1e-6, rtol=1e-13
    )
    extra = RigidArm(ROBOT, extra_torque=lambda t, q, qd: 0.0 * q)
    assert simulate(extra, CT, REF, 0.01, period=1e-3).info["loop"] == "python"
    assert simulate(plant, CT, REF, 0.01, period=1e-3, method="RK45").info["loop"] == "python"
    with pytest.raises(ValueError, match="has a part written in Python"):
        simulate(extra, CT, REF, 0.01, period=1e-3, compiled=True)
    with pytest.raises(ValueError, match="overrides the Python methods of its law"):
        simulate(plant, sub, REF, 0.01, period=1e-3, compiled=True)
    with pytest.raises(ValueError, match="not the fixed-step RK4"):
        simulate(plant, CT, REF, 0.01, period=1e-3, method="RK45", compiled=True)
    with pytest.raises(ValueError, match="not a whole number"):
        simulate(plant, CT, REF, 0.0105, period=1e-3, compiled=True)


# --- the RK4 stages' cos/sin by angle addition ----------------------------------------------
@pytest.mark.slow
def test_trig_near_a_base_equals_libm_to_rounding():
    """joint_trig_near (used for RK4 stages 2–4) gives libm's cos/sin to a few ulp, for
    offsets up to 1/32 rad and beyond it (where it calls libm), and keeps NaN."""
    from armcontrol.model.articulated_body import NEAR, joint_trig, joint_trig_near, workspace

    chain = ROBOT.kin.chain
    rng = np.random.default_rng(5)
    base = rng.uniform(-4, 4, 6)
    W = workspace(6)
    joint_trig(chain, base, 0, W)
    cs = np.ascontiguousarray(np.vstack([W[:6, 32:34].T, base]))
    for scale in (1e-6, 1e-3, NEAR, 0.5):
        q = base + rng.uniform(-scale, scale, 6)
        joint_trig_near(chain, q, cs, W)
        np.testing.assert_allclose(W[:6, 32], np.cos(q), rtol=0, atol=4e-16)
        np.testing.assert_allclose(W[:6, 33], np.sin(q), rtol=0, atol=4e-16)
    q = base.copy()
    q[2] = np.nan
    joint_trig_near(chain, q, cs, W)
    assert np.isnan(W[2, 32]) and np.isnan(W[2, 33]) and np.all(np.isfinite(W[[0, 1], 32:34]))


@pytest.mark.parametrize("joints", ["RPRPRPR", "PPRRRPR"])
def test_integrator_on_mixed_joints_equals_rk4_on_crba(joints):
    """The integrator both loops use (ABA passes, angle-added cos/sin on the revolute joints,
    none on the prismatic ones, a time-varying τ_d) against classical RK4 written here on
    CRBA + Cholesky forward dynamics with libm trig."""
    from armcontrol.model.dynamics import forward_dynamics_crba

    from arms_for_tests import random_arm

    robot = random_arm(21, joints=joints, friction=True)
    n, h, steps = robot.n, 2e-3, 4
    rng = np.random.default_rng(4)
    x0 = np.concatenate([rng.uniform(-2, 2, n), rng.uniform(-3, 3, n)])
    u = rng.uniform(-5, 5, n)
    times = 0.5 * h * np.arange(2 * steps + 1)
    d_dir = rng.uniform(-1, 1, n)
    dist = np.outer(np.sin(7.0 * times), d_dir)
    plant = RigidArm(robot, disturbance=lambda t: np.outer(np.sin(7.0 * t), d_dir))
    out = plant.advance(0.0, x0, u, h * steps, steps)

    def f(x, j):
        return np.concatenate([x[n:], forward_dynamics_crba(robot, x[:n], x[n:], u - dist[j])])

    x = x0.copy()
    for s in range(steps):
        k1 = f(x, 2 * s)
        k2 = f(x + 0.5 * h * k1, 2 * s + 1)
        k3 = f(x + 0.5 * h * k2, 2 * s + 1)
        k4 = f(x + h * k3, 2 * s + 2)
        x = x + (h / 6.0) * (k1 + 2 * k2 + 2 * k3 + k4)
    assert np.max(np.abs(out - x0)) > 1e-3  # it moved
    # rounding only: ABA vs CRBA + Cholesky (cond M ~ 1e2 here) and angle addition vs libm
    np.testing.assert_allclose(out, x, rtol=0, atol=1e-12 * np.max(np.abs(x)))


# --- Slotine–Li: a controller with an internal state ----------------------------------------
PAYLOAD = 2.0
PLANT_WITH_PAYLOAD = RigidArm(ROBOT.with_payload(PAYLOAD))
# Λ = 10, K_v = 10 M̂(q_n): with the exact model r decays as e^{−10t} and e as the computed-
# torque job's (double pole at −10); K_v scaled by M̂ keeps K_v T / M ≪ 1 on the light wrist
LAM_SL = 10.0
KV_SL = 10.0 * inertia(ROBOT, nominal_configuration())


def test_slotine_li_payload_estimate_as_the_python_loop():
    """θ = the payload mass, unknown to the controller (θ̂(0) = 0 kg, the plant carries 2 kg)."""
    ctl = SlotineLi.create(LinearParametrisation.payload(ROBOT), LAM_SL, KV_SL, 2.0)
    a, b = both(PLANT_WITH_PAYLOAD, ctl, REF, 0.4, period=1e-3, substeps=5)
    assert_same(a, b)
    assert b.controller_state.shape == (401, 1)
    # the estimate moves towards the true payload (not a trivially equal pair of constants)
    assert b.controller_state[0, 0] == 0.0
    assert 0.05 < b.controller_state[-1, 0] < 2.5 * PAYLOAD


def test_slotine_li_last_link_inertials_with_sensors_and_actuation():
    """p = 10 (link 6's inertial parameters), with noise, the velocity filter, a delay and
    saturation: every logged array, the estimates included, as the Python loop's."""
    par = LinearParametrisation.inertial(ROBOT, [5])
    ctl = SlotineLi.create(par, np.diag([8, 8, 8, 10, 10, 10]), KV_SL, 0.5 * np.eye(10))
    sens = Sensors(resolution=1e-5, position_noise=1e-5, velocity="difference", seed=3)
    act = Actuation(delay=1, torque_limit=[60, 90, 40, 8, 8, 4])
    a, b = both(
        PLANT_WITH_PAYLOAD, ctl, REF, 0.2, period=1e-3, substeps=2, sensors=sens, actuation=act
    )
    assert_same(a, b)
    assert b.controller_state.shape == (201, 10)
    assert np.max(np.abs(b.controller_state[-1] - b.controller_state[0])) > 1e-6


def test_a_controller_state_beyond_the_bound_stops_both_loops_alike():
    """A diverging *controller* state (θ̂ past state_bound) stops the run as the Python loop
    stops it: same message, same partial result."""
    par = LinearParametrisation.payload(ROBOT)
    ctl = SlotineLi.create(par, LAM_SL, KV_SL, 2e3, theta0=[4.0])
    kw = dict(period=1e-3, state_bound=5.0)
    with pytest.raises(SimulationError) as python_run:
        simulate(PLANT_WITH_PAYLOAD, ctl, REF, 1.0, compiled=False, **kw)
    with pytest.raises(SimulationError) as compiled_run:
        simulate(PLANT_WITH_PAYLOAD, ctl, REF, 1.0, **kw)
    assert "|state| reached" in str(compiled_run.value)
    assert str(python_run.value) == str(compiled_run.value)
    a, b = python_run.value.result, compiled_run.value.result
    assert np.all(np.abs(b.state) < 5.0)  # the plant did not diverge: θ̂ did
    assert_same(a, b)


def test_smooth_friction_plant_in_the_compiled_loop_equals_the_python_loop():
    from armcontrol.model.arms.triple_step import PAPER_FRICTION_LAW, triple_step_arm

    robot = triple_step_arm()
    plant = RigidArm(robot, smooth_friction=PAPER_FRICTION_LAW)
    ctrl = ComputedTorquePD.create(robot, 100.0, 20.0)
    ref = Sinusoid.create([0.2, 0.4, 0.8], amplitude=0.3, period=3.0)
    a, b = both(plant, ctrl, ref, 0.5, period=1e-3, substeps=4)
    assert_same(a, b)
    # the controller does not know the friction: it shows in the error
    frictionless = simulate(RigidArm(robot), ctrl, ref, 0.5, period=1e-3, substeps=4)
    assert np.abs(frictionless.q - a.q).max() > 1e-6


@pytest.mark.slow
def test_triple_step_literal_parts_and_reduced_form_agree():
    """TripleStep on a RigidArmForm with the paper's smooth friction: its literal three parts
    (6), (7), (16) and its reduced form (17), each compiled, agree to rounding, and each as its
    Python loop; a Python friction law runs the Python parts."""
    from armcontrol.control.triple_step import RigidArmForm, TripleStep
    from armcontrol.model.arms.triple_step import PAPER_FRICTION_LAW, triple_step_arm

    robot = triple_step_arm()
    form = RigidArmForm(robot, extra_friction=PAPER_FRICTION_LAW)
    parts = TripleStep.create(form)
    reduced = TripleStep.create(form, reduced=True)
    plant = RigidArm(triple_step_arm(payload=5.0), smooth_friction=PAPER_FRICTION_LAW)
    ref = Sinusoid.create([0.2, 0.4, 0.8], amplitude=0.3, period=3.0)
    kw = dict(q0=[0.3, 0.3, 0.9], period=1e-3, substeps=4)
    a, b = both(plant, parts, ref, 1.0, **kw)
    assert_same(a, b)
    c, d = both(plant, reduced, ref, 1.0, **kw)
    assert_same(c, d)
    np.testing.assert_allclose(a.q, c.q, rtol=0, atol=1e-10)
    np.testing.assert_allclose(a.controller_state, c.controller_state, rtol=0, atol=1e-11)
    other = TripleStep.create(RigidArmForm(robot, extra_friction=lambda qd: 0.1 * qd))
    assert other.compiled() is None  # a Python friction law cannot be compiled
    assert simulate(plant, other, ref, 0.01, **kw).info["loop"] == "python"


def test_computed_torque_pid_with_an_unknown_payload_and_a_velocity_filter():
    from armcontrol.control import ComputedTorquePID

    ctrl = ComputedTorquePID.create(ROBOT.with_payload(0.5), 100.0, 20.0, 50.0)
    plant = RigidArm(ROBOT.with_payload(1.5))  # an unknown payload: the integral has work
    ref = Sinusoid.create(np.array([0.0, 0.8, -3.0, 0.0, 0.8, 0.0]), amplitude=0.3, period=3.0)
    sensors = Sensors(counts_per_revolution=2**18, velocity="difference", filter_alpha=2.0)
    a, b = both(plant, ctrl, ref, 0.6, period=1e-3, substeps=3, sensors=sensors)
    assert_same(a, b)
    assert np.abs(b.controller_state[-1]).max() > 1e-4  # the integral moved
