"""The SCARA of app. C: printed (C.3)–(C.16), written out by hand, against the general engine."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from armcontrol.model import ModelError, coriolis_vector, fkine, gravity, inertia
from armcontrol.model.arms import get
from armcontrol.model.arms.scara import scara

G_BOOK = 9.8
angle = st.floats(-math.pi, math.pi, allow_nan=False)
stroke = st.floats(-0.5, 0.5, allow_nan=False)
rate = st.floats(-3.0, 3.0, allow_nan=False)
q4 = st.tuples(angle, angle, stroke, angle).map(np.array)
qd4 = st.tuples(rate, rate, rate, rate).map(np.array)
params = st.fixed_dictionaries(
    dict(
        m1=st.floats(0.1, 20.0),
        m2=st.floats(0.1, 20.0),
        m3=st.floats(0.1, 5.0),
        L1=st.floats(0.1, 1.0),
        L2=st.floats(0.1, 1.0),
        Izz1=st.floats(0.0, 1.0),
        Izz2=st.floats(0.0, 1.0),
        Izz4=st.floats(0.0, 0.1),
    )
)


def M_book(p, q):  # (C.3)–(C.12)
    m1, m2, m3, L1, L2 = p["m1"], p["m2"], p["m3"], p["L1"], p["L2"]
    C2 = math.cos(q[1])
    M = np.zeros((4, 4))
    M[0, 0] = (
        m1 * L1**2
        + p["Izz1"]
        + m2 * (L1**2 + L2**2 + 2 * L1 * L2 * C2)
        + p["Izz2"]
        + m3 * (L1**2 + L2**2 + 2 * L1 * L2 * C2)
    )
    M[0, 1] = M[1, 0] = m2 * (L2**2 + L1 * L2 * C2) + p["Izz2"] + m3 * (L2**2 + L1 * L2 * C2)
    M[1, 1] = m2 * L2**2 + p["Izz2"] + m3 * L2**2
    M[2, 2] = m3
    M[3, 3] = p["Izz4"]
    return M


def N_book(p, q, qd, g=G_BOOK):  # (C.13)–(C.16): Coriolis/centripetal plus gravity
    k = (p["m2"] + p["m3"]) * p["L1"] * p["L2"] * math.sin(q[1])
    return np.array([-k * (2 * qd[0] * qd[1] + qd[1] ** 2), k * qd[0] ** 2, -p["m3"] * g, 0.0])


@pytest.mark.book
@given(p=params, q=q4, qd=qd4)
def test_printed_model_equals_engine(p, q, qd):
    robot = scara(**p)
    np.testing.assert_allclose(inertia(robot, q), M_book(p, q), rtol=0, atol=1e-10)
    N = coriolis_vector(robot, q, qd) + gravity(robot, q)
    np.testing.assert_allclose(N, N_book(p, q, qd), rtol=0, atol=1e-10)
    np.testing.assert_allclose(gravity(robot, q), [0, 0, -p["m3"] * G_BOOK, 0], rtol=0, atol=1e-10)


@pytest.mark.book
@given(q=q4)
def test_kinematics_quill_positive_down(q):
    L1, L2, d1 = 0.425, 0.375, 0.3
    robot = scara(L1=L1, L2=L2, d1=d1)
    x = L1 * math.cos(q[0]) + L2 * math.cos(q[0] + q[1])
    y = L1 * math.sin(q[0]) + L2 * math.sin(q[0] + q[1])
    np.testing.assert_allclose(fkine(robot, q)[:3, 3], [x, y, d1 - q[2]], rtol=0, atol=1e-12)


def test_registry_and_validation():
    robot = get("scara")
    assert robot.name == "scara" and robot.joint_types == "RRPR"
    with pytest.raises(ModelError, match="Izz2"):
        scara(Izz2=-0.1)
    with pytest.raises(ModelError, match="L1"):
        scara(L1=0.0)
    with pytest.raises(ModelError, match="d1"):
        scara(d1=float("nan"))
