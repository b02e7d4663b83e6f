"""Ex. 7.2-1: DCAL on the two-link arm (20 s, quick or not).

Expected values and their sources:

* the book (图 7.2.2, lost): the tracking errors are asymptotically stable and the mass estimates
  stay bounded; the thresholds are this file's: the windowed peaks of |e| fall, below 1e-8 rad
  on [15, 20] s;
* notes-ch7-8 §2 (their independent RK4 run, dt = 1e-3): max |e| = 0.0359 on t < 1 s, |e|, |ė| <
  4e-9 on [15, 20] s, m̂(2 s) = (0.874, 2.221), m̂(5 s) = (0.8016, 2.2972), m̂ → (0.8, 2.3); with
  the printed (7.31): |e| ≈ 0.38 on [15, 20] s and m̂ → (−6.2, 11.4);
* derived here: V(0) of (7.14) from r(0) = q̇_d(0) = (1, 1) (e(0) = 0), M(0) of the point-mass
  arm (notes §2: M11 = (m1 + m2) + m2 + 2m2, M12 = 2m2, M22 = m2 at q = 0, links 1 m) and
  θ̃(0) = θ = (0.8, 2.3): V(0) = ½ r(0)ᵀM(0)r(0) + ½‖θ‖²/γ = 10.75 + 0.14825; the bound
  ‖θ − θ̂‖ ≤ √(2γV(0)) follows from V̇ ≤ 0.
"""

import math

import numpy as np
import pytest

from armcontrol.control.reduced_computation.desired_compensation import dcal_lyapunov_history
from armcontrol.examples import EXAMPLES, ex_7_2_1
from armcontrol.examples import run as run_example

pytestmark = pytest.mark.book

M1, M2, GAMMA = 0.8, 2.3, 20.0


@pytest.fixture(scope="module")
def outcome(tmp_path_factory):
    return run_example("7.2-1", out_dir=tmp_path_factory.mktemp("ex_7_2_1"), quick=True)


def window(res, a, b, values=None):
    values = res.error if values is None else values
    return np.abs(values[(res.t >= a - 1e-9) & (res.t <= b + 1e-9)]).max()


def v0_by_hand() -> float:
    """V(0) of (7.14): r(0) = (1, 1), e(0) = 0, M(0) of the point-mass arm, θ̃(0) = θ."""
    r0 = np.array([1.0, 1.0])
    M0 = np.array([[M1 + 4 * M2, 2 * M2], [2 * M2, M2]])
    return 0.5 * r0 @ M0 @ r0 + 0.5 * (M1**2 + M2**2) / GAMMA


def test_registered():
    assert EXAMPLES["7.2-1"] == "armcontrol.examples.ex_7_2_1"


@pytest.mark.slow
def test_book_errors_converge_and_estimates_stay_bounded(outcome):
    res = outcome.results["dcal"]
    assert res.t[-1] == pytest.approx(20.0)
    peaks = [window(res, a, b) for a, b in [(0, 1), (1, 5), (5, 10), (10, 15), (15, 20)]]
    assert np.all(np.diff(peaks) < 0)
    assert peaks[-1] < 1e-8  # notes: < 4e-9
    assert window(res, 15, 20, res.error_rate) < 1e-7
    V0 = v0_by_hand()
    assert V0 == pytest.approx(10.89825, abs=1e-9)
    drift = np.linalg.norm(res.controller_state - [M1, M2], axis=1).max()
    assert drift <= math.sqrt(2 * GAMMA * V0)
    assert outcome.statement("errors_converge").reproduced
    assert outcome.statement("estimates_bounded").reproduced
    assert sum(s.source == "book" for s in outcome.statements) == 2


@pytest.mark.slow
def test_lyapunov_function_is_non_increasing_from_its_hand_value(outcome):
    res = outcome.results["dcal"]
    V = dcal_lyapunov_history(ex_7_2_1.controller(), ex_7_2_1.setup.arm(), res)
    assert V[0] == pytest.approx(v0_by_hand(), rel=1e-9)
    assert np.diff(V).max() <= 1e-9 * V[0]
    assert outcome.statement("lyapunov").reproduced


@pytest.mark.slow
def test_numbers_of_the_notes(outcome):
    res = outcome.results["dcal"]
    t, theta = res.t, res.controller_state
    assert np.abs(res.error[t <= 1]).max() == pytest.approx(0.0359, abs=5e-4)
    assert theta[-1] == pytest.approx([M1, M2], abs=1e-6)
    assert theta[np.argmin(abs(t - 2))] == pytest.approx([0.874, 2.221], abs=2e-3)
    assert theta[np.argmin(abs(t - 5))] == pytest.approx([0.8016, 2.2972], abs=2e-4)
    assert outcome.statement("estimates_converge").reproduced


@pytest.mark.slow
def test_printed_regressor_does_not_converge(outcome):
    printed = outcome.results["dcal_printed"]
    assert printed.t[-1] == pytest.approx(20.0)
    assert window(printed, 15, 20) == pytest.approx(0.38, abs=0.01)  # notes: ≈ 0.38
    assert printed.controller_state[-1] == pytest.approx([-6.2, 11.4], abs=0.1)
    assert outcome.statement("printed_diverges").reproduced


@pytest.mark.slow
def test_regressor_table_made_before_the_run_gives_the_torque(outcome):
    res = outcome.results["dcal"]
    tau = ex_7_2_1.offline_torque(ex_7_2_1.controller(), res)
    assert np.abs(tau - res.torque).max() < 1e-9 * np.abs(res.torque).max()
    assert outcome.statement("offline_regressor").reproduced


@pytest.mark.slow
def test_figures(outcome):
    names = {(f.parent.name, f.name) for f in outcome.files}
    for folder in ("dcal", "dcal_printed_7_31"):
        assert {(folder, "errors.png"), (folder, "states.png")} <= names
    assert all(f.stat().st_size > 1000 for f in outcome.files)
