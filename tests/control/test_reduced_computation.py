"""DCAL (表 7.2.1) and RCL (表 7.2.2 rebuilt), book §7.2.

Proven here: the desired regressor equals the notes' hand derivation of ex. 7.2-1 (not the
printed (7.31)); the corrected error systems (7.13), (7.47) and Lyapunov derivatives (7.17),
(7.51) hold exactly at random states of an arm with friction (the printed signs do not); the
RCL's delay line is (7.37) at the samples and its learning term changes by exactly
T_s(−rᵀũ_d − ½rᵀK_L r); its ring buffer advanced in place gives, over several periods, the run
of the table's law written out here as a shift register (both loops, a diverging run too), and
logs 2n numbers a sample; the refusals (period not a whole number of samples, wrong sample period,
continuous mode, bad gains); both laws run on the PUMA 560. The loop equality is
tests/sim/test_every_law_in_both_loops.py (catalogue/chapter7.py); ex. 7.2-1 and 7.2-2 are
tests/examples/test_example_7_2_{1,2}.py.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pytest

from armcontrol.control.adaptive import LinearParametrisation
from armcontrol.control.base import Controller, Measurement
from armcontrol.control.reduced_computation import (
    DesiredCompensation,
    RepetitiveControl,
    repeatable_torque,
    sample_period_for,
    samples_per_period,
)
from armcontrol.control.reduced_computation.repetitive import rcl_lyapunov_history
from armcontrol.examples import chapter7_setup
from armcontrol.model import coriolis, friction, gravity, inertia, inverse_dynamics
from armcontrol.model.arms import get
from armcontrol.model.arms.puma560 import nominal_configuration
from armcontrol.model.arms.two_link import two_link_planar
from armcontrol.sim import RigidArm, SimulationError, simulate
from armcontrol.trajectory import Reference, Sinusoid

G = 9.8
#: the ex. 6.2-1 arm with viscous friction, so that the F_d terms of the error systems show
FRICTION_ARM = two_link_planar(m1=0.8, m2=2.3, v1=3.0, v2=2.0)


def notes_desired_regressor(qd, vd, ad, l1=1.0, l2=1.0):
    """Y_d of ex. 7.2-1 derived by hand (notes-ch7-8 §2, 示例 7.2-1, "Corrected Y_d")."""
    c1, c2, s2, c12 = math.cos(qd[0]), math.cos(qd[1]), math.sin(qd[1]), math.cos(qd[0] + qd[1])
    y11 = l1**2 * ad[0] + G * l1 * c1
    y12 = (
        l1**2 * ad[0]
        + l2**2 * (ad[0] + ad[1])
        + l1 * l2 * c2 * (2 * ad[0] + ad[1])
        - l1 * l2 * s2 * (2 * vd[0] * vd[1] + vd[1] ** 2)
        + G * l1 * c1
        + G * l2 * c12
    )
    y22 = l2**2 * (ad[0] + ad[1]) + l1 * l2 * c2 * ad[0] + l1 * l2 * s2 * vd[0] ** 2 + G * l2 * c12
    return np.array([[y11, y12], [0.0, y22]])  # fmt: skip


def random_state(rng, n=2):
    q, qd = rng.uniform(-2, 2, n), rng.uniform(-2, 2, n)
    ref = Reference(q=rng.uniform(-2, 2, n), qd=rng.uniform(-2, 2, n), qdd=rng.uniform(-3, 3, n))
    return Measurement(q=q, qd=qd), ref


def closed_loop_acceleration(robot, meas, tau, td=None):
    """q̈ of M q̈ + V_m q̇ + G + F(q̇) + T_d = τ."""
    rest = coriolis(robot, meas.q, meas.qd) @ meas.qd + gravity(robot, meas.q)
    rest = rest + friction(robot, meas.qd) + (0.0 if td is None else td)
    return np.linalg.solve(inertia(robot, meas.q), tau - rest)


def inertia_rate(robot, q, qd, h=1e-6):
    return (inertia(robot, q + h * qd) - inertia(robot, q - h * qd)) / (2 * h)


# --- DCAL -------------------------------------------------------------------------------------
def dcal(robot=FRICTION_ARM, **kw):
    p = LinearParametrisation.link_masses(robot)
    kw = dict(dict(kv=30.0, kp=40.0, ka=15.0, gamma=[5.0, 7.0], lam=2.0, theta0=[0.3, 1.1]), **kw)
    return DesiredCompensation.create(p, kw.pop("kv"), kw.pop("kp"), kw.pop("ka"),
                                      kw.pop("gamma"), **kw)  # fmt: skip


@pytest.mark.book
def test_desired_regressor_is_the_notes_derivation_not_the_print():
    c = dcal(two_link_planar("ex6.2-1"))
    rng = np.random.default_rng(0)
    for _ in range(20):
        _, ref = random_state(rng)
        Yd, tau0 = c.desired_regressor(ref)
        np.testing.assert_allclose(Yd, notes_desired_regressor(ref.q, ref.qd, ref.qdd),
                                   rtol=0, atol=1e-12)  # fmt: skip
        assert np.abs(tau0).max() < 1e-12  # both masses estimated, no friction: τ₀ = 0
        # (7.31) as printed (with ė = 0) has no gravity: it differs by the gravity columns
        printed = np.array([[ref.qdd[0], ref.qdd.sum() + ref.qd[0] * ref.qd[1]],
                            [0.0, ref.qdd.sum()]])  # fmt: skip
        assert np.abs(Yd - printed).max() > 1.0


@pytest.mark.slow
def test_dcal_regressor_reads_the_reference_only():
    c = dcal()
    rng = np.random.default_rng(1)
    meas_a, ref = random_state(rng)
    meas_b, _ = random_state(rng)
    theta = np.array([0.7, 1.9])
    tau_a = c.torque(0.0, meas_a, ref, theta)
    tau_b = c.torque(0.0, meas_b, ref, theta)
    Yd, tau0 = c.desired_regressor(ref)
    for meas, tau in ((meas_a, tau_a), (meas_b, tau_b)):  # τ − feedback = Y_d θ̂ + τ₀_d for both
        e, ed = ref.q - meas.q, ref.qd - meas.qd
        r = ed + c.lam @ e
        fb = c.kv @ r + c.kp @ e + c.ka * (e @ e) * r
        np.testing.assert_allclose(tau - fb, Yd @ theta + tau0, rtol=0, atol=1e-11)
        np.testing.assert_allclose(c.state_rate(0.0, meas, ref, theta), c.gamma @ Yd.T @ r,
                                   rtol=0, atol=1e-11)  # fmt: skip


def test_dcal_error_system_and_lyapunov_derivative_as_corrected():
    """(7.13), (7.17) corrected; the printed signs of Y_dθ̃, Ỹ and the missing F_d r fail."""
    robot = FRICTION_ARM
    c = dcal(robot)
    theta = c.parametrisation.theta_of(robot)
    rng = np.random.default_rng(2)
    for _ in range(10):
        meas, ref = random_state(rng)
        theta_hat = rng.uniform(0, 3, 2)
        tau = c.torque(0.0, meas, ref, theta_hat)
        qdd = closed_loop_acceleration(robot, meas, tau)
        e, ed = ref.q - meas.q, ref.qd - meas.qd
        r = ed + c.lam @ e
        rdot = (ref.qdd - qdd) + c.lam @ ed
        M, Vm = inertia(robot, meas.q), coriolis(robot, meas.q, meas.qd)
        Fd = np.diag([L.viscous for L in robot.links])
        Yd, tau0 = c.desired_regressor(ref)
        qdr, qddr = ref.qd + c.lam @ e, ref.qdd + c.lam @ ed
        Y_phi = M @ qddr + Vm @ qdr + gravity(robot, meas.q) + Fd @ qdr
        Yd_phi = inverse_dynamics(robot, ref.q, ref.qd, ref.qdd)
        np.testing.assert_allclose(Yd @ theta + tau0, Yd_phi, atol=1e-11)
        Ytil = Y_phi - Yd_phi
        tt = theta - theta_hat
        fb = c.kv @ r + c.kp @ e + c.ka * (e @ e) * r
        corrected = -(Vm + Fd) @ r - fb + Yd @ tt + Ytil
        np.testing.assert_allclose(M @ rdot, corrected, rtol=0, atol=1e-9)
        printed = -Vm @ r - fb - Yd @ tt - Ytil
        assert np.abs(M @ rdot - printed).max() > 1e-3
        # V̇ = rᵀMṙ + ½rᵀṀr + eᵀK_p ė − θ̃ᵀΓ⁻¹θ̂̇
        rate = c.state_rate(0.0, meas, ref, theta_hat)
        Vdot = (r @ M @ rdot + 0.5 * r @ inertia_rate(robot, meas.q, meas.qd) @ r
                + e @ c.kp @ ed - tt @ np.linalg.solve(c.gamma, rate))  # fmt: skip
        expected = (-r @ (c.kv + Fd) @ r - e @ c.kp @ c.lam @ e - c.ka * (e @ e) * (r @ r)
                    + r @ Ytil)  # fmt: skip
        assert Vdot == pytest.approx(expected, rel=1e-6, abs=1e-6)


def test_dcal_refuses_bad_gains_naming_them():
    p = LinearParametrisation.link_masses(FRICTION_ARM)
    with pytest.raises(ValueError, match="ka"):
        DesiredCompensation.create(p, 10, 10, -1.0, 1.0)
    with pytest.raises(ValueError, match="kv"):
        DesiredCompensation.create(p, [10, -1], 10, 1.0, 1.0)
    with pytest.raises(ValueError, match="kp @ lam"):
        DesiredCompensation.create(p, 10, [[10, 3], [3, 10]], 1.0, 1.0, lam=[1.0, 5.0])
    with pytest.raises(ValueError, match="theta0"):
        DesiredCompensation.create(p, 10, 10, 1.0, 1.0, theta0=[1.0])


def puma_reference(period=1.0):
    return Sinusoid.create(nominal_configuration(), 0.2, period)


def puma_gains(robot):
    """Per-joint scale M(q_n) for the light wrist (benchmarks/families.py does the same)."""
    return inertia(robot, nominal_configuration())


def test_dcal_runs_on_the_puma_and_tracks_an_unknown_payload():
    robot = get("puma560", friction=False)
    plant = RigidArm(robot.with_payload(2.0))
    M = puma_gains(robot)
    c = DesiredCompensation.create(LinearParametrisation.payload(robot), 20.0 * M, 400.0 * M,
                                   5.0, 2.0, lam=10.0, theta0=[0.0])  # fmt: skip
    ref = puma_reference()
    res = simulate(plant, c, ref, 4.0, period=1e-3, substeps=2, q0=ref(0.0).q)
    assert res.completed and res.info["loop"] == "compiled"
    e = np.abs(res.error)
    assert e[res.t >= 3].max() < 0.2 * e[res.t <= 1].max()
    assert 0.5 < res.controller_state[-1, 0] < 3.5  # m̂_payload learns towards 2 kg


# --- RCL --------------------------------------------------------------------------------------
def rcl(N=50, **kw):
    kw = dict(dict(kv=30.0, kp=40.0, ka=15.0, kl=[20.0, 12.0], lam=2.0), **kw)
    return RepetitiveControl.create(2, 0.05 * N, 0.05, kw.pop("kv"), kw.pop("kp"),
                                    kw.pop("ka"), kw.pop("kl"), **kw)  # fmt: skip


@pytest.mark.slow
def test_rcl_delay_line_is_the_learning_recursion_at_the_samples():
    c = rcl(initial_line=np.arange(100.0).reshape(50, 2))
    rng = np.random.default_rng(3)
    meas, ref = random_state(rng)
    z = c.initial_state(0.0, meas, ref)
    e, ed = ref.q - meas.q, ref.qd - meas.qd
    r = ed + c.lam @ e
    line = c.line(z)
    np.testing.assert_array_equal(line, c.initial_line)
    np.testing.assert_array_equal(z[:2], line[0])  # logged: û_d(k − N), the line's output
    u_hat = z[:2] + c.kl * r  # û_d(k) = û_d(k − N) + K_L r_k (7.37)
    tau = c.torque(0.0, meas, ref, z)
    np.testing.assert_allclose(tau, u_hat + c.kv @ r + c.kp @ e + c.ka * (e @ e) * r, atol=1e-12)
    z_before = z.copy()
    nxt = c.discrete_update(0.0, meas, ref, z, 0.05)
    np.testing.assert_array_equal(z, z_before)  # the Python method does not touch its argument
    np.testing.assert_array_equal(c.line(nxt)[:-1], line[1:])  # the line shifts by one sample
    np.testing.assert_allclose(c.line(nxt)[-1], u_hat, atol=1e-12)
    np.testing.assert_array_equal(nxt[:2], line[1])  # the next output, û_d(k + 1 − N)
    np.testing.assert_allclose(nxt[2:4], u_hat, atol=1e-12)  # logged: û_d(k), stored last
    for _ in range(60):  # around the ring more than once: still the shifted line
        nxt2 = c.discrete_update(0.0, meas, ref, nxt, 0.05)
        np.testing.assert_array_equal(c.line(nxt2)[:-1], c.line(nxt)[1:])
        nxt = nxt2


def test_rcl_learning_term_changes_by_the_corrected_amount():
    """(7.48)'s integral as T_s Σ ũ_dᵀK_L⁻¹ũ_d/2 over the line changes in one sample by exactly
    T_s(−rᵀũ_d(k) − ½rᵀK_L r) (T5: rᵀũ_d cancels and ½K_L adds damping; the print's
    −(1/2k_L)‖ũ_d + k_L r‖² is something else)."""
    c = rcl()
    rng = np.random.default_rng(4)
    line = rng.normal(size=(50, 2)) * 5
    c = rcl(initial_line=line)
    u_d = rng.normal(size=(51, 2)) * 5  # u_d at samples k − N … k (u_d(k) = u_d(k − N))
    u_d[-1] = u_d[0]
    meas, ref = random_state(rng)
    z = c.initial_state(0.0, meas, ref)
    nxt = c.discrete_update(0.0, meas, ref, z, c.sample_period)

    def learning(state, ud):
        ut = ud - c.line(state)
        return 0.5 * c.sample_period * np.sum(ut * ut / c.kl)

    r = (ref.qd - meas.qd) + c.lam @ (ref.q - meas.q)
    u_tilde_k = u_d[-1] - nxt[2:4]
    change = learning(nxt, u_d[1:]) - learning(z, u_d[:-1])
    expected = c.sample_period * (-r @ u_tilde_k - 0.5 * r @ (c.kl * r))
    assert change == pytest.approx(expected, rel=1e-10, abs=1e-10)
    printed = -c.sample_period * np.sum((u_tilde_k + c.kl * r) ** 2 / c.kl) / 2
    assert abs(change - printed) > 1e-3


def test_rcl_error_system_and_lyapunov_derivative_as_corrected():
    """(7.47), (7.51) corrected: M ṙ = −(V_m + F_d + K_v)r − K_p e − k_a‖e‖²r + ũ_d + ũ and
    V̇ = −rᵀ(K_v + F_d + ½K_L)r − eᵀK_pΛe − k_a‖e‖²‖r‖² + rᵀũ (continuous-time form)."""
    robot = FRICTION_ARM
    c = rcl()
    Fd = np.diag([L.viscous for L in robot.links])
    rng = np.random.default_rng(5)
    for _ in range(10):
        meas, ref = random_state(rng)
        c = rcl(initial_line=rng.normal(size=(50, 2)) * 10)
        z = c.initial_state(0.0, meas, ref)
        tau = c.torque(0.0, meas, ref, z)
        qdd = closed_loop_acceleration(robot, meas, tau)
        e, ed = ref.q - meas.q, ref.qd - meas.qd
        r = ed + c.lam @ e
        rdot = (ref.qdd - qdd) + c.lam @ ed
        M, Vm = inertia(robot, meas.q), coriolis(robot, meas.q, meas.qd)
        u_d = inverse_dynamics(robot, ref.q, ref.qd, ref.qdd)  # (7.34)
        qdr, qddr = ref.qd + c.lam @ e, ref.qdd + c.lam @ ed
        u_a = M @ qddr + Vm @ qdr + gravity(robot, meas.q) + Fd @ qdr  # (7.43)
        u_hat = z[:2] + c.kl * r
        fb = c.kv @ r + c.kp @ e + c.ka * (e @ e) * r
        np.testing.assert_allclose(M @ rdot, -(Vm + Fd) @ r - fb + (u_d - u_hat) + (u_a - u_d),
                                   rtol=0, atol=1e-9)  # fmt: skip
        printed = -Vm @ r - fb + (u_d - u_hat) - (u_a - u_d)
        assert np.abs(M @ rdot - printed).max() > 1e-3
        # d/dt of ½∫ũ_dᵀK_L⁻¹ũ_d is ½ũ_d(t)ᵀK_L⁻¹ũ_d(t) − ½ũ_d(t−T)ᵀK_L⁻¹ũ_d(t−T)
        ut_now, ut_old = u_d - u_hat, u_d - z[:2]
        learn = 0.5 * np.sum(ut_now**2 / c.kl) - 0.5 * np.sum(ut_old**2 / c.kl)
        Vdot = (r @ M @ rdot + 0.5 * r @ inertia_rate(robot, meas.q, meas.qd) @ r
                + e @ c.kp @ ed + learn)  # fmt: skip
        expected = (-r @ (c.kv + Fd + 0.5 * np.diag(c.kl)) @ r - e @ c.kp @ c.lam @ e
                    - c.ka * (e @ e) * (r @ r) + r @ (u_a - u_d))  # fmt: skip
        assert Vdot == pytest.approx(expected, rel=1e-6, abs=1e-6)


def test_rcl_needs_a_whole_number_of_samples_per_period():
    assert samples_per_period(2 * math.pi, 2 * math.pi / 6283) == 6283
    with pytest.raises(ValueError, match=r"period T = 6.28.*sample_period T_s = 0.001"):
        RepetitiveControl.create(2, 2 * math.pi, 1e-3, 1, 1, 1, 1)
    Ts = sample_period_for(2 * math.pi, 1e-3)
    assert Ts == 2 * math.pi / 6283
    assert RepetitiveControl.create(2, 2 * math.pi, Ts, 1, 1, 1, 1).samples == 6283
    with pytest.raises(ValueError, match=r"gain sample_period = -0.001: must be > 0"):
        RepetitiveControl.create(2, 1.0, -1e-3, 1, 1, 1, 1)
    with pytest.raises(ValueError, match="gain period = inf: must be a finite number > 0"):
        RepetitiveControl.create(2, math.inf, 1e-3, 1, 1, 1, 1)


@pytest.mark.parametrize(
    "field, value, match",
    [("kl", 0.0, "gain kl = 0.0: every entry must be > 0"),
     ("kl", [1.0, 2.0, 3.0], r"gain kl = \[1.0, 2.0, 3.0\]: must be a number or 2 numbers"),
     ("ka", math.nan, "gain ka = nan: must be a finite number >= 0"),
     ("kv", [[1, 2], [0, 1]], "gain kv"),
     ("learning_limit", -1.0, "gain learning_limit = -1.0: every entry must be > 0"),
     ("initial_line", np.zeros((3, 2)), r"initial_line must be .* \(50, 2\)")],
)  # fmt: skip
def test_rcl_refuses_bad_input_naming_the_field(field, value, match):
    with pytest.raises(ValueError, match=match):
        rcl(**{field: value})


def test_rcl_refuses_a_run_at_another_sample_period_and_continuous_time():
    c = rcl(N=20)  # T = 1 s, T_s = 50 ms
    ref = Sinusoid.create([0.0, 0.0], 0.1, 1.0)
    for compiled in (True, False):
        with pytest.raises(ValueError, match="sample_period"):
            simulate(RigidArm(FRICTION_ARM), c, ref, 0.2, period=0.02, compiled=compiled)
    with pytest.raises(ValueError, match="discrete by nature"):
        simulate(RigidArm(FRICTION_ARM), c, ref, 0.2)
    with pytest.raises(TypeError, match="discrete law"):
        c.state_rate(0.0, Measurement(q=np.zeros(2), qd=np.zeros(2)), ref(0.0),
                     c.initial_state(0.0, None, None))  # fmt: skip


def test_rcl_learning_limit_bounds_the_learned_torque():
    c = rcl(initial_line=np.full((50, 2), 9.0), learning_limit=[10.0, 2.0])
    meas, ref = random_state(np.random.default_rng(6))
    nxt = c.discrete_update(0.0, meas, ref, c.initial_state(0.0, meas, ref), 0.05)
    assert np.all(np.abs(nxt[2:4]) <= [10.0, 2.0])
    np.testing.assert_array_equal(c.line(nxt)[-1], nxt[2:4])


@dataclass(frozen=True, eq=False)
class ShiftRegisterRCL(Controller):
    """The reference: the law of table 7.2.2 (7.36), (7.37) written out in Python, its state the
    delay line itself, oldest first, shifted by one sample a step (no ring buffer, no kernel)."""

    c: RepetitiveControl
    continuous = False

    def state_size(self):
        return self.c.samples * self.c.n

    def initial_state(self, t0, measurement, reference):
        return np.array(self.c.initial_line, dtype=float).ravel()

    def _terms(self, meas, ref, z):
        c = self.c
        e = ref.q - meas.q
        r = ref.qd - meas.qd + c.lam @ e
        u = z[: c.n] + c.kl * r  # û_d(k) = û_d(k − N) + K_L r_k (7.37)
        if c.learning_limit is not None:
            u = np.clip(u, -c.learning_limit, c.learning_limit)
        return e, r, u

    def torque(self, t, measurement, reference, state):
        c = self.c
        e, r, u = self._terms(measurement, reference, state)
        return u + c.kv @ r + c.kp @ e + c.ka * (e @ e) * r  # (7.36)

    def discrete_update(self, t, measurement, reference, state, period):
        return np.concatenate([state[self.c.n :], self._terms(measurement, reference, state)[2]])


#: 5 periods of 0.1 s (100 samples of 1 ms) on the catalogue's repeated reference, warm start and
#: bounded learning so that the limit acts (catalogue/chapter7.py's second RCL)
_RCL_PERIOD, _RCL_TS = 0.1, 1e-3
_RCL_REF = Sinusoid.create([0.4, 0.9], amplitude=0.1, period=_RCL_PERIOD)


def _rcl_runs(c, duration, **kw):
    """(ring buffer, compiled loop), (ring buffer, Python loop), (shift register, Python loop)."""
    kw = dict(dict(period=_RCL_TS, substeps=2, q0=[0.3, 1.0]), **kw)
    out = []
    for ctl, compiled in ((c, True), (c, False), (ShiftRegisterRCL(c), False)):
        try:
            out.append(simulate(RigidArm(FRICTION_ARM), ctl, _RCL_REF, duration,
                                compiled=compiled, **kw))  # fmt: skip
        except SimulationError as exc:
            out.append(exc)
    return out


@pytest.mark.slow
def test_rcl_ring_buffer_is_the_table_law_in_both_loops_over_several_periods():
    """Over 5 periods the in-place ring buffer gives, in the compiled and the Python loop (to
    1e-12: one kernel), the run of the table's law written as a shift register here (to 1e-10:
    the same arithmetic in another order), and its log is û_d(k − N), û_d(k − 1) of that line."""
    c = RepetitiveControl.create(2, _RCL_PERIOD, _RCL_TS, 20.0, 100.0, 10.0, [20.0, 10.0],
                                 lam=5.0, initial_line=[[20.0, 5.0]] * 100,
                                 learning_limit=[25.0, 8.0])  # fmt: skip
    ring, ring_py, ref = _rcl_runs(c, 5 * _RCL_PERIOD)
    assert ring.info["loop"] == "compiled" and ring_py.info["loop"] == "python"
    assert ring.completed and ref.completed and len(ring) == len(ref) == 501
    K, n = len(ring), 2
    for name in ("q", "qd", "torque", "torque_commanded", "controller_state"):
        a, b = getattr(ring, name), getattr(ring_py, name)
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-12 * max(1.0, np.abs(a).max()))
    for name in ("q", "qd", "torque"):
        a, b = getattr(ring, name), getattr(ref, name)
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-10 * max(1.0, np.abs(a).max()))
    # the log: (samples × 2n), named, the shift register's oldest and newest rows
    assert ring.controller_state.shape == ring_py.controller_state.shape == (K, 2 * n)
    assert ring.state_names == ["u_hat1[k-N]", "u_hat2[k-N]", "u_hat1[k-1]", "u_hat2[k-1]"]
    line = ref.controller_state.reshape(K, c.samples, n)
    np.testing.assert_allclose(ring.controller_state[:, :n], line[:, 0], rtol=0, atol=1e-9)
    np.testing.assert_allclose(ring.controller_state[:, n:], line[:, -1], rtol=0, atol=1e-9)
    # the line at every sample rebuilt from the log (what rcl_lyapunov_history reads)
    seq = c.logged_lines(ring)
    for k in (0, 1, 99, 100, 101, 250, K - 1):
        np.testing.assert_allclose(seq[k : k + c.samples], line[k], rtol=0, atol=1e-9)
    # it learned over the periods, and the bound on û_d acted
    assert np.abs(ring.controller_state[:, 1]).max() == pytest.approx(8.0, abs=1e-12)
    assert np.ptp(ring.controller_state[-100:, 0]) > 1.0
    u_d = repeatable_torque(FRICTION_ARM, _RCL_REF, np.arange(c.samples) * _RCL_TS)
    V = rcl_lyapunov_history(c, FRICTION_ARM, ring, u_d)
    direct = [c.tracking_energy(FRICTION_ARM, Measurement(q=ref.q[k], qd=ref.qd[k]),
                                Reference(q=ref.q_ref[k], qd=ref.qd_ref[k], qdd=ref.qdd_ref[k]))
              + 0.5 * _RCL_TS * np.sum((u_d[(k + np.arange(c.samples)) % c.samples]
                                        - line[k]) ** 2 / c.kl)
              for k in range(K)]  # fmt: skip
    np.testing.assert_allclose(V, direct, rtol=1e-9)


@pytest.mark.slow
def test_a_diverging_rcl_run_keeps_its_partial_result_in_both_loops():
    """A state bound (400) below the learned torque: every run stops after the sample whose û_d(k)
    first leaves it (the in-place law's logged entries are what the loops check), and keeps the
    samples before it, the same in all three runs."""
    c = RepetitiveControl.create(2, _RCL_PERIOD, _RCL_TS, 20.0, 100.0, 10.0, 20.0, lam=5.0)
    start = _RCL_REF(0.0)  # on the trajectory: û_d grows from 0 over the first periods
    runs = _rcl_runs(c, 5 * _RCL_PERIOD, state_bound=400.0, q0=start.q, qd0=start.qd)
    assert all(isinstance(r, SimulationError) for r in runs), runs
    assert all("state_bound = 400" in str(r) for r in runs), [str(r) for r in runs]
    ring, ring_py, ref = (r.result for r in runs)
    assert 100 < len(ring) == len(ring_py) == len(ref) < 200  # in the second period
    assert ring.controller_state.shape == (len(ring), 4)
    np.testing.assert_allclose(ring.q, ring_py.q, rtol=0, atol=1e-12)
    np.testing.assert_allclose(ring.q, ref.q, rtol=0, atol=1e-10)
    line = ref.controller_state.reshape(len(ref), c.samples, 2)
    np.testing.assert_allclose(ring.controller_state[:, 2:], line[:, -1], rtol=0, atol=1e-9)
    assert np.abs(ring.controller_state).max() <= 400.0


@pytest.mark.slow
def test_rcl_runs_on_the_puma_and_learns_trial_by_trial():
    robot = get("puma560", friction=False)
    M = puma_gains(robot)
    T = 1.0
    c = RepetitiveControl.create(6, T, 1e-3, 20.0 * M, 400.0 * M, 0.0, 100.0 * np.diag(M),
                                 lam=10.0)  # fmt: skip
    ref = puma_reference(T)
    # started on the trajectory (r(0) = 0): no jump k_L r(0) at the trial boundaries
    res = simulate(RigidArm(robot), c, ref, 4 * T, period=1e-3, substeps=2, q0=ref(0.0).q,
                   qd0=ref(0.0).qd)  # fmt: skip
    assert res.completed and res.info["loop"] == "compiled"
    peaks = chapter7_setup.windows(res.t, res.error, np.arange(5) * T)
    assert np.all(np.diff(peaks) < 0) and peaks[-1] < 0.5 * peaks[0]
