"""Synchronised LSPB: every joint arrives together, within its velocity and acceleration limits."""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from trajectory_checks import jumps

from armcontrol.trajectory import MinimumTime, SynchronisedLSPB

vectors = st.lists(st.floats(-3, 3), min_size=3, max_size=3)
limits = st.lists(st.floats(0.2, 5), min_size=3, max_size=3)


@pytest.mark.slow
@given(vectors, vectors, limits, limits, st.floats(1.0, 2.0))
def test_all_joints_end_together_within_limits(q0, q1, V, A, stretch):
    q0, q1 = np.array(q0), np.array(q1)
    t_min = SynchronisedLSPB.minimum_duration(q0, q1, V, A)
    for duration in (None, stretch * t_min if t_min > 0 else None):
        traj = SynchronisedLSPB.create(q0, q1, V, A, duration=duration)
        moving = np.abs(q1 - q0) > 0
        if not moving.any():
            continue
        T = t_min if duration is None else duration
        assert traj.final_time[moving] == pytest.approx(np.full(moving.sum(), T))
        assert traj(T).q == pytest.approx(q1, abs=1e-9) and traj(T).qd == pytest.approx(0, abs=1e-9)
        ts = np.linspace(0, T, 301)
        qd = np.array([traj(t).qd for t in ts])
        qdd = np.array([traj(t).qdd for t in ts])
        assert np.all(np.abs(qd) <= np.array(V) * (1 + 1e-9))
        assert np.all(np.abs(qdd) <= np.array(A) * (1 + 1e-9))
        assert np.max(jumps(traj, 1), initial=0) < 1e-9
        # straight line in joint space: every joint at the same fraction of its move
        frac = (np.array([traj(t).q for t in ts])[:, moving] - q0[moving]) / (q1 - q0)[moving]
        assert np.ptp(frac, axis=1) == pytest.approx(np.zeros(len(ts)), abs=1e-9)
        if duration is None:
            # fastest: some joint is at a limit, and no joint could do better on its own
            tight = max(np.max(np.abs(qd) / V), np.max(np.abs(qdd) / A))
            assert tight == pytest.approx(1.0, rel=1e-6)
            assert T >= np.max(MinimumTime.create(q0, q1, A).final_time) - 1e-12


def test_worked_numbers():
    """Δq = (1, −2, ½), V = 1, A = 2: c* = max(2, 1) = 2, t_b = α/c* = ½, t_f = 2.5."""
    traj = SynchronisedLSPB.create([0, 0, 0], [1, -2, 0.5], 1.0, 2.0)
    assert traj.tf == pytest.approx(2.5)
    assert traj.blend_time.tolist() == pytest.approx([0.5] * 3)
    assert traj.velocity.tolist() == pytest.approx([0.5, -1.0, 0.25])
    bang = SynchronisedLSPB.create([0, 0], [1, 0.5], 10.0, 2.0)  # velocity limit slack
    assert bang.tf == pytest.approx(2 * math.sqrt(1 / 2)) and bang.blend_time[0] == pytest.approx(
        bang.tf / 2
    )


def test_impossible_input_is_refused():
    with pytest.raises(
        ValueError, match=r"duration = 1.0 s is shorter .* allowed duration >= 2.5 s"
    ):
        SynchronisedLSPB.create([0, 0, 0], [1, -2, 0.5], 1.0, 2.0, duration=1.0)
    with pytest.raises(ValueError, match=r"max_velocity\[1\] must be > 0, got -1.0"):
        SynchronisedLSPB.create([0, 0], [1, 1], [1.0, -1.0], 2.0)
    with pytest.raises(ValueError, match=r"max_acceleration must have shape \(2,\)"):
        SynchronisedLSPB.create([0, 0], [1, 1], 1.0, [1.0, 2.0, 3.0])
