"""Saturated digital PID with the corrected (4.113) anti-windup (book §4.5.2).

Proves: (1) the closed-form integrator update equals the literal polynomial recursion
A₀ v_k = s_k + (A₀ − R) u_k on random signals, while the printed (4.113) (no (A₀ − R)u term)
is a different law even without saturation; (2) with nothing saturating the closed loop on the
ex. 4.4-1 two-link arm is bit-identical to the plain digital ClassicalJointPID; (3) with
anti_windup=False and the actuator limit it is bit-identical to the plain PID under
Actuation(torque_limit); (4) under saturation (±50 N·m step) the anti-windup law overshoots far
less and settles sooner than the plain PID.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from armcontrol.control import AntiWindupPID, ClassicalJointPID, Measurement
from armcontrol.model.arms import get
from armcontrol.sim import Actuation, RigidArm, simulate
from armcontrol.trajectory import Reference

ROBOT = get("two_link", parameter_set="ex4.4-1")
KP, KV, KI = 100.0, 20.0, 100.0


def step(target):
    target = np.asarray(target, dtype=float)

    def ref(t, order=0):
        return Reference(target, np.zeros(2), np.zeros(2))

    return ref


def run(controller, target, duration=6.0, actuation=None):
    return simulate(RigidArm(ROBOT), controller, step(target), duration, q0=np.zeros(2),
                    period=1e-3, actuation=actuation)  # fmt: skip


@pytest.mark.slow
@settings(max_examples=25)
@given(
    seed=st.integers(0, 10_000),
    a0=st.floats(0.0, 0.9),
    T=st.floats(1e-3, 0.05),
)
def test_closed_form_equals_polynomial_recursion(seed, a0, T):
    """ε-update ≡ A₀ v_k = s_k + (A₀ − R)u_k with R = 1 − z⁻¹, A₀ = 1 − a₀z⁻¹ (corrected 4.113)."""
    rng = np.random.default_rng(seed)
    kp, kv, ki, lim = 3.0, 0.5, 2.0, 1.0
    ctl = AntiWindupPID.create(1, kp, kv, ki, lim, observer_pole=a0)
    e, ed = rng.normal(0, 1.0, 60), rng.normal(0, 1.0, 60)
    zero = np.zeros(1)
    z = ctl.initial_state(0.0, Measurement(zero, zero), Reference(zero, zero, zero))
    u_closed = []
    for k in range(60):
        meas = Measurement(q=np.array([-e[k]]), qd=np.array([-ed[k]]))
        ref = Reference(zero, zero, zero)
        u_closed.append(ctl.torque(0.0, meas, ref, z)[0])
        z = ctl.discrete_update(0.0, meas, ref, z, T)
    # literal recursion: v_k = a0 v_{k-1} + s_k + (1 - a0) u_{k-1}, u = sat(v), with
    # s_k = P_k - P_{k-1} + ki T e_{k-1}, and initial conditions of a zero integral
    P = kp * e + kv * ed
    v = P[0]
    u = [float(np.clip(v, -lim, lim))]
    for k in range(1, 60):
        s = P[k] - P[k - 1] + ki * T * e[k - 1]
        v = a0 * v + s + (1 - a0) * u[-1]
        u.append(float(np.clip(v, -lim, lim)))
    assert np.max(np.abs(np.array(u) - u_closed)) < 1e-10
    assert np.any(np.abs(u) >= lim)  # the signals do saturate


def test_printed_4_113_is_not_the_plain_law():
    """A₀ v = s (the translation's (4.113)) ≠ R v = s even when nothing saturates (a₀ = 0)."""
    rng = np.random.default_rng(1)
    e = rng.normal(size=40)
    P, T, ki = 3.0 * e, 0.01, 2.0
    plain = P + ki * T * np.concatenate([[0.0], np.cumsum(e)[:-1]])  # R v = s
    printed = np.concatenate([[P[0]], P[1:] - P[:-1] + ki * T * e[:-1]])  # A₀ = 1: v = s
    assert np.max(np.abs(plain - printed)) > 0.1


@pytest.mark.slow
def test_identical_to_plain_pid_without_saturation():
    aw = AntiWindupPID.create(2, KP, KV, KI, torque_limit=1e4, observer_pole=0.0)
    plain = ClassicalJointPID.create(2, KP, KV, KI)
    ra, rp = run(aw, [0.2, -0.1], 2.0), run(plain, [0.2, -0.1], 2.0)
    assert np.max(np.abs(ra.torque)) < 1e3  # far from the limit
    assert np.array_equal(ra.torque, rp.torque)
    assert np.array_equal(ra.state, rp.state)
    assert np.array_equal(ra.controller_state, rp.controller_state)


def test_without_anti_windup_equals_plain_saturated_pid():
    lim = 50.0
    no_aw = AntiWindupPID.create(2, KP, KV, KI, lim, anti_windup=False)
    plain = ClassicalJointPID.create(2, KP, KV, KI)
    ra = run(no_aw, [1.0, 0.5], 2.0)
    rp = run(plain, [1.0, 0.5], 2.0, Actuation(torque_limit=lim))
    assert np.array_equal(ra.torque, rp.torque)
    assert np.array_equal(ra.state, rp.state)


def settling_time(result, tol=0.02) -> float:
    bad = np.any(np.abs(result.error) > tol, axis=1)
    return float(result.t[np.nonzero(bad)[0][-1] + 1]) if bad.any() else 0.0


def test_anti_windup_overshoots_less_and_recovers_faster_under_saturation():
    lim = 50.0
    target = [1.0, 0.5]
    plain = run(ClassicalJointPID.create(2, KP, KV, KI), target, actuation=Actuation(lim))
    aw = run(AntiWindupPID.create(2, KP, KV, KI, lim), target, actuation=Actuation(lim))
    assert np.any(np.abs(aw.torque_commanded) >= lim)  # it does saturate
    over_plain = np.max(-plain.error[:, 0])  # overshoot past q_d on joint 1
    over_aw = np.max(-aw.error[:, 0])
    # measured: plain 0.714 rad, anti-windup 0.016 rad
    assert over_plain > 0.5
    assert over_aw < 0.1 * over_plain
    assert settling_time(aw) < settling_time(plain)


@pytest.mark.parametrize(
    "kwargs, word",
    [
        (dict(torque_limit=0.0), "torque_limit"),
        (dict(torque_limit=[1.0]), "torque_limit"),
        (dict(torque_limit=10.0, observer_pole=1.0), "observer_pole"),
    ],
)
def test_refuses_bad_input(kwargs, word):
    with pytest.raises(ValueError, match=word):
        AntiWindupPID.create(2, KP, KV, KI, **kwargs)


def test_is_discrete_only():
    ctl = AntiWindupPID.create(2, KP, KV, KI, 50.0)
    assert ctl.continuous is False
    with pytest.raises(ValueError, match="discrete"):
        simulate(RigidArm(ROBOT), ctl, step([0.1, 0.1]), 0.1, q0=np.zeros(2))
