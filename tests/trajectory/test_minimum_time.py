"""Minimum-time bang-bang motion, book §4.2.4 (4.17)–(4.21)."""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from trajectory_checks import central_difference, jumps

from armcontrol.trajectory import LSPB, MinimumTime


@pytest.mark.book
def test_notes_example():
    """Δq = 1, a_M = 2: t_f = 1.41421, t_s = 0.70711 (notes-ch4 §4 item 4)."""
    traj = MinimumTime.create(0.0, 1.0, 2.0)
    assert traj.final_time[0] == pytest.approx(1.41421, abs=1e-5)
    assert traj.switch_time[0] == pytest.approx(0.70711, abs=1e-5)
    assert traj.peak_velocity[0] == pytest.approx(math.sqrt(2.0))
    assert traj(traj.switch_time[0]).qd[0] == pytest.approx(math.sqrt(2.0))
    assert traj(traj.tf).q[0] == pytest.approx(1.0) and traj(traj.tf).qd[0] == pytest.approx(
        0.0, abs=1e-12
    )


@pytest.mark.slow
@given(st.floats(-5, 5), st.floats(-5, 5), st.floats(0.1, 10.0), st.floats(-2, 2))
def test_closed_forms(q0, qf, a, t0):
    traj = MinimumTime.create(q0, qf, a, t0=t0)
    dq = abs(qf - q0)
    assert traj.final_time[0] - t0 == pytest.approx(2 * math.sqrt(dq / a))  # (4.21)
    assert traj.switch_time[0] == pytest.approx(0.5 * (t0 + traj.final_time[0]))  # (4.19)
    assert traj.peak_velocity[0] == pytest.approx(math.sqrt(a * dq))
    if dq > 1e-6:
        ts = traj.switch_time[0]
        assert traj(ts - 1e-9).qdd[0] == pytest.approx(math.copysign(a, qf - q0))
        assert traj(ts + 1e-9).qdd[0] == pytest.approx(-math.copysign(a, qf - q0))
        assert traj(ts).q[0] == pytest.approx(
            q0 + math.copysign(0.5 * a * (ts - t0) ** 2, qf - q0)
        )  # (4.17)
        assert np.max(jumps(traj, 1), initial=0) < 1e-9
        x = t0 + 0.3 * (traj.tf - t0)
        assert traj.derivative(x, 1) == pytest.approx(central_difference(traj, x, 0), rel=1e-6)
    assert traj(traj.final_time[0]).q[0] == pytest.approx(qf)


def test_no_lspb_within_the_same_limit_is_faster():
    """Any rest-to-rest LSPB with |q̈| ≤ a_M takes at least 2√(Δq/a_M) (notes-ch4 §4 item 4)."""
    dq, a = 1.0, 2.0
    best = MinimumTime.create(0.0, dq, a).tf
    for tb in np.linspace(0.05, 0.7, 14):
        # the fastest LSPB with blend acceleration a and blend time tb: v = a tb, t_f = Δq/v + tb
        v = a * tb
        if v * tb > dq:
            continue
        traj = LSPB.create(0.0, dq, v, tb)
        assert np.max(traj.acceleration) <= a * (1 + 1e-12)
        assert traj.tf >= best - 1e-12


def test_several_joints_each_take_their_own_minimum_time():
    traj = MinimumTime.create([0.0, 0.0, 1.0], [1.0, -4.0, 1.0], [2.0, 1.0, 3.0])
    assert traj.final_time.tolist() == pytest.approx([math.sqrt(2), 4.0, 0.0])
    assert traj(math.sqrt(2) + 0.5).q[0] == pytest.approx(1.0)  # joint 0 holds after arriving
    assert traj(math.sqrt(2) + 0.5).qd[0] == 0.0
    assert traj.tf == pytest.approx(4.0)


@pytest.mark.parametrize("limit", [0.0, -1.0, math.inf, math.nan])
def test_non_positive_limit_is_refused(limit):
    with pytest.raises(ValueError, match=r"max_acceleration.* must be"):
        MinimumTime.create(0.0, 1.0, limit)
