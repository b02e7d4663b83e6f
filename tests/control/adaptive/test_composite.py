"""Composite adaptive control (table 6.4), consistent form (notes §5 items 45–46).

Proven here on the single link, the two-link arm (θ = link masses) and a random 3-joint arm:
V = ½rᵀMr + ½θ̃ᵀP⁻¹θ̃ is non-increasing and V̇ = −rᵀK_vr − ½θ̃ᵀW_fᵀW_fθ̃ (6.163) (item 17);
the in-loop filter gives τ_f − w_f0 = W_fθ* exactly; P⁻¹(t) = P⁻¹(0) + ∫W_fᵀW_f. The printed
law (constant Γ on the tracking term) has no such V: its V rises.
"""

import numpy as np
import pytest
from scipy.integrate import cumulative_simpson, cumulative_trapezoid

from armcontrol.control.adaptive.composite import CompositeAdaptive
from armcontrol.control.adaptive.parametrisation import LinearParametrisation
from armcontrol.control.base import Measurement
from armcontrol.examples import chapter6_single_link as setup
from armcontrol.model.arms.two_link import two_link_planar
from armcontrol.sim import RigidArm, simulate
from armcontrol.trajectory import Sinusoid
from armcontrol.trajectory.reference import Reference

from arms_for_tests import random_arm

pytestmark = pytest.mark.slow


def _run(robot, par, ctrl, ref, duration, dt=2e-3):
    n = robot.n
    return simulate(RigidArm(robot), ctrl, ref, duration, q0=np.zeros(n), qd0=np.zeros(n),
                    output_interval=dt, substeps=2)  # fmt: skip


def _history(ctrl, res, theta):
    V, vdot, resid, grams, Pinv = [], [], [], [], []
    for k in range(res.t.size):
        meas = Measurement(q=res.q[k], qd=res.qd[k])
        ref = Reference(q=res.q_ref[k], qd=res.qd_ref[k], qdd=res.qdd_ref[k])
        z = res.controller_state[k]
        V.append(ctrl.lyapunov(meas, ref, z, theta))
        th, P, filt = ctrl.split(z)
        W, w0, tf = ctrl.filter.outputs(filt, meas.q, meas.qd)
        r = (ref.qd - meas.qd) + ctrl.lam @ (ref.q - meas.q)
        err = theta - th
        vdot.append(-r @ ctrl.kv @ r - 0.5 * err @ W.T @ W @ err)
        resid.append(np.abs(tf - w0 - W @ theta).max())
        grams.append(W.T @ W)
        Pinv.append(np.linalg.inv(P))
    info = np.linalg.inv(ctrl.estimator.P0) + cumulative_trapezoid(
        np.array(grams), res.t, axis=0, initial=0.0
    )
    return np.array(V), np.array(vdot), max(resid), info, np.array(Pinv)


CASES = {
    "single link": (
        setup.arm(),
        lambda r: setup.mass_and_viscous(r),
        setup.references()["sin t + cos 3t"],
        2.0,
    ),
    "two-link": (
        two_link_planar("ex6.2-1"),
        lambda r: LinearParametrisation.link_masses(r),
        Sinusoid.create([0.0, 0.0], amplitude=1.0, period=2 * np.pi),
        1.5,
    ),
    "random 3-joint": (
        random_arm(11, n=3, joints="RRR"),
        lambda r: LinearParametrisation.link_masses(r),
        Sinusoid.create(np.zeros(3), amplitude=0.4, period=3.0),
        1.0,
    ),
}


@pytest.fixture(scope="module", params=list(CASES))
def case(request):
    robot, make, ref, duration = CASES[request.param]
    par = make(robot)
    ctrl = CompositeAdaptive.create(par, 5.0, 10.0, bandwidth=2.0, P0=5.0)
    res = _run(robot, par, ctrl, ref, duration)
    theta = par.theta_of(robot)
    return ctrl, res, theta, _history(ctrl, res, theta)


