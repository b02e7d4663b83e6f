"""The sampled-data simulator (issue 3, "How it must be proven").

* digital mode calls the controller exactly once per sample, at t = kT, and holds its torque:
  every RK stage of the plant sees the torque of its sample interval, and a one-link double
  integrator follows the exact zero-order-hold recursion (q piecewise quadratic);
* digital → continuous as T → 0, with error ∝ T;
* exact-model computed torque gives the analytic solution of ë + K_v ė + K_p e = 0 (4.37);
* the controller's internal state is integrated with the plant (continuous) or advanced once
  per sample (digital);
* delay, saturation, rate limit, quantization, noise and the velocity filter act on the run;
* digital runs of the built-in controllers are checked in the Python loop and in the compiled loop;
* a diverging run stops with an error saying when and why and carries the partial result,
  which saves, loads and plots; bad settings are refused with a message naming them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pytest
from scipy.linalg import expm

from armcontrol.control import PD, ComputedTorquePD, Controller
from armcontrol.model import Link, Robot
from armcontrol.model.arms import get
from armcontrol.sim import Actuation, Result, RigidArm, Sensors, SimulationError, simulate
from armcontrol.trajectory import Sinusoid

I_ZZ = 0.4  # joint inertia of the one-link arm [kg m²]


def one_link(**link) -> Robot:
    """A revolute link about z, no gravity: I q̈ = u (a double integrator), I = 0.4 kg m²."""
    link = Link(joint="R", mass=1.0, com=np.zeros(3), inertia=np.diag([0.2, 0.2, I_ZZ]), **link)
    return Robot(links=(link,), gravity=(0.0, 0.0, 0.0), name="one_link")


def constant(q) -> Sinusoid:
    """A constant reference q_d (a sinusoid of zero amplitude)."""
    return Sinusoid.create(np.atleast_1d(np.asarray(q, dtype=float)), amplitude=0.0)


TWO_LINK = get("two_link")

#: Digital runs of the built-in controllers go through the Python loop (compiled=False) and
#: through the compiled loop (compiled=True: an error if it cannot take the job).
LOOPS = pytest.mark.parametrize("compiled", [False, True], ids=["python-loop", "compiled-loop"])
REFERENCE = Sinusoid.create([0.3, -0.4], amplitude=0.5, period=2.0)


class Counting(Controller):
    """Wraps a controller and records every call of ``torque`` (time and measurement)."""

    def __init__(self, inner: Controller):
        self.inner = inner
        self.times: list[float] = []
        self.measured: list[tuple[np.ndarray, np.ndarray]] = []

    def torque(self, t, measurement, reference, state):
        self.times.append(t)
        self.measured.append((measurement.q.copy(), measurement.qd.copy()))
        return self.inner.torque(t, measurement, reference, state)


class Zero(Controller):
    def torque(self, t, measurement, reference, state):
        return np.zeros(measurement.q.shape)


@dataclass(frozen=True, eq=False)
class ProbedArm(RigidArm):
    """A RigidArm that records (t, u) at every evaluation of its right-hand side."""

    seen: list = field(default_factory=list)

    @property
    def compiled(self) -> bool:
        return False  # advance → rk4_python(self.derivative, …)

    def derivative(self, t, x, u):
        self.seen.append((t, np.array(u, dtype=float)))
        return super().derivative(t, x, u)


@dataclass(frozen=True, eq=False)
class PI(Controller):
    """τ = k_p e + k_v ė + k_i z with ż = e: a controller with one internal state per joint."""

    kp: float
    kv: float
    ki: float
    n: int

    def state_size(self):
        return self.n

    def torque(self, t, measurement, reference, state):
        return (
            self.kp * (reference.q - measurement.q)
            + self.kv * (reference.qd - measurement.qd)
            + self.ki * state
        )

    def state_rate(self, t, measurement, reference, state):
        return reference.q - measurement.q


def replay_double_integrator(result: Result) -> np.ndarray:
    """x_{k+1} of I q̈ = u_k held over [kT, (k+1)T): q += q̇T + u T²/(2I), q̇ += uT/I."""
    T = result.info["period"]
    x = np.empty_like(result.state)
    x[0] = result.state[0]
    for k in range(len(result) - 1):
        u = result.torque[k, 0]
        q, v = x[k]
        x[k + 1] = q + v * T + u * T**2 / (2 * I_ZZ), v + u * T / I_ZZ
    return x


# --- digital mode: one call per sample, zero-order hold ---------------------------------------
def test_digital_mode_calls_the_controller_once_per_sample_at_kT():
    T, N = 2e-3, 150
    ctl = Counting(ComputedTorquePD.create(TWO_LINK, 100, 20))
    result = simulate(
        RigidArm(TWO_LINK), ctl, REFERENCE, N * T, period=T, substeps=7, q0=[0.4, -0.3]
    )
    assert len(ctl.times) == N + 1
    np.testing.assert_allclose(ctl.times, T * np.arange(N + 1), rtol=0, atol=1e-15)
    np.testing.assert_allclose(result.t, T * np.arange(N + 1), rtol=0, atol=1e-15)
    # the controller saw the plant's state at the sample instants (perfect sensors)
    np.testing.assert_array_equal(np.array([m[0] for m in ctl.measured]), result.q)
    np.testing.assert_array_equal(np.array([m[1] for m in ctl.measured]), result.qd)
    np.testing.assert_array_equal(result.q, result.state[:, :2])


@pytest.mark.parametrize("method", ["rk4", "RK45"])
def test_every_integrator_stage_sees_the_torque_of_its_sample(method):
    """The plant-side probe: u at every stage in [kT, (k+1)T] is the k-th applied torque."""
    T, N, substeps = 5e-3, 40, 3
    plant = ProbedArm(TWO_LINK, extra_torque=lambda t, q, qd: 0.0 * qd)
    result = simulate(
        plant,
        PD.create(2, 200, 10),
        REFERENCE,
        N * T,
        period=T,
        substeps=substeps,
        method=method,
        q0=[0.4, -0.3],
        atol=1e-8,
        rtol=1e-6,
    )
    if method == "rk4":
        assert len(plant.seen) == 4 * substeps * N
    times = np.array([s[0] for s in plant.seen])
    torques = np.array([s[1] for s in plant.seen])
    interval = np.minimum(np.floor(times / T + 1e-9).astype(int), N - 1)
    # a stage exactly at (k+1)T (the last RK4 stage) belongs to interval k: accept either
    ok = np.all(np.isclose(torques, result.torque[interval], rtol=0, atol=1e-12), axis=1)
    at_end = np.isclose(times / T, np.round(times / T), rtol=0, atol=1e-9) & (interval > 0)
    ok_end = np.all(
        np.isclose(torques, result.torque[np.maximum(interval - 1, 0)], rtol=0, atol=1e-12), axis=1
    )
    assert np.all(ok | (at_end & ok_end))
    # and the torque really changes between samples (otherwise the check would be empty)
    assert np.min(np.max(np.abs(np.diff(result.torque, axis=0)), axis=1)) > 0


@LOOPS
def test_digital_pd_follows_the_exact_zero_order_hold_recursion(compiled):
    """I q̈ = u_k on [kT, (k+1)T) is integrated exactly by RK4 (q is piecewise quadratic), so the
    digital run equals the ZOH recursion to rounding; torque evaluated at the RK stages instead
    would differ by O(T)."""
    T, N = 0.05, 60
    plant = RigidArm(one_link())
    ctl = PD.create(1, 4.0, 1.5)
    result = simulate(
        plant, ctl, constant(1.0), N * T, period=T, substeps=2, q0=[0.0], compiled=compiled
    )
    x = replay_double_integrator(result)
    np.testing.assert_allclose(result.state, x, rtol=0, atol=1e-12)
    # the torque is the PD law of the sample: u_k = k_p (1 − q_k) − k_v q̇_k
    np.testing.assert_allclose(result.torque[:, 0], 4.0 * (1.0 - x[:, 0]) - 1.5 * x[:, 1])
    # a coarse sample period makes this clearly different from continuous-time PD
    cont = simulate(plant, ctl, constant(1.0), N * T, output_interval=T, substeps=20, q0=[0.0])
    assert np.max(np.abs(cont.q - result.q)) > 1e-2


@pytest.mark.slow
@LOOPS
def test_digital_mode_converges_to_continuous_mode_linearly_in_T(compiled):
    """Approximate computed torque (plant with a payload the controller does not know)."""
    plant = RigidArm(TWO_LINK.with_payload(0.5, np.zeros(3), np.zeros((3, 3))))
    ctl = ComputedTorquePD.create(TWO_LINK, 100, 20)
    q0, duration, every = [0.5, -0.2], 0.4, 0.02
    cont = simulate(
        plant, ctl, REFERENCE, duration, output_interval=every, method="DOP853", q0=q0,
        rtol=1e-11, atol=1e-11,
    )  # fmt: skip
    errors = []
    for T in (4e-3, 2e-3, 1e-3):
        dig = simulate(
            plant, ctl, REFERENCE, duration, period=T, substeps=4, q0=q0, compiled=compiled
        )
        stride = int(round(every / T))
        errors.append(np.max(np.abs(dig.state[::stride] - cont.state)))
    ratios = np.array(errors[:-1]) / np.array(errors[1:])
    np.testing.assert_allclose(ratios, 2.0, rtol=0.15)
    assert errors[-1] < 1e-2


def test_scipy_solver_between_samples_matches_rk4():
    ctl = ComputedTorquePD.create(TWO_LINK, 100, 20)
    kw = dict(period=2e-3, q0=[0.4, -0.3])
    a = simulate(RigidArm(TWO_LINK), ctl, REFERENCE, 0.2, substeps=5, compiled=False, **kw)
    b = simulate(RigidArm(TWO_LINK), ctl, REFERENCE, 0.2, method="DOP853", **kw)
    np.testing.assert_allclose(a.state, b.state, rtol=0, atol=1e-9)


# --- exact computed torque: the analytic error dynamics (4.37) -------------------------------
KP, KV = np.array([100.0, 64.0]), np.array([20.0, 6.0])  # critically damped, underdamped
E0, ED0 = np.array([0.2, -0.15]), np.array([-0.5, 1.0])


def analytic_error(t: np.ndarray) -> np.ndarray:
    """e(t_k) of ë + K_v ė + K_p e = 0 per joint at uniformly spaced t_k: [e, ė]_k = Φ^k [e, ė]_0
    with Φ = exp(A Δt), A = [[0, 1], [−k_p, −k_v]]."""
    dt = t[1] - t[0]
    np.testing.assert_allclose(np.diff(t), dt, rtol=1e-9)
    out = np.empty((t.size, 2))
    for i in range(2):
        phi = expm(np.array([[0.0, 1.0], [-KP[i], -KV[i]]]) * dt)
        x = np.array([E0[i], ED0[i]])
        for k in range(t.size):
            out[k, i] = x[0]
            x = phi @ x
    return out


def exact_ct_run(**settings) -> Result:
    robot = TWO_LINK.replace_link(0, viscous=0.4).replace_link(1, viscous=0.2)
    ref0 = REFERENCE(0.0)
    return simulate(
        RigidArm(robot),
        ComputedTorquePD.create(robot, KP, KV),
        REFERENCE,
        1.0,
        q0=ref0.q - E0,
        qd0=ref0.qd - ED0,
        **settings,
    )


@pytest.mark.slow
@pytest.mark.book
@pytest.mark.parametrize(
    "settings",
    [
        dict(output_interval=1e-3, substeps=4),
        dict(output_interval=1e-2, method="DOP853", rtol=1e-12, atol=1e-12),
    ],
    ids=["rk4", "DOP853"],
)
def test_exact_computed_torque_gives_the_analytic_error_continuous(settings):
    result = exact_ct_run(**settings)
    np.testing.assert_allclose(result.error, analytic_error(result.t), rtol=0, atol=1e-10)
    # the error really decays (not a trivially small run)
    assert np.max(np.abs(result.error)) > 0.1 and np.max(np.abs(result.error[-1])) < 1e-3


@pytest.mark.slow
@pytest.mark.book
@LOOPS
def test_exact_computed_torque_digital_is_within_order_T_of_the_analytic_error(compiled):
    deviations = []
    for T in (2e-3, 1e-3):
        result = exact_ct_run(period=T, substeps=2, compiled=compiled)
        deviations.append(np.max(np.abs(result.error - analytic_error(result.t))))
    assert deviations[1] < 0.02 * np.max(np.abs(E0))  # O(T) at T = 1 ms
    np.testing.assert_allclose(deviations[0] / deviations[1], 2.0, rtol=0.15)


# --- controller internal state -----------------------------------------------------------------
@pytest.mark.slow
def test_continuous_mode_integrates_the_controller_state_with_the_plant():
    """I q̈ = k_p e − k_v q̇ + k_i z, ż = e, q_d = 1: linear in [q, q̇, z], solved by expm."""
    kp, kv, ki = 3.0, 2.0, 1.5
    result = simulate(
        RigidArm(one_link()), PI(kp, kv, ki, 1), constant(1.0), 2.0, output_interval=0.01,
        substeps=10, q0=[0.0],
    )  # fmt: skip
    a = np.array([[0, 1, 0], [-kp / I_ZZ, -kv / I_ZZ, ki / I_ZZ], [-1, 0, 0]])
    b = np.array([0, kp / I_ZZ, 1.0])  # the constant q_d = 1 enters through e = 1 − q
    x_ss = -np.linalg.solve(a, b)
    exact = np.array([x_ss + expm(a * t) @ (np.zeros(3) - x_ss) for t in result.t])
    np.testing.assert_allclose(result.q[:, 0], exact[:, 0], atol=1e-9)
    np.testing.assert_allclose(result.controller_state[:, 0], exact[:, 2], atol=1e-9)


def test_digital_mode_advances_the_controller_state_once_per_sample():
    """The default discrete_update is forward Euler: z_{k+1} = z_k + T e_k."""
    T = 0.01
    result = simulate(
        RigidArm(one_link()), PI(3.0, 2.0, 1.5, 1), constant(1.0), 1.0, period=T, q0=[0.0]
    )
    e = result.q_ref - result.q_measured
    z = np.concatenate([[0.0], T * np.cumsum(e[:-1, 0])])
    np.testing.assert_allclose(result.controller_state[:, 0], z, atol=1e-13)
    np.testing.assert_allclose(result.state, replay_double_integrator(result), atol=1e-12)


# --- actuation: delay, saturation, rate limit ---------------------------------------------------
@LOOPS
@pytest.mark.parametrize("delay", [1, 2])
def test_delay_shifts_the_applied_torque_by_whole_samples(delay, compiled):
    result = simulate(
        RigidArm(one_link()),
        PD.create(1, 4.0, 1.5),
        constant(1.0),
        1.0,
        period=0.02,
        q0=[0.0],
        actuation=Actuation(delay=delay),
        compiled=compiled,
    )
    np.testing.assert_array_equal(result.torque[:delay], 0.0)
    np.testing.assert_array_equal(result.torque[delay:], result.torque_commanded[:-delay])
    assert np.max(np.abs(result.torque_commanded)) > 1.0
    # the plant received the delayed torque
    np.testing.assert_allclose(result.state, replay_double_integrator(result), atol=1e-12)
    undelayed = simulate(
        RigidArm(one_link()), PD.create(1, 4.0, 1.5), constant(1.0), 1.0, period=0.02, q0=[0.0],
        compiled=compiled,
    )  # fmt: skip
    assert np.max(np.abs(undelayed.q - result.q)) > 1e-2


@LOOPS
def test_saturation_clips_the_applied_torque(compiled):
    limit = np.array([30.0, 8.0])
    result = simulate(
        RigidArm(TWO_LINK),
        ComputedTorquePD.create(TWO_LINK, 400, 40),
        REFERENCE,
        0.5,
        period=1e-3,
        q0=[-0.5, 0.6],
        actuation=Actuation(torque_limit=limit),
        compiled=compiled,
    )
    assert np.all(np.abs(result.torque) <= limit)
    assert np.all(np.max(np.abs(result.torque_commanded), axis=0) > 2 * limit)
    np.testing.assert_array_equal(result.torque, np.clip(result.torque_commanded, -limit, limit))
    free = simulate(
        RigidArm(TWO_LINK),
        ComputedTorquePD.create(TWO_LINK, 400, 40),
        REFERENCE,
        0.5,
        period=1e-3,
        q0=[-0.5, 0.6],
        compiled=compiled,
    )
    assert np.max(np.abs(free.q - result.q)) > 1e-2


@LOOPS
def test_saturated_torque_is_what_the_plant_receives(compiled):
    result = simulate(
        RigidArm(one_link()),
        PD.create(1, 50.0, 5.0),
        constant(1.0),
        1.0,
        period=0.01,
        q0=[0.0],
        actuation=Actuation(torque_limit=2.0),
        compiled=compiled,
    )
    assert np.max(np.abs(result.torque_commanded)) > 40.0
    assert np.max(np.abs(result.torque)) == 2.0
    np.testing.assert_allclose(result.state, replay_double_integrator(result), atol=1e-12)


@LOOPS
def test_rate_limit_bounds_the_torque_change_per_sample(compiled):
    rate, T = 20.0, 0.01
    result = simulate(
        RigidArm(one_link()),
        PD.create(1, 50.0, 5.0),
        constant(1.0),
        1.0,
        period=T,
        q0=[0.0],
        actuation=Actuation(rate_limit=rate),
        compiled=compiled,
    )
    steps = np.abs(np.diff(np.concatenate([[[0.0]], result.torque]), axis=0))
    assert np.all(steps <= rate * T * (1 + 1e-12))
    assert result.torque[0, 0] == pytest.approx(rate * T)  # from rest: the first step is limited
    assert np.max(np.abs(np.diff(result.torque_commanded, axis=0))) > 10 * rate * T
    np.testing.assert_allclose(result.state, replay_double_integrator(result), atol=1e-12)


# --- sensors: quantization, noise, velocity filter ------------------------------------------------
@LOOPS
def test_encoder_quantization_puts_the_measured_position_on_the_grid(compiled):
    counts = 1000
    step = 2 * math.pi / counts
    ctl = ComputedTorquePD.create(TWO_LINK, 100, 20)
    kw = dict(period=1e-3, q0=[0.4, -0.3], compiled=compiled)
    quantized = simulate(
        RigidArm(TWO_LINK), ctl, REFERENCE, 0.5, sensors=Sensors(counts_per_revolution=counts), **kw
    )
    ticks = quantized.q_measured / step
    np.testing.assert_allclose(ticks, np.round(ticks), rtol=0, atol=1e-9)
    assert np.all(np.abs(quantized.q_measured - quantized.q) <= step / 2 + 1e-12)
    exact = simulate(RigidArm(TWO_LINK), ctl, REFERENCE, 0.5, **kw)
    np.testing.assert_array_equal(exact.q_measured, exact.q)
    assert np.max(np.abs(quantized.error - exact.error)) > step / 100


def test_resolution_overrides_counts_per_revolution():
    sensors = Sensors(counts_per_revolution=10, resolution=1e-3)
    result = simulate(
        RigidArm(one_link()), Zero(), constant(0.0), 0.5, period=0.01, q0=[0.1234567],
        qd0=[0.3], sensors=sensors,
    )  # fmt: skip
    ticks = result.q_measured[:, 0] / 1e-3
    np.testing.assert_allclose(ticks, np.round(ticks), rtol=0, atol=1e-9)
    assert np.all(np.abs(result.q_measured - result.q) <= 5e-4 + 1e-12)
    assert np.max(np.abs(result.q_measured - result.q)) > 1e-4


@LOOPS
def test_noise_is_seeded(compiled):
    def run(seed):
        sensors = Sensors(position_noise=1e-3, velocity_noise=1e-2, seed=seed)
        return simulate(
            RigidArm(TWO_LINK),
            ComputedTorquePD.create(TWO_LINK, 100, 20),
            REFERENCE,
            0.5,
            period=1e-3,
            q0=[0.4, -0.3],
            sensors=sensors,
            compiled=compiled,
        )

    a, b, c = run(7), run(7), run(8)
    for name in ("q", "q_measured", "qd_measured", "torque"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    assert np.max(np.abs(a.q_measured - c.q_measured)) > 1e-4
    assert np.max(np.abs(a.q - c.q)) > 0
    # the noise has the stated standard deviations
    assert np.std(a.q_measured - a.q) == pytest.approx(1e-3, rel=0.1)
    assert np.std(a.qd_measured - a.qd) == pytest.approx(1e-2, rel=0.1)


@LOOPS
@pytest.mark.parametrize("alpha", [0.0, 0.5, 2.0])
def test_velocity_filter_on_a_constant_velocity_ramp(alpha, compiled):
    """q = q0 + w t: v_0 = 0 and v_k = w (1 − p^k), p = α/(1+α) (exact w after one sample if α = 0).

    The arm glides (zero torque: a counting wrapper in the Python loop, PD with zero gains in the
    compiled loop)."""
    w, T = 0.7, 0.01
    ctl = PD.create(1, 0.0, 0.0, allow_unstable=True) if compiled else Counting(Zero())
    result = simulate(
        RigidArm(one_link()), ctl, constant(0.0), 0.3, period=T, q0=[0.2], qd0=[w],
        sensors=Sensors(velocity="difference", filter_alpha=alpha), compiled=compiled,
    )  # fmt: skip
    np.testing.assert_allclose(result.qd[:, 0], w, rtol=1e-13)  # the arm glides
    p = alpha / (1 + alpha)
    k = np.arange(len(result))
    np.testing.assert_allclose(result.qd_measured[:, 0], w * (1 - p**k), rtol=1e-9, atol=1e-12)
    if not compiled:  # the controller saw exactly this estimate
        np.testing.assert_array_equal(np.array([m[1] for m in ctl.measured]), result.qd_measured)


@pytest.mark.slow
@LOOPS
def test_velocity_estimate_enters_the_control_loop(compiled):
    """PD computed torque from encoder counts and a filtered difference: it still tracks, but not
    like the run with measured velocity."""
    ctl = ComputedTorquePD.create(TWO_LINK, 100, 20)
    kw = dict(period=1e-3, q0=[0.4, -0.3], compiled=compiled)
    sensors = Sensors(counts_per_revolution=2**16, velocity="difference", filter_alpha=0.1)
    estimated = simulate(RigidArm(TWO_LINK), ctl, REFERENCE, 1.0, sensors=sensors, **kw)
    measured = simulate(RigidArm(TWO_LINK), ctl, REFERENCE, 1.0, **kw)
    np.testing.assert_array_equal(estimated.qd_measured[0], 0.0)
    assert np.max(np.abs(estimated.error[-100:])) < 5e-3
    assert np.max(np.abs(estimated.error - measured.error)) > 1e-4


# --- divergence: the error and the partial result ------------------------------------------------
@pytest.mark.slow
@pytest.mark.parametrize(
    "settings",
    [
        dict(period=1e-3, compiled=False),
        dict(period=1e-3, compiled=True),
        dict(output_interval=1e-3),
        dict(output_interval=1e-3, method="RK45"),
    ],
    ids=["digital-python-loop", "digital-compiled-loop", "continuous-rk4", "continuous-RK45"],
)
def test_diverging_run_raises_with_when_why_and_the_partial_result(settings, tmp_path):
    with pytest.raises(SimulationError) as info:
        simulate(
            RigidArm(TWO_LINK),
            PD.create(2, -100.0, -10.0, allow_unstable=True),
            REFERENCE,
            5.0,
            q0=[0.4, -0.3],
            state_bound=1e3,
            **settings,
        )
    err = info.value
    message = str(err)
    assert "stopped at t = " in message and "state_bound" in message
    t_stop = float(message.split("stopped at t = ")[1].split(" s")[0])
    assert 0 < t_stop < 5.0
    partial = err.result
    assert isinstance(partial, Result) and not partial.completed
    assert "stopped" in partial.info["status"]
    assert 10 < len(partial) < 5001
    assert np.all(np.isfinite(partial.q)) and np.all(np.isfinite(partial.torque))
    assert partial.t[-1] <= t_stop
    np.testing.assert_allclose(partial.t, 1e-3 * np.arange(len(partial)), atol=1e-12)
    # nothing computed is lost: saved and loaded back unchanged
    partial.save(tmp_path / "diverged.h5")
    back = Result.load(tmp_path / "diverged.h5")
    for name in ("t", "q", "qd", "torque", "q_ref", "state"):
        np.testing.assert_array_equal(getattr(back, name), getattr(partial, name))
    assert back.info["status"] == partial.info["status"]
    # and plotted
    from armcontrol.sim import figures  # the project's own module: a broken import must fail

    fig = figures.joint_tracking(partial, TWO_LINK, path=tmp_path / "diverged.png")
    assert (tmp_path / "diverged.png").stat().st_size > 1000
    assert fig.axes


@pytest.mark.parametrize(
    "settings",
    [
        dict(period=1e-3),
        dict(period=1e-3, method="RK45"),
        dict(output_interval=1e-3),
        dict(output_interval=1e-3, method="RK45"),
    ],
    ids=["digital-rk4", "digital-RK45", "continuous-rk4", "continuous-RK45"],
)
def test_a_plant_that_turns_nan_stops_the_run(settings):
    """A NaN force from t = 0.1005 s on (scipy's step control alone would retry forever)."""

    def extra(t, q, qd):
        return np.full(2, np.nan) if t > 0.1005 else np.zeros(2)

    with pytest.raises(
        SimulationError, match=r"stopped at t = 0\.10?\d* s.*NaN or infinite"
    ) as info:
        simulate(
            RigidArm(TWO_LINK, extra_torque=extra), PD.create(2, 100, 10), REFERENCE, 0.2,
            **settings,
        )  # fmt: skip
    partial = info.value.result
    assert len(partial) == 101 and np.all(np.isfinite(partial.state))
    np.testing.assert_allclose(partial.t, 1e-3 * np.arange(101), atol=1e-12)


def test_a_non_finite_torque_stops_the_run():
    class Broken(Controller):
        def torque(self, t, measurement, reference, state):
            return np.full(2, np.nan) if t >= 0.05 else np.zeros(2)

    with pytest.raises(SimulationError, match=r"t = 0\.05 s .*NaN or infinite") as info:
        simulate(RigidArm(TWO_LINK), Broken(), REFERENCE, 1.0, period=0.01)
    assert len(info.value.result) == 6


def test_progress_is_reported_after_every_sample():
    calls = []
    simulate(
        RigidArm(TWO_LINK),
        PD.create(2, 100, 10),
        REFERENCE,
        0.1,
        period=0.01,
        progress=lambda k, n: calls.append((k, n)),
    )
    assert calls == [(k, 10) for k in range(11)]


# --- bad settings --------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "settings, message",
    [
        (dict(duration=0.0), "duration must be > 0"),
        (dict(duration=-1.0), "duration must be > 0"),
        (dict(duration=math.nan), "duration must be > 0"),
        (dict(duration=math.inf), "duration must be > 0"),
        (dict(period=0.0), "period must be > 0"),
        (dict(period=2.0), "period must be > 0 s and at most the duration"),
        (dict(period=0.3), "not a whole number of periods"),
        (dict(period=0.3, compiled=False), "not a whole number of periods"),
        (dict(period=0.01, substeps=0), "substeps must be a positive integer"),
        (dict(period=0.01, substeps=2.5), "substeps must be a positive integer"),
        (dict(method="euler"), "method must be one of"),
        (dict(q0=[0.1, 0.2, 0.3]), "q0 must have 2 entries"),
        (dict(qd0=[0.1]), "qd0 must have 2 entries"),
        (dict(x0=np.zeros(3)), "x0 must have 4 entries"),
        (dict(output_interval=0.3), "not a whole number of output intervals"),
        (dict(output_interval=-1.0), "output_interval must be > 0"),
        (dict(state_bound=0.0), "state_bound must be > 0"),
        (dict(sensors=Sensors(counts_per_revolution=100)), "sensor models need a digital"),
        (dict(actuation=Actuation(delay=1)), "delay and rate limits need a digital"),
        (dict(actuation=Actuation(rate_limit=5.0)), "delay and rate limits need a digital"),
    ],
)
def test_bad_settings_are_refused(settings, message):
    settings = {"duration": 1.0, **settings}
    with pytest.raises(ValueError, match=message):
        simulate(RigidArm(TWO_LINK), PD.create(2, 100, 10), REFERENCE, **settings)


