"""Ex. 6.6-2: least-squares identification of (m, b) with the corrected (6.145) (item 45).

Recomputed here, independently of the example's estimator, from each record (τ = m q̈ + b q̇,
m = b = 1, from rest): f = 1/(s + 1) applied by scipy's lsim, W_f = [q̇ − f*q̇, f*q̇], the
information ∫₀ᵗ W_fᵀW_f and the batch least-squares θ̂ = (∫W_fᵀW_f)⁻¹ ∫W_fᵀ f*τ:

* on the exciting records (sin t, sin t + cos 3t) λ_min of the information grows by more than
  1.5× from half time to the end and θ̂ is (1, 1) to 1e-3 (book: convergence when λ_min → ∞);
* on q_d = 1 − e^{−2t} it grows by less than 5 % (bounded information, derived: Y_d decays).
"""

import numpy as np
import pytest
from scipy.integrate import cumulative_trapezoid
from scipy.signal import lsim

from armcontrol.examples import run as run_example

pytestmark = [pytest.mark.book, pytest.mark.slow]


@pytest.fixture(scope="module")
def outcome():
    return run_example("6.6-2", quick=True)


def _information_and_estimate(res):
    t, qd, tau = res.t, res.qd[:, 0], res.torque[:, 0]
    f_qd = lsim(([1.0], [1.0, 1.0]), qd, t)[1]
    tau_f = lsim(([1.0], [1.0, 1.0]), tau, t)[1]
    W = np.column_stack([qd - f_qd, f_qd])
    info = cumulative_trapezoid(W[:, :, None] * W[:, None, :], t, axis=0, initial=0.0)
    theta = np.linalg.solve(info[-1], np.trapezoid(W * tau_f[:, None], t, axis=0))
    lam = [np.linalg.eigvalsh(info[k])[0] for k in (t.size // 2, -1)]
    return lam, theta


def test_convergence_under_infinite_information(outcome):
    for name in ("sin", "sin_cos3"):
        (half, end), theta = _information_and_estimate(outcome.results[name])
        assert end > 1.5 * half
        np.testing.assert_allclose(theta, [1.0, 1.0], atol=1e-3)
    (half, end), _ = _information_and_estimate(outcome.results["exp"])
    assert end < 1.05 * half
    assert outcome.statement("estimates_converge").reproduced


def test_information_identities(outcome):
    assert outcome.statement("information_form").reproduced
    assert outcome.statement("noise_free_identity").reproduced


def test_decaying_trajectory_and_printed_law(outcome):
    assert outcome.statement("no_excitation_no_convergence").reproduced
    assert outcome.statement("printed_6_145").reproduced
    assert outcome.all_reproduced
