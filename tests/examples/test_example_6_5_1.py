"""Ex. 6.5-1: Slotine–Li on q_d = 1 − e^{−2t} (single link); the book's claims and the
corrected PE argument (notes §5 item 41), with the documented defaults of ex. 6.5-2.

Expected values and their sources:

* Y_d = [q̈_d, q̇_d] = [−4e^{−2t}, 2e^{−2t}] for τ = m q̈ + b q̇ (derived): Y_dᵀY_d =
  e^{−4t}[[16, −8], [−8, 4]], eigenvalues {0, 20e^{−4t}}, so the window integral over
  [t, t + 2π] has eigenvalues {0, 5e^{−4t}(1 − e^{−8π})}: 5.0000 at t = 0, 1.677e-03 at t = 2;
* "the tracking error still converges to zero and the estimates stay bounded" (book): max |e|
  over the last 2 s below 1e-4 rad, |θ̂| < 10;
* "the estimates do not converge to (m, b) = (1, 1)" (book): θ̂(6 s) more than 0.1 away from
  them on each entry; they freeze at (1.3383, 1.5382) (notes-ch5-6's values), to 2e-4.
"""

import numpy as np
import pytest

from armcontrol.examples import run as run_example

pytestmark = [pytest.mark.book, pytest.mark.slow]


@pytest.fixture(scope="module")
def outcome(tmp_path_factory):
    return run_example("6.5-1", out_dir=tmp_path_factory.mktemp("ex_6_5_1"), quick=True)


def test_book_claims_reproduced(outcome):
    res = outcome.results["no_excitation"]
    assert np.abs(res.error[res.t >= res.t[-1] - 2]).max() < 1e-4
    assert np.abs(res.controller_state).max() < 10
    assert np.all(np.abs(res.controller_state[-1] - 1.0) > 0.1)
    assert outcome.statement("not_persistently_exciting").reproduced
    assert outcome.statement("error_converges").reproduced
    assert outcome.statement("estimates_not_true").reproduced


def test_corrected_regressor_and_eigenvalues(outcome):
    s = outcome.statement("regressor")
    assert s.reproduced
    window = {t: 5 * np.exp(-4 * t) * (1 - np.exp(-8 * np.pi)) for t in (0.0, 2.0)}
    assert window[0.0] == pytest.approx(5.0, abs=1e-9)
    measured = outcome.statement("not_persistently_exciting").measured
    assert f"(0, {window[0.0]:.4f})" in measured and f"{window[2.0]:.3e}" in measured


def test_estimates_freeze_at_the_notes_values(outcome):
    theta = outcome.results["no_excitation"].controller_state[-1]
    assert theta == pytest.approx([1.3383, 1.5382], abs=2e-4)
    assert outcome.all_reproduced


def test_figures(outcome):
    files = outcome.files
    assert {f.name for f in files} == {
        "errors.png",
        "torques.png",
        "estimates.png",
        "excitation.png",
    }
    assert all(f.stat().st_size > 0 for f in files)
