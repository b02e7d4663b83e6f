"""Ex. 9.2-3 (quick run): stiffness control on the incline reaches v_d = 3 m and ≈ 2 N in
about 4 s with the corrected u_d = 0.9071; the printed 0.3414 never touches."""

import numpy as np
import pytest

from armcontrol.examples import ex_9_2_3 as example

pytestmark = pytest.mark.book


@pytest.fixture(scope="module")
def outcome():
    return example.run(quick=True)


@pytest.mark.slow
def test_every_statement_reproduced(outcome):
    failed = [s.text for s in outcome.statements if not s.reproduced]
    assert not failed, outcome.verdict
    assert sum(s.source == "book" for s in outcome.statements) == 2


def test_u_d_and_the_steady_force():
    # (9.50): 2 = 10(u_d − 1/√2) gives 0.9071, not the printed 0.3414
    assert example.U_D == pytest.approx(0.2 + 1 / np.sqrt(2))
    assert example.U_D == pytest.approx(0.9071, abs=1e-4)
    kp, ke = 10.0, 1000.0
    f_ss = kp * ke / (kp + ke) * 0.2  # (9.44): 1.9802 N
    assert f_ss == pytest.approx(1.9802, abs=1e-4)


@pytest.mark.slow
def test_the_notes_simulation(outcome):
    """v(t) and the 2 % settling time of the notes' simulation (notes §2, [derived]):
    v(1, 2, 3, 4, 5) = 1.8866, 2.6393, 2.8831, 2.9621, 2.9877; settling 3.59 s."""
    r = outcome.results["u_d = 0.9071, q(0) on the incline"]
    v = (r.q[:, 0] + r.q[:, 1]) / np.sqrt(2)
    for t, value in ((1, 1.8866), (2, 2.6393), (3, 2.8831), (4, 2.9621), (5, 2.9877)):
        assert v[int(t * 1000)] == pytest.approx(value, abs=1e-4)
    settle = dict((q, v) for _, q, v in outcome.metrics if _ == "u_d = 0.9071, q(0) on the incline")
    assert float(settle["v 2 % settling [s]"]) == pytest.approx(3.59, abs=0.01)
