"""Metrics of a Result: synthetic runs with known answers, and a real simulation against the
analytic error of computed-torque PD (ë + K_v ė + K_p e = 0)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from armcontrol.control.computed_torque import ComputedTorquePD
from armcontrol.control.pd import PD
from armcontrol.model.arms import get
from armcontrol.sim import RigidArm, SimulationError, simulate
from armcontrol.sim.metrics import (
    Summary,
    control_total_variation,
    end_effector_error,
    format_summary,
    max_error,
    peak_torque,
    rms_error,
    settling_time,
    steady_state_error,
    summary,
)
from armcontrol.sim.result import Result
from armcontrol.trajectory import Sinusoid


def synthetic(t, error=None, torque=None, commanded=None, q_ref=None, status="completed"):
    """A Result with q = q_ref − error on the grid t (everything else zero)."""
    t = np.asarray(t, dtype=float)
    n = (np.asarray(error if error is not None else torque)).shape[1]
    z = np.zeros((t.size, n))
    e = z if error is None else np.asarray(error, dtype=float)
    qr = z if q_ref is None else np.asarray(q_ref, dtype=float)
    u = z if torque is None else np.asarray(torque, dtype=float)
    c = u if commanded is None else np.asarray(commanded, dtype=float)
    q = qr - e
    return Result(
        t=t,
        state=np.hstack([q, z]),
        q=q,
        qd=z,
        q_measured=q,
        qd_measured=z,
        q_ref=qr,
        qd_ref=z,
        qdd_ref=z,
        torque=u,
        torque_commanded=c,
        controller_state=np.zeros((t.size, 0)),
        info={"status": status},
    )


def test_rms_and_max_of_a_sampled_sinusoid():
    # 400 samples over one whole period: mean of sin² over the grid is exactly 1/2.
    t = np.arange(400) / 400.0
    amp = np.array([0.2, 3.0])
    r = synthetic(t, error=np.sin(2 * np.pi * t)[:, None] * amp)
    np.testing.assert_allclose(rms_error(r), amp / math.sqrt(2), rtol=1e-12)
    np.testing.assert_allclose(max_error(r), amp, rtol=1e-12)  # t = 0.25 is a sample


def test_start_option_skips_the_transient():
    t = np.linspace(0.0, 2.0, 201)
    e = np.where(t < 1.0, 5.0, 0.1)[:, None]
    r = synthetic(t, error=e)
    assert max_error(r)[0] == 5.0
    assert max_error(r, start=1.0)[0] == 0.1
    assert rms_error(r, start=1.0)[0] == pytest.approx(0.1)
    with pytest.raises(ValueError, match="start"):
        max_error(r, start=3.0)


@given(arrays(float, (30, 3), elements=st.floats(-1e3, 1e3)))
def test_rms_bounded_by_max_and_sign_invariant(e):
    r = synthetic(np.arange(30) * 0.01, error=e)
    assert np.all(rms_error(r) <= max_error(r) * (1 + 1e-12) + 1e-300)
    np.testing.assert_array_equal(max_error(r), max_error(synthetic(r.t, error=-e)))
    np.testing.assert_allclose(rms_error(r), rms_error(synthetic(r.t, error=-e)))


def test_steady_state_error_is_the_max_over_the_last_window():
    t = np.linspace(0.0, 5.0, 501)  # dt = 0.01
    r = synthetic(t, error=np.exp(-t)[:, None] * [1.0, -2.0])
    ss = steady_state_error(r, window=1.0)
    np.testing.assert_allclose(ss, [math.exp(-4.0), 2 * math.exp(-4.0)], rtol=1e-9)
    np.testing.assert_allclose(steady_state_error(r, 100.0), [1.0, 2.0])  # whole run
    for bad in (0.0, -1.0, math.nan):
        with pytest.raises(ValueError, match="window"):
            steady_state_error(r, bad)


@pytest.mark.parametrize("dt", [1e-3, 7e-3])
def test_settling_time_of_an_exponential_is_log_e0_over_tol(dt):
    t = np.arange(0.0, 10.0, dt)
    e0 = np.array([1.0, 0.5, -3.0])
    r = synthetic(t, error=np.exp(-t)[:, None] * e0)
    tol = 1e-2
    ts = settling_time(r, tol)
    exact = np.log(np.abs(e0) / tol)
    # the last sample outside the band lies within one sample before the true crossing
    assert np.all(ts <= exact) and np.all(exact < ts + dt)
    # per-joint tolerances
    ts2 = settling_time(r, [1e-2, 1e-1, 1e-3])
    exact2 = np.log(np.abs(e0) / np.array([1e-2, 1e-1, 1e-3]))
    assert np.all(ts2 <= exact2) and np.all(exact2 < ts2 + dt)


def test_settling_time_special_cases():
    t = np.linspace(0.0, 4.0, 401)
    e = np.zeros((t.size, 4))
    e[:, 1] = 1.0  # never inside: not settled
    e[t == 2.5, 2] = 0.5  # a late excursion resets the settling time
    e[-1, 3] = np.nan  # a non-finite error at the end counts as outside
    ts = settling_time(synthetic(t, error=e), 0.1)
    assert ts[0] == 0.0  # inside from the first sample
    assert math.isinf(ts[1])
    assert ts[2] == 2.5
    assert math.isinf(ts[3])
    for bad in (0.0, -1.0, math.inf, [0.1, 0.1]):
        with pytest.raises(ValueError, match="tolerance"):
            settling_time(synthetic(t, error=e), bad)


def test_peak_torque_applied_and_commanded():
    t = np.arange(5) * 0.1
    u = np.array([[1.0, -2.0], [3.0, 0.0], [-4.0, 1.0], [0.0, 0.5], [2.0, -7.0]])
    r = synthetic(t, torque=u, commanded=2 * u)
    np.testing.assert_array_equal(peak_torque(r), [4.0, 7.0])
    np.testing.assert_array_equal(peak_torque(r, which="commanded"), [8.0, 14.0])
    with pytest.raises(ValueError, match="which"):
        peak_torque(r, which="motor")


@pytest.mark.parametrize("transitions", [1, 7, 40])
def test_total_variation_of_a_square_wave_is_2_amplitude_transitions(transitions):
    amp = np.array([2.5, 0.1])
    k = np.arange(10 * (transitions + 1))
    sign = np.where((k // 10) % 2 == 0, 1.0, -1.0)  # switches every 10 samples
    r = synthetic(k * 1e-3, torque=sign[:, None] * amp)
    np.testing.assert_allclose(control_total_variation(r), 2 * amp * transitions, rtol=1e-12)


@given(arrays(float, (25, 2), elements=st.floats(-1e3, 1e3)))
def test_total_variation_bounds(u):
    r = synthetic(np.arange(25) * 0.01, torque=u)
    tv = control_total_variation(r)
    assert np.all(tv >= np.abs(u[-1] - u[0]) * (1 - 1e-12))
    monotone = synthetic(r.t, torque=np.sort(u, axis=0))
    np.testing.assert_allclose(
        control_total_variation(monotone), np.ptp(u, axis=0), rtol=1e-9, atol=1e-9
    )


def test_end_effector_error_of_a_planar_arm():
    # two-link planar arm, a1 = a2 = 1: q_ref = 0 puts the tip at (2, 0, 0); q = (θ, 0) rotates
    # it about z, so the chord is 2·2·sin(θ/2) and the tool orientation is off by θ.
    robot = get("two_link")
    assert [link.a for link in robot.links] == [1.0, 1.0]
    theta = np.linspace(0.0, 1.5, 31)
    e = np.zeros((theta.size, 2))
    e[:, 0] = -theta  # q = q_ref − e = (θ, 0)
    ee = end_effector_error(synthetic(theta, error=e), robot)
    np.testing.assert_allclose(ee.position, 4 * np.sin(theta / 2), atol=1e-12)
    np.testing.assert_allclose(ee.orientation, theta, atol=1e-7)
    assert ee.max_position == pytest.approx(4 * math.sin(0.75))
    assert ee.rms_position == pytest.approx(math.sqrt(np.mean(16 * np.sin(theta / 2) ** 2)))
    assert ee.max_orientation == pytest.approx(1.5, abs=1e-7)
    with pytest.raises(ValueError, match="joints"):
        end_effector_error(synthetic(theta, error=np.zeros((theta.size, 3))), robot)


def critically_damped(t, e0, ed0, w):
    """Solution of ë + 2w ė + w² e = 0."""
    return (e0 + (ed0 + w * e0) * t) * np.exp(-w * t)


@pytest.fixture(scope="module")
def two_link_run():
    robot = get("two_link")
    ref = Sinusoid.create(np.array([0.3, -0.2]), 0.5, 5.0)
    e0 = np.array([0.05, -0.1])
    result = simulate(
        RigidArm(robot),
        ComputedTorquePD.create(robot, 100.0, 20.0),
        ref,
        1.0,
        q0=ref(0.0).q - e0,
        qd0=np.zeros(2),
    )
    return robot, ref, e0, result


def test_metrics_of_a_computed_torque_run_match_the_analytic_error(two_link_run):
    robot, ref, e0, result = two_link_run
    t = result.t
    ed0 = ref(0.0).qd  # q̇(0) = 0
    e = np.column_stack([critically_damped(t, e0[i], ed0[i], 10.0) for i in range(2)])
    np.testing.assert_allclose(result.error, e, atol=1e-7)  # the integration is that good
    np.testing.assert_allclose(max_error(result), np.max(np.abs(e), axis=0), atol=1e-7)
    np.testing.assert_allclose(rms_error(result), np.sqrt(np.mean(e**2, axis=0)), atol=1e-7)
    tol = 1e-3
    ts = settling_time(result, tol)
    # analytic settling time on a fine grid: the last instant with |e| > tol
    fine = np.linspace(0.0, 1.0, 1_000_001)
    ef = np.column_stack([critically_damped(fine, e0[i], ed0[i], 10.0) for i in range(2)])
    exact = np.array([fine[np.flatnonzero(np.abs(ef[:, i]) > tol)[-1]] for i in range(2)])
    assert np.all(ts <= exact + 1e-6) and np.all(exact < ts + 1e-3 + 1e-6)
    assert 0.3 < ts.min() < ts.max() < 1.0  # sanity: the transient takes a few 1/ω
    s = summary(result, robot, window=0.2, tolerance=tol)
    np.testing.assert_array_equal(s.settling_time, ts)
    np.testing.assert_array_equal(s.steady_state_error, steady_state_error(result, 0.2))
    assert s.end_effector_max == pytest.approx(end_effector_error(result, robot).max_position)
    assert s.status == "completed" and s.samples == len(result) == 1001


def test_summary_defaults_dict_and_text(two_link_run):
    robot, _, _, result = two_link_run
    s = summary(result)
    assert isinstance(s, Summary) and s.n == 2
    assert s.window == pytest.approx(0.1)  # 10 % of the run
    assert s.end_effector_max is None
    d = json.loads(json.dumps(s.to_dict()))
    assert d["rms_error"] == pytest.approx(list(s.rms_error))
    assert d["status"] == "completed"
    text = format_summary(result, robot, window=0.2)
    lines = text.splitlines()
    assert lines[0].startswith("status: completed")
    assert sum(line.split()[0] in ("1", "2") for line in lines if line.strip()) == 2
    assert "(last 0.2 s)" in text and "end-effector position error" in text
    assert "end-effector" not in str(s)
    tight = format_summary(summary(result, tolerance=1e-9))
    assert tight.count("not settled") == 2
    with pytest.raises(TypeError):
        format_summary(s, robot)
    with pytest.raises(TypeError, match="Summary or a Result"):
        format_summary("result")


def test_summary_of_a_diverged_run():
    robot = get("two_link")
    ref = Sinusoid.create(np.zeros(2), 0.5, 5.0)
    with pytest.raises(SimulationError) as info:
        simulate(
            RigidArm(robot),
            PD.create(2, -100.0, 5.0, allow_unstable=True),
            ref,
            5.0,
            q0=np.array([0.1, 0.0]),
            period=1e-3,
            state_bound=50.0,
        )
    partial = info.value.result
    s = summary(partial, robot)
    assert s.status.startswith("stopped")
    assert s.samples == len(partial) < 5001
    assert np.all(np.isfinite(s.max_error))
    assert "stopped" in format_summary(s)


def test_bad_input_is_refused():
    with pytest.raises(TypeError, match="Result"):
        rms_error(np.zeros((3, 2)))
    empty = synthetic(np.zeros(0), error=np.zeros((0, 2)))
    with pytest.raises(ValueError, match="no samples"):
        max_error(empty)
