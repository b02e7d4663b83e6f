"""Ex. 5.2-5, Sugie 2-DOF: the printed K2 fails, the inferred PID passes, q = K1 q_d.

"K1 q_d → q_d" is false for this sinusoid: the steady error is |1 − K1(j)| = 0.2466 rad
(derived), so that book statement is reported not reproduced.
"""

import numpy as np
import pytest

from armcontrol.examples import chapter5_setup, ex_5_2_5

pytestmark = pytest.mark.book


@pytest.fixture(scope="module")
def outcome():
    return ex_5_2_5.run(quick=True)


def test_printed_k2_unstable_inferred_pid_stable(outcome):
    assert not outcome.statement("(5.89)").reproduced
    assert outcome.statement("the inferred PID").reproduced


def test_initial_transient_and_steady_error(outcome):
    assert outcome.statement("initially the torque").reproduced
    assert not outcome.statement("as t → ∞").reproduced
    assert outcome.statement("q = K1 q_d").reproduced
    res = outcome.results["2-DOF (corrected)"]
    late = res.t >= 7.0
    assert np.abs(res.error[late]).max(axis=0) == pytest.approx([0.2466, 0.2466], abs=2e-4)


def test_figures_are_written(outcome, tmp_path):
    chapter5_setup.save_figures(outcome, tmp_path, chapter5_setup.arm())
    assert outcome.files and all(p.exists() and p.stat().st_size > 0 for p in outcome.files)
