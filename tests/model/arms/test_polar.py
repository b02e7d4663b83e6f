"""The polar RP arm of ex. 3.2-1: printed (3.26), written out by hand, against the general engine.

The engine reproduces the printed V and G exactly and M up to the documented correction
M22 = m1 + m2 (printed m2; see ``armcontrol.model.arms.polar``). (3.23)'s spurious term
(notes-ch2-3.md T3.1) is shown against the engine's Lagrangian.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from armcontrol.model import (
    ModelError,
    coriolis_vector,
    fkine,
    gravity,
    inertia,
    jacobian,
    kinetic_energy,
    potential_energy,
)
from armcontrol.model.arms import get
from armcontrol.model.arms.polar import polar_rp

G_BOOK = 9.8
angle = st.floats(-math.pi, math.pi, allow_nan=False)
radius = st.floats(0.05, 3.0, allow_nan=False)
rate = st.floats(-3.0, 3.0, allow_nan=False)
mass = st.floats(0.1, 5.0, allow_nan=False)
q_pr = st.tuples(angle, radius).map(np.array)
qd_pr = st.tuples(rate, rate).map(np.array)


def M_book(m1, m2, q):  # (3.26)
    return np.diag([(m1 + m2) * q[1] ** 2, m2])


def V_book(m1, m2, q, qd):  # (3.26)
    r = q[1]
    return np.array([2 * (m1 + m2) * r * qd[1] * qd[0], -(m1 + m2) * r * qd[0] ** 2])


def G_book(m1, m2, q, g=G_BOOK):  # (3.26)
    return np.array([(m1 + m2) * g * q[1] * math.cos(q[0]), (m1 + m2) * g * math.sin(q[0])])


def dL_dq_printed(m1, m2, q, qd, g=G_BOOK):  # (3.23) as printed
    r, th_d = q[1], qd[0]
    return np.array(
        [
            -(m1 + m2) * g * r * math.cos(q[0]) + (m1 + m2) * r * th_d**2,
            (m1 + m2) * th_d**2 * r - (m1 + m2) * g * math.sin(q[0]),
        ]
    )


def dL_dq_corrected(m1, m2, q, qd, g=G_BOOK):  # notes T3.1
    return dL_dq_printed(m1, m2, q, qd, g) - np.array([(m1 + m2) * q[1] * qd[0] ** 2, 0.0])


def dL_dq_engine(robot, q, qd, eps=1e-6):
    """∂(K − P)/∂q of the engine's K = ½q̇ᵀM(q)q̇ and P, by central differences."""
    L = lambda x: kinetic_energy(robot, x, qd) - potential_energy(robot, x)
    return np.array([(L(q + eps * e) - L(q - eps * e)) / (2 * eps) for e in np.eye(2)])


@pytest.mark.book
@given(m1=mass, m2=mass, q=q_pr, qd=qd_pr)
def test_printed_V_G_equal_engine_and_M_up_to_M22(m1, m2, q, qd):
    robot = polar_rp(m1=m1, m2=m2)
    np.testing.assert_allclose(
        coriolis_vector(robot, q, qd), V_book(m1, m2, q, qd), rtol=0, atol=1e-10
    )
    np.testing.assert_allclose(gravity(robot, q), G_book(m1, m2, q), rtol=0, atol=1e-10)
    # the correction: M22 = m1 + m2 (the printed K (3.18) omits m1's ½ m1 ṙ²)
    np.testing.assert_allclose(
        inertia(robot, q), M_book(m1, m2, q) + np.diag([0.0, m1]), rtol=0, atol=1e-10
    )


@pytest.mark.book
def test_printed_M22_differs_by_m1():
    robot = polar_rp(m1=1.5, m2=0.5)
    M = inertia(robot, np.array([0.3, 1.2]))
    assert M[1, 1] - M_book(1.5, 0.5, [0.3, 1.2])[1, 1] == pytest.approx(1.5, abs=1e-12)


@pytest.mark.book
@given(m1=mass, m2=mass, q=q_pr, qd=qd_pr)
def test_lagrangian_gradient_corrected_323(m1, m2, q, qd):
    """∂L/∂q of the engine's Lagrangian equals the corrected (3.23) (notes T3.1)."""
    robot = polar_rp(m1=m1, m2=m2)
    np.testing.assert_allclose(
        dL_dq_engine(robot, q, qd), dL_dq_corrected(m1, m2, q, qd), rtol=0, atol=1e-6
    )


@pytest.mark.book
def test_printed_323_first_row_disagrees_with_engine():
    m1, m2 = 1.0, 2.0
    q, qd = np.array([0.4, 1.5]), np.array([1.2, -0.3])
    robot = polar_rp(m1=m1, m2=m2)
    engine = dL_dq_engine(robot, q, qd)
    printed = dL_dq_printed(m1, m2, q, qd)
    assert abs(printed[0] - engine[0]) == pytest.approx((m1 + m2) * q[1] * qd[0] ** 2, rel=1e-6)
    assert abs(printed[0] - engine[0]) > 1.0
    assert printed[1] == pytest.approx(engine[1], abs=1e-6)


@pytest.mark.book
@given(q=q_pr)
def test_kinematics_of_ex_a23(q):
    """Tool at (r cos θ, r sin θ) in the vertical x–y plane; Jacobian of that point."""
    robot = polar_rp()
    th, r = q
    np.testing.assert_allclose(
        fkine(robot, q)[:3, 3], [r * math.cos(th), r * math.sin(th), 0.0], rtol=0, atol=1e-12
    )
    J = np.array([[-r * math.sin(th), math.cos(th)], [r * math.cos(th), math.sin(th)], [0, 0]])
    np.testing.assert_allclose(jacobian(robot, q)[:3], J, rtol=0, atol=1e-12)


def test_registry_and_validation():
    robot = get("polar")
    assert robot.name == "polar_rp" and robot.joint_types == "RP"
    assert robot.qlim[1, 0] == 0.0
    with pytest.raises(ModelError, match="m2"):
        polar_rp(m2=-1.0)
    with pytest.raises(ModelError, match="g"):
        polar_rp(g="x")
