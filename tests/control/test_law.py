"""The law contract (armcontrol.control.law): a user's kernel runs compiled, equals the same law
written as a Python Controller, and what does not fit the contract is refused clearly."""

from __future__ import annotations

import numpy as np
import pytest
from numba import njit

from armcontrol.control import Controller, LawController, LawError, pack
from armcontrol.control.base import Measurement, tracking_error
from armcontrol.control.law import Law
from armcontrol.model import gravity
from armcontrol.model.arms import get
from armcontrol.model.kernels import gravity_torque
from armcontrol.sim import Actuation, RigidArm, Sensors, SimulationError, simulate
from armcontrol.trajectory import Reference, Sinusoid

ARM = get("two_link")
REF = Sinusoid.create([0.4, 0.9], amplitude=0.3, period=2.0)


@njit(cache=True)
def pd_gravity_kernel(t, period, measured, reference, state, params, work):
    """τ = k_p e + k_v ė + G(q): the README's example."""
    n = measured.q.shape[0]
    kp, kv = params[0], params[1]
    chain = params[2:].reshape((n + 1, -1))
    tau = np.empty(n)
    gravity_torque(chain, measured.q, tau)
    for i in range(n):
        tau[i] += kp * (reference[0, i] - measured.q[i]) + kv * (reference[1, i] - measured.qd[i])
    return tau, state


class PythonPDGravity(Controller):
    """The same law in plain Python."""

    def __init__(self, robot, kp, kv):
        self.robot, self.kp, self.kv = robot, kp, kv

    def torque(self, t, measurement: Measurement, reference: Reference, state):
        e, ed = tracking_error(measurement, reference)
        return self.kp * e + self.kv * ed + gravity(self.robot, measurement.q)


def user_law():
    return LawController.create(pd_gravity_kernel, pack(400.0, 40.0, ARM.kin.chain), n=ARM.n)


@pytest.mark.slow
def test_a_users_kernel_runs_compiled_and_equals_the_python_controller():
    kw = dict(
        period=1e-3, q0=[0.5, 0.8], sensors=Sensors(resolution=1e-6, position_noise=1e-6, seed=2),
        actuation=Actuation(delay=1, torque_limit=300.0),
    )  # fmt: skip
    plant = RigidArm(ARM.with_payload(0.5))
    a = simulate(plant, user_law(), REF, 1.0, **kw)
    b = simulate(plant, PythonPDGravity(ARM, 400.0, 40.0), REF, 1.0, **kw)
    assert (a.info["loop"], b.info["loop"]) == ("compiled", "python")
    np.testing.assert_allclose(a.q, b.q, rtol=0, atol=1e-12)
    np.testing.assert_allclose(a.torque, b.torque, rtol=0, atol=1e-10)
    assert np.abs(a.error[-200:]).max() < np.abs(a.error[:5]).max()  # it controls


@pytest.mark.slow
def test_the_kernel_is_the_python_method_too():
    ctl = user_law()
    m = Measurement(q=np.array([0.3, 0.1]), qd=np.array([0.2, -0.4]))
    r = REF(0.4)
    expected = PythonPDGravity(ARM, 400.0, 40.0).torque(0.4, m, r, np.zeros(0))
    np.testing.assert_allclose(ctl.torque(0.4, m, r, np.zeros(0)), expected, rtol=1e-13)


@njit(cache=True)
def five_arguments(t, measured, reference, state, params):
    return np.zeros(2), state


@njit(cache=True)
def short_torque(t, period, measured, reference, state, params, work):
    return np.zeros(1), state


@njit(cache=True)
def long_state(t, period, measured, reference, state, params, work):
    return np.zeros(2), np.zeros(3)


def test_a_kernel_with_the_wrong_signature_is_refused_naming_the_contract():
    ctl = LawController.create(five_arguments, n=2)
    with pytest.raises(LawError, match=r"law five_arguments does not fit the law signature"):
        simulate(RigidArm(ARM), ctl, REF, 0.01, period=1e-3)
    with pytest.raises(LawError, match="does not fit the law signature"):
        ctl.torque(0.0, Measurement(q=np.zeros(2), qd=np.zeros(2)), REF(0.0), np.zeros(0))


