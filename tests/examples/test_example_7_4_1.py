"""Ex. 7.4-1 (quick run): RLED corrective control of the single link.

The translation's figure 7.4.3 is lost; its claim (asymptotically stable tracking) is a
statement of the example. The numbers checked here: the closed-form values derived in the test
from (7.125)–(7.128) corrected (η(0), u_E(0)), and the windowed errors of the notes' authors'
independent simulation (notes-ch7-8 §2, 示例 7.4-1: max|e| 0.280 on [0, 1] s, 0.219 on [1, 3] s,
0.0168 on [3, 6] s, 2.7e-4 on [6, 10] s; u_E(0) = 1.74 V, max|u_E| ≈ 20 V, max|I| ≈ 3.97 A).
"""

import numpy as np
import pytest

from armcontrol.examples import EXAMPLES
from armcontrol.examples import ex_7_4_1 as example

pytestmark = pytest.mark.book


@pytest.fixture(scope="module")
def outcome():
    return example.run(quick=True)


@pytest.mark.slow
def test_every_statement_reproduced(outcome):
    failed = [s.text for s in outcome.statements if not s.reproduced]
    assert not failed, outcome.verdict
    assert any(s.source == "book" for s in outcome.statements)
    assert "NOT REPRODUCED" not in outcome.verdict


@pytest.mark.slow
def test_closed_form_start(outcome):
    """At t = 0: q = q̇ = I = 0, q_d = sin t. u_L(0) = m̄K_Lv = 6 N·m → I_d(0) = 3 A; q̈(0) = 0,
    u̇_L(0) = m̄(q⃛_d + K_Lp ė) = 1.2(−1 + 5) = 4.8 → u_E(0) = L_a(4.8/2 + 5·3) = 1.74 V."""
    res = outcome.results[example.RUN]
    assert res.torque[0, 0] == pytest.approx(0.1 * (4.8 / 2 + 5 * 3), abs=1e-12)


def test_numbers_of_the_independent_simulation(outcome):
    res = outcome.results[example.RUN]
    t, e = res.t, np.abs(res.error[:, 0])
    for (a, b), expected in zip([(0, 1), (1, 3), (3, 6)], [0.280, 0.219, 0.0168], strict=True):
        assert e[(t >= a) & (t <= b)].max() == pytest.approx(expected, rel=0.01)
    assert np.abs(res.state[:, 2]).max() == pytest.approx(3.97, abs=0.01)
    assert np.abs(res.torque).max() == pytest.approx(20.0, abs=0.1)


@pytest.mark.slow
def test_full_run_and_figures(tmp_path):
    out = example.run(out_dir=tmp_path)
    assert out.all_reproduced, out.verdict
    res = out.results[example.RUN]
    late = np.abs(res.error[res.t >= 6.0, 0]).max()
    assert late == pytest.approx(2.7e-4, rel=0.02)
    names = {p.name for p in out.files}
    assert {"figure_7_4_3.png", "plant_states.png", "errors.png"} <= names
    assert all(p.stat().st_size > 0 for p in out.files)


def test_registered():
    assert EXAMPLES.get("7.4-1") == "armcontrol.examples.ex_7_4_1"
