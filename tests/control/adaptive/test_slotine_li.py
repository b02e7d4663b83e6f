"""Slotine–Li (表 6.2) on ex. 6.3-1 and on the PUMA 560 with an unknown payload.

Proven: V = ½rᵀMr + ½θ̃ᵀΓ⁻¹θ̃ non-increasing along the continuous closed loop (fine RK4),
e → 0, θ̂ → θ* under the PE reference q_d = sin t (notes §4 item 12) and not under a
non-exciting set-point; the law contract; the digital update is forward Euler.
"""

import math

import numpy as np
import pytest
from adaptive_setup import MASSES, SINE, THETA_TRUE, TRUE
from scipy.integrate import cumulative_simpson

from armcontrol.control.adaptive.parametrisation import LinearParametrisation
from armcontrol.control.adaptive.slotine_li import SlotineLi, lyapunov_history
from armcontrol.control.base import Measurement
from armcontrol.model import arms, inertia
from armcontrol.sim import RigidArm, simulate
from armcontrol.trajectory import Sinusoid


def ex631():
    return SlotineLi.create(MASSES, 2.5, 10, 20, theta0=[0, 0])


@pytest.fixture(scope="module")
def run631():
    c = ex631()
    res = simulate(RigidArm(TRUE), c, SINE, 10.0, q0=[0, 0], qd0=[0, 0],
                   output_interval=1e-2, substeps=10)  # fmt: skip
    return c, res


@pytest.mark.book
def test_lyapunov_non_increasing_and_value_at_zero(run631):
    c, res = run631
    V = lyapunov_history(c, TRUE, res)
    assert V[0] == pytest.approx(10.898, abs=1e-3)  # notes §2 ex. 6.3-1 (computed there)
    assert np.diff(V).max() <= 1e-9 * V[0]
    assert V[-1] < 1e-6


@pytest.mark.book
def test_error_to_zero_and_estimates_to_true_masses(run631):
    _, res = run631
    assert np.abs(res.error[res.t >= 5]).max() < 1e-4
    assert res.controller_state[-1] == pytest.approx(THETA_TRUE, abs=1e-4)


def test_lyapunov_derivative_is_minus_rT_kv_r(run631):
    c, res = run631
    V = lyapunov_history(c, TRUE, res)
    r = (res.qd_ref - res.qd) + (res.q_ref - res.q) @ c.lam.T
    rate = -np.einsum("ki,ij,kj->k", r, c.kv, r)
    integral = cumulative_simpson(rate, x=res.t, initial=0.0)
    assert np.abs(V - V[0] - integral).max() < 1e-3 * V[0]  # V(t) − V(0) = −∫ rᵀK_v r


def test_non_exciting_set_point_leaves_estimates_away_from_truth():
    """q_d = (π/2, 0) constant: at that posture gravity and Y(q_d) vanish, nothing excites θ."""
    c = ex631()
    ref = Sinusoid.create([math.pi / 2, 0.0], 0.0, 1.0)
    res = simulate(RigidArm(TRUE), c, ref, 6.0, q0=[0, 0], qd0=[0, 0],
                   output_interval=1e-2, substeps=10)  # fmt: skip
    assert np.abs(res.error[res.t >= 5]).max() < 1e-4
    theta = res.controller_state
    assert np.linalg.norm(theta[-1] - THETA_TRUE) > 1.0
    assert np.abs(theta[-1] - theta[-100]).max() < 1e-3  # frozen at a wrong value


def test_puma_unknown_payload_converges():
    puma = arms.get("puma560")
    plant = puma.with_payload(2.0)
    par = LinearParametrisation.payload(puma)
    kv = 10 * np.diag(inertia(puma, np.zeros(6)))
    c = SlotineLi.create(par, 2.0, kv, 5.0, theta0=[0.0])
    res = simulate(RigidArm(plant), c, Sinusoid.create(np.zeros(6), 0.3, 2.0), 4.0,
                   output_interval=1e-2, substeps=5)  # fmt: skip
    V = lyapunov_history(c, plant, res)
    assert np.diff(V).max() <= 1e-9 * V[0]
    assert np.abs(res.error[res.t >= 3]).max() < 5e-3 < np.abs(res.error).max()
    assert res.controller_state[-1, 0] == pytest.approx(2.0, abs=5e-3)


def test_law_contract():
    """The law is one kernel; a subclass that overrides a Python method of the law runs that
    method instead (no compiled law)."""
    from armcontrol.control.adaptive.slotine_li import slotine_li_law

    c = ex631()
    law = c.compiled()
    assert law.kernel is slotine_li_law and law.update == "rate" and law.state_size == 2

    class Changed(SlotineLi):
        def torque(self, t, measurement, reference, state):
            return super().torque(t, measurement, reference, state)

    assert Changed(c.parametrisation, c.lam, c.kv, c.gamma, c.theta0).compiled() is None


def test_defaults_and_errors():
    c = SlotineLi.create(MASSES, 1, 1, 1)
    assert c.theta0 == pytest.approx([0.85, 2.2])
    assert c.state_size() == 2 and c.state_names() == ["m_1_hat", "m_2_hat"]
    with pytest.raises(ValueError, match="theta0"):
        SlotineLi.create(MASSES, 1, 1, 1, theta0=[1, 2, 3])
    with pytest.raises(ValueError, match="gamma"):
        SlotineLi.create(MASSES, 1, 1, -1)


def test_torque_and_digital_update_are_the_table_law():
    c = ex631()
    rng = np.random.default_rng(5)
    q, qd = rng.normal(size=(2, 2))
    meas, ref, theta = Measurement(q=q, qd=qd), SINE(0.7), np.array([0.5, 1.5])
    e, ed = ref.q - q, ref.qd - qd
    r = ed + 2.5 * e
    Y, _ = MASSES.regressor(q, qd, ref.qd + 2.5 * e, ref.qdd + 2.5 * ed)
    assert c.torque(0.7, meas, ref, theta) == pytest.approx(Y @ theta + 10 * r)
    nxt = c.discrete_update(0.7, meas, ref, theta, 1e-3)
    assert nxt == pytest.approx(theta + 1e-3 * 20 * Y.T @ r)


@pytest.mark.slow
def test_compiled_loop_runs_the_same_law():
    """The digital Python loop (forward-Euler θ̂ update) and the compiled loop agree."""
    c = ex631()
    kw = dict(q0=[0, 0], qd0=[0, 0], period=2e-3, substeps=2)
    python = simulate(RigidArm(TRUE), c, SINE, 1.0, compiled=False, **kw)
    compiled = simulate(RigidArm(TRUE), c, SINE, 1.0, compiled=True, **kw)
    assert np.abs(python.q - compiled.q).max() < 1e-10
    assert np.abs(python.controller_state - compiled.controller_state).max() < 1e-9
