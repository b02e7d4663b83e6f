"""Ex. 7.4-1 (quick run, 6 s; the full 10 s once): RLED corrective control of the single link.

Expected values and their sources:

* the book (fig. 7.4.3, lost): the tracking error is asymptotically stable; the thresholds are
  this file's (windowed peaks fall, the last below 10% of the first);
* derived here from (7.125)–(7.128) corrected, at t = 0 (q = q̇ = I = 0, q_d = sin t):
  u_L(0) = m̄K_Lv = 6 N·m, I_d(0) = η(0) = 3 A, q̈(0) = 0, u̇_L(0) = m̄(−1 + K_Lp) = 4.8, so
  u_E(0) = L_a(4.8/2 + 5·3) = 1.74 V; η(t) = η(0)e^{−K_Ep t} (7.114);
* notes-ch7-8 §2 (示例 7.4-1, their independent run, dt = 1e-4): max |e| 0.280 on [0, 1] s,
  0.219 on [1, 3] s, 0.0168 on [3, 6] s, 2.7e-4 on [6, 10] s; max |u_E| ≈ 20 V, max |I| ≈ 3.97 A.
"""

import numpy as np
import pytest

from armcontrol.examples import EXAMPLES
from armcontrol.examples import ex_7_4_1 as example
from armcontrol.examples import run as run_example

pytestmark = pytest.mark.book

MBAR, KLV, KLP, KEP, KT, LA = 1.2, 5.0, 5.0, 5.0, 2.0, 0.1


@pytest.fixture(scope="module")
def outcome():
    return run_example("7.4-1", quick=True)


def test_registered():
    assert EXAMPLES.get("7.4-1") == "armcontrol.examples.ex_7_4_1"


@pytest.mark.slow
def test_book_tracking_error_converges(outcome):
    res = outcome.results["corrective"]
    t, e = res.t, np.abs(res.error[:, 0])
    peaks = [e[(t >= a) & (t <= b)].max() for a, b in [(0, 1), (1, 3), (3, 6)]]
    assert np.all(np.diff(peaks) < 0) and peaks[-1] < 0.1 * peaks[0]
    assert outcome.statement("tracking_converges").reproduced
    assert "NOT REPRODUCED" not in outcome.verdict


@pytest.mark.slow
def test_closed_form_start_and_current_error(outcome):
    res = outcome.results["corrective"]
    eta0 = MBAR * KLV / KT
    assert eta0 == pytest.approx(3.0)
    u_rate0 = MBAR * (-1.0 + KLP)
    assert res.torque[0, 0] == pytest.approx(LA * (u_rate0 / KT + KEP * eta0), abs=1e-12)
    assert res.torque[0, 0] == pytest.approx(1.74, abs=1e-12)
    eta = example.controller().signals(res, example.reference())["current_error"][:, 0]
    np.testing.assert_allclose(eta, eta0 * np.exp(-KEP * res.t), rtol=0, atol=1e-8 * eta0)
    for key in ("current_error_decay", "voltage_at_start", "torque_rate", "lyapunov"):
        assert outcome.statement(key).reproduced, key
    assert outcome.statement("printed_coupling_bound").reproduced


@pytest.mark.slow
def test_numbers_of_the_independent_simulation(outcome):
    res = outcome.results["corrective"]
    t, e = res.t, np.abs(res.error[:, 0])
    for (a, b), expected in zip([(0, 1), (1, 3), (3, 6)], [0.280, 0.219, 0.0168], strict=True):
        assert e[(t >= a) & (t <= b)].max() == pytest.approx(expected, rel=0.01)
    assert np.abs(res.state[:, 2]).max() == pytest.approx(3.97, abs=0.01)
    assert np.abs(res.torque).max() == pytest.approx(20.0, abs=0.1)
    assert outcome.statement("moderate_drive").reproduced


@pytest.mark.slow
def test_full_run_and_figures(tmp_path):
    out = run_example("7.4-1", out_dir=tmp_path)
    assert out.all_reproduced, out.verdict
    res = out.results["corrective"]
    assert res.t[-1] == pytest.approx(10.0)
    assert np.abs(res.error[res.t >= 6.0, 0]).max() == pytest.approx(2.7e-4, rel=0.02)
    names = {p.name for p in out.files}
    assert {"figure_7_4_3.png", "plant_states.png", "errors.png"} <= names
    assert all(p.stat().st_size > 1000 for p in out.files)
