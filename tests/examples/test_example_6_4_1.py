"""Ex. 6.4-1 (quick run): the book's statements and the derived checks are reproduced.

The translation prints no figure or number for this example; the numeric checks are those of
the notes' authors or of this implementation (see the example's docstring). Derived here:

* β = ½θ̃(0)ᵀΓ⁻¹θ̃(0) (6.85) with θ = (0.8, 2.3) kg, θ̂(0) = 0, Γ = 20I: β = 0.14825;
* for the gradient update θ̂̇ = ΓZᵀr, d/dt(½θ̃ᵀΓ⁻¹θ̃) = −rᵀZθ̃, so the passivity integral (6.79)
  is ∫₀ᵗ −rᵀZθ̃ dσ = ½θ̃(t)ᵀΓ⁻¹θ̃(t) − β ≥ −β whatever Z is: the example's integral, computed
  from Z along the run, must equal this (its minimum to 1e-3), for K(s) = Λ and Λ + Ψ/s.
"""

import re

import numpy as np
import pytest

from armcontrol.examples import run as run_example

pytestmark = pytest.mark.book

THETA, GAMMA = np.array([0.8, 2.3]), 20.0


@pytest.fixture(scope="module")
def outcome():
    return run_example("6.4-1", quick=True)


@pytest.mark.slow
def test_every_statement_reproduced(outcome):
    failed = [s.text for s in outcome.statements if not s.reproduced]
    assert not failed, outcome.verdict
    assert any(s.source == "book" for s in outcome.statements)
    assert "NOT REPRODUCED" not in outcome.verdict


@pytest.mark.slow
@pytest.mark.parametrize("name", ["static", "pid_filter"])
def test_passivity_integral_is_the_parameter_energy(outcome, name):
    beta = 0.5 * THETA @ THETA / GAMMA
    assert beta == pytest.approx(0.14825, abs=1e-6)
    theta_error = THETA - outcome.results[name].controller_state[:, :2]
    identity = 0.5 * (theta_error**2).sum(axis=1) / GAMMA - beta
    s = outcome.statement(f"passivity_{name}")
    measured_min, measured_beta = (float(v) for v in re.findall(r"= (-?[\d.]+)", s.measured))
    assert measured_beta == pytest.approx(-beta, abs=1e-4)
    assert measured_min == pytest.approx(identity.min(), abs=1e-3)
    assert identity.min() >= -beta and s.reproduced


def test_pid_filter_is_strictly_proper_and_stable(outcome):
    """ex. 6.4-3 with λ = 2.5, ψ = 1: H(s) = s/(s² + 2.5s + 1), poles −2 and −0.5 (derived)."""
    poles = np.sort(np.roots([1.0, 2.5, 1.0]).real)
    np.testing.assert_allclose(poles, [-2.0, -0.5])
    s = outcome.statement("pid_filter_transfer")
    assert s.reproduced and f"poles ({poles[0]:g}, {poles[1]:g})" in s.measured
