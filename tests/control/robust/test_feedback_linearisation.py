"""Static robust feedback linearisation (thms 5.2-1, 5.2-2) and its gain-design helpers."""

import math

import numpy as np
import pytest
from scipy import signal
from scipy.integrate import trapezoid
from scipy.linalg import expm

from armcontrol.control.robust.feedback_linearisation import (
    RobustFeedbackLinearisation,
    best_scalar_inertia,
    critically_damped_l1_gains,
    inertia_eigenvalue_range,
    inertia_uncertainty,
    input_output_design_holds,
    inverse_inertia_bounds,
    joint_grid,
    lyapunov_design_holds,
    perturbation,
    perturbation_bounds,
)
from armcontrol.model import forward_dynamics, inertia
from armcontrol.model.arms.two_link import two_link_planar
from armcontrol.sim import RigidArm, simulate
from armcontrol.trajectory import Sinusoid

SQ2 = math.sqrt(2.0)


@pytest.fixture(scope="module")
def arm():
    return two_link_planar("ex5.2-1")


@pytest.fixture(scope="module")
def grid(arm):
    return joint_grid(arm, 37, [[-math.pi, math.pi]] * 2)


def test_inertia_eigenvalues_of_the_chapter5_arm(arm, grid):
    """Notes §4 item 6: eig M(q) ∈ [3 − 2√2, 3 + 2√2]; so is eig M⁻¹ (product 1 at q2 = 0)."""
    lo, hi = inertia_eigenvalue_range(arm, grid)
    assert (lo, hi) == pytest.approx((3 - 2 * SQ2, 3 + 2 * SQ2), rel=1e-12)
    mu1, mu2 = inverse_inertia_bounds(arm, grid)
    assert (mu1, mu2) == pytest.approx((3 - 2 * SQ2, 3 + 2 * SQ2), rel=1e-12)
    # the printed (5.39) μ1 = 0.5, μ2 = 3.5 are not bounds: M⁻¹ has eigenvalues outside
    assert mu1 < 0.5 and mu2 > 3.5


def test_best_scalar_inertia_minimises_the_uncertainty(arm, grid):
    """a = (μ2 − μ1)/(μ2 + μ1) = min_c sup_q ‖I − cM⁻¹‖₂ at c = 2/(μ1 + μ2) (item 6)."""
    mu1, mu2 = inverse_inertia_bounds(arm, grid)
    c, a = best_scalar_inertia(mu1, mu2)
    assert inertia_uncertainty(arm, c * np.eye(2), grid) == pytest.approx(a, rel=1e-9)
    for other in (0.8 * c, 0.95 * c, 1.05 * c, 1.2 * c):
        assert inertia_uncertainty(arm, other * np.eye(2), grid) > a
    assert a < 1
    with pytest.raises(ValueError, match="mu1"):
        best_scalar_inertia(2.0, 1.0)


def test_printed_a_of_example_5_2_2_is_not_reproduced(arm, grid):
    """(5.59) a = 0.72: sup‖M⁻¹(M − M̂)‖∞ = 14.0 for M̂ = [[6, 1], [1, 2]] (notes §2)."""
    a_inf = inertia_uncertainty(arm, [[6.0, 1.0], [1.0, 2.0]], grid, ord=np.inf)
    assert a_inf == pytest.approx(14.0, rel=1e-9)
    assert not input_output_design_holds(a_inf, inverse_inertia_bounds(arm, grid)[0])


@pytest.mark.parametrize("kp", [50.0, 225.0, 7.0])
def test_critically_damped_l1_gains(kp):
    """Notes §4 item 5: ‖1/(s²+2√k s+k)‖₁ = 1/k, ‖s/(·)‖₁ = 2/(e√k), from impulse responses."""
    w = math.sqrt(kp)
    t = np.linspace(0.0, 40.0 / w, 40001)
    _, h11 = signal.impulse(([1.0], [1.0, 2 * w, kp]), T=t)
    _, h12 = signal.impulse(([1.0, 0.0], [1.0, 2 * w, kp]), T=t)
    g11, g12 = critically_damped_l1_gains(kp)
    assert trapezoid(np.abs(h11), t) == pytest.approx(g11, rel=1e-4)
    assert trapezoid(np.abs(h12), t) == pytest.approx(g12, rel=1e-4)


def test_l1_gain_values_of_the_notes():
    assert critically_damped_l1_gains(50.0) == pytest.approx((0.02, 0.10405), abs=1e-5)
    assert critically_damped_l1_gains(225.0) == pytest.approx((0.004444, 0.04905), abs=1e-5)
    with pytest.raises(ValueError, match="kp"):
        critically_damped_l1_gains(-1.0)


