"""Cubic via-point interpolation, book §4.2.2 (4.10)–(4.14), and problem 4.2-2."""

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st
from trajectory_checks import central_difference, far_from_breaks, jumps

from armcontrol.trajectory import CubicViaPoints


def random_table(seed, N=5, n=3):
    rng = np.random.default_rng(seed)
    t = np.cumsum(rng.uniform(0.2, 1.5, N)) - 0.3
    return t, rng.normal(size=(N, n)), rng.normal(size=(N, n))


@pytest.mark.book
def test_problem_4_2_2_coefficients():
    """Problem 4.2-2: q(0)=0, q̇(0)=0; q(1)=5, q̇(1)=40; q(2)=10, q̇(2)=0 (notes-ch4 §4 item 2)."""
    traj = CubicViaPoints.create([0, 1, 2], [0, 5, 10], [0, 40, 0])
    assert traj.coefficients[0, :, 0] == pytest.approx([0, 0, -25, 30])  # q = −25t² + 30t³
    assert traj.coefficients[1, :, 0] == pytest.approx([5, 40, -65, 30])  # local s = t − 1
    # absolute-time coefficients of segment 2 from (4.14) solved directly
    tk, tk1 = 1.0, 2.0
    A = np.array(
        [
            [1, tk, tk**2, tk**3],
            [0, 1, 2 * tk, 3 * tk**2],
            [1, tk1, tk1**2, tk1**3],
            [0, 1, 2 * tk1, 3 * tk1**2],
        ]
    )
    assert np.linalg.solve(A, [5, 40, 10, 0]) == pytest.approx([-130, 260, -155, 30])
    for t in np.linspace(1, 2, 7):
        assert traj(t).q[0] == pytest.approx(-130 + 260 * t - 155 * t**2 + 30 * t**3)


@pytest.mark.slow
@given(st.integers(0, 10_000))
def test_boundary_conditions_and_c1_at_via_points(seed):
    t, q, v = random_table(seed)
    traj = CubicViaPoints.create(t, q, v)
    for k in range(len(t)):
        assert traj(t[k]).q == pytest.approx(q[k], abs=1e-10)
        assert traj(t[k]).qd == pytest.approx(v[k], abs=1e-9)
    assert np.max(jumps(traj, 0)) < 1e-10 and np.max(jumps(traj, 1)) < 1e-9


def test_acceleration_is_linear_in_each_segment_and_jumps_at_vias():
    t, q, v = random_table(3)
    traj = CubicViaPoints.create(t, q, v)
    s = np.linspace(t[1], t[2], 6)[:5]
    qdd = np.array([traj(x).qdd for x in s])
    assert np.diff(qdd, 2, axis=0) == pytest.approx(np.zeros((3, 3)), abs=1e-8)  # linear (4.13)
    assert np.max(jumps(traj, 2)) > 1e-2  # C¹ only: q̈ jumps with tabulated velocities


def test_continuous_rule_gives_c2_and_heuristic_rule_is_the_stated_one():
    t, q, _ = random_table(7)
    spline = CubicViaPoints.create(t, q, "continuous")
    assert np.max(jumps(spline, 2)) < 1e-8
    assert spline(t[0]).qd == pytest.approx(0) and spline(t[-1]).qd == pytest.approx(0)
    heur = CubicViaPoints.create([0, 1, 2, 3], [0, 1, 3, 2], "heuristic")
    assert heur.velocities[:, 0].tolist() == pytest.approx([0.0, 1.5, 0.0, 0.0])


@pytest.mark.slow
@given(st.integers(0, 10_000), st.floats(0, 1))
def test_derivatives_equal_finite_differences(seed, frac):
    t, q, v = random_table(seed)
    traj = CubicViaPoints.create(t, q, v)
    x = t[0] + frac * (t[-1] - t[0])
    assume(far_from_breaks(traj, x))
    for k in range(3):
        assert traj.derivative(x, k + 1) == pytest.approx(
            central_difference(traj, x, k), rel=1e-5, abs=1e-5
        )


@pytest.mark.parametrize(
    "times, positions, velocities, match",
    [
        ([0, 1, 1], [0, 1, 2], "heuristic", r"times must be strictly increasing.*times\[2\] = 1"),
        ([0, 2, 1], [0, 1, 2], "heuristic", "strictly increasing"),
        ([0, 1, 2], [0, 1], "heuristic", r"positions must have shape \(3, n\)"),
        ([0, 1, 2], [0, 1, 2], [[0], [0]], r"velocities must have shape \(3, 1\)"),
        ([0, 1, 2], [0, 1, 2], "smooth", "velocities must be an .* or one of"),
        ([0, np.nan], [0, 1], "heuristic", "times must be finite"),
    ],
)
def test_impossible_input_is_refused(times, positions, velocities, match):
    with pytest.raises(ValueError, match=match):
        CubicViaPoints.create(times, positions, velocities)
