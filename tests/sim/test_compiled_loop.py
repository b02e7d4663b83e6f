"""The compiled digital loop gives the Python loop's results, errors and partial results."""

from dataclasses import dataclass

import numpy as np
import pytest

from armcontrol.control import PD, ComputedTorquePD
from armcontrol.control.adaptive.parametrisation import LinearParametrisation
from armcontrol.control.base import Controller, as_gain, tracking_error
from armcontrol.model import inertia, regressor
from armcontrol.model.arms import get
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


# --- the RK4 stages' cos/sin by angle addition ----------------------------------------------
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
    from armcontrol.sim import kernels as sk

    from arms_for_tests import random_arm

    robot = random_arm(21, joints=joints, friction=True)
    n, h, steps = robot.n, 2e-3, 4
    rng = np.random.default_rng(4)
    x0 = np.concatenate([rng.uniform(-2, 2, n), rng.uniform(-3, 3, n)])
    u = rng.uniform(-5, 5, n)
    times = 0.5 * h * np.arange(2 * steps + 1)
    dist = np.outer(np.sin(7.0 * times), rng.uniform(-1, 1, n))
    out = np.empty(2 * n)
    sk.rk4_rigid(robot.kin.chain, x0, u, dist, h, steps, np.zeros((0, 2)), out)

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
@dataclass(frozen=True, eq=False)
class _StandInSlotineLi(Controller):
    """The Slotine–Li law of the contract, written here on ``armcontrol.model.regressor``:
    r = ė + Λe, q̇_r = q̇_d + Λe, q̈_r = q̈_d + Λė, Y = Y(q, q̇, q̇_r, q̈_r),
    τ = Y(φ₀ + Bθ̂) + K_v r, θ̂̇ = Γ Bᵀ Yᵀ r (表 6.2)."""

    parametrisation: LinearParametrisation
    lam: np.ndarray
    kv: np.ndarray
    gamma: np.ndarray
    theta0: np.ndarray

    @classmethod
    def create(cls, parametrisation, lam, kv, gamma, theta0=None):
        n, p = parametrisation.model.n, parametrisation.size
        if theta0 is None:
            theta0 = parametrisation.theta_of(parametrisation.model)
        return cls(
            parametrisation,
            as_gain(lam, n, "lam"),
            as_gain(kv, n, "kv"),
            as_gain(gamma, p, "gamma"),
            np.array(theta0, dtype=float).reshape(p),
        )

    def state_size(self):
        return self.parametrisation.size

    def initial_state(self, t0, measurement, reference):
        return self.theta0.copy()

    def _signals(self, meas, ref):
        e, ed = tracking_error(meas, ref)
        r = ed + self.lam @ e
        Y = regressor(
            self.parametrisation.model, meas.q, meas.qd, ref.qd + self.lam @ e,
            ref.qdd + self.lam @ ed,
        )  # fmt: skip
        return Y, r

    def torque(self, t, measurement, reference, state):
        Y, r = self._signals(measurement, reference)
        return Y @ self.parametrisation.phi(state) + self.kv @ r

    def state_rate(self, t, measurement, reference, state):
        Y, r = self._signals(measurement, reference)
        return self.gamma @ (self.parametrisation.basis.T @ (Y.T @ r))

    def compiled_law(self):
        kin = self.parametrisation.model.kin
        par = self.parametrisation
        return (
            "slotine_li",
            {
                "lam": self.lam,
                "kv": self.kv,
                "gamma": self.gamma,
                "basis": par.basis,
                "offset": par.offset,
                "chain": kin.chain,
                "param_map": kin.param_map,
            },
        )


PAYLOAD = 2.0
PLANT_WITH_PAYLOAD = RigidArm(ROBOT.with_payload(PAYLOAD))
# Λ = 10, K_v = 10 M̂(q_n): with the exact model r decays as e^{−10t} and e as the computed-
# torque job's (double pole at −10); K_v scaled by M̂ keeps K_v T / M ≪ 1 on the light wrist
LAM_SL = 10.0
KV_SL = 10.0 * inertia(ROBOT, nominal_configuration())


def _slotine_li_classes():
    classes = [_StandInSlotineLi]
    try:
        from armcontrol.control.adaptive.slotine_li import SlotineLi
    except ImportError:
        return classes
    return classes + [SlotineLi]