def test_design_rules():
    """Thm 5.2-1: K_v = 2aI, K_p = 4a²I ((5.29) corrected); thm 5.2-2: K_v = 2√K_p."""
    c = RobustFeedbackLinearisation.lyapunov_design(6.0, a=3.0, n=2)
    assert np.allclose(c.kv, 6.0 * np.eye(2)) and np.allclose(c.kp, 36.0 * np.eye(2))
    d = RobustFeedbackLinearisation.input_output_design(np.eye(2), [225.0, 100.0])
    assert np.allclose(d.kv, np.diag([30.0, 20.0]))
    with pytest.raises(ValueError, match="design parameter a"):
        RobustFeedbackLinearisation.lyapunov_design(6.0, a=0.0, n=2)
    with pytest.raises(ValueError, match="kp"):
        RobustFeedbackLinearisation.input_output_design(np.eye(2), [225.0, -1.0])
    with pytest.raises(ValueError, match="positive definite"):
        RobustFeedbackLinearisation.create([[1.0, 2.0], [2.0, 1.0]], 1.0, 1.0)


def test_lyapunov_conditions_for_the_examples_nominal(arm, grid):
    """M̂ = 6I ≥ μ2 I holds with the true μ2 = 5.83 (5.28)."""
    _, mu2 = inverse_inertia_bounds(arm, grid)
    bound = perturbation_bounds(
        arm, arm, Sinusoid.create([0, 0], 1.0, 2 * math.pi), [0.0], 50, 25, 0.1
    )
    ok = lyapunov_design_holds(6.0, mu2, 12.5, bound, 0.1)
    assert ok == {"M̂ ≥ μ2 I": True, "a > α1 + α2‖e‖": True}
    assert not lyapunov_design_holds(5.0, mu2, 12.5, bound, 0.1)["M̂ ≥ μ2 I"]


@pytest.mark.slow
def test_perturbation_is_the_exact_acceleration_defect(arm):
    """With τ = M̂ν + N̂ the plant gives q̈ = ν − η (5.13), η = M⁻¹[ΔMν + ΔN] + M⁻¹τ_d."""
    rng = np.random.default_rng(3)
    ctrl = RobustFeedbackLinearisation.create(6.0, 1.0, 1.0, n=2)
    for _ in range(5):
        q, qd, nu, td = rng.normal(size=(4, 2))
        tau = ctrl.nominal.two_velocity(q, qd, qd, nu)
        qdd = forward_dynamics(arm, q, qd, tau - td)
        assert np.allclose(qdd, nu - perturbation(arm, 6.0 * np.eye(2), q, qd, nu, td), atol=1e-10)


def test_perturbation_bounds_vanish_for_the_exact_model(arm):
    ref = Sinusoid.create([0.0, 0.0], 1.0, 2 * math.pi, phase=[0.0, 0.5 * math.pi])
    exact = perturbation_bounds(arm, arm, ref, [0.0, 1.0], 50, 25, 0.2, errors=20)
    assert exact.alpha0 < 1e-9 and exact.alpha1 < 1e-9 and exact.alpha2 < 1e-9
    crude = perturbation_bounds(arm, 6.0 * np.eye(2), ref, [0.0, 1.5, 3.0], 50, 25, 0.2, errors=50)
    assert crude.alpha0 > 1.0  # gravity and the inertia mismatch are not compensated
    # deterministic for a seed (the samples are drawn from default_rng(seed))
    again = perturbation_bounds(arm, 6.0 * np.eye(2), ref, [0.0, 1.5, 3.0], 50, 25, 0.2, errors=50)
    assert again == crude


@pytest.mark.slow
def test_exact_model_gives_the_linear_error_dynamics(arm):
    """M̂ = M, N̂ = N: ë + K_v ė + K_p e = 0 (4.37); compared with expm of the error system."""
    ref = Sinusoid.create([0.0, 0.0], 1.0, 2 * math.pi, phase=[0.0, 0.5 * math.pi])
    ctrl = RobustFeedbackLinearisation.create(arm, 50.0, 25.0)
    res = simulate(RigidArm(arm), ctrl, ref, 1.0, q0=[0.2, 0.8], qd0=[1.0, 0.3],
                   output_interval=2e-3, substeps=1)  # fmt: skip
    a = np.block([[np.zeros((2, 2)), np.eye(2)], [-50 * np.eye(2), -25 * np.eye(2)]])
    x0 = np.array([-0.2, 0.2, 0.0, -0.3])
    expected = np.array([expm(a * t) @ x0 for t in res.t])[:, :2]
    assert np.max(np.abs(res.error - expected)) < 1e-6


def test_joint_grid_shape_and_limits(arm):
    g = joint_grid(arm, 5, [[-1.0, 1.0], [0.0, 2.0]])
    assert g.shape == (25, 2) and g[:, 0].min() == -1.0 and g[:, 1].max() == 2.0
    with pytest.raises(ValueError, match="limits"):
        joint_grid(arm, 5, [[0.0, 1.0]])
    assert inertia(arm, g[0]).shape == (2, 2)
