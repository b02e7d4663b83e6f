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


@njit(cache=True)
def summed_error_in_place(t, period, measured, reference, state, params, work):
    """τ = k_i z, z_{k+1} = z_k + T e_k, advanced in place (``in_place``): the integral law's
    forward-Euler run written as an in-place "next" law."""
    n = measured.q.shape[0]
    tau = work[:n]
    for i in range(n):
        tau[i] = params[0] * state[i]
        state[i] += period * (reference[0, i] - measured.q[i])
    return tau, state


def test_a_law_logs_the_state_entries_it_declares_in_every_loop():
    """``logged_state`` = 1 of a 2-entry state: every loop logs one column, the first entry of
    the full log (the same run), named by ``state_names``."""
    plant = RigidArm(ARM.with_payload(0.0))
    full = LawController.create(integral_of_error, pack(5.0), n=2, state_size=2)
    one = LawController.create(integral_of_error, pack(5.0), n=2, state_size=2, logged_state=1,
                               state_names=("chi1",))  # fmt: skip
    for kw in (dict(period=1e-3), dict(output_interval=1e-3)):
        for compiled in (True, False):
            a = simulate(plant, full, REF, 0.2, q0=[0.5, 0.8], compiled=compiled, **kw)
            b = simulate(plant, one, REF, 0.2, q0=[0.5, 0.8], compiled=compiled, **kw)
            assert a.controller_state.shape == (201, 2), (kw, compiled)
            assert b.controller_state.shape == (201, 1) and b.state_names == ["chi1"]
            np.testing.assert_array_equal(b.controller_state[:, 0], a.controller_state[:, 0])
            np.testing.assert_array_equal(b.q, a.q)
    assert LawController.create(integral_of_error, n=2, state_size=2, logged_state=0) \
        .state_names() == []  # fmt: skip


def test_an_in_place_law_is_the_same_run_as_its_next_form_in_both_loops():
    """The integral law advanced in place gives the forward-Euler run of its rate form, in the
    compiled and the Python loop, logging z_k (before the call advances it); its Python method
    leaves its argument alone."""
    plant = RigidArm(ARM.with_payload(0.0))
    rate = LawController.create(integral_of_error, pack(5.0), n=2, state_size=2)
    inplace = LawController.create(summed_error_in_place, pack(5.0), n=2, state_size=2,
                                   update="next", work_size=2, in_place=True)  # fmt: skip
    a = simulate(plant, rate, REF, 0.3, period=1e-3, q0=[0.5, 0.8])
    for compiled in (True, False):
        b = simulate(plant, inplace, REF, 0.3, period=1e-3, q0=[0.5, 0.8], compiled=compiled)
        assert b.info["loop"] == ("compiled" if compiled else "python")
        np.testing.assert_allclose(b.controller_state, a.controller_state, rtol=0, atol=1e-15)
        np.testing.assert_allclose(b.q, a.q, rtol=0, atol=1e-14)
    z = np.array([0.1, 0.2])
    m, r = Measurement(q=np.zeros(2), qd=np.zeros(2)), REF(0.0)
    nxt = inplace.discrete_update(0.0, m, r, z, 1e-3)
    np.testing.assert_array_equal(z, [0.1, 0.2])
    np.testing.assert_allclose(nxt, z + 1e-3 * r.q, rtol=0, atol=1e-15)
    with pytest.raises(ValueError, match="discrete by nature"):
        simulate(plant, inplace, REF, 0.1, q0=[0.5, 0.8])


def test_what_logged_state_and_in_place_are_refused_for():
    with pytest.raises(LawError, match=r"logged_state must be a whole number in \[0, state_size"):
        Law(integral_of_error, np.zeros(1), state_size=2, update="rate", logged_state=3)
    with pytest.raises(LawError, match="logged_state must be"):
        Law(integral_of_error, np.zeros(1), state_size=2, update="rate", logged_state=-1)
    for kw in (dict(update="rate"), dict(update="next", continuous=True),
               dict(update="next", needs_acceleration=True)):  # fmt: skip
        with pytest.raises(LawError, match='in_place=True needs update="next"'):
            Law(summed_error_in_place, np.zeros(1), state_size=2, in_place=True, **kw)
    with pytest.raises(ValueError, match="state_names must name the 1 logged state entries"):
        LawController.create(integral_of_error, n=2, state_size=2, logged_state=1,
                             state_names=("a", "b"))  # fmt: skip
