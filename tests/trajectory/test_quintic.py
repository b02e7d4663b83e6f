"""Quintic via-point interpolation (problem 4.2-4): q, q̇, q̈ matched, C² through via points."""

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st
from trajectory_checks import central_difference, far_from_breaks, jumps

from armcontrol.trajectory import CubicViaPoints, QuinticViaPoints


def table(seed, N=4, n=2):
    rng = np.random.default_rng(seed)
    t = np.cumsum(rng.uniform(0.3, 1.2, N))
    return t, rng.normal(size=(N, n)), rng.normal(size=(N, n)), rng.normal(size=(N, n))


@given(st.integers(0, 10_000))
def test_boundary_conditions_and_c2(seed):
    t, q, v, a = table(seed)
    traj = QuinticViaPoints.create(t, q, v, a)
    for k in range(len(t)):
        r = traj(t[k])
        assert r.q == pytest.approx(q[k], abs=1e-9)
        assert r.qd == pytest.approx(v[k], abs=1e-8)
        assert r.qdd == pytest.approx(a[k], abs=1e-7)
    for order in range(3):
        assert np.max(jumps(traj, order)) < 1e-7
    assert np.max(jumps(traj, 3)) > 1e-3  # the jerk is free to jump: C² exactly, not C³


def test_default_accelerations_are_zero_and_rest_to_rest():
    traj = QuinticViaPoints.create([0.0, 2.0], [1.0, 3.0])
    for t in (0.0, 2.0):
        assert traj(t).qd == pytest.approx(0) and traj(t).qdd == pytest.approx(0)
    assert traj(1.0).q == pytest.approx([2.0])  # symmetric: half way at half time
    # the cubic through the same table has q̈ ≠ 0 at the ends
    assert abs(CubicViaPoints.create([0.0, 2.0], [1.0, 3.0])(0.0).qdd[0]) > 0.1


@pytest.mark.slow
@given(st.integers(0, 10_000), st.floats(0, 1))
def test_derivatives_equal_finite_differences(seed, frac):
    t, q, v, a = table(seed)
    traj = QuinticViaPoints.create(t, q, v, a)
    x = t[0] + frac * (t[-1] - t[0])
    assume(far_from_breaks(traj, x))
    for k in range(4):
        assert traj.derivative(x, k + 1) == pytest.approx(
            central_difference(traj, x, k), rel=1e-5, abs=1e-4
        )
    assert not np.any(traj.derivative(x, 6))


def test_impossible_input_is_refused():
    with pytest.raises(ValueError, match=r"accelerations must have shape \(2, 1\)"):
        QuinticViaPoints.create([0, 1], [0, 1], "heuristic", [0, 0, 0])
    with pytest.raises(ValueError, match="strictly increasing"):
        QuinticViaPoints.create([1, 0], [0, 1])