@pytest.mark.parametrize("cls", _slotine_li_classes(), ids=lambda c: c.__name__)
def test_slotine_li_payload_estimate_as_the_python_loop(calls, cls):
    """θ = the payload mass, unknown to the controller (θ̂(0) = 0 kg, the plant carries 2 kg)."""
    par = LinearParametrisation.payload(ROBOT)
    ctl = cls.create(par, LAM_SL, KV_SL, 2.0)
    assert ctl.compiled_law()[0] == "slotine_li"
    a, b = both(PLANT_WITH_PAYLOAD, ctl, REF, 0.4, calls, period=1e-3, substeps=5)
    assert_same(a, b)
    assert b.controller_state.shape == (401, 1)
    # the estimate moves towards the true payload (not a trivially equal pair of constants)
    assert b.controller_state[0, 0] == 0.0
    assert 0.05 < b.controller_state[-1, 0] < 2.5 * PAYLOAD


@pytest.mark.parametrize("cls", _slotine_li_classes(), ids=lambda c: c.__name__)
def test_slotine_li_last_link_inertials_with_sensors_and_actuation(calls, cls):
    """p = 10 (link 6's inertial parameters), with noise, the velocity filter, a delay and
    saturation: every logged array, the estimates included, as the Python loop's."""
    par = LinearParametrisation.inertial(ROBOT, [5])
    ctl = cls.create(par, np.diag([8, 8, 8, 10, 10, 10]), KV_SL, 0.5 * np.eye(10))
    sens = Sensors(resolution=1e-5, position_noise=1e-5, velocity="difference", seed=3)
    act = Actuation(delay=1, torque_limit=[60, 90, 40, 8, 8, 4])
    a, b = both(
        PLANT_WITH_PAYLOAD, ctl, REF, 0.2, calls, period=1e-3, substeps=2, sensors=sens,
        actuation=act,
    )  # fmt: skip
    assert_same(a, b)
    assert b.controller_state.shape == (201, 10)
    assert np.max(np.abs(b.controller_state[-1] - b.controller_state[0])) > 1e-6


def test_slotine_li_estimate_beyond_the_bound_stops_both_loops_alike(calls):
    """A diverging *controller* state (θ̂ past state_bound) stops the run as the Python loop
    stops it: same message, same partial result."""
    par = LinearParametrisation.payload(ROBOT)
    ctl = _StandInSlotineLi.create(par, LAM_SL, KV_SL, 2e3, theta0=[4.0])
    kw = dict(period=1e-3, state_bound=5.0)
    with pytest.raises(SimulationError) as python_run:
        simulate(PLANT_WITH_PAYLOAD, ctl, REF, 1.0, compiled=False, **kw)
    with pytest.raises(SimulationError) as compiled_run:
        simulate(PLANT_WITH_PAYLOAD, ctl, REF, 1.0, **kw)
    assert len(calls) == 1
    assert "|state| reached" in str(compiled_run.value)
    assert str(python_run.value) == str(compiled_run.value)
    a, b = python_run.value.result, compiled_run.value.result
    assert np.all(np.abs(b.state) < 5.0)  # the plant did not diverge: θ̂ did
    assert_same(a, b)


class _ImplicitUpdate(_StandInSlotineLi):
    def discrete_update(self, t, measurement, reference, state, period):
        return state + 0.5 * period * self.state_rate(t, measurement, reference, state)


def test_what_the_compiled_loop_refuses_of_a_stateful_law(calls):
    par = LinearParametrisation.payload(ROBOT)
    plant = PLANT_WITH_PAYLOAD
    why = compiled_loop.unsupported(
        plant, _ImplicitUpdate.create(par, LAM_SL, KV_SL, 2.0), "rk4", Sensors(), Actuation()
    )
    assert "discrete update" in why
    ok = _StandInSlotineLi.create(par, LAM_SL, KV_SL, 2.0)
    assert compiled_loop.unsupported(plant, ok, "rk4", Sensors(), Actuation()) is None
    bad_keys = _StandInSlotineLi.create(par, LAM_SL, KV_SL, 2.0)
    law = bad_keys.compiled_law()
    del law[1]["param_map"]
    with pytest.raises(ValueError, match="keys"):
        compiled_loop._law_data(law, 6)
    two_link = LinearParametrisation.payload(get("two_link"))
    other = _StandInSlotineLi.create(two_link, 5.0, 2.0, 2.0)
    assert "does not fit" in compiled_loop.unsupported(plant, other, "rk4", Sensors(), Actuation())
    try:
        from armcontrol.control.adaptive.robust_term import SwitchingTerm
        from armcontrol.control.adaptive.slotine_li import ModifiedSlotineLi
    except ImportError:
        return
    # the real class's variant with a robust term changes the law: the Python loop runs it
    modified = ModifiedSlotineLi.create(
        par, LAM_SL, KV_SL, 2.0, robust_term=SwitchingTerm.create(1e-3, 6)
    )
    assert modified.compiled_law() is None
    simulate(plant, modified, REF, 0.005, period=1e-3)
    assert len(calls) == 0


