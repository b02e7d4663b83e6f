"""Gain design (book (4.47)–(4.49), §4.6 (4.116)–(4.132), corrected K_v).

The LQ gains from :func:`lq_outer_loop` satisfy the Riccati equation (4.122) (residual checked
here, independently of the solver), stabilise the error system, equal the corrected closed form
K_p = √(Q_p/R), K_v = √(2K_p + Q_v/R) and the notes' numbers, and differ from the printed
K_v = √(2K_p) whenever Q_v > 0. For one joint (the double integrator) P is also compared with
its closed form r [[k_p k_v, k_p], [k_p, k_v]].
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from armcontrol.control import (
    ComputedTorquePD,
    lq_diagonal_gains,
    lq_outer_loop,
    natural_frequency_gains,
)
from armcontrol.control.gain_design import error_system
from armcontrol.model.arms import get
from armcontrol.sim import RigidArm, simulate
from armcontrol.trajectory import Sinusoid


def test_natural_frequency_gains():
    """(4.48)/(4.49); ex. 4.4-1: ω_n = 10 → k_p = 100, k_v = 20."""
    kp, kv = natural_frequency_gains(10.0)
    assert kp[0] == 100.0 and kv[0] == 20.0
    kp, kv = natural_frequency_gains([10.0, 50.0], zeta=[0.5, 1.0])
    np.testing.assert_allclose(kp, [100.0, 2500.0])
    np.testing.assert_allclose(kv, [10.0, 100.0])
    # s² + k_v s + k_p then has ω_n and ζ as designed
    roots = np.roots([1.0, kv[0], kp[0]])
    np.testing.assert_allclose(np.abs(roots), 10.0)
    np.testing.assert_allclose(-roots.real / np.abs(roots), 0.5)
    with pytest.raises(ValueError, match="omega_n"):
        natural_frequency_gains(-1.0)
    with pytest.raises(ValueError, match="zeta"):
        natural_frequency_gains(10.0, zeta=0.0)


@pytest.mark.book
@pytest.mark.parametrize(
    ("qp", "qv", "r", "kp", "kv"),
    [(100, 0, 1, 10.0, 4.47214), (100, 10, 1, 10.0, 5.47723), (4, 3, 2, 1.41421, 2.08049)],
)
def test_lq_numbers_of_the_notes(qp, qv, r, kp, kv):
    """notes-ch4 §4 #13 (computed there with scipy): scalar joint, (q_p, q_v, r) → (K_p, K_v)."""
    design = lq_outer_loop(qp, qv, r, n=1)
    assert design.kp[0, 0] == pytest.approx(kp, abs=1e-5)
    assert design.kv[0, 0] == pytest.approx(kv, abs=1e-5)


def double_integrator_riccati(qp: float, qv: float, r: float) -> np.ndarray:
    """Closed-form ARE solution for ë = u: with k_p = √(q_p/r), k_v = √(2k_p + q_v/r),
    P = r [[k_p k_v, k_p], [k_p, k_v]] (from K = R⁻¹BᵀP = [P12, P22]/r and the (1,1) entry
    of (4.122), P12² / r = q_p)."""
    kp = np.sqrt(qp / r)
    kv = np.sqrt(2 * kp + qv / r)
    return r * np.array([[kp * kv, kp], [kp, kv]])


@pytest.mark.slow
@given(st.floats(0.01, 1e4), st.floats(0.0, 1e3), st.floats(0.01, 100.0))
def test_scalar_riccati_equals_the_closed_form(qp, qv, r):
    design = lq_outer_loop(qp, qv, r, n=1)
    np.testing.assert_allclose(design.riccati, double_integrator_riccati(qp, qv, r), rtol=1e-6)
    kp, kv = lq_diagonal_gains(qp, qv, r)
    np.testing.assert_allclose([design.kp[0, 0], design.kv[0, 0]], [kp[0], kv[0]], rtol=1e-6)
    if qv > 1e-3 * r:  # the printed (4.132) K_v = √(2K_p) is wrong unless Q_v = 0
        assert abs(design.kv[0, 0] - np.sqrt(2 * kp[0])) > 1e-6 * kv[0]