@pytest.mark.slow
def test_a_returned_array_of_the_wrong_length_is_refused_naming_the_output():
    m = Measurement(q=np.zeros(2), qd=np.zeros(2))
    bad = LawController.create(short_torque, n=2)
    with pytest.raises(LawError, match=r"law short_torque returned a torque of shape \(1,\); "
                       r"the arm has 2 joints"):  # fmt: skip
        bad.torque(0.0, m, REF(0.0), np.zeros(0))
    with pytest.raises(LawError, match=r"law short_torque returned a torque of the wrong length"):
        simulate(RigidArm(ARM), bad, REF, 0.01, period=1e-3)
    stateful = LawController.create(long_state, n=2, state_size=2)
    with pytest.raises(LawError, match="returned a state output of shape"):
        stateful.state_rate(0.0, m, REF(0.0), np.zeros(2))
    with pytest.raises(LawError, match="state output of the wrong length"):
        simulate(RigidArm(ARM), stateful, REF, 0.01, period=1e-3)
    with pytest.raises(LawError, match="wrong length"):
        simulate(RigidArm(ARM), stateful, REF, 0.01)  # continuous time


def test_what_a_law_is_refused_for():
    with pytest.raises(LawError, match="kernel must be a numba function"):
        Law(lambda *a: None, np.zeros(0))
    with pytest.raises(LawError, match="update must be one of"):
        Law(pd_gravity_kernel, np.zeros(0), update="sometimes")
    with pytest.raises(LawError, match='needs update="rate" or "next"'):
        Law(pd_gravity_kernel, np.zeros(0), state_size=2)
    with pytest.raises(LawError, match="work_size must be a whole number >= 0"):
        Law(pd_gravity_kernel, np.zeros(0), work_size=-1)
    with pytest.raises(ValueError, match="state0 must be 2 finite numbers"):
        LawController.create(long_state, n=2, state_size=2, state0=[1.0])
    with pytest.raises(ValueError, match="n must be a positive whole number"):
        LawController.create(long_state, n=0)


@njit(cache=True)
def integral_of_error(t, period, measured, reference, state, params, work):
    """τ = k_i ∫e (a pure integral law), ż = e."""
    n = measured.q.shape[0]
    tau = np.empty(n)
    rate = np.empty(n)
    for i in range(n):
        tau[i] = params[0] * state[i]
        rate[i] = reference[0, i] - measured.q[i]
    return tau, rate


def test_a_stateful_user_law_integrates_its_state_in_both_modes():
    ctl = LawController.create(integral_of_error, pack(5.0), n=2, state_size=2,
                               state_names=("chi1", "chi2"))  # fmt: skip
    plant = RigidArm(ARM.with_payload(0.0))
    a = simulate(plant, ctl, REF, 0.2, period=1e-3, q0=[0.5, 0.8])
    b = simulate(plant, ctl, REF, 0.2, period=1e-3, q0=[0.5, 0.8], compiled=False)
    np.testing.assert_allclose(a.controller_state, b.controller_state, rtol=0, atol=1e-13)
    # z_{k+1} = z_k + T e_k (forward Euler on the rate)
    np.testing.assert_allclose(
        np.diff(a.controller_state, axis=0), 1e-3 * a.error[:-1], rtol=0, atol=1e-15
    )
    assert a.state_names == ["chi1", "chi2"]
    c = simulate(plant, ctl, REF, 0.2, output_interval=1e-3, q0=[0.5, 0.8])
    assert c.info["loop"] == "compiled" and np.abs(c.controller_state[-1]).max() > 1e-3


def test_a_diverging_user_law_keeps_its_partial_result():
    ctl = LawController.create(pd_gravity_kernel, pack(-400.0, 0.0, ARM.kin.chain), n=2)
    with pytest.raises(SimulationError) as info:
        simulate(RigidArm(ARM), ctl, REF, 5.0, period=1e-3, state_bound=20.0)
    assert info.value.result.info["loop"] == "compiled"
    assert 1 < len(info.value.result) < 5001
