"""Ex. 7.4-2 (quick run, 6 s; the full 10 s once): RLFJ corrective control of the single joint.

Expected values and their sources:

* the book (fig. 7.4.6, lost): the tracking error is asymptotically stable; the thresholds are
  this file's (windowed peaks fall, the last below 10% of the first);
* derived here from (7.157)–(7.164) corrected, at t = 0 (all states 0, q_d = sin t): q̈ = q⃛ = 0,
  u_L = m̄K_Lv = 6, u̇_L = m̄(−1 + K_Lp) = 4.8, ü_L = −m̄K_Lv = −6, so η(0) = 6, η̇(0) = 4.8 and
  u_F(0) = (J/K)(ü_L + K_Fv η̇ + K_Fp η) = 0.02·102 = 2.04 N·m; η solves
  η̈ + K_Fv η̇ + K_Fp η = 0, roots s = −5 ± √15, written out below;
* notes-ch7-8 §2 (示例 7.4-2, their independent run, dt = 1e-4): η_F(0) = 5.0, η̇_F(0) = 4.0 for
  the scaled η_F = η/m̄; max |e| 0.55 on [0, 1] and [1, 3] s, 0.167 on [3, 6] s, 8.7e-3 on
  [6, 10] s; max |u_F| ≈ 13.4.
"""

import math

import numpy as np
import pytest

from armcontrol.examples import EXAMPLES
from armcontrol.examples import ex_7_4_2 as example
from armcontrol.examples import run as run_example

pytestmark = pytest.mark.book

MBAR, KLV, KLP, KFP, KFV, J, K = 1.2, 5.0, 5.0, 10.0, 10.0, 0.2, 10.0


@pytest.fixture(scope="module")
def outcome():
    return run_example("7.4-2", quick=True)


def test_registered():
    assert EXAMPLES.get("7.4-2") == "armcontrol.examples.ex_7_4_2"


@pytest.mark.slow
def test_book_tracking_error_converges(outcome):
    res = outcome.results["corrective"]
    t, e = res.t, np.abs(res.error[:, 0])
    peaks = [e[(t >= a) & (t <= b)].max() for a, b in [(0, 2.5), (2.5, 5), (5, 6)]]
    assert np.all(np.diff(peaks) < 0) and peaks[-1] < 0.1 * peaks[0]
    assert outcome.statement("tracking_converges").reproduced


@pytest.mark.slow
def test_closed_form_start_and_torque_error(outcome):
    res = outcome.results["corrective"]
    eta0, eta1 = MBAR * KLV, MBAR * (KLP - 1.0)
    assert res.torque[0, 0] == pytest.approx(J / K * (-MBAR * KLV + KFV * eta1 + KFP * eta0),
                                             abs=1e-12)  # fmt: skip
    assert res.torque[0, 0] == pytest.approx(2.04, abs=1e-12)
    sig = example.controller().signals(res, example.reference())
    assert sig["torque_error"][0, 0] / MBAR == pytest.approx(5.0, abs=1e-12)  # notes: η_F(0)
    assert sig["torque_error_rate"][0, 0] / MBAR == pytest.approx(4.0, abs=1e-12)
    # η(t) = c1 e^{s1 t} + c2 e^{s2 t}, s = −5 ± √15, from η(0), η̇(0)
    s1, s2 = -5 + math.sqrt(15), -5 - math.sqrt(15)
    c1 = (eta1 - s2 * eta0) / (s1 - s2)
    closed = c1 * np.exp(s1 * res.t) + (eta0 - c1) * np.exp(s2 * res.t)
    np.testing.assert_allclose(sig["torque_error"][:, 0], closed, rtol=0, atol=1e-8 * eta0)
    for key in ("torque_error_decay", "torque_at_start", "torque_second_rate", "lyapunov"):
        assert outcome.statement(key).reproduced, key


@pytest.mark.slow
def test_numbers_of_the_independent_simulation(outcome):
    res = outcome.results["corrective"]
    t, e = res.t, np.abs(res.error[:, 0])
    for (a, b), expected in zip([(0, 1), (1, 3), (3, 6)], [0.55, 0.55, 0.167], strict=True):
        assert e[(t >= a) & (t <= b)].max() == pytest.approx(expected, rel=0.01)
    assert outcome.statement("moderate_drive").reproduced


@pytest.mark.slow
def test_full_run_and_figures(tmp_path):
    out = run_example("7.4-2", out_dir=tmp_path)
    assert out.all_reproduced, out.verdict
    res = out.results["corrective"]
    assert res.t[-1] == pytest.approx(10.0)
    assert np.abs(res.error[res.t >= 6.0, 0]).max() == pytest.approx(8.7e-3, rel=0.02)
    assert np.abs(res.torque).max() == pytest.approx(13.4, abs=0.05)
    names = {p.name for p in out.files}
    assert {"figure_7_4_6.png", "plant_states.png", "errors.png"} <= names
    assert all(p.stat().st_size > 1000 for p in out.files)