def test_lyapunov_function_is_non_increasing(case):
    ctrl, res, theta, (V, vdot, *_) = case
    assert V[0] > 1e-3
    assert np.max(np.diff(V)) <= 1e-9 * V[0]
    assert V[-1] < 0.5 * V[0]


def test_lyapunov_derivative_is_6_163(case):
    """V̇ = −rᵀK_vr − ½θ̃ᵀW_fᵀW_fθ̃: the integral of the right side reproduces V(t) − V(0)."""
    ctrl, res, theta, (V, vdot, *_) = case
    predicted = V[0] + cumulative_simpson(vdot, x=res.t, initial=0.0)
    assert np.abs(predicted - V).max() < 1e-4 * V[0]


def test_in_loop_filter_is_exact(case):
    ctrl, res, theta, (_, _, resid, _, _) = case
    assert resid < 1e-8


def test_information_matrix_is_the_integral(case):
    ctrl, res, theta, (*_, info, Pinv) = case
    assert np.abs(Pinv - info).max() < 1e-4 * np.abs(info).max()


def test_printed_form_has_no_lyapunov_function():
    """With Γ on the tracking term (table 6.4 as printed) V of (6.159) rises at some step."""
    robot = setup.arm()
    par = setup.mass_and_viscous(robot)
    ref = setup.references()["1 - exp(-2t)"]
    ctrl = CompositeAdaptive.create(par, 5.0, 10.0, P0=10.0, form="printed", gamma=10.0)
    res = _run(robot, par, ctrl, ref, 1.5)
    V, *_ = _history(ctrl, res, setup.TRUE_THETA)
    assert np.max(np.diff(V)) > 1e-6 * V[0]
    assert np.abs(res.error[-1]).max() < 0.05  # it still tracks


def test_digital_mode_with_covariance_reset():
    robot = setup.arm()
    par = setup.mass_and_viscous(robot)
    ctrl = CompositeAdaptive.create(par, 5.0, 10.0, P0=10.0, reset_below=0.5)
    res = simulate(RigidArm(robot), ctrl, setup.references()["sin t + cos 3t"], 2.0,
                   q0=[0.0], qd0=[0.0], period=1e-3, compiled=False)  # fmt: skip
    P = res.controller_state[:, 2:6].reshape(-1, 2, 2)
    assert np.linalg.eigvalsh(P).min() >= 0.5 - 0.05  # reset keeps P from collapsing
    assert np.abs(res.error[res.t > 1.5]).max() < 0.1


def test_layout_and_validation():
    par = setup.mass_and_viscous(setup.arm())
    ctrl = CompositeAdaptive.create(par, 5.0, 10.0, P0=[10.0, 5.0], theta0=[0.5, 0.2])
    assert ctrl.state_size() == 2 + 4 + ctrl.filter.size == len(ctrl.state_names())
    z = ctrl.initial_state(0.0, Measurement(q=np.zeros(1), qd=np.zeros(1)), None)
    theta, P, _ = ctrl.split(z)
    np.testing.assert_allclose(theta, [0.5, 0.2])
    np.testing.assert_allclose(P, np.diag([10.0, 5.0]))
    with pytest.raises(ValueError, match="gamma"):
        CompositeAdaptive.create(par, 5.0, 10.0, form="printed")
    with pytest.raises(ValueError, match="gamma is used"):
        CompositeAdaptive.create(par, 5.0, 10.0, gamma=1.0)
    with pytest.raises(ValueError, match="form"):
        CompositeAdaptive.create(par, 5.0, 10.0, form="literal")
    with pytest.raises(ValueError, match="kv"):
        CompositeAdaptive.create(par, 5.0, -1.0)
    with pytest.raises(ValueError, match="theta0"):
        CompositeAdaptive.create(par, 5.0, 10.0, theta0=[1.0])
    with pytest.raises(ValueError, match="P0"):
        CompositeAdaptive.create(par, 5.0, 10.0, P0=-1.0)
