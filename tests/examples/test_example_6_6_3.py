"""Ex. 6.6-3: composite adaptive control (table 6.4), consistent and printed updates.

The book gives no numbers; the notes' values (1.041, 1.113) / (1.259, 1.180) on 1 − e^{−2t} are
reproduced, V of (6.159) is non-increasing for the consistent law only (item 46).

Measured here from the runs (θ̂ is the first two entries of the controller state):

* "the tracking error converges to zero" (book): max |e| over the last second below 1e-3 rad on
  every run;
* "the parameter error converges" on the exciting sin t + cos 3t (book): θ̂(4 s) within 5e-3 of
  (m, b) = (1, 1);
* on 1 − e^{−2t} it does not (derived: bounded information): θ̂ more than 0.03 from (1, 1), at
  the notes' (1.041, 1.113) (consistent) and (1.259, 1.180) (printed), to 1e-3.
"""

import numpy as np
import pytest

from armcontrol.examples import run as run_example

pytestmark = [pytest.mark.book, pytest.mark.slow]


@pytest.fixture(scope="module")
def outcome(tmp_path_factory):
    return run_example("6.6-3", out_dir=tmp_path_factory.mktemp("ex_6_6_3"), quick=True)


def test_book_claims(outcome):
    for res in outcome.results.values():
        assert np.abs(res.error[res.t >= res.t[-1] - 1]).max() < 1e-3
    theta = outcome.results["consistent_sin_cos3"].controller_state[-1, :2]
    np.testing.assert_allclose(theta, [1.0, 1.0], atol=5e-3)
    assert outcome.statement("tracking_converges").reproduced
    assert outcome.statement("parameters_converge").reproduced


def test_no_convergence_without_infinite_information(outcome):
    for name, stop in (
        ("consistent_exp", [1.041, 1.113]),
        ("printed_exp", [1.259, 1.180]),
    ):
        theta = outcome.results[name].controller_state[-1, :2]
        assert np.abs(theta - 1.0).max() > 0.03
        np.testing.assert_allclose(theta, stop, atol=1e-3)
    assert outcome.statement("no_excitation_no_convergence").reproduced
    assert outcome.statement("estimates_stop").reproduced


def test_lyapunov_and_filter_identities(outcome):
    assert outcome.statement("consistent_lyapunov").reproduced
    assert outcome.statement("printed_lyapunov").reproduced
    assert outcome.statement("filtering_exact").reproduced
    assert outcome.statement("information_form").reproduced
    assert outcome.all_reproduced


def test_figures(outcome):
    files = outcome.files
    assert len(files) == 3 * 4 and all(f.stat().st_size > 0 for f in files)
