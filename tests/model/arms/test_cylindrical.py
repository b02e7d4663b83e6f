"""The cylindrical RPP arm of ex. 3.2-3 / 3.5-1 against the general engine.

Printed (3.52), (3.253), (3.254) and the Cartesian inertia of ex. 3.5-1 are written out by hand.
The engine gives (3.52)'s V and G exactly and M up to the documented M33 = m1 + m2; (3.256)'s
M' is shown wrong and the notes' corrected form right (T3.16).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from armcontrol.model import ModelError, coriolis_vector, fkine, gravity, inertia, jacobian
from armcontrol.model.arms import get
from armcontrol.model.arms.cylindrical import cylindrical

G_BOOK = 9.8
angle = st.floats(-math.pi, math.pi, allow_nan=False)
height = st.floats(-2.0, 2.0, allow_nan=False)
radius = st.floats(0.1, 3.0, allow_nan=False)
rate = st.floats(-3.0, 3.0, allow_nan=False)
mass = st.floats(0.1, 5.0, allow_nan=False)
base_inertia = st.floats(0.0, 3.0, allow_nan=False)
q_thr = st.tuples(angle, height, radius).map(np.array)
qd3 = st.tuples(rate, rate, rate).map(np.array)


def M_book(m1, m2, J, q):  # (3.52)
    return np.diag([J + m1 * q[2] ** 2 + m2 * q[2] ** 2, m1 + m2, m2])


def V_book(m1, m2, q, qd):  # (3.52)
    r = q[2]
    return np.array([2 * (m1 + m2) * r * qd[2] * qd[0], 0.0, -(m1 + m2) * r * qd[0] ** 2])


def G_book(m1, m2, g=G_BOOK):  # (3.52)
    return np.array([0.0, (m1 + m2) * g, 0.0])


def J_book(q):  # (3.253)
    th, r = q[0], q[2]
    return np.array(
        [[-r * math.sin(th), 0, math.cos(th)], [r * math.cos(th), 0, math.sin(th)], [0, 1, 0]]
    )


def Jinv_book(q):  # (3.254)
    th, r = q[0], q[2]
    return np.array(
        [[-math.sin(th) / r, math.cos(th) / r, 0], [0, 0, 1], [math.cos(th), math.sin(th), 0]]
    )


def Mprime_printed(m1, m2, J, q):  # (3.256)
    r = q[2]
    return np.diag([(J + m1 * r**2 + m2 * r**2) / r**2, m1 + m2, m2])


def Mprime_corrected(m1, m2, J, q, mu):  # notes T3.16, with M33 = mu
    th, r = q[0], q[2]
    Jp = J / r**2 + m1 + m2
    s, c = math.sin(th), math.cos(th)
    return np.array(
        [
            [Jp * s * s + mu * c * c, (mu - Jp) * s * c, 0.0],
            [(mu - Jp) * s * c, Jp * c * c + mu * s * s, 0.0],
            [0.0, 0.0, m1 + m2],
        ]
    )


@pytest.mark.book
@given(m1=mass, m2=mass, J=base_inertia, q=q_thr, qd=qd3)
def test_printed_V_G_equal_engine_and_M_up_to_M33(m1, m2, J, q, qd):
    robot = cylindrical(m1=m1, m2=m2, J=J)
    np.testing.assert_allclose(
        coriolis_vector(robot, q, qd), V_book(m1, m2, q, qd), rtol=0, atol=1e-10
    )
    np.testing.assert_allclose(gravity(robot, q), G_book(m1, m2), rtol=0, atol=1e-10)
    np.testing.assert_allclose(
        inertia(robot, q), M_book(m1, m2, J, q) + np.diag([0.0, 0.0, m1]), rtol=0, atol=1e-10
    )


@pytest.mark.book
@given(q=q_thr)
def test_kinematics_and_jacobian_of_ex_351(q):
    """Tool at (r cos θ, r sin θ, h); engine Jacobian rows 0–2 = (3.253); (3.254) is its inverse."""
    robot = cylindrical()
    th, h, r = q
    np.testing.assert_allclose(
        fkine(robot, q)[:3, 3], [r * math.cos(th), r * math.sin(th), h], rtol=0, atol=1e-12
    )
    np.testing.assert_allclose(jacobian(robot, q)[:3], J_book(q), rtol=0, atol=1e-12)
    np.testing.assert_allclose(Jinv_book(q) @ J_book(q), np.eye(3), rtol=0, atol=1e-12)


@pytest.mark.book
@given(m1=mass, m2=mass, J=base_inertia, q=q_thr)
def test_cartesian_inertia_corrected_form(m1, m2, J, q):
    """M' = J⁻ᵀ M J⁻¹ (3.240): the corrected closed form, both for the engine's M (M33 = m1 + m2)
    and for the printed M of (3.52)/(3.255) (M33 = m2)."""
    robot = cylindrical(m1=m1, m2=m2, J=J)
    Jl_inv = np.linalg.inv(jacobian(robot, q)[:3])
    engine = Jl_inv.T @ inertia(robot, q) @ Jl_inv
    np.testing.assert_allclose(
        engine, Mprime_corrected(m1, m2, J, q, mu=m1 + m2), rtol=0, atol=1e-9
    )
    book = Jinv_book(q).T @ M_book(m1, m2, J, q) @ Jinv_book(q)
    np.testing.assert_allclose(book, Mprime_corrected(m1, m2, J, q, mu=m2), rtol=0, atol=1e-9)


@pytest.mark.book
def test_printed_cartesian_inertia_256_is_wrong():
    m1, m2, J = 1.0, 2.0, 0.5
    q = np.array([0.7, 0.2, 1.3])
    robot = cylindrical(m1=m1, m2=m2, J=J)
    Jl_inv = np.linalg.inv(jacobian(robot, q)[:3])
    engine = Jl_inv.T @ inertia(robot, q) @ Jl_inv
    book = Jinv_book(q).T @ M_book(m1, m2, J, q) @ Jinv_book(q)
    printed = Mprime_printed(m1, m2, J, q)
    assert np.abs(printed - engine).max() > 0.5
    assert np.abs(printed - book).max() > 0.5


def test_registry_and_validation():
    robot = get("cylindrical", J=0.3)
    assert robot.name == "cylindrical" and robot.joint_types == "RPP"
    assert inertia(robot, np.array([0.0, 0.0, 0.0]))[0, 0] == pytest.approx(0.3)
    with pytest.raises(ModelError, match="J"):
        cylindrical(J=-1.0)
    with pytest.raises(ModelError, match="m1"):
        cylindrical(m1=0.0)
