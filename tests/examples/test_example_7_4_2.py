"""Ex. 7.4-2 (quick run): RLFJ corrective control of the single flexible joint.

The translation's figure 7.4.6 is lost; its claim (asymptotically stable tracking) is a
statement of the example. The numbers checked here: the closed-form start derived in the test
from (7.157)–(7.164) corrected, and the values of the notes' authors' independent simulation
(notes-ch7-8 §2, 示例 7.4-2: η_F(0) = 5.0 and η̇_F(0) = 4.0 for the scaled η_F = η/m̄; max|e|
0.55 on [0, 1] and [1, 3] s, 0.167 on [3, 6] s, 8.7e-3 on [6, 10] s; u_F(0) = 2.04,
max|u_F| ≈ 13.4).
"""

import numpy as np
import pytest

from armcontrol.examples import EXAMPLES
from armcontrol.examples import ex_7_4_2 as example

pytestmark = pytest.mark.book


@pytest.fixture(scope="module")
def outcome():
    return example.run(quick=True)


@pytest.mark.slow
def test_every_statement_reproduced(outcome):
    failed = [s.text for s in outcome.statements if not s.reproduced]
    assert not failed, outcome.verdict
    assert any(s.source == "book" for s in outcome.statements)


@pytest.mark.slow
def test_closed_form_start(outcome):
    """At t = 0 (all states 0, q_d = sin t): q̈ = q⃛ = 0, u_L = m̄K_Lv = 6, u̇_L = m̄(−1 + K_Lp) =
    4.8, ü_L = m̄(0 − K_Lv) = −6, so u_F(0) = (J/K)(ü_L + K_Fv η̇ + K_Fp η) = 0.02·102 = 2.04."""
    res = outcome.results[example.RUN]
    assert res.torque[0, 0] == pytest.approx(0.02 * (-6.0 + 10 * 4.8 + 10 * 6.0), abs=1e-12)
    sig = example.controller().signals(res.slice(1), example.reference())
    mbar = 1.2
    assert sig["torque_error"][0, 0] / mbar == pytest.approx(5.0, abs=1e-12)
    assert sig["torque_error_rate"][0, 0] / mbar == pytest.approx(4.0, abs=1e-12)


def test_numbers_of_the_independent_simulation(outcome):
    res = outcome.results[example.RUN]
    t, e = res.t, np.abs(res.error[:, 0])
    for (a, b), expected in zip([(0, 1), (1, 3), (3, 6)], [0.55, 0.55, 0.167], strict=True):
        assert e[(t >= a) & (t <= b)].max() == pytest.approx(expected, rel=0.01)


@pytest.mark.slow
def test_full_run_and_figures(tmp_path):
    out = example.run(out_dir=tmp_path)
    assert out.all_reproduced, out.verdict
    res = out.results[example.RUN]
    assert np.abs(res.error[res.t >= 6.0, 0]).max() == pytest.approx(8.7e-3, rel=0.02)
    assert np.abs(res.torque).max() == pytest.approx(13.4, abs=0.05)
    names = {p.name for p in out.files}
    assert {"figure_7_4_6.png", "plant_states.png", "errors.png"} <= names


def test_registered():
    assert EXAMPLES.get("7.4-2") == "armcontrol.examples.ex_7_4_2"
