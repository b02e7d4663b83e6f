"""Ex. 5.2-2, input–output design, M̂ = [[6, 1], [1, 2]], k_p = 225, k_v = 30.

The comparison claim is checked by simulation; (5.59) a = 0.72 is not reproducible (notes §2).
The numbers are measured here from the runs and held against thresholds of this file:

* "much smaller … at comparable effort" (book): max |e| at least 2× smaller on both joints,
  max |τ₁| within 25 % of ex. 5.2-1's (this file's reading of the words);
* a = 0.72 (book (5.59)) against sup_q ‖M⁻¹(M − M̂)‖∞, derived here from the closed form (3.46)
  of the ch. 5 arm (m = a = 1): M = [[3 + 2c₂, 1 + c₂], [1 + c₂, 1]];
* k_v = 2√k_p (book (5.54)), derived;
* max |e| = (0.0203, 0.0184) rad: this implementation's regression values (the book prints no
  number), to 1e-3 rad.
"""

import numpy as np
import pytest

from armcontrol.examples import run as run_example

pytestmark = [pytest.mark.book, pytest.mark.slow]

THIS, PD = "input_output", "ex_5_2_1"


@pytest.fixture(scope="module")
def outcome():
    return run_example("5.2-2", quick=True)


def _max_error(result):
    return np.abs(result.error).max(axis=0)


def _max_torque(result):
    return np.abs(result.torque).max(axis=0)


def test_error_smaller_than_example_5_2_1_at_comparable_effort(outcome):
    this, pd = outcome.results[THIS], outcome.results[PD]
    assert np.all(_max_error(pd) / _max_error(this) >= 2.0)
    assert _max_torque(this)[0] <= 1.25 * _max_torque(pd)[0]
    assert _max_error(this) == pytest.approx([0.0203, 0.0184], abs=1e-3)
    assert outcome.statement("smaller_error_than_pd").reproduced


def _uncertainty(order) -> float:
    """sup over q₂ of ‖M⁻¹(M − M̂)‖ from the closed form (3.46) (M depends on q₂ only)."""
    mhat = np.array([[6.0, 1.0], [1.0, 2.0]])
    worst = 0.0
    for q2 in np.linspace(-np.pi, np.pi, 3601):
        c = np.cos(q2)
        M = np.array([[3 + 2 * c, 1 + c], [1 + c, 1.0]])
        worst = max(worst, np.linalg.norm(np.linalg.solve(M, M - mhat), order))
    return worst


def test_printed_uncertainty_bound_not_reproduced(outcome):
    worst = _uncertainty(np.inf)
    assert worst == pytest.approx(14.0, abs=1e-3) and worst > 0.72
    s = outcome.statement("printed_a")
    assert not s.reproduced and f"{worst:.3f}" in s.measured


def test_derived_and_own(outcome):
    kp = 225.0
    assert (
        outcome.statement("critical_damping").measured
        == f"K_v = ({2 * kp**0.5:g}, {2 * kp**0.5:g})"
    )
    assert outcome.statement("critical_damping").reproduced
    # (5.55) a/μ₁ < 1 fails with the true a = sup‖M⁻¹ΔM‖₂ and μ₁ = 3 − 2√2 (the smallest
    # eigenvalue of M⁻¹ of the closed form), yet the simulated loop stays bounded
    assert _uncertainty(2) / (3 - 2 * np.sqrt(2)) > 1.0
    assert np.all(_max_error(outcome.results[THIS]) < 0.1)
    assert outcome.statement("sufficient_condition_fails").reproduced
    assert outcome.statement("own_numbers").reproduced
