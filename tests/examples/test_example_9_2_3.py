"""Ex. 9.2-3 (quick run): stiffness control on the incline reaches v_d = 3 m and ≈ 2 N in
about 4 s with the corrected u_d = 0.9071; the printed 0.3414 never touches.

Expected values and their sources:

* "v_d = 3 m and a normal force of about 2 N in about 4 s" (book, fig. 9.2.7's text): 2 %
  settling of v ≤ 4.5 s, of f₁ ≤ 4 s;
* u_d from (9.50) 2 = 10(u_d − 1/√2): 0.9071, not the printed 0.3414 (derived in the test);
* the steady state (9.43)–(9.44): u_ss = (k_p u_d + k_e u_e)/(k_p + k_e),
  f_ss = k_p k_e/(k_p + k_e)(u_d − u_e) = 1.9802 N (derived in the test);
* v(t) of v̈ + 10v̇ + 10v = 30 from rest at 0 (derived in the test, closed form with the poles
  −5 ± √15), equal to the notes' simulation v(1…5) = 1.8866, 2.6393, 2.8831, 2.9621, 2.9877
  and its 2 % settling time 3.59 s (notes-ch9-10-app §2);
* from 5 mm inside: f₁(0) = k_e·5 mm = 5 N (derived); from q(0) = 0 the first contact at
  1.46 s (the notes' simulation, notes-ch9-10-app §2), to 0.02 s.
"""

import math

import numpy as np
import pytest

from armcontrol.examples import ex_9_2_3 as example
from armcontrol.examples import run as run_example

pytestmark = pytest.mark.book

KP, KE, U_E = 10.0, 1000.0, 1 / math.sqrt(2)
U_D = U_E + 2.0 / KP  # (9.50)


@pytest.fixture(scope="module")
def outcome():
    return run_example("9.2-3", quick=True)


def v_closed_form(t):
    """v̈ + 10v̇ + 10v = 30, v(0) = v̇(0) = 0: v = 3 + (3/(r₁ − r₂))(r₂e^(r₁t) − r₁e^(r₂t))."""
    r1, r2 = -5 + math.sqrt(15), -5 - math.sqrt(15)
    return 3.0 + 3.0 * (r2 * np.exp(r1 * t) - r1 * np.exp(r2 * t)) / (r1 - r2)


@pytest.mark.slow
def test_every_statement_reproduced(outcome):
    assert outcome.all_reproduced, outcome.verdict
    book = [s.key for s in outcome.statements if s.source == "book"]
    assert book == ["tangential_in_4_s", "force_in_4_s"]


def test_u_d_and_the_steady_force():
    assert example.U_D == pytest.approx(U_D)
    assert example.U_D == pytest.approx(0.9071, abs=1e-4)
    assert example.U_D_PRINTED == pytest.approx(0.2 + math.sqrt(2) / 10, abs=1e-4)
    assert KP * KE / (KP + KE) * (U_D - U_E) == pytest.approx(1.9802, abs=1e-4)  # (9.44)


@pytest.mark.slow
def test_the_main_run(outcome):
    r = outcome.results["on_incline"]
    u = (r.q[:, 0] - r.q[:, 1]) / math.sqrt(2)
    v = (r.q[:, 0] + r.q[:, 1]) / math.sqrt(2)
    f1 = r.contact.along(example.NORMAL)[0]
    u_ss = (KP * U_D + KE * U_E) / (KP + KE)
    f_ss = KP * KE / (KP + KE) * (U_D - U_E)
    assert u[-1] == pytest.approx(u_ss, abs=1e-7)
    assert f1[-1] == pytest.approx(f_ss, abs=1e-4)
    assert np.abs(v - v_closed_form(r.t)).max() < 1e-8
    for t, value in ((1, 1.8866), (2, 2.6393), (3, 2.8831), (4, 2.9621), (5, 2.9877)):
        assert v[int(t * 1000)] == pytest.approx(value, abs=1e-4)
    settle = r.t[np.nonzero(np.abs(v - 3.0) > 0.06)[0][-1]]
    assert settle == pytest.approx(3.59, abs=0.01)  # the notes' 2 % settling time
    assert settle <= 4.5  # the book's "about 4 s"


@pytest.mark.slow
def test_the_other_starts(outcome):
    inside = outcome.results["inside"].contact.along(example.NORMAL)[0]
    assert inside[0] == pytest.approx(KE * 0.005, abs=1e-9)  # 5 N
    zero = outcome.results["from_zero"]
    first = zero.t[np.argmax(zero.contact.in_contact[:, 0])]
    assert first == pytest.approx(1.46, abs=0.02)
    assert not outcome.results["printed_u_d"].contact.in_contact.any()


@pytest.mark.slow
def test_mujoco_reaches_the_same_steady_state(outcome):
    mj = outcome.results["mujoco"]
    assert mj.info["loop"] == "mujoco"
    f_ss = KP * KE / (KP + KE) * (U_D - U_E)
    assert mj.contact.along(example.NORMAL)[0][-1] == pytest.approx(f_ss, abs=2e-3)
    assert (mj.q[-1, 0] + mj.q[-1, 1]) / math.sqrt(2) == pytest.approx(3.0, abs=1e-2)
