"""Ex. 7.3-1: the adaptive robust controller on the two-link arm, 60 s (quick or not).

Expected values and their sources:

* the book (图 7.3.2, lost): position and velocity errors asymptotically stable, the bound
  estimates bounded; the thresholds are this file's (windowed peaks of |e| fall; |ė|'s last
  window below 10% of the first second's; θ̂ never decreases, its updates (7.98) being ≥ 0);
* notes-ch7-8 §2 (their independent run, dt = 5e-4, ‖r‖ form): max |e| 0.14 on [15, 20] s,
  0.048 on [50, 60] s; θ̂(20) = (43.8, 18.6, 19.0), θ̂(60) = (64.0, 19.7, 20.4); |τ| ≤ 63; the
  per-joint form 0.13 on [15, 20] s;
* derived here: ε(t) = ε(0)e^{−k_ε t} (7.74) with ε(0) = 1, k_ε = 0.001.
"""

import numpy as np
import pytest

from armcontrol.examples import EXAMPLES
from armcontrol.examples import run as run_example

pytestmark = pytest.mark.book

EDGES = [0, 1, 5, 10, 15, 20, 30, 40, 50, 60]


@pytest.fixture(scope="module")
def outcome(tmp_path_factory):
    return run_example("7.3-1", out_dir=tmp_path_factory.mktemp("ex_7_3_1"), quick=True)


def window(res, a, b, values=None):
    values = res.error if values is None else values
    return np.abs(values[(res.t >= a - 1e-9) & (res.t <= b + 1e-9)]).max()


def test_registered():
    assert EXAMPLES["7.3-1"] == "armcontrol.examples.ex_7_3_1"


@pytest.mark.slow
def test_book_errors_converge_and_bounds_stay_bounded(outcome):
    res = outcome.results["arc_norm"]
    assert res.t[-1] == pytest.approx(60.0)
    peaks = [window(res, a, b) for a, b in zip(EDGES[:-1], EDGES[1:], strict=True)]
    assert np.all(np.diff(peaks) < 0)
    peaks_d = [window(res, a, b, res.error_rate) for a, b in [(0, 1), (50, 60)]]
    assert peaks_d[1] < 0.1 * peaks_d[0]
    theta = res.controller_state[:, :3]
    assert np.all(np.diff(theta, axis=0) >= -1e-12) and np.all(np.isfinite(theta))
    for key in ("position_converges", "velocity_converges", "estimates_bounded"):
        assert outcome.statement(key).reproduced, key
    assert sum(s.source == "book" for s in outcome.statements) == 3


@pytest.mark.slow
def test_numbers_of_the_notes(outcome):
    res = outcome.results["arc_norm"]
    assert window(res, 15, 20) == pytest.approx(0.14, abs=5e-3)
    assert window(res, 50, 60) == pytest.approx(0.048, abs=2e-3)
    z = res.controller_state
    assert z[np.argmin(abs(res.t - 20)), :3] == pytest.approx([43.8, 18.6, 19.0], abs=0.1)
    assert z[-1, :3] == pytest.approx([64.0, 19.7, 20.4], abs=0.1)
    assert np.abs(res.torque).max() == pytest.approx(63, abs=0.5)
    per_joint = outcome.results["arc_per_joint"]
    assert window(per_joint, 15, 20) == pytest.approx(0.13, abs=5e-3)
    assert outcome.statement("per_joint_converges").reproduced


@pytest.mark.slow
def test_epsilon_decays_exponentially(outcome):
    res = outcome.results["arc_norm"]
    eps = res.controller_state[:, 3]
    np.testing.assert_allclose(eps, np.exp(-0.001 * res.t), rtol=0, atol=1e-12)
    assert outcome.statement("epsilon_decay").reproduced


@pytest.mark.slow
def test_lyapunov_and_residual_set(outcome):
    assert outcome.statement("lyapunov").reproduced
    s = outcome.statement("residual_set")
    assert s.reproduced, s.measured
    assert "the run ends first" not in s.measured


@pytest.mark.slow
def test_figures(outcome):
    folders = {f.parent.name for f in outcome.files}
    assert folders == {"arc_r", "arc_r_i_7_95"}
    assert all(f.stat().st_size > 1000 for f in outcome.files)
