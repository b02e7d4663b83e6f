"""The triple-step controller: the literal three parts equal the reduced form and CT-PID, and
the simulated error follows the analytic error dynamics (issue #6, 'How it must be proven')."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from armcontrol.control import ComputedTorquePID, Measurement
from armcontrol.control.triple_step import (
    AffineForm,
    RigidArmForm,
    TripleStep,
    analytic_error,
    error_poles,
    pid_gains,
)
from armcontrol.model import forward_dynamics
from armcontrol.model.arms import get
from armcontrol.model.arms.triple_step import (
    PAPER_FRICTION_LAW,
    triple_step_arm,
    triple_step_friction,
)
from armcontrol.sim import RigidArm, simulate
from armcontrol.trajectory import Reference, Sinusoid

ARM = triple_step_arm()


def _random_instant(seed, n=3):
    rng = np.random.default_rng(seed)
    meas = Measurement(q=rng.uniform(-2, 2, n), qd=rng.uniform(-2, 2, n))
    ref = Reference(q=rng.uniform(-2, 2, n), qd=rng.uniform(-2, 2, n), qdd=rng.uniform(-5, 5, n))
    return meas, ref, rng.uniform(-0.5, 0.5, n)


def test_gains_of_the_paper_give_the_pid_gains_and_poles_of_the_notes():
    assert pid_gains(5, 15, 38) == (576.0, 190.0, 53.0)
    np.testing.assert_allclose(
        error_poles(5, 15, 38), [-0.340458, -14.702854, -37.956688], atol=1e-5
    )


def test_rigid_form_A_is_zero_and_B_is_the_inverse_inertia():
    form = RigidArmForm(ARM, extra_friction=triple_step_friction)
    meas, _, _ = _random_instant(1)
    # the base class's finite-difference A of ẋ₁ = f₁ + g₁x₂ is zero for a rigid arm
    assert np.abs(AffineForm.A(form, meas.q, meas.qd)).max() < 1e-9
    M = np.linalg.inv(form.B(meas.q, meas.qd))
    # f₂ + g₂u is the forward dynamics of the arm with the paper's friction
    u = np.array([1.0, -2.0, 0.5])
    rate = form.f2(meas.q, meas.qd) + form.g2(meas.q, meas.qd) @ u
    expected = forward_dynamics(ARM, meas.q, meas.qd, u - triple_step_friction(meas.qd))
    np.testing.assert_allclose(rate, expected, rtol=1e-10, atol=1e-10)
    assert np.allclose(M, M.T)


@given(st.integers(0, 10_000))
def test_literal_three_parts_equal_the_reduced_form(seed):
    ctrl = TripleStep.create(RigidArmForm(ARM, extra_friction=triple_step_friction))
    meas, ref, chi = _random_instant(seed)
    parts = ctrl.parts(0.0, meas, ref, chi)
    reduced = ctrl.reduced_torque(0.0, meas, ref, chi)
    scale = np.abs(reduced).max() + 1.0
    assert np.abs(parts.total - reduced).max() < 1e-11 * scale
    np.testing.assert_allclose(ctrl.torque(0.0, meas, ref, chi), parts.total)


@pytest.mark.slow
@pytest.mark.parametrize("arm", ["puma560", "stanford", "scara"])
def test_equals_computed_torque_pid_on_any_rigid_arm(arm):
    """For a rigid arm the controller is CT with a PID loop 1+k0+k1k2, k0k2, k1+k2."""
    robot = get(arm)
    k0, k1, k2 = 2.0, 7.0, 11.0
    ts = TripleStep.create(RigidArmForm(robot), k0, k1, k2)
    kp, ki, kd = pid_gains(k0, k1, k2)
    ct = ComputedTorquePID.create(robot, kp=kp, kv=kd, ki=ki)
    for seed in range(5):
        meas, ref, chi = _random_instant(seed, robot.n)
        a = ts.torque(0.0, meas, ref, chi)
        b = ct.torque(0.0, meas, ref, chi)
        assert np.abs(a - b).max() < 1e-10 * (1.0 + np.abs(b).max())


def test_parts_are_the_paper_formulas_for_a_rigid_arm():
    """u_s = V_m q̇ + G + F (6), u_f = M q̈* (7)."""
    from armcontrol.model import coriolis, gravity, inertia

    ctrl = TripleStep.create(RigidArmForm(ARM, extra_friction=triple_step_friction))
    meas, ref, chi = _random_instant(3)
    parts = ctrl.parts(0.0, meas, ref, chi)
    q, qd = meas.q, meas.qd
    us = coriolis(ARM, q, qd) @ qd + gravity(ARM, q) + triple_step_friction(qd)
    np.testing.assert_allclose(parts.steady_state, us, rtol=1e-10, atol=1e-10)
    np.testing.assert_allclose(parts.feedforward, inertia(ARM, q) @ ref.qdd, rtol=1e-10, atol=1e-10)


def test_bad_gains_are_refused_naming_the_gain():
    with pytest.raises(ValueError, match="gain k1 = -1.0: must be > 0"):
        TripleStep.create(RigidArmForm(ARM), k1=-1.0)
    with pytest.raises(ValueError, match="gain k2 must be a number or 3 numbers"):
        TripleStep.create(RigidArmForm(ARM), k2=[1.0, 2.0])


@pytest.mark.slow
def test_simulated_error_matches_the_analytic_error_dynamics():
    """Exact model, continuous control: e(t) solves χ⃛ + 53χ̈ + 576χ̇ + 190χ = 0."""
    ctrl = TripleStep.create(RigidArmForm(ARM, extra_friction=triple_step_friction))
    plant = RigidArm(ARM, smooth_friction=PAPER_FRICTION_LAW)
    ref = Sinusoid.create([0.3, 0.4, 0.5], amplitude=0.2, period=4.0)
    q0 = np.array([0.35, 0.3, 0.6])
    res = simulate(plant, ctrl, ref, 3.0, q0=q0, output_interval=2e-3, substeps=4)
    r0 = ref(0.0)
    expected = analytic_error(res.t, 5, 15, 38, r0.q - q0, r0.qd)
    assert np.abs(res.error - expected).max() < 1e-7
    assert np.abs(res.error[0]).max() > 0.05  # the test starts off the reference


@pytest.mark.slow
def test_lyapunov_function_does_not_increase_along_the_exact_loop():
    ctrl = TripleStep.create(RigidArmForm(ARM))
    ref = Sinusoid.create([0.1, 0.4, 0.2], amplitude=0.3, period=3.0)
    res = simulate(RigidArm(ARM), ctrl, ref, 2.0, q0=[0.3, 0.2, 0.5], output_interval=2e-3)
    V = np.array(
        [
            ctrl.lyapunov(
                Measurement(q=res.q[k], qd=res.qd[k]),
                Reference(q=res.q_ref[k], qd=res.qd_ref[k], qdd=res.qdd_ref[k]),
                res.controller_state[k],
            )
            for k in range(len(res))
        ]
    )
    assert V[0] > 0.01 and np.all(np.diff(V) <= 1e-9 * V[0])


class _CoupledAffineSystem(AffineForm):
    """A 2-state affine system with A(x) ≠ 0 (g₁ depends on x₁), used as model and as plant."""

    n = 2
    G2 = np.array([[2.0, 0.3], [0.1, 1.5]])

    def f1(self, x1):
        return 0.3 * np.sin(x1)

    def g1(self, x1):
        return np.diag(1.0 + 0.5 * np.cos(x1) ** 2)

    def f2(self, x1, x2):
        return -x2 - np.sin(x1[::-1])

    def g2(self, x1, x2):
        return self.G2

    # the plant protocol of armcontrol.sim, x = [x₁, x₂]
    def state_size(self):
        return 4

    def initial_state(self, q0, qd0=None):
        return np.concatenate([q0, np.zeros(2) if qd0 is None else qd0])

    def joint_state(self, x):
        return x[:2], x[2:]

    def derivative(self, t, x, u):
        x1, x2 = x[:2], x[2:]
        return np.concatenate([self.output_rate(x1, x2), self.f2(x1, x2) + self.G2 @ u])


@pytest.mark.slow
def test_general_affine_form_with_nonzero_A_follows_the_error_dynamics():
    """Eqs. (6), (7), (16) on a system whose A(x) ≠ 0: the output error still obeys (20)–(22)."""
    system = _CoupledAffineSystem()
    x1, x2 = np.array([0.4, -0.2]), np.array([0.3, 0.1])
    assert np.abs(system.A(x1, x2)).max() > 0.05
    ctrl = TripleStep.create(system, 2.0, 6.0, 9.0)
    ref = Sinusoid.create([0.2, -0.1], amplitude=0.3, period=5.0)
    res = simulate(system, ctrl, ref, 3.0, q0=[0.5, 0.2], output_interval=2e-3, substeps=4)
    # ė₁(0) = ẏ*(0) − ẏ(0), with ẏ = f₁ + g₁x₂ (x₂(0) = 0)
    r0 = ref(0.0)
    y0 = np.array([0.5, 0.2])
    e0 = r0.q - y0
    ed0 = r0.qd - system.output_rate(y0, np.zeros(2))
    expected = analytic_error(res.t, 2.0, 6.0, 9.0, e0, ed0)
    assert np.abs(res.q_ref - res.q - expected).max() < 1e-6
    assert np.abs(e0).max() > 0.2


def test_rigid_form_terms_equal_the_generic_ones():
    form = RigidArmForm(ARM, extra_friction=triple_step_friction)
    meas, _, _ = _random_instant(11)
    fast = form.terms(meas.q, meas.qd)
    generic = AffineForm.terms(form, meas.q, meas.qd)
    for a, b in zip(fast, generic, strict=True):
        np.testing.assert_allclose(a, b, rtol=1e-10, atol=1e-10)