@pytest.mark.slow
@given(st.integers(0, 10_000), st.integers(1, 4))
def test_general_weights_solve_the_riccati_equation(seed, n):
    """Coupled (non-diagonal) weights: P = Pᵀ > 0 solves (4.122), K = R⁻¹BᵀP, A − BK Hurwitz."""
    rng = np.random.default_rng(seed)

    def spd(shift):
        a = rng.normal(size=(n, n))
        return a @ a.T + shift * np.eye(n)

    Qp, Qv, R = spd(0.1), spd(0.0), spd(0.1)
    design = lq_outer_loop(Qp, Qv, R)
    A, B = error_system(n)
    Q = np.block([[Qp, np.zeros((n, n))], [np.zeros((n, n)), Qv]])
    P = design.riccati
    residual = A.T @ P + P @ A - P @ B @ np.linalg.solve(R, B.T @ P) + Q
    assert np.max(np.abs(residual)) < 1e-7 * max(1.0, np.max(np.abs(P)))
    np.testing.assert_allclose(P, P.T, atol=1e-9 * np.max(np.abs(P)))
    assert np.min(np.linalg.eigvalsh(0.5 * (P + P.T))) > 0
    np.testing.assert_allclose(design.gain, np.linalg.solve(R, B.T @ P), rtol=1e-9, atol=1e-12)
    assert np.all(np.linalg.eigvals(design.closed_loop).real < 0)


def test_diagonal_weights_decouple_per_joint():
    design = lq_outer_loop([100.0, 4.0], [10.0, 3.0], [1.0, 2.0])
    kp, kv = lq_diagonal_gains([100.0, 4.0], [10.0, 3.0], [1.0, 2.0])
    np.testing.assert_allclose(design.kp, np.diag(kp), atol=1e-9)
    np.testing.assert_allclose(design.kv, np.diag(kv), atol=1e-9)


@pytest.mark.slow
def test_lq_gains_drive_computed_torque():
    """The LQ outer loop used in computed torque (§4.6): exact model, ex. 4.4-1 arm and
    trajectory, from an initial error. e(t) follows ẋ = (A − BK) x."""
    from scipy.linalg import expm

    robot = get("two_link", parameter_set="ex4.4-1")
    design = lq_outer_loop(100.0, 10.0, 1.0, n=2)
    reference = Sinusoid.create([0.0, 0.0], amplitude=0.1, period=2.0)
    ctl = ComputedTorquePD.create(robot, design.kp, design.kv)
    e0 = np.array([0.05, -0.02])
    r = simulate(
        RigidArm(robot), ctl, reference, 1.0, q0=reference(0.0).q - e0, qd0=reference(0.0).qd,
        method="DOP853", rtol=1e-10, atol=1e-10, output_interval=0.02,
    )  # fmt: skip
    x0 = np.concatenate([e0, np.zeros(2)])
    expected = np.array([(expm(design.closed_loop * t) @ x0)[:2] for t in r.t])
    np.testing.assert_allclose(r.error, expected, atol=1e-8)


def test_bad_weights_are_refused():
    with pytest.raises(ValueError, match="q_p"):
        lq_outer_loop(0.0, 1.0, 1.0, n=1)
    with pytest.raises(ValueError, match="weight r "):
        lq_outer_loop(1.0, 1.0, -1.0, n=1)
    with pytest.raises(ValueError, match="q_v"):
        lq_outer_loop(1.0, [[1.0, 2.0], [0.0, 1.0]], 1.0, n=2)
    with pytest.raises(ValueError, match="q_p"):
        lq_diagonal_gains(-1.0, 0.0, 1.0)
