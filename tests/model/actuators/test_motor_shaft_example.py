"""Ex. 3.6-1: DC motor + flexible shaft (3.274)–(3.284), with K_T = 2, K_b = 0.5 inferred."""

import numpy as np
import pytest
from scipy import signal

from armcontrol.model import ModelError
from armcontrol.model.actuators import MotorWithFlexibleShaft

pytestmark = pytest.mark.book


def _sorted(z):
    z = np.asarray(z, dtype=complex)
    return z[np.lexsort((z.imag, z.real))]


def test_rigid_shaft_transfer_function_3_282():
    """H(s) = 20/((s + 2.3)(s + 8.7)): with K_T = 2, K_b = 0.5 it is 20/(s² + 11s + 20)."""
    ex = MotorWithFlexibleShaft.book_example()
    num, den = ex.rigid_transfer_function()
    np.testing.assert_allclose(num / den[0], [20.0])
    np.testing.assert_allclose(den / den[0], [1.0, 11.0, 20.0])
    np.testing.assert_allclose(np.sort(np.roots(den)), [-8.702, -2.298], atol=5e-4)
    # (3.279) with the corrected state [θ, ω, i] and output ω (3.280) gives the same H(s)
    A, B, C = ex.rigid_state_space()
    ss_num, ss_den = signal.ss2tf(A, B, C, np.zeros((1, 1)))
    s = np.array([0.5, 2.0j, -1.0 + 3.0j])
    np.testing.assert_allclose(
        np.polyval(ss_num[0], s) / np.polyval(ss_den, s),
        np.polyval(num, s) / np.polyval(den, s),
        rtol=1e-12,
    )
    np.testing.assert_allclose(num[-1] / den[-1], 1.0)  # DC gain 1


def test_flexible_shaft_eigenvalues_and_shaft_mode():
    """Eigenvalues {0, −3.403 ± 5.577j, −3.051, −6.143}; the book rounds the pair to −3.4 ± j5.6
    and quotes ζ = 0.52, ω_n = 6.55 (= |−3.4 + 5.6j|); the exact pair gives ω_n = 6.533."""
    ex = MotorWithFlexibleShaft.book_example()
    eig = np.linalg.eigvals(ex.state_space()[0])
    expected = [0.0, -3.4029 + 5.5771j, -3.4029 - 5.5771j, -3.0509, -6.1433]
    np.testing.assert_allclose(_sorted(eig), _sorted(expected), atol=1e-4)
    wn, zeta = ex.shaft_mode()
    assert abs(wn - 6.55) < 0.02 and abs(zeta - 0.52) < 0.005
    np.testing.assert_allclose(abs(-3.4 + 5.6j), 6.55, atol=2e-3)  # the book's rounding


@pytest.mark.parametrize(
    ("output", "zeros"),
    [
        ("omega_m", np.roots([1.0, 2.0, 20.0])),  # J_L s² + b s + k, ∝ s² + 2s + 20
        ("omega_L", [-10.0]),  # b s + k
    ],
)
def test_speed_transfer_functions_zeros_and_unit_dc_gain(output, zeros):
    ex = MotorWithFlexibleShaft.book_example()
    z, p, k = ex.zeros_poles_gain(output)
    np.testing.assert_allclose(_sorted(z), _sorted(zeros), atol=1e-8)
    assert p.size == 4 and np.all(p.real < 0)  # the s = 0 pole cancels: BIBO stable
    dc_gain = k * np.prod(-z) / np.prod(-p)
    np.testing.assert_allclose(dc_gain.real, 1.0, rtol=1e-9)
    num, den = ex.transfer_function(output)
    quartic = [1.0, 16.0, 124.0, 520.0, 800.0]
    np.testing.assert_allclose(den, np.polymul(quartic, [1.0, 0.0]), atol=1e-9)


def test_printed_flexible_transfer_functions_do_not_follow_from_the_parameters():
    """(3.283) has numerator s² + 3s + 44; the physics fixes J_L s² + b s + k ∝ s² + 2s + 20."""
    ex = MotorWithFlexibleShaft.book_example()
    z, _, _ = ex.zeros_poles_gain("omega_m")
    assert np.abs(np.polyval([1.0, 3.0, 44.0], z)).min() > 1.0


def test_stiff_shaft_reduces_to_the_rigid_model():
    """As k → ∞ the ω_m response of the 5-state model approaches (3.281) (b_L = 0)."""
    s = 1j * np.array([0.3, 1.0, 3.0])
    rigid = MotorWithFlexibleShaft.book_example()
    num, den = rigid.rigid_transfer_function()
    h_rigid = np.polyval(num, s) / np.polyval(den, s)
    gaps = []
    for k in (1e2, 1e4, 1e6):
        num, den = MotorWithFlexibleShaft.book_example(shaft_stiffness=k).transfer_function(
            "omega_m"
        )
        gaps.append(np.abs(np.polyval(num, s) / np.polyval(den, s) - h_rigid).max())
    assert gaps[0] > 1e-3 and gaps[2] < 1e-5 and gaps[1] < gaps[0]


def test_parameters_are_validated():
    with pytest.raises(ModelError, match="resistance must be finite and > 0"):
        MotorWithFlexibleShaft.book_example().__class__(
            motor_inertia=0.1,
            load_inertia=0.1,
            motor_damping=0.2,
            shaft_stiffness=2.0,
            shaft_damping=0.2,
            inductance=0.5,
            resistance=0.0,
            torque_constant=2.0,
            back_emf=0.5,
        )
    with pytest.raises(ValueError, match="output must be one of"):
        MotorWithFlexibleShaft.book_example().transfer_function("torque")
