"""Two-link planar IK (ex. 4.2-1, (4.2)–(4.6)): fkine round trips, branches, reachability."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from armcontrol.model import Link, ModelError, Robot, fkine
from armcontrol.model.inverse_kinematics import TwoLinkPlanarIK, two_link_ik
from armcontrol.model.spatial import homogeneous, rotx, rotz


def two_link(a1: float = 2.0, a2: float = 2.0, **robot_fields) -> Robot:
    return Robot(links=(Link(a=a1), Link(a=a2)), name="two-link", **robot_fields)


lengths = st.floats(0.2, 3.0)
fractions = st.floats(0.0, 1.0)
angles = st.floats(-np.pi, np.pi)


def point_in_annulus(a1, a2, fraction, angle):
    r = abs(a1 - a2) + fraction * (a1 + a2 - abs(a1 - a2))
    r = max(r, 1e-3)
    return r * np.cos(angle), r * np.sin(angle)


@given(
    a1=lengths, a2=lengths, fraction=fractions, angle=angles, elbow=st.sampled_from(["down", "up"])
)
def test_both_elbows_round_trip_through_fkine(a1, a2, fraction, angle, elbow):
    x, y = point_in_annulus(a1, a2, fraction, angle)
    q = two_link_ik(x, y, a1, a2, elbow)
    np.testing.assert_allclose(fkine(two_link(a1, a2), q)[:2, 3], [x, y], atol=1e-9)
    # the branch: elbow down is the book's D = sin θ₂ ≥ 0, elbow up D ≤ 0
    assert (np.sin(q[1]) >= -1e-12) if elbow == "down" else (np.sin(q[1]) <= 1e-12)


@given(a1=lengths, a2=lengths, fraction=st.floats(0.05, 0.95), angle=angles)
def test_elbow_down_puts_the_elbow_below_the_shoulder_to_tip_line(a1, a2, fraction, angle):
    """With y up, "down" means the elbow lies clockwise of the shoulder→tip line."""
    x, y = point_in_annulus(a1, a2, fraction, angle)
    for elbow, side in (("down", -1.0), ("up", 1.0)):
        t1, _ = two_link_ik(x, y, a1, a2, elbow)
        elbow_point = a1 * np.array([np.cos(t1), np.sin(t1)])
        assert np.sign(x * elbow_point[1] - y * elbow_point[0]) == side


@pytest.mark.book
def test_book_values_on_the_circle_of_ex_4_2_1():
    """a1 = a2 = 2, x = 2 + ½cos t, y = 1 + ½sin t (4.7)–(4.8); values of notes-ch4 §2."""
    t = np.array([0.0, np.pi / 2, np.pi, 3 * np.pi / 2])
    down = two_link_ik(2 + 0.5 * np.cos(t), 1 + 0.5 * np.sin(t), 2.0, 2.0, "down")
    expected = [[-0.45184, 1.66468], [-0.25216, 1.79133], [-0.51525, 2.20651], [-0.78436, 2.05867]]
    np.testing.assert_allclose(down, expected, atol=6e-6)
    up = two_link_ik(2.5, 1.0, 2.0, 2.0, "up")
    np.testing.assert_allclose(up, [1.21285, -1.66468], atol=6e-6)
    ts = np.linspace(0, 2 * np.pi, 20001)
    q = two_link_ik(2 + 0.5 * np.cos(ts), 1 + 0.5 * np.sin(ts), 2.0, 2.0)
    np.testing.assert_allclose([q[:, 0].min(), q[:, 0].max()], [-0.7946, -0.2520], atol=6e-5)
    np.testing.assert_allclose([q[:, 1].min(), q[:, 1].max()], [1.6351, 2.2437], atol=6e-5)


def test_batched_points_keep_their_shape():
    x = np.full((3, 4), 2.5)
    assert two_link_ik(x, 1.0, 2.0, 2.0).shape == (3, 4, 2)


@pytest.mark.parametrize(
    ("x", "y", "a1", "a2"),
    [(4.0, 0.0, 2.0, 2.0), (0.0, 1.0, 2.0, 1.0), (0.0, 0.0, 1.0, 1.0), (-2.1, 2.1, 1.5, 1.5)],
)
def test_annulus_edges_are_reachable(x, y, a1, a2):
    """Stretched (r = a1 + a2) and folded (r = |a1 − a2|) arms, where |C| = 1 up to rounding."""
    for elbow in ("down", "up"):
        q = two_link_ik(x, y, a1, a2, elbow)
        np.testing.assert_allclose(fkine(two_link(a1, a2), q)[:2, 3], [x, y], atol=1e-7)


@pytest.mark.parametrize(
    ("x", "y", "a1", "a2"), [(4.5, 0.0, 2.0, 2.0), (0.5, 0.0, 2.0, 1.0), (np.nan, 0.0, 1, 1)]
)
def test_unreachable_points_are_refused_naming_point_and_annulus(x, y, a1, a2):
    with pytest.raises(ValueError, match=r"unreachable.*annulus.*<= r <="):
        two_link_ik(x, y, a1, a2)


def test_the_first_unreachable_sample_is_named():
    with pytest.raises(
        ValueError, match=r"\(5, 0\) \(sample 2\).*annulus \|a1 - a2\| = 1 <= r <= a1 \+ a2 = 3"
    ):
        two_link_ik([1.0, 2.0, 5.0, 6.0], 0.0, 2.0, 1.0)


@pytest.mark.parametrize("bad", [{"elbow": "sideways"}, {"a1": 0.0}, {"a2": -1.0}])
def test_bad_arguments_are_refused(bad):
    args = {"a1": 1.0, "a2": 1.0, "elbow": "down"} | bad
    with pytest.raises(ValueError, match=next(iter(bad))):
        two_link_ik(1.0, 0.5, **args)


@given(
    seed=st.integers(0, 10_000),
    fraction=st.floats(0.02, 0.98),
    angle=angles,
    elbow=st.sampled_from(["down", "up"]),
)
def test_solver_from_robot_handles_offsets_base_and_tool(seed, fraction, angle, elbow):
    rng = np.random.default_rng(seed)
    a1 = rng.choice([-1.0, 1.0]) * rng.uniform(0.3, 2.0)
    links = (
        Link(a=a1, theta=rng.uniform(-np.pi, np.pi), d=rng.uniform(-1, 1)),
        Link(
            a=rng.uniform(0.3, 2.0),
            theta=rng.uniform(-np.pi, np.pi),
            d=rng.uniform(-1, 1),
            alpha=rng.uniform(-np.pi, np.pi),
        ),
    )
    base = homogeneous(
        rotx(rng.uniform(-1, 1)) @ rotz(rng.uniform(-np.pi, np.pi)), rng.uniform(-1, 1, 3)
    )
    tool = homogeneous(rotz(rng.uniform(-1, 1)), rng.uniform(-0.3, 0.3, 3))
    robot = Robot(links=links, base=base, tool=tool, name="offset two-link")
    ik = TwoLinkPlanarIK.from_robot(robot, elbow)
    # a reachable world point: the tool point of some configuration, found via the plane
    x, y = point_in_annulus(ik.a1, ik.a2, fraction, angle)
    q_any = ik((base @ [x, y, 0.0, 1.0])[:3])
    target = fkine(robot, q_any)[:3, 3]
    guess = rng.uniform(-10, 10, 2)
    q = ik(target, guess)
    np.testing.assert_allclose(fkine(robot, q)[:3, 3], target, atol=1e-9)
    assert np.all(np.abs(q - guess) <= np.pi + 1e-12)  # the 2π representative nearest the guess
    # the other elbow reaches the same point with a different q (off the annulus edges)
    other = TwoLinkPlanarIK.from_robot(robot, "up" if elbow == "down" else "down")(target)
    np.testing.assert_allclose(fkine(robot, other)[:3, 3], target, atol=1e-9)


def test_two_vector_targets_need_a_plane_parallel_to_world_xy():
    flat = TwoLinkPlanarIK.from_robot(two_link(base=homogeneous(rotz(0.4), [1.0, 2.0, 3.0])))
    q = flat([2.5, 3.0])
    np.testing.assert_allclose(fkine(two_link(base=flat.base), q)[:2, 3], [2.5, 3.0], atol=1e-12)
    tilted = TwoLinkPlanarIK.from_robot(two_link(base=homogeneous(rotx(0.4), [0.0, 0.0, 0.0])))
    with pytest.raises(ValueError, match="plane parallel"):
        tilted([2.5, 1.0])


@pytest.mark.parametrize(
    ("robot", "field"),
    [
        (Robot(links=(Link(a=1.0), Link(a=1.0), Link(a=1.0))), "joints"),
        (Robot(links=(Link(a=1.0), Link(joint="P", a=1.0))), "joints"),
        (Robot(links=(Link(a=1.0, alpha=0.3), Link(a=1.0))), "alpha"),
        (Robot(links=(Link(a=1.0), Link(a=1.0)), convention="modified"), "convention"),
        (Robot(links=(Link(a=0.0), Link(a=1.0))), "link lengths"),
    ],
)
def test_from_robot_refuses_arms_that_are_not_planar_rr(robot, field):
    with pytest.raises(ModelError, match=field):
        TwoLinkPlanarIK.from_robot(robot)
