"""The Stanford arm (app. C): the corrected model of notes-ch9-10-app.md §6.2, written out by hand,
equals the general engine; the printed (C.17)–(C.27) does not, and fails a change of length unit.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from armcontrol.model import ModelError, coriolis_vector, fkine, gravity, inertia
from armcontrol.model.arms import get
from armcontrol.model.arms.stanford import stanford

G_BOOK = 9.8
angle = st.floats(-math.pi, math.pi, allow_nan=False)
boom = st.floats(0.05, 1.5, allow_nan=False)
rate = st.floats(-3.0, 3.0, allow_nan=False)
q3s = st.tuples(angle, angle, boom).map(np.array)
qd3s = st.tuples(rate, rate, rate).map(np.array)


@st.composite
def principal_triple(draw):
    """Principal moments of a box (so the triangle inequality holds)."""
    a, b, c = (draw(st.floats(0.02, 1.0)) for _ in range(3))
    m = draw(st.floats(0.5, 5.0))
    return m / 12 * (b * b + c * c), m / 12 * (a * a + c * c), m / 12 * (a * a + b * b)


@st.composite
def stanford_params(draw):
    Ixx2, Iyy2, Izz2 = draw(principal_triple())
    Ixx3, Iyy3, Izz3 = draw(principal_triple())
    return dict(
        m2=draw(st.floats(0.5, 10.0)),
        m3=draw(st.floats(0.5, 10.0)),
        d2=draw(st.floats(0.0, 0.5)),
        Ixx2=Ixx2,
        Iyy2=Iyy2,
        Izz2=Izz2,
        Ixx3=Ixx3,
        Iyy3=Iyy3,
        Izz3=Izz3,
    )


DEFAULTS = dict(
    m2=5.01, m3=4.25, d2=0.154, Ixx2=0.108, Iyy2=0.100, Izz2=0.018, Ixx3=2.51, Iyy3=0.006, Izz3=2.51
)


def M_corrected(p, q):
    S2, C2, q3 = math.sin(q[1]), math.cos(q[1]), q[2]
    Ix, Iy = p["Ixx2"] + p["Ixx3"], p["Iyy2"] + p["Iyy3"]
    m2, m3, d2 = p["m2"], p["m3"], p["d2"]
    m11 = Ix * S2**2 + Iy * C2**2 + (m2 + m3) * d2**2 + m3 * q3**2 * S2**2
    m12, m13 = -m3 * d2 * q3 * C2, -m3 * d2 * S2
    m22 = m3 * q3**2 + p["Izz2"] + p["Izz3"]
    return np.array([[m11, m12, m13], [m12, m22, 0.0], [m13, 0.0, m3]])


def n_corrected(p, q, qd, g=G_BOOK):
    """Corrected n = V + G (notes §6.2)."""
    S2, C2, q3 = math.sin(q[1]), math.cos(q[1]), q[2]
    Ix, Iy = p["Ixx2"] + p["Ixx3"], p["Iyy2"] + p["Iyy3"]
    m3, d2 = p["m3"], p["d2"]
    a, b, c = qd
    k = Ix - Iy + m3 * q3**2
    n1 = (
        2 * k * S2 * C2 * a * b
        + 2 * m3 * q3 * S2**2 * a * c
        - 2 * m3 * d2 * C2 * b * c
        + m3 * d2 * q3 * S2 * b**2
    )
    n2 = -k * S2 * C2 * a**2 + 2 * m3 * q3 * b * c - m3 * g * q3 * S2
    n3 = -m3 * q3 * (S2**2 * a**2 + b**2) + m3 * g * C2
    return np.array([n1, n2, n3])


def M_printed(p, q):  # (C.17)–(C.22)
    S2, C2, q3 = math.sin(q[1]), math.cos(q[1]), q[2]
    m2, m3, d2 = p["m2"], p["m3"], p["d2"]
    m11 = (
        p["Ixx2"] * S2**2
        + p["Iyy2"] * C2**2
        + m2 * d2**2 * C2**2
        + m3 * q3**2 * S2**2
        + p["Ixx3"] * S2**2
        + p["Iyy3"] * C2**2
    )
    m12, m13 = -m3 * q3 * C2, -m3 * d2 * S2
    m22 = m3 * q3**2 + p["Izz2"] + p["Izz3"]
    return np.array([[m11, m12, m13], [m12, m22, 0.0], [m13, 0.0, m3]])


def n_printed(p, q, qd, g=G_BOOK):  # (C.23)–(C.27)
    S2, C2, q3 = math.sin(q[1]), math.cos(q[1]), q[2]
    CS2 = C2 * S2
    m3, d2 = p["m3"], p["d2"]
    a, b, c = qd
    k = p["Iyy2"] - p["Ixx2"] + m3 * q3**2 + p["Iyy3"] - p["Ixx3"]
    n1 = (
        k * CS2 * a * b
        + m3 * q3**2 * S2 * C2 * a * c
        + (p["Iyy3"] - p["Ixx3"] + m3 * q3**2) * CS2 * a * b
    )
    n2 = (
        -k * CS2 * a**2 / 2
        - m3 * q3**2 * S2 * C2 * a**2 / 2
        + m3 * q3 * S2 * b * c
        - m3 * q3 * C2**2 * a**2
        - m3 * q3 * b**2 / 2
        + m3 * g * C2
    )
    n3 = -m3 * q3 * S2**2 * a**2 - m3 * d2 * C2 * b**2 + m3 * q3 * b**2 - m3 * g * S2
    return np.array([n1, n2, n3])


@pytest.mark.book
@given(p=stanford_params(), q=q3s, qd=qd3s)
def test_corrected_model_equals_engine(p, q, qd):
    robot = stanford(**p)
    np.testing.assert_allclose(inertia(robot, q), M_corrected(p, q), rtol=0, atol=1e-10)
    n = coriolis_vector(robot, q, qd) + gravity(robot, q)
    np.testing.assert_allclose(n, n_corrected(p, q, qd), rtol=0, atol=1e-10)


@pytest.mark.book
def test_printed_model_disagrees_with_engine():
    p = DEFAULTS
    robot = stanford()
    q, qd = np.array([0.4, 0.9, 0.8]), np.array([1.1, -0.7, 0.5])
    M, n = inertia(robot, q), coriolis_vector(robot, q, qd) + gravity(robot, q)
    Mp, npr = M_printed(p, q), n_printed(p, q, qd)
    assert abs(Mp[0, 1] - M[0, 1]) > 0.5 * abs(M[0, 1])  # (C.18) lacks the factor d2
    assert abs(Mp[0, 0] - M[0, 0]) > 0.05  # (C.17): m2 d2² C2², no m3 d2²
    assert np.abs(npr - n).min() > 0.5  # every printed n_i is off
    np.testing.assert_allclose(M, M_corrected(p, q), atol=1e-12)
    np.testing.assert_allclose(n, n_corrected(p, q, qd), atol=1e-12)


def _scaled(p, lam):
    """The same arm in a length unit λ times smaller: lengths ×λ, inertias ×λ², masses fixed."""
    out = dict(p)
    out["d2"] = p["d2"] * lam
    for k in ("Ixx2", "Iyy2", "Izz2", "Ixx3", "Iyy3", "Izz3"):
        out[k] = p[k] * lam**2
    return out


@pytest.mark.book
def test_change_of_length_unit_exposes_printed_dimension_errors():
    """Under lengths ×λ (q3, q̇3, d2, g ×λ; inertias ×λ²) a torque row scales by λ² and the force
    row by λ; M scales as D M D, D = diag(λ, λ, 1). Engine and corrected model obey this; the
    printed m12 and n_i do not (notes §6.2: dimensional errors)."""
    lam = 10.0
    q, qd = np.array([0.4, 0.9, 0.8]), np.array([1.1, -0.7, 0.5])
    qs, qds = q * [1, 1, lam], qd * [1, 1, lam]
    D = np.diag([lam, lam, 1.0])
    row = np.array([lam**2, lam**2, lam])
    p, ps = DEFAULTS, _scaled(DEFAULTS, lam)
    base, scaled = stanford(**p, g=G_BOOK), stanford(**ps, g=G_BOOK * lam)
    np.testing.assert_allclose(inertia(scaled, qs), D @ inertia(base, q) @ D, rtol=1e-12)
    n_engine = lambda r, x, xd: coriolis_vector(r, x, xd) + gravity(r, x)
    np.testing.assert_allclose(n_engine(scaled, qs, qds), row * n_engine(base, q, qd), rtol=1e-12)
    np.testing.assert_allclose(
        n_corrected(ps, qs, qds, G_BOOK * lam), row * n_corrected(p, q, qd), rtol=1e-12
    )
    Mp, Mps = M_printed(p, q), M_printed(ps, qs)
    assert abs(Mps[0, 1] - lam**2 * Mp[0, 1]) > 0.5 * abs(lam**2 * Mp[0, 1])
    npr, nps = n_printed(p, q, qd), n_printed(ps, qs, qds, G_BOOK * lam)
    assert abs(nps[0] - row[0] * npr[0]) > 0.1 * abs(row[0] * npr[0])
    assert abs(nps[1] - row[1] * npr[1]) > 0.1 * abs(row[1] * npr[1])


@pytest.mark.book
@given(q=q3s)
def test_kinematics_of_the_corrected_model(q):
    """The boom end is Rz(q1)[q3 S2, d2, q3 C2] above the shoulder at height d1."""
    d1, d2 = 0.412, 0.154
    robot = stanford(d1=d1, d2=d2)
    c1, s1, S2, C2, q3 = math.cos(q[0]), math.sin(q[0]), math.sin(q[1]), math.cos(q[1]), q[2]
    local = np.array([q3 * S2, d2, q3 * C2])
    expected = np.array(
        [c1 * local[0] - s1 * local[1], s1 * local[0] + c1 * local[1], d1 + local[2]]
    )
    np.testing.assert_allclose(fkine(robot, q)[:3, 3], expected, rtol=0, atol=1e-12)


def test_book_axes_map_to_dh_frames():
    """Book (x, y, z) = DH (−x2, z2, y2): book diag(Ixx, Iyy, Izz) is DH diag(Ixx, Izz, Iyy);
    Corke's mdl_stanford link-2 tensor diag(0.108, 0.018, 0.100) is the default."""
    robot = stanford()
    np.testing.assert_allclose(np.diag(robot.links[1].inertia), [0.108, 0.018, 0.100])
    np.testing.assert_allclose(np.diag(robot.links[2].inertia), [2.51, 2.51, 0.006])
    np.testing.assert_allclose(robot.qlim[2], [0.3048, 1.27])


def test_registry_and_validation():
    robot = get("stanford")
    assert robot.name == "stanford" and robot.joint_types == "RRP"
    with pytest.raises(ModelError, match="Iyy3"):
        stanford(Iyy3=-1.0)
    with pytest.raises(ModelError, match="triangle"):
        stanford(Ixx2=1.0, Iyy2=0.1, Izz2=0.1)
    with pytest.raises(ModelError, match="m3"):
        stanford(m3=0.0)
