"""Persistency of excitation (6.112)–(6.113) with the upper bound: window integrals of YᵀY.

Notes-ch5-6 §4 item 8 numbers for the single link τ = m q̈ + b q̇, Y_d = [q̈_d, q̇_d]:
∫₀^{2π}YᵀY = πI for sin t, diag(82π, 10π) = diag(257.61, 31.42) for sin t + cos 3t, eigenvalues
{0, 5e^{−4t}(1 − e^{−8π})} for 1 − e^{−2t} (5.0 from t = 0, 1.68e-3 from t = 2): not PE.
"""

import math

import numpy as np
import pytest

from armcontrol.control.adaptive.parametrisation import LinearParametrisation
from armcontrol.control.adaptive.persistency_of_excitation import (
    cumulative_excitation,
    desired_regressor,
    excitation_integral,
    logged_regressor,
    reference_excitation,
    window_excitation,
)
from armcontrol.examples import chapter6_single_link as setup
from armcontrol.model.arms.two_link import two_link_planar
from armcontrol.trajectory import Sinusoid

RHO = 2.0 * math.pi


@pytest.fixture(scope="module")
def par():
    return setup.mass_and_viscous(setup.arm())


@pytest.fixture(scope="module")
def refs():
    return setup.references()


def test_regressor_on_the_desired_trajectory_is_qdd_qd(par, refs):
    t = np.linspace(0.0, 3.0, 13)
    Y = desired_regressor(par, refs["sin t + cos 3t"], t)[:, 0, :]
    np.testing.assert_allclose(Y[:, 0], -np.sin(t) - 9 * np.cos(3 * t), atol=1e-12)
    np.testing.assert_allclose(Y[:, 1], np.cos(t) - 3 * np.sin(3 * t), atol=1e-12)


def test_sin_t_is_persistently_exciting_with_pi_identity(par, refs):
    """∫_t^{t+2π} Y_dᵀY_d = πI for every t — sin t IS PE (the book's ex. 6.5-2(a) is wrong)."""
    rep = reference_excitation(par, refs["sin t"], RHO, 2.5 * RHO)
    np.testing.assert_allclose(rep.lambda_min, math.pi, rtol=1e-9)
    np.testing.assert_allclose(rep.lambda_max, math.pi, rtol=1e-9)
    assert rep.persistent and rep.alpha == pytest.approx(math.pi) and rep.rho == RHO
    t = np.linspace(0.0, RHO, 2001)
    np.testing.assert_allclose(
        excitation_integral(t, desired_regressor(par, refs["sin t"], t)),
        math.pi * np.eye(2),
        atol=1e-9,
    )


def test_sin_plus_cos3t_integral(par, refs):
    t = np.linspace(0.0, RHO, 2001)
    C = excitation_integral(t, desired_regressor(par, refs["sin t + cos 3t"], t))
    np.testing.assert_allclose(C, np.diag([82 * math.pi, 10 * math.pi]), atol=1e-8)
    assert C[0, 0] == pytest.approx(257.61, abs=5e-3) and C[1, 1] == pytest.approx(31.42, abs=5e-3)
    assert reference_excitation(par, refs["sin t + cos 3t"], RHO, 2 * RHO).persistent


def test_exponential_rise_is_not_persistently_exciting(par, refs):
    ref = refs["1 - exp(-2t)"]
    rep = reference_excitation(par, ref, RHO, 2.0 * RHO)
    assert not rep.persistent
    assert rep.lambda_max[0] == pytest.approx(5.0 * (1 - math.exp(-8 * math.pi)), rel=1e-8)
    predicted = 5.0 * np.exp(-4.0 * rep.starts) * (1 - math.exp(-8 * math.pi))
    np.testing.assert_allclose(rep.lambda_max, predicted, rtol=1e-6, atol=1e-12)
    assert np.all(np.abs(rep.lambda_min) < 1e-12)
    t = np.linspace(2.0, 2.0 + RHO, 4001)
    eig = np.linalg.eigvalsh(excitation_integral(t, desired_regressor(par, ref, t)))
    assert eig[0] == pytest.approx(0.0, abs=1e-12)
    assert eig[1] == pytest.approx(1.68e-3, abs=5e-6)
    assert "NOT persistently exciting" in rep.describe()


def test_simpson_and_trapezoid_agree(par, refs):
    t = np.linspace(0.0, 3.0, 3001)
    Y = desired_regressor(par, refs["sin t + cos 3t"], t)
    simpson = cumulative_excitation(t, Y, "simpson")
    trapezoid = cumulative_excitation(t, Y, "trapezoid")
    np.testing.assert_allclose(simpson, trapezoid, rtol=1e-4, atol=1e-4)
    assert np.allclose(simpson, np.swapaxes(simpson, 1, 2))


def test_logged_regressor_matches_desired_on_the_reference(par, refs):
    t = np.linspace(0.0, 2.0, 2001)
    ref = refs["sin t + cos 3t"]
    q = np.array([ref(s).q for s in t])
    qd = np.array([ref(s).qd for s in t])
    logged = logged_regressor(par, t, q, qd)
    np.testing.assert_allclose(logged, desired_regressor(par, ref, t), atol=1e-4)


def test_two_link_masses_on_sine_reference_are_exciting():
    """Ex. 6.3-1's data: θ = (m1, m2), q_d1 = q_d2 = sin t is PE (notes §2: φ̂ → true)."""
    par = LinearParametrisation.link_masses(two_link_planar("ex6.2-1"))
    ref = Sinusoid.create([0.0, 0.0], amplitude=1.0, period=RHO)
    rep = reference_excitation(par, ref, RHO, 1.5 * RHO, samples_per_window=400)
    assert rep.persistent and rep.alpha > 1.0
    # at rest Y_d holds only the gravity columns [[g l1 C1, g(l1 C1 + l2 C12)], [0, g l2 C12]]:
    # rank 2, so a constant posture identifies both masses of the vertical arm ...
    const = Sinusoid.create([0.3, 0.2], amplitude=0.0, period=RHO)
    assert reference_excitation(par, const, RHO, 1.5 * RHO, samples_per_window=200).persistent
    # ... but nothing of the same arm in a horizontal plane (Y_d = 0)
    flat = LinearParametrisation.link_masses(two_link_planar("ex6.2-1", g=0.0))
    still = reference_excitation(flat, const, RHO, 1.5 * RHO, samples_per_window=200)
    assert still.beta == 0.0 and not still.persistent


def test_rejects_bad_windows(par, refs):
    t = np.linspace(0.0, 1.0, 11)
    Y = desired_regressor(par, refs["sin t"], t)
    with pytest.raises(ValueError, match="whole number"):
        window_excitation(t, Y, 0.25)
    with pytest.raises(ValueError, match="not shorter"):
        window_excitation(t, Y, 2.0)
    with pytest.raises(ValueError, match="uniform"):
        window_excitation(np.r_[t[:-1], 1.5], Y, 0.2)
    with pytest.raises(ValueError, match="rule"):
        cumulative_excitation(t, Y, "euler")
    with pytest.raises(ValueError, match="exceed"):
        reference_excitation(par, refs["sin t"], 1.0, 0.5)