def test_smooth_friction_plant_in_the_compiled_loop_equals_the_python_loop():
    from armcontrol.control import ComputedTorquePD
    from armcontrol.model.arms.triple_step import PAPER_FRICTION_LAW, triple_step_arm
    from armcontrol.sim import RigidArm, simulate
    from armcontrol.trajectory import Sinusoid

    robot = triple_step_arm()
    plant = RigidArm(robot, smooth_friction=PAPER_FRICTION_LAW)
    ctrl = ComputedTorquePD.create(robot, 100.0, 20.0)
    ref = Sinusoid.create([0.2, 0.4, 0.8], amplitude=0.3, period=3.0)
    a = simulate(plant, ctrl, ref, 0.5, period=1e-3, substeps=4)
    b = simulate(plant, ctrl, ref, 0.5, period=1e-3, substeps=4, compiled=False)
    assert a.info["loop"] == "compiled" and b.info["loop"] == "python"
    np.testing.assert_allclose(a.q, b.q, rtol=0, atol=1e-13)
    # the controller does not know the friction: it shows in the error
    frictionless = simulate(RigidArm(robot), ctrl, ref, 0.5, period=1e-3, substeps=4)
    assert np.abs(frictionless.q - a.q).max() > 1e-6


def test_computed_torque_pid_in_the_compiled_loop_equals_the_python_loop():
    from armcontrol.control import ComputedTorquePID
    from armcontrol.model.arms import get
    from armcontrol.sim import RigidArm, Sensors, simulate
    from armcontrol.trajectory import Sinusoid

    robot = get("puma560")
    ctrl = ComputedTorquePID.create(robot.with_payload(0.5), 100.0, 20.0, 50.0)
    plant = RigidArm(robot.with_payload(1.5))  # an unknown payload: the integral has work
    ref = Sinusoid.create(np.array([0.0, 0.8, -3.0, 0.0, 0.8, 0.0]), amplitude=0.3, period=3.0)
    sensors = Sensors(counts_per_revolution=2**18, velocity="difference", filter_alpha=2.0)
    kw = dict(period=1e-3, substeps=3, sensors=sensors)
    a = simulate(plant, ctrl, ref, 0.6, **kw)
    b = simulate(plant, ctrl, ref, 0.6, compiled=False, **kw)
    assert a.info["loop"] == "compiled" and b.info["loop"] == "python"
    np.testing.assert_allclose(a.q, b.q, rtol=0, atol=1e-12)
    np.testing.assert_allclose(a.controller_state, b.controller_state, rtol=0, atol=1e-13)
    assert np.abs(a.controller_state[-1]).max() > 1e-4  # the integral moved


def test_triple_step_runs_compiled_as_its_reduced_form():
    """TripleStep on a RigidArmForm with the paper's smooth friction: the compiled loop runs
    (17); the Python loop runs the three literal parts; they agree to rounding."""
    from armcontrol.control.triple_step import RigidArmForm, TripleStep
    from armcontrol.model.arms.triple_step import PAPER_FRICTION_LAW, triple_step_arm
    from armcontrol.sim import RigidArm, simulate
    from armcontrol.trajectory import Sinusoid

    robot = triple_step_arm()
    ctrl = TripleStep.create(RigidArmForm(robot, extra_friction=PAPER_FRICTION_LAW))
    plant = RigidArm(triple_step_arm(payload=5.0), smooth_friction=PAPER_FRICTION_LAW)
    ref = Sinusoid.create([0.2, 0.4, 0.8], amplitude=0.3, period=3.0)
    a = simulate(plant, ctrl, ref, 1.0, q0=[0.3, 0.3, 0.9], period=1e-3, substeps=4)
    b = simulate(plant, ctrl, ref, 1.0, q0=[0.3, 0.3, 0.9], period=1e-3, substeps=4,
                 compiled=False)  # fmt: skip
    assert a.info["loop"] == "compiled" and b.info["loop"] == "python"
    np.testing.assert_allclose(a.q, b.q, rtol=0, atol=1e-10)
    np.testing.assert_allclose(a.controller_state, b.controller_state, rtol=0, atol=1e-11)

    class Changed(TripleStep):
        def parts(self, t, measurement, reference, state):
            return super().parts(t, measurement, reference, state)

    changed = Changed(ctrl.form, ctrl.k0, ctrl.k1, ctrl.k2, ctrl.integral0)
    assert changed.compiled_law() is None
    other = TripleStep.create(RigidArmForm(robot, extra_friction=lambda qd: 0.1 * qd))
    assert other.compiled_law() is None  # a Python friction law cannot be compiled