def test_a_discrete_controller_is_refused_in_continuous_mode():
    class DelayLine(PD):
        continuous = False

    with pytest.raises(ValueError, match="discrete by nature; give period=T"):
        simulate(RigidArm(TWO_LINK), DelayLine.create(2, 1, 1), REFERENCE, 1.0)


class _AccelerationProbe:
    """A PD whose state integrates the measured q̈ (so z(t) = q̇(t) − q̇(0) if q̈ is the plant's)."""

    reference_order = 0
    continuous = True
    needs_acceleration = True

    def state_size(self):
        return 2

    def state_names(self):
        return ["z1", "z2"]

    def initial_state(self, t0, measurement, reference):
        return np.zeros(2)

    def torque(self, t, measurement, reference, state):
        assert measurement.qdd is None  # q̈ depends on this torque: never given to the law
        return 30.0 * (reference.q - measurement.q) - 5.0 * measurement.qd

    def state_rate(self, t, measurement, reference, state):
        return np.asarray(measurement.qdd)

    def discrete_update(self, t, measurement, reference, state, period):
        return state + period * np.asarray(measurement.qdd)


@pytest.mark.slow
def test_the_plant_acceleration_reaches_the_state_update_of_a_controller_that_needs_it():
    from armcontrol.model import forward_dynamics
    from armcontrol.model.arms import get
    from armcontrol.sim import RigidArm
    from armcontrol.trajectory import Sinusoid

    robot = get("two_link")
    ref = Sinusoid.create([0.3, -0.2], amplitude=0.4, period=2.0)
    res = simulate(RigidArm(robot), _AccelerationProbe(), ref, 1.0, q0=[0.0, 0.0],
                   output_interval=1e-3, substeps=4)  # fmt: skip
    np.testing.assert_allclose(res.controller_state, res.qd - res.qd[0], atol=1e-9)
    # digital: z_{k+1} = z_k + T q̈(t_k⁺), q̈ of the plant under the held u_k
    T = 1e-3
    dig = simulate(RigidArm(robot), _AccelerationProbe(), ref, 0.05, q0=[0.0, 0.0], period=T)
    qdd = [forward_dynamics(robot, dig.q[k], dig.qd[k], dig.torque[k]) for k in range(len(dig))]
    expected = np.vstack([np.zeros(2), T * np.cumsum(qdd, axis=0)[:-1]])
    np.testing.assert_allclose(dig.controller_state, expected, atol=1e-12)
