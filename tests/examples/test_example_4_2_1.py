"""Ex. 4.2-1, the two-link arm's Cartesian circle mapped to joint space.

The book states that the IK (4.2)–(4.6) maps the circle to joint angles and that the other sign
of D gives elbow up with the same Cartesian path: tests marked "book" check those. It prints no
numbers, so the others check what a correct implementation gives (derivatives, closure, values).
"""

import math

import numpy as np
import pytest

from armcontrol.examples import EXAMPLES, run
from armcontrol.examples.ex_4_2_1 import circle, elbow_side, sample
from armcontrol.model import fkine
from armcontrol.trajectory import example_4_2_1

pytestmark = [pytest.mark.book, pytest.mark.slow]


@pytest.fixture(scope="module")
def outcome():
    return run("4.2-1", quick=True)


def test_registered():
    assert EXAMPLES["4.2-1"] == "armcontrol.examples.ex_4_2_1"


def test_book_both_elbows_trace_the_circle():
    """Book: the elbow-down IK reproduces the circle; elbow up gives the same Cartesian path."""
    t = np.linspace(0.0, 2 * math.pi, 37)
    robot = example_4_2_1().robot
    for elbow in ("down", "up"):
        q = sample(elbow, t)[0]
        tips = np.array([fkine(robot, qi)[:2, 3] for qi in q])
        np.testing.assert_allclose(tips, circle(t), atol=1e-12)
    down, up = sample("down", t)[0], sample("up", t)[0]
    np.testing.assert_allclose(up[:, 1], -down[:, 1], atol=1e-12)
    assert not np.allclose(up[:, 0], down[:, 0])  # really two different joint paths


def test_correct_implementation_elbow_down_geometry_and_values(outcome):
    """Documented default (ex. A.3-5 lost): D > 0 is elbow down, elbow below the base-tip line.
    Own values at t = 0, π/2, π, 3π/2 (notes-ch4 §2 [computed here])."""
    t = np.array([0.0, 0.5 * math.pi, math.pi, 1.5 * math.pi])
    q = sample("down", t)[0]
    np.testing.assert_allclose(
        q,
        [[-0.45184, 1.66468], [-0.25216, 1.79133], [-0.51525, 2.20651], [-0.78436, 2.05867]],
        atol=1e-5,
    )
    assert np.all(elbow_side(q) < 0) and np.all(elbow_side(sample("up", t)[0]) > 0)
    assert sample("up", t[:1])[0][0] == pytest.approx([1.21285, -1.66468], abs=1e-5)


def test_correct_implementation_derivatives_match_finite_differences():
    """Derived: q̇_d, q̈_d are the time derivatives of q_d (central differences, O(h²))."""
    h = 1e-4
    t = np.array([0.3, 2.0, 4.4])
    for elbow in ("down", "up"):
        q, qd, qdd = sample(elbow, t)
        qp, qdp, _ = sample(elbow, t + h)
        qm, qdm, _ = sample(elbow, t - h)
        np.testing.assert_allclose((qp - qm) / (2 * h), qd, atol=1e-7)
        np.testing.assert_allclose((qdp - qdm) / (2 * h), qdd, atol=1e-7)


def test_verdict(outcome):
    assert outcome.results == {}
    assert "Statements of the book" in outcome.verdict and "own numbers" in outcome.verdict
    assert outcome.all_reproduced


def test_figures_written(tmp_path):
    files = run("4.2-1", out_dir=tmp_path).files
    assert [f.name for f in files] == ["joint_trajectories.png", "circle.png"]
    for f in files:
        assert f.read_bytes()[:4] == b"\x89PNG" and f.stat().st_size > 1000
