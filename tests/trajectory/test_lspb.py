"""LSPB / LFPB, book §4.2.3 (4.15)–(4.16): corrected coefficients, closed forms, refusals."""

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st
from trajectory_checks import central_difference, far_from_breaks, jumps

from armcontrol.trajectory import LSPB
from armcontrol.trajectory.lspb import book_coefficients


def pieces(a, b, c, tb, tf):
    """q(t), q̇(t) of (4.15) from coefficient triples, local time."""

    def q(t):
        if t < tb:
            return a[0] + a[1] * t + a[2] * t**2
        if t < tf - tb:
            return b[0] + b[1] * t
        return c[0] + c[1] * t + c[2] * t**2

    def qd(t):
        if t < tb:
            return a[1] + 2 * a[2] * t
        if t < tf - tb:
            return b[1]
        return c[1] + 2 * c[2] * t

    return q, qd


@pytest.mark.book
def test_notes_example_closed_form():
    """q_k = 0, q_{k+1} = 10, v = 4, t_b = 0.5 ⇒ t_f = Δq/v + t_b = 3 (notes-ch4 §4 item 3)."""
    traj = LSPB.create(0.0, 10.0, velocity=4.0, blend_time=0.5)
    assert traj.final_time[0] == pytest.approx(3.0) and traj.tf == pytest.approx(3.0)
    assert traj.breaks.tolist() == pytest.approx([0.0, 0.5, 2.5, 3.0])
    assert traj(0.0).qd[0] == 0.0 and traj(3.0).qd[0] == pytest.approx(0.0, abs=1e-12)
    assert traj(0.0).q[0] == 0.0 and traj(3.0).q[0] == pytest.approx(10.0)
    for t in np.linspace(0.5, 2.49, 5):
        assert traj(t).qd[0] == pytest.approx(4.0)  # q̇ = v on the linear part
        assert traj(t).qdd[0] == pytest.approx(0.0, abs=1e-12)
    for t in (0.1, 0.4):
        assert traj(t).qdd[0] == pytest.approx(8.0)  # v/t_b
        assert traj(3.0 - t).qdd[0] == pytest.approx(-8.0)
    assert np.max(jumps(traj, 0)) < 1e-12 and np.max(jumps(traj, 1)) < 1e-12
    assert np.max(jumps(traj, 2)) == pytest.approx(8.0)  # C¹ only


@pytest.mark.book
def test_printed_coefficients_break_continuity_and_corrected_ones_do_not():
    """(4.16) as printed: a1 = v/t_b, a2 = −v/(2t_b), b0 = q_k + v t_b/2 (notes-ch4 §5 #2)."""
    qk, qk1, v, tb = 0.0, 10.0, 4.0, 0.5
    tf = (qk1 - qk) / v + tb
    printed = (
        (qk, v / tb, -v / (2 * tb)),
        (qk + v * tb / 2, v),
        (qk1 - v * tf**2 / (2 * tb), v * tf / tb, -v / (2 * tb)),
    )
    q, qd = pieces(*printed, tb, tf)
    assert qd(0.0) == pytest.approx(8.0)  # not at rest: q̇(0) = v/t_b
    assert qd(tb) == pytest.approx(v) and q(tb - 1e-12) == pytest.approx(q(tb))  # a, b agree
    jump = q(tf - tb) - q(tf - tb - 1e-12)
    assert jump == pytest.approx(-2.0, abs=1e-9)  # position jump v t_b at t_f − t_b
    corrected = [
        tuple(float(x[0]) for x in part) for part in book_coefficients([qk], [qk1], [v], [tb], [tf])
    ]
    q, qd = pieces(*corrected, tb, tf)
    assert qd(0.0) == 0.0
    for tj in (tb, tf - tb):
        assert q(tj - 1e-12) == pytest.approx(q(tj), abs=1e-9)
        assert qd(tj - 1e-12) == pytest.approx(qd(tj), abs=1e-9)
    traj = LSPB.create(qk, qk1, v, tb)
    for t in np.linspace(0, tf, 13):
        assert traj(t).q[0] == pytest.approx(q(t))  # the generator uses exactly these


@pytest.mark.slow
@given(
    st.lists(st.floats(-3, 3), min_size=2, max_size=2),
    st.lists(st.floats(-3, 3), min_size=2, max_size=2),
    st.floats(0.2, 2.0),
    st.floats(0.05, 1.0),
    st.floats(0, 1),
)
def test_random_segments_are_c1_rest_to_rest_and_match_finite_differences(
    q0, q1, duration, frac_tb, frac_t
):
    traj = LSPB.with_duration(q0, q1, duration=duration, blend_time=0.5 * duration * frac_tb)
    assert traj(0.0).q == pytest.approx(q0) and traj(duration).q == pytest.approx(q1, abs=1e-9)
    assert traj(0.0).qd == pytest.approx(0.0) and traj(duration).qd == pytest.approx(0.0, abs=1e-9)
    assert np.max(jumps(traj, 0), initial=0) < 1e-9 and np.max(jumps(traj, 1), initial=0) < 1e-8
    dq = np.subtract(q1, q0)
    assert traj.velocity == pytest.approx(dq / (duration - traj.blend_time))
    x = frac_t * duration
    assume(far_from_breaks(traj, x))
    for k in range(2):
        assert traj.derivative(x, k + 1) == pytest.approx(
            central_difference(traj, x, k), rel=1e-5, abs=1e-5
        )


def test_decreasing_and_still_joints():
    traj = LSPB.create([1.0, 2.0], [-1.0, 2.0], velocity=[1.0, 1.0], blend_time=0.5)
    assert traj.velocity.tolist() == [-1.0, 0.0]
    assert traj.final_time.tolist() == pytest.approx([2.5, 0.0])
    assert traj(1.0).qd.tolist() == pytest.approx([-1.0, 0.0])
    assert traj(2.5).q.tolist() == pytest.approx([-1.0, 2.0])


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (
            dict(velocity=4.0, blend_time=3.0),
            r"blend_time\[0\] = 3.0 s is too long for joint 0.*"
            r"allowed 0 < blend_time <= .* = 2.5 s",
        ),
        (dict(velocity=-4.0, blend_time=0.5), r"velocity\[0\] must be > 0, got -4.0"),
        (dict(velocity=0.0, blend_time=0.5), r"velocity\[0\] must be > 0, got 0.0"),
        (dict(velocity=4.0, blend_time=0.0), r"blend_time\[0\] must be > 0"),
    ],
)
def test_impossible_design_is_refused(kwargs, match):
    with pytest.raises(ValueError, match=match):
        LSPB.create(0.0, 10.0, **kwargs)


def test_impossible_duration_is_refused():
    with pytest.raises(
        ValueError, match=r"blend_time\[0\] = 1.5 s is too long .* duration/2 = 1.0 s"
    ):
        LSPB.with_duration(0.0, 1.0, duration=2.0, blend_time=1.5)
    with pytest.raises(ValueError, match="duration must be > 0"):
        LSPB.with_duration(0.0, 1.0, duration=-1.0, blend_time=0.1)
    with pytest.raises(ValueError, match=r"q_end must have shape \(2,\)"):
        LSPB.create([0.0, 1.0], [1.0, 2.0, 3.0], 1.0, 0.1)
