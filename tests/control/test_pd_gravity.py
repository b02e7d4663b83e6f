"""PD plus gravity τ = K_v ė + K_p e + G(q) (book §4.4.5, Theorem 4.1; sign corrected).

Set point on the ex. 4.4-1 two-link arm: V = ½ q̇ᵀ M q̇ + ½ eᵀ K_p e (4.81) never increases,
its decrease equals ∫ q̇ᵀ K_v q̇ dt (4.84), and e → 0. The printed law (4.78)/(4.88),
τ = −K_v ė − K_p e + G, diverges from the same start. On a sinusoid (ex. 4.4-3) the error stays
bounded with mean ≈ 0 and shrinks as ω_n grows.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.integrate import trapezoid

from armcontrol.control import Controller, Measurement, PDGravity
from armcontrol.control.base import tracking_error
from armcontrol.model import gravity, inertia
from armcontrol.model.arms import get
from armcontrol.sim import RigidArm, SimulationError, simulate
from armcontrol.trajectory import Reference, Sinusoid

ROBOT = get("two_link", parameter_set="ex4.4-1")
SET_POINT = np.array([0.8, -0.6])
DT = 0.001
TIGHT = dict(method="DOP853", rtol=1e-11, atol=1e-11, output_interval=DT)


def set_point(t, order=0):
    return Reference(SET_POINT, np.zeros(2), np.zeros(2))


class PrintedPDGravity(Controller):
    """The translation's (4.88): τ = −K_v ė − K_p e + G(q) (positive feedback)."""

    def __init__(self, kp, kv):
        self.kp, self.kv = kp, kv

    def torque(self, t, measurement, reference, state):
        e, ed = tracking_error(measurement, reference)
        return -self.kv * ed - self.kp * e + gravity(ROBOT, measurement.q)


@pytest.mark.slow
def test_lyapunov_function_is_non_increasing_and_the_set_point_is_reached():
    ctl = PDGravity.create(ROBOT, 100.0, 20.0)
    r = simulate(RigidArm(ROBOT), ctl, set_point, 6.0, q0=np.zeros(2), **TIGHT)
    V = np.array([ctl.lyapunov(q, qd, SET_POINT) for q, qd in zip(r.q, r.qd, strict=True)])
    assert V[0] == pytest.approx(0.5 * 100.0 * SET_POINT @ SET_POINT)
    assert np.max(np.diff(V)) <= 1e-9 * V[0]
    # V(t) − V(0) = −∫ q̇ᵀ K_v q̇ dt (4.84, skew-symmetry of Ṁ − 2V_m)
    dissipation = np.array([qd @ ctl.kv @ qd for qd in r.qd])
    integral = np.concatenate([[0.0], np.cumsum(0.5 * (dissipation[1:] + dissipation[:-1]))])
    np.testing.assert_allclose(V - V[0], -integral * DT, atol=1e-4 * V[0])
    assert trapezoid(dissipation, r.t) == pytest.approx(V[0] - V[-1], rel=1e-4)
    assert np.max(np.abs(r.error[-1])) < 1e-4 and np.max(np.abs(r.qd[-1])) < 1e-3
    assert V[-1] < 1e-6 * V[0]


def test_printed_sign_diverges():
    """(4.88) as printed, same gains and start: the error leaves every bound."""
    try:
        r = simulate(
            RigidArm(ROBOT), PrintedPDGravity(100.0, 20.0), set_point, 3.0, q0=np.zeros(2),
            output_interval=0.005, state_bound=1e3,
        )  # fmt: skip
    except SimulationError as exc:
        r = exc.result
    assert r.info["status"].startswith("stopped")  # |state| passed the bound
    assert np.max(np.abs(r.state)) > 500.0
    assert np.max(np.abs(r.error)) > 10 * np.max(np.abs(SET_POINT))
    assert r.t[-1] < 0.5  # within half a second


@given(st.integers(0, 10_000))
def test_torque_is_pd_plus_the_model_gravity(seed):
    rng = np.random.default_rng(seed)
    q, qd, qr, qdr, qddr = rng.uniform(-2, 2, (5, 2))
    kp, kv = np.diag([120.0, 60.0]), np.diag([25.0, 10.0])
    tau = PDGravity.create(ROBOT, kp, kv).torque(
        0.0, Measurement(q, qd), Reference(qr, qdr, qddr), np.zeros(0)
    )
    np.testing.assert_allclose(tau, kv @ (qdr - qd) + kp @ (qr - q) + gravity(ROBOT, q))
    ctl = PDGravity.create(ROBOT, kp, kv)
    expected = 0.5 * qd @ inertia(ROBOT, q) @ qd + 0.5 * (qr - q) @ kp @ (qr - q)
    assert ctl.lyapunov(q, qd, qr) == pytest.approx(expected)


def test_tracking_error_is_bounded_with_zero_mean_and_shrinks_with_omega_n():
    """Ex. 4.4-3 (same sinusoid as ex. 4.4-1, period 2 s): over the second period the mean error
    is ≈ 0 (gravity, the DC part, is compensated) and max|e| falls as ω_n rises."""
    reference = Sinusoid.create([0.0, 0.0], amplitude=0.1, period=2.0)
    peaks = []
    for wn in (10.0, 20.0, 50.0):
        ctl = PDGravity.create(ROBOT, wn**2, 2 * wn)
        r = simulate(RigidArm(ROBOT), ctl, reference, 4.0, output_interval=0.005, substeps=5)
        last = r.t >= 2.0
        peak = np.max(np.abs(r.error[last]), axis=0)
        mean = np.mean(r.error[last], axis=0)
        assert np.all(np.abs(mean) < 0.1 * peak)
        peaks.append(peak)
    assert np.all(np.diff(np.array(peaks), axis=0) < 0)


def test_gains_must_be_positive_definite():
    with pytest.raises(ValueError, match="kp"):
        PDGravity.create(ROBOT, -100.0, 20.0)
    with pytest.raises(ValueError, match="kv"):
        PDGravity.create(ROBOT, 100.0, [[20.0, 1.0], [0.0, 20.0]])
