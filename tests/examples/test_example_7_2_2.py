"""Ex. 7.2-2: the RCL on the two-link arm (quick: 5 of the 10 periods).

Expected values and their sources:

* the book (图 7.2.4, lost): position and velocity errors both asymptotically stable; the
  thresholds are this file's (the peak per period falls, the last below 10% of the first);
* notes-ch7-8 §2 (their independent RK4 run with a delay buffer, N = 6284 steps a period): max
  |e| per period 1.000, 0.272, 0.184, 0.124, 0.083; max |ė| in periods 2, 3: 0.25, 0.21; û_d
  keeps a jump of k_L r(0) at every t = jT;
* derived here: r(0) = ė(0) + e(0) = q̇_d(0) + q_d(0) = (1, 0) + (0, 1) = (1, 1), so the jump is
  k_L r(0) = (50, 50) N·m; V(0) of (7.48) = ½r(0)ᵀM(0)r(0) + ½k_p‖e(0)‖² + (1/2k_L)∫_{−T}^0
  ‖u_d‖² (û_d = 0 before t = 0), with M and u_d (7.34) of the point-mass arm written out below
  (notes §2's closed form, not the library's dynamics); ‖e(t)‖ ≤ √(2V(0)/k_p) follows from
  V̇ ≤ −k_p‖e‖².
"""

import math

import numpy as np
import pytest

from armcontrol.examples import EXAMPLES
from armcontrol.examples import run as run_example

pytestmark = pytest.mark.book

M1, M2, G, GAIN = 0.8, 2.3, 9.8, 50.0
T, N = 2 * math.pi, 6283


@pytest.fixture(scope="module")
def outcome(tmp_path_factory):
    return run_example("7.2-2", out_dir=tmp_path_factory.mktemp("ex_7_2_2"), quick=True)


def per_period(res, values, periods=5):
    return [np.abs(values[(res.t >= j * T - 1e-9) & (res.t <= (j + 1) * T + 1e-9)]).max()
            for j in range(periods)]  # fmt: skip


def u_d_closed_form(t):
    """(7.34) for q_d = (sin t, cos t) on the arm of notes §2 (a1 = a2 = 1, point masses)."""
    q1, q2 = np.sin(t), np.cos(t)
    v1, v2 = np.cos(t), -np.sin(t)
    a1, a2 = -np.sin(t), -np.cos(t)
    c2, s2 = np.cos(q2), np.sin(q2)
    m11 = (M1 + M2) + M2 + 2 * M2 * c2
    m12 = M2 + M2 * c2
    u1 = m11 * a1 + m12 * a2 - M2 * s2 * (2 * v1 * v2 + v2**2)
    u1 += (M1 + M2) * G * np.cos(q1) + M2 * G * np.cos(q1 + q2)
    u2 = m12 * a1 + M2 * a2 + M2 * s2 * v1**2 + M2 * G * np.cos(q1 + q2)
    return np.column_stack([u1, u2])


def test_registered():
    assert EXAMPLES["7.2-2"] == "armcontrol.examples.ex_7_2_2"


@pytest.mark.slow
def test_book_position_and_velocity_errors_fall_as_in_the_notes(outcome):
    res = outcome.results["rcl"]
    assert res.t[-1] == pytest.approx(5 * T, abs=1e-6)
    peaks = per_period(res, res.error)
    np.testing.assert_allclose(peaks, [1.000, 0.272, 0.184, 0.124, 0.083], atol=2e-3)
    assert np.all(np.diff(peaks) < 0) and peaks[-1] < 0.1 * peaks[0]
    peaks_d = per_period(res, res.error_rate)
    assert np.all(np.diff(peaks_d) < 0)
    np.testing.assert_allclose(peaks_d[1:3], [0.25, 0.21], atol=0.01)
    assert outcome.statement("position_converges").reproduced
    assert outcome.statement("velocity_converges").reproduced


@pytest.mark.slow
def test_learned_torque_jumps_by_k_l_r0_at_each_boundary(outcome):
    res = outcome.results["rcl"]
    r = res.error_rate + res.error  # (7.6), Λ = I
    assert r[0] == pytest.approx([1.0, 1.0], abs=1e-12)
    applied = res.controller_state[:, :2] + GAIN * r  # û_d(t) = û_d(t − T) + k_L r (7.37)
    for j in range(1, 5):
        assert applied[j * N] - applied[j * N - 1] == pytest.approx([50.0, 50.0], rel=0.01)
    assert outcome.statement("boundary_jump").reproduced


@pytest.mark.slow
def test_error_stays_within_the_lyapunov_bound(outcome):
    res = outcome.results["rcl"]
    Ts = T / N
    u_d = u_d_closed_form(np.arange(N) * Ts)
    M0 = np.array([[M1 + 4 * M2, 2 * M2], [2 * M2, M2]])  # at q = 0
    V0 = 0.5 * np.ones(2) @ M0 @ np.ones(2) + 0.5 * GAIN * 1.0 + Ts * np.sum(u_d**2) / (2 * GAIN)
    metrics = {quantity: value for _, quantity, value in outcome.metrics}
    assert float(metrics["V(0)"]) == pytest.approx(V0, rel=1e-4)  # printed to 5 digits
    assert np.linalg.norm(res.error, axis=1).max() <= math.sqrt(2 * V0 / GAIN)
    assert outcome.statement("lyapunov").reproduced
    assert outcome.statement("theory_bound").reproduced
    assert outcome.statement("learns_u_d").reproduced


@pytest.mark.slow
def test_figures_show_the_applied_learned_torque(outcome):
    names = {f.name for f in outcome.files}
    assert {"errors.png", "states.png", "torques.png"} <= names
    assert all(f.parent.name == "rcl" and f.stat().st_size > 1000 for f in outcome.files)
