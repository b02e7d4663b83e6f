"""Sampling-period bound and the §4.4.2 error-system H∞ norms (armcontrol.control.gain_design).

* the bound T* = min(2/k_v, 2k_v/k_p) (Jury, notes-ch4 §1.4 [derived]) agrees with a direct
  eigenvalue test of the ZOH-sampled error system built here from the matrix exponential: stable
  just below T*, unstable just above, for damping on both sides of ζ = ½;
* ex. 4.5-1 (k_p = 100, k_v = 20): T* = 0.1 s, with poles z = 0.5 and z = −1 at T = 0.1 s, and
  the digital computed-torque simulation at T = 0.1 s keeps oscillating while T = 5 ms tracks;
* ‖H‖∞, ‖sH‖∞ match the closed forms (and the notes' numbers), not the text's (4.58).
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.linalg import expm
from scipy.signal import TransferFunction

from armcontrol.control import ComputedTorquePD, sampling_period_bound
from armcontrol.control.gain_design import (
    discrete_error_system,
    error_system_hinf_norms,
    error_transfer_functions,
    hinf_norm,
)
from armcontrol.model.arms import get
from armcontrol.sim import RigidArm, simulate
from armcontrol.trajectory import Sinusoid


def spectral_radius_direct(kp: float, kv: float, T: float) -> float:
    """ρ of the sampled PD loop via the augmented matrix exponential (not scipy.signal)."""
    aug = np.zeros((3, 3))
    aug[0, 1] = 1.0
    aug[1, 2] = 1.0  # [[A, B], [0, 0]] for the double integrator
    E = expm(aug * T)
    phi, gamma = E[:2, :2], E[:2, 2:]
    return float(np.max(np.abs(np.linalg.eigvals(phi - gamma @ np.array([[kp, kv]])))))


@pytest.mark.slow
@given(st.floats(1.0, 100.0), st.floats(0.05, 3.0))
def test_bound_agrees_with_the_eigenvalue_test(omega_n, zeta):
    kp, kv = omega_n**2, 2 * zeta * omega_n
    T = sampling_period_bound(kp, kv)
    expected = 1 / (zeta * omega_n) if zeta >= 0.5 else 4 * zeta / omega_n
    assert T == pytest.approx(expected, rel=1e-12)
    assert spectral_radius_direct(kp, kv, T * (1 - 1e-4)) < 1.0
    assert spectral_radius_direct(kp, kv, T * (1 + 1e-4)) > 1.0
    # stable on the whole interval (0, T*), not just near its end
    for s in np.linspace(0.01, 0.999, 25):
        assert spectral_radius_direct(kp, kv, s * T) < 1.0
    # the library's scipy.signal ZOH matrix is the same one
    direct = discrete_error_system(kp, kv, 0.7 * T)
    assert np.max(np.abs(np.linalg.eigvals(direct))) == pytest.approx(
        spectral_radius_direct(kp, kv, 0.7 * T), rel=1e-9
    )


def test_multi_joint_bound_is_the_worst_joint():
    kp, kv = [100.0, 2500.0], [20.0, 100.0]
    assert sampling_period_bound(kp, kv) == pytest.approx(0.02)  # ω_n = 50: T < 20 ms (notes)
    rho = np.max(np.abs(np.linalg.eigvals(discrete_error_system(kp, kv, 0.021))))
    assert rho > 1.0
    assert np.max(np.abs(np.linalg.eigvals(discrete_error_system(kp, kv, 0.019)))) < 1.0


@pytest.mark.book
def test_example_4_5_1_sits_on_the_bound_at_100_ms():
    assert sampling_period_bound(100.0, 20.0) == pytest.approx(0.1)
    poles = np.sort(np.linalg.eigvals(discrete_error_system(100.0, 20.0, 0.1)).real)
    np.testing.assert_allclose(poles, [-1.0, 0.5], atol=1e-12)
    assert spectral_radius_direct(100.0, 20.0, 0.11) > 1.0
    assert spectral_radius_direct(100.0, 20.0, 0.005) < 1.0


@pytest.mark.book
def test_example_4_5_1_digital_computed_torque_oscillates_at_100_ms():
    """Ex. 4.5-1: T = 5 ms tracks like the continuous loop; at T = 0.1 s the torque keeps a
    large period-2T oscillation that does not decay (book: a limit cycle, Fig. 4.5.6c).
    Zero initial state, exact model, RK step 5 ms."""
    robot = get("two_link", parameter_set="ex4.4-1")
    ref = Sinusoid.create([0.0, 0.0], amplitude=0.1, period=2.0, phase=[0.0, np.pi / 2])
    ctl = ComputedTorquePD.create(robot, 100.0, 20.0)

    def run(period, substeps):
        r = simulate(
            RigidArm(robot),
            ctl,
            ref,
            10.0,
            q0=np.zeros(2),
            qd0=np.zeros(2),
            period=period,
            substeps=substeps,
        )
        early, late = (r.t >= 2.0) & (r.t <= 4.0), r.t >= 8.0
        return (
            np.max(np.abs(r.error[late]), axis=0),
            np.ptp(r.torque[early], axis=0),
            np.ptp(r.torque[late], axis=0),
        )

    e_fast, _, swing_fast = run(0.005, 1)
    e_slow, swing_early, swing_late = run(0.1, 20)
    assert np.all(e_fast < 2e-4)  # notes-ch4 [computed here]: (7e-5, 9e-5)
    assert np.all(e_slow > 5 * e_fast)
    assert np.all(swing_late > 5 * swing_fast)  # torque swing ≫ the tracking torque's
    assert np.all(swing_late > 0.8 * swing_early)  # sustained, not decaying (pole at z = −1)


def test_error_transfer_functions_are_the_closed_loop_of_4_42():
    ((h, sh),) = error_transfer_functions(100.0, 20.0)
    w = np.array([0.3, 10.0, 77.0])
    s = 1j * w
    np.testing.assert_allclose(h(s), 1 / (s**2 + 20 * s + 100), rtol=1e-12)
    np.testing.assert_allclose(sh(s), s / (s**2 + 20 * s + 100), rtol=1e-12)


@given(st.floats(0.5, 200.0), st.floats(0.05, 3.0))
def test_hinf_norms_match_the_closed_forms(omega_n, zeta):
    h, sh = error_system_hinf_norms(omega_n**2, 2 * zeta * omega_n)
    if zeta < 1 / np.sqrt(2):
        expected = 1 / (2 * zeta * np.sqrt(1 - zeta**2) * omega_n**2)
    else:
        expected = 1 / omega_n**2
    assert h == pytest.approx(expected, rel=1e-8)
    assert sh == pytest.approx(1 / (2 * zeta * omega_n), rel=1e-8)


def test_hinf_numbers_of_the_notes_and_the_misprinted_4_58():
    np.testing.assert_allclose(error_system_hinf_norms(100.0, 20.0), (0.01, 0.05), rtol=1e-9)
    h, sh = error_system_hinf_norms(100.0, 6.0)  # ζ = 0.3
    assert h == pytest.approx(0.0174714, rel=1e-5) and sh == pytest.approx(1 / 6, rel=1e-9)
    assert h > 1 / (2 * 0.3 * 100) * 1.04  # (4.58)'s 1/(2ζω_n²) = |H(jω_n)| underestimates
    # worst joint of several
    assert error_system_hinf_norms([100.0, 2500.0], [20.0, 100.0]) == pytest.approx((0.01, 0.05))


def test_hinf_norm_of_a_sharp_resonance_and_of_a_mimo_system():
    """ζ = 5e-6: the closed forms ‖H‖∞ = 1/(2ζ√(1−ζ²)ω_n²), ‖sH‖∞ = 1/k_v (a peak 1e-5 wide in
    relative frequency, which the former grid search missed by 1e-5); a diagonal MIMO system's
    norm is its largest channel's (here 3/(s+2)'s DC gain 1.5)."""
    import control as ct

    kp, kv = 1e4, 1e-3
    zeta = kv / (2 * np.sqrt(kp))
    h, sh = error_system_hinf_norms(kp, kv)
    assert h == pytest.approx(1 / (2 * zeta * np.sqrt(1 - zeta**2) * kp), rel=1e-9)
    assert sh == pytest.approx(1 / kv, rel=1e-9)
    mimo = ct.ss(np.diag([-2.0, -1.0]), np.eye(2), np.diag([3.0, 1.0]), np.zeros((2, 2)))
    assert hinf_norm(mimo) == pytest.approx(1.5, rel=1e-9)


def test_hinf_norm_general_siso_and_refusals():
    assert hinf_norm(([3.0], [1.0, 2.0])) == pytest.approx(1.5)  # DC peak of 3/(s+2)
    assert hinf_norm(([2.0, 1.0], [1.0, 1.0])) == pytest.approx(2.0)  # high-frequency peak
    with pytest.raises(ValueError, match="stable"):
        hinf_norm(TransferFunction([1.0], [1.0, 0.0, 1.0]))
    with pytest.raises(ValueError, match="proper"):
        hinf_norm(([1.0, 0.0, 0.0], [1.0, 1.0]))
    with pytest.raises(ValueError, match="gain kv"):
        sampling_period_bound(100.0, -1.0)
    with pytest.raises(ValueError, match="sampling period"):
        discrete_error_system(100.0, 20.0, 0.0)
