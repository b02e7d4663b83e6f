"""The piecewise-polynomial base: Taylor shift, joint merging, held end values."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from numpy.polynomial import polynomial as P

from armcontrol.trajectory import LSPB, CubicViaPoints
from armcontrol.trajectory.piecewise import merge_joints, taylor_shift


@given(
    st.lists(st.floats(-5, 5), min_size=1, max_size=6),
    st.floats(-3, 3),
    st.floats(-3, 3),
)
def test_taylor_shift_moves_the_origin(c, h, s):
    c = np.array(c)
    assert P.polyval(s, taylor_shift(c, h)) == pytest.approx(P.polyval(s + h, c), abs=1e-8)


def test_merge_keeps_each_joint_and_holds_the_short_one():
    a = (np.array([0.0, 1.0, 2.0]), np.array([[0.0, 1.0], [1.0, -1.0]]))  # tent 0→1→0
    b = (np.array([0.0, 0.5]), np.array([[2.0, 4.0]]))  # 2 + 4s on [0, 0.5], then 4
    breaks, c = merge_joints([a, b])
    assert breaks.tolist() == [0.0, 0.5, 1.0, 2.0]
    for t, want in [(0.25, (0.25, 3.0)), (0.75, (0.75, 4.0)), (1.5, (0.5, 4.0))]:
        j = np.searchsorted(breaks, t) - 1
        got = [P.polyval(t - breaks[j], c[j, :, i]) for i in range(2)]
        assert got == pytest.approx(want)


def test_outside_the_interval_holds_end_values_with_zero_derivatives():
    traj = CubicViaPoints.create(
        [1.0, 2.0, 4.0], [[0.0, 1.0], [3.0, 2.0], [1.0, 5.0]], [[1, 1], [0, 0], [2, -1]]
    )
    before, after = traj(0.0, order=1), traj(9.0, order=1)
    assert before.q.tolist() == [0.0, 1.0] and after.q.tolist() == [1.0, 5.0]
    for r in (before, after):
        assert not np.any(r.qd) and not np.any(r.qdd) and not np.any(r.higher[0])
    # inside, the tabulated end velocity is reached (the hold drops it: documented behaviour)
    assert traj(4.0).qd.tolist() == pytest.approx([2.0, -1.0])


def test_generators_are_immutable():
    traj = LSPB.create([0.0, 1.0], [2.0, -1.0], 1.0, 0.5)
    with pytest.raises(ValueError):
        traj.coefficients[0, 0, 0] = 1.0
    with pytest.raises(ValueError):
        traj.velocity[0] = 3.0
    with pytest.raises(AttributeError):
        traj.breaks = np.zeros(2)
