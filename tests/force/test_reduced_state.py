"""Reduced-state position/force control under holonomic constraints (§9.5, table 9.5.1): the
constrained plant keeps ψ = 0, the reduction (9.112)–(9.115), the controller's position and
force errors, and the force loop's sampled-data limit K_f < (1 + e^{−ω_cT})/(1 − e^{−ω_cT})."""

from __future__ import annotations

import math

import numpy as np
import pytest

from armcontrol.control.force import ellipse, plane
from armcontrol.control.force.reduced_state import HolonomicConstraint, ReducedStatePositionForce
from armcontrol.model.arms import get
from armcontrol.sim import simulate
from armcontrol.sim.force_sensor import ForceSensor
from armcontrol.sim.plants.constrained_arm import ConstrainedArm
from armcontrol.trajectory import Sinusoid

pytestmark = pytest.mark.book

CARTESIAN = get("cartesian_pp")
ELLIPSE = ellipse((0.0, 0.0), (1.0, 2.0))


def on_ellipse(x: float) -> np.ndarray:
    return np.array([2.0 * math.sqrt(1.0 - x * x), x])


def test_the_reduction_sigma_is_the_null_space_and_sigma_dot_its_rate():
    """AΣ = 0 (9.112), q̇ = Σẋ (9.114) and Σ̇ẋ by differentiating Σ(x(t))ẋ along a motion on
    the ellipse (a finite difference)."""
    con = HolonomicConstraint.create(ELLIPSE, free_joints=(1,), n=2)
    for x, xd in ((0.3, 0.7), (-0.6, -0.2), (0.0, 1.0)):
        q = on_ellipse(x)
        ev0 = con.evaluate(CARTESIAN, q)
        qd = ev0["Sigma"][:, 0] * xd
        ev = con.evaluate(CARTESIAN, q, qd)
        assert np.abs(ev["A"] @ ev["Sigma"]).max() < 1e-14
        assert abs(ev["psi"][0]) < 1e-14
        h = 1e-6
        s_plus = con.evaluate(CARTESIAN, on_ellipse(x + h * xd))["Sigma"][:, 0]
        s_minus = con.evaluate(CARTESIAN, on_ellipse(x - h * xd))["Sigma"][:, 0]
        np.testing.assert_allclose(ev["sigma_dot_xdot"], (s_plus - s_minus) / (2 * h) * xd,
                                   atol=1e-7)  # fmt: skip


def test_the_plant_refuses_a_start_off_the_constraint_and_a_sensor_without_dynamics():
    with pytest.raises(ValueError, match="not on the constraint"):
        ConstrainedArm(CARTESIAN, ELLIPSE).initial_state([1.0, 0.0])
    with pytest.raises(ValueError, match="bandwidth"):
        ConstrainedArm(CARTESIAN, ELLIPSE, sensor=ForceSensor())
    with pytest.raises(ValueError, match="fewer than n"):
        ConstrainedArm(CARTESIAN, (ELLIPSE, plane((0, 1, 0), (1, 1, 0))))
    x0 = ConstrainedArm(CARTESIAN, ELLIPSE).initial_state(on_ellipse(0.2), [1.0, 1.0])
    A = HolonomicConstraint.create(ELLIPSE, (1,), 2).evaluate(CARTESIAN, x0[:2])["A"]
    assert abs((A @ x0[2:4])[0]) < 1e-14  # q̇(0) projected onto Aq̇ = 0 (9.110)


def run(kf, *, period=None, bandwidth=200.0, duration=2.0, stabilisation=(0.0, 0.0)):
    plant = ConstrainedArm(CARTESIAN, ELLIPSE, sensor=ForceSensor(bandwidth=bandwidth),
                           stabilisation=stabilisation)  # fmt: skip
    con = HolonomicConstraint.create(ELLIPSE, free_joints=(1,), n=2)
    law = ReducedStatePositionForce.create(CARTESIAN, con, 25.0, 10.0, kf)
    ref = Sinusoid.create([0.0, 3.0], [0.3, 0.0], 2.0)
    kw = dict(period=period) if period else dict(output_interval=1e-3, substeps=4)
    return plant, simulate(plant, law, ref, duration, q0=on_ellipse(0.1), **kw)


@pytest.mark.slow
def test_the_constraint_holds_to_the_integrators_tolerance_and_the_errors_decay():
    plant, res = run(0.5, duration=3.0)
    psi = np.array([plant.constraint(x[:2])["psi"][0] for x in res.state])
    assert np.abs(psi).max() < 1e-11  # RK4 at 0.25 ms, no stabilisation: its own error
    late = res.t >= 2.0
    # (9.123): ë + K_v ė + K_p e = 0 exactly (critically damped, ω = 5) from e(0) = x_d(0) − x(0),
    # ė(0) = ẋ_d(0): e(t) = (e₀ + (ė₀ + ωe₀)t)e^{−ωt}
    e = res.q_ref[:, 0] - res.q[:, 1]
    e0, ed0, w = -0.1, 0.3 * math.pi, 5.0
    np.testing.assert_allclose(e, (e0 + (ed0 + w * e0) * res.t) * np.exp(-w * res.t), atol=1e-8)
    lam = np.array([plant.multipliers(res.state[k], res.torque[k])[0] for k in range(len(res))])
    assert np.abs(3.0 - lam[late]).max() < 1e-6  # (9.126)
    _, stab = run(0.5, duration=3.0, stabilisation=(20.0, 20.0))
    psi_s = np.array([plant.constraint(x[:2])["psi"][0] for x in stab.state])
    assert np.abs(psi_s).max() < 1e-11


def test_in_continuous_time_the_measured_force_error_decays_at_omega_1_plus_kf():
    """The algebraic (I + K_f)e_λ = 0 (9.125) holds with λ measured at the same instant; through
    a first-order sensor, ė_s = −ω_c(1 + K_f)e_s, so e_s(t) = e_s(0)e^{−ω_c(1 + K_f)t}."""
    kf, fc = 0.5, 50.0
    plant, res = run(kf, bandwidth=fc, duration=0.05)
    e_s = 3.0 - res.state[:, 4]  # the sensor starts at 0
    rate = 2 * math.pi * fc * (1 + kf)
    np.testing.assert_allclose(e_s, 3.0 * np.exp(-rate * res.t), atol=2e-3)


@pytest.mark.parametrize("kf, stable", [(0.5, True), (1.5, True), (2.2, False)])
def test_sampled_the_force_loop_needs_kf_below_its_limit(kf, stable):
    """e_{k+1} = r e_k, r = e^{−ω_cT} − (1 − e^{−ω_cT})K_f: for ω_c = 2π·200, T = 1 ms the limit
    is K_f < (1 + e^{−ω_cT})/(1 − e^{−ω_cT}) = 1.80."""
    from armcontrol.sim import SimulationError

    a = math.exp(-2 * math.pi * 200.0 * 1e-3)
    assert (kf < (1 + a) / (1 - a)) == stable
    try:
        _, res = run(kf, period=1e-3, duration=0.5)
        finished = True
    except SimulationError as exc:
        res, finished = exc.result, False
    e_s = 3.0 - res.state[:, 4]
    if stable:
        assert finished
        r = a - (1 - a) * kf
        # the first samples, while the error is far above the O(T) drift of λ within a period
        np.testing.assert_allclose(e_s[1:3] / e_s[0:2], r, atol=0.01)
        assert abs(e_s[-1]) < 1e-2
    else:
        assert not finished or abs(e_s[-1]) > 1e3
