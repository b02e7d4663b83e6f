"""The two-link planar arm: ex. 3.2-2 / 3.3-1 closed forms, written out here by hand, against the
general engine (CRBA, Christoffel V_m, RNEA gravity and regressor), which knows nothing of them.

Printed formulas the notes list as wrong (notes-ch2-3.md T3.9, T3.10) are shown to disagree with
the engine, and their corrections to agree.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from armcontrol.model import (
    ModelError,
    coriolis,
    coriolis_vector,
    fkine,
    friction,
    gravity,
    inertia,
    inverse_dynamics,
    regressor,
)
from armcontrol.model.arms import get
from armcontrol.model.arms.two_link import (
    PARAMETER_SETS,
    book_parameters,
    book_regressor,
    two_link_planar,
)

G_BOOK = 9.8
angle = st.floats(-math.pi, math.pi, allow_nan=False)
rate = st.floats(-3.0, 3.0, allow_nan=False)
accel = st.floats(-5.0, 5.0, allow_nan=False)
positive = st.floats(0.2, 3.0, allow_nan=False)
pair = lambda s: st.tuples(s, s).map(np.array)
arm_params = st.fixed_dictionaries(dict(m1=positive, m2=positive, a1=positive, a2=positive))


# --- the printed closed form (3.47)-(3.49) = (3.159)-(3.161) -------------------------------------
def M_book(p, q):
    m1, m2, a1, a2 = p["m1"], p["m2"], p["a1"], p["a2"]
    c2 = math.cos(q[1])
    m12 = m2 * a2**2 + m2 * a1 * a2 * c2
    return np.array(
        [[(m1 + m2) * a1**2 + m2 * a2**2 + 2 * m2 * a1 * a2 * c2, m12], [m12, m2 * a2**2]]
    )


def V_book(p, q, qd):
    h = p["m2"] * p["a1"] * p["a2"] * math.sin(q[1])
    return np.array([-h * (2 * qd[0] * qd[1] + qd[1] ** 2), h * qd[0] ** 2])


def G_book(p, q, g=G_BOOK):
    m1, m2, a1, a2 = p["m1"], p["m2"], p["a1"], p["a2"]
    c1, c12 = math.cos(q[0]), math.cos(q[0] + q[1])
    return np.array([(m1 + m2) * g * a1 * c1 + m2 * g * a2 * c12, m2 * g * a2 * c12])


def h_of(p, q):
    return p["m2"] * p["a1"] * p["a2"] * math.sin(q[1])


def Vm1_book(p, q, qd):  # (3.167)
    h = h_of(p, q)
    return np.array([[-h * qd[1], -h * (qd[0] + qd[1])], [h * qd[0], 0.0]])


def Vm2_book(p, q, qd):  # (3.168), printed
    h = h_of(p, q)
    return np.array([[-h * qd[1], h * qd[0]], [-h * (qd[0] + qd[1]), 0.0]])


def S_book(p, q, qd):  # (3.169), printed
    h = h_of(p, q)
    w = 2 * qd[0] + qd[1]
    return np.array([[0.0, -h * w], [h * w, 0.0]])


def Mdot_numeric(robot, q, qd, eps=1e-6):
    """Ṁ = Σ_k ∂M/∂q_k q̇_k from the engine's M, by central differences along q̇."""
    return (inertia(robot, q + eps * qd) - inertia(robot, q - eps * qd)) / (2 * eps)


# --- closed form = engine -------------------------------------------------------------------------
@pytest.mark.book
@given(p=arm_params, q=pair(angle), qd=pair(rate))
def test_printed_M_V_G_equal_engine(p, q, qd):
    robot = two_link_planar(**p)
    np.testing.assert_allclose(inertia(robot, q), M_book(p, q), rtol=0, atol=1e-10)
    np.testing.assert_allclose(coriolis_vector(robot, q, qd), V_book(p, q, qd), rtol=0, atol=1e-10)
    np.testing.assert_allclose(gravity(robot, q), G_book(p, q), rtol=0, atol=1e-10)


@pytest.mark.book
@given(
    q=pair(angle), qd=pair(rate), v=st.tuples(positive, positive), k=st.tuples(positive, positive)
)
def test_friction_is_viscous_plus_coulomb(q, qd, v, k):
    robot = two_link_planar(v1=v[0], v2=v[1], k1=k[0], k2=k[1])
    expected = np.array(v) * qd + np.array(k) * np.sign(qd)
    np.testing.assert_allclose(friction(robot, qd), expected, rtol=0, atol=1e-12)


@pytest.mark.book
@given(p=arm_params, q=pair(angle))
def test_fkine_is_the_book_tip_position(p, q):
    """(3.32)–(3.33): the arm moves in the base x–y plane."""
    robot = two_link_planar(**p)
    x = p["a1"] * math.cos(q[0]) + p["a2"] * math.cos(q[0] + q[1])
    y = p["a1"] * math.sin(q[0]) + p["a2"] * math.sin(q[0] + q[1])
    np.testing.assert_allclose(fkine(robot, q)[:3, 3], [x, y, 0.0], rtol=0, atol=1e-12)


# --- ex. 3.3-1 structure matrices -------------------------------------------------------------
@pytest.mark.book
@given(p=arm_params, q=pair(angle), qd=pair(rate))
def test_vm1_is_the_engine_christoffel_matrix(p, q, qd):
    robot = two_link_planar(**p)
    np.testing.assert_allclose(coriolis(robot, q, qd), Vm1_book(p, q, qd), rtol=0, atol=1e-10)


@pytest.mark.book
@given(p=arm_params, q=pair(angle), qd=pair(rate))
def test_printed_vm2_is_not_a_factorisation(p, q, qd):
    """(3.168): V_m2 q̇ = [0, −h(θ̇1+θ̇2)θ̇1] (notes T3.9), not V."""
    h = h_of(p, q)
    np.testing.assert_allclose(
        Vm2_book(p, q, qd) @ qd, [0.0, -h * (qd[0] + qd[1]) * qd[0]], rtol=0, atol=1e-10
    )


@pytest.mark.book
def test_printed_vm2_disagrees_with_engine_at_a_generic_state():
    p = dict(m1=1.0, m2=1.0, a1=1.0, a2=1.0)
    q, qd = np.array([0.3, 1.1]), np.array([1.0, 0.8])
    robot = two_link_planar(**p)
    V = coriolis_vector(robot, q, qd)
    assert np.linalg.norm(Vm2_book(p, q, qd) @ qd - V) > 1.0
    np.testing.assert_allclose(Vm1_book(p, q, qd) @ qd, V, rtol=0, atol=1e-12)


@pytest.mark.book
@given(p=arm_params, q=pair(angle), qd=pair(rate))
def test_skew_matrix_sign_corrected(p, q, qd):
    """Ṁ − 2V_m (engine) = −S(3.169) = [[0, h(2θ̇1+θ̇2)], [−h(2θ̇1+θ̇2), 0]]; (3.169) is Ṁ − 2V_m2."""
    robot = two_link_planar(**p)
    Mdot = Mdot_numeric(robot, q, qd)
    S_engine = Mdot - 2 * coriolis(robot, q, qd)
    np.testing.assert_allclose(S_engine, -S_book(p, q, qd), rtol=0, atol=1e-7)
    np.testing.assert_allclose(Mdot - 2 * Vm2_book(p, q, qd), S_book(p, q, qd), rtol=0, atol=1e-7)


@pytest.mark.book
def test_printed_skew_matrix_disagrees_with_engine_at_a_generic_state():
    p = dict(m1=1.0, m2=1.0, a1=1.0, a2=1.0)
    q, qd = np.array([0.3, 1.1]), np.array([0.7, -0.2])
    robot = two_link_planar(**p)
    S_engine = Mdot_numeric(robot, q, qd) - 2 * coriolis(robot, q, qd)
    assert np.abs(S_engine - S_book(p, q, qd)).max() > 1.0


@pytest.mark.book
@given(p=arm_params, q=pair(angle), qd=pair(rate))
def test_quadratic_forms_and_vp_reproduce_engine_V(p, q, qd):
    """(3.170)–(3.172) and the Kronecker V_v(q) of notes T3.6 all give the engine's V."""
    robot = two_link_planar(**p)
    V = coriolis_vector(robot, q, qd)
    h = h_of(p, q)
    V1, V2 = np.array([[0.0, -h], [-h, -h]]), np.array([[h, 0.0], [0.0, 0.0]])
    np.testing.assert_allclose([qd @ V1 @ qd, qd @ V2 @ qd], V, rtol=0, atol=1e-10)
    Vp = np.array([[0.0, -h * (2 * qd[0] + qd[1])], [h * qd[0], 0.0]])
    np.testing.assert_allclose(Vp @ qd, V, rtol=0, atol=1e-10)
    Vv = h * np.array([[0.0, -1.0, -1.0, -1.0], [1.0, 0.0, 0.0, 0.0]])
    np.testing.assert_allclose(Vv @ np.kron(qd, qd), V, rtol=0, atol=1e-10)


# --- ex. 3.3-1 hand regressor ------------------------------------------------------------------
friction_params = st.fixed_dictionaries(
    dict(
        v1=st.floats(0.0, 3.0),
        k1=st.floats(0.0, 3.0),
        v2=st.floats(0.0, 3.0),
        k2=st.floats(0.0, 3.0),
    )
)


@pytest.mark.book
@given(p=arm_params, f=friction_params, q=pair(angle), qd=pair(rate), qdd=pair(accel))
def test_hand_regressor_times_phi_is_engine_torque(p, f, q, qd, qdd):
    """(3.174): W(q, q̇, q̈) φ = M q̈ + V + F_v q̇ + F_d sgn(q̇) + G with the corrected φ order."""
    robot = two_link_planar(**p, **f)
    tau = inverse_dynamics(robot, q, qd, qdd)
    W = book_regressor(q, qd, qdd, g=G_BOOK)
    np.testing.assert_allclose(W @ book_parameters(**p, **f), tau, rtol=0, atol=1e-10)


@pytest.mark.book
def test_printed_phi_order_pairs_friction_wrongly():
    """(3.176) as printed, [.., v1, v2, k1, k2], against W (3.177): wrong torque (notes T3.10)."""
    f = dict(v1=0.5, k1=2.0, v2=1.5, k2=3.0)
    robot = two_link_planar(**f)
    q, qd, qdd = np.array([0.2, -0.4]), np.array([0.8, 1.3]), np.array([0.1, -0.6])
    phi = book_parameters(**f)
    printed = np.concatenate([phi[:5], [f["v1"], f["v2"], f["k1"], f["k2"]]])
    W = book_regressor(q, qd, qdd)
    tau = inverse_dynamics(robot, q, qd, qdd)
    assert np.abs(W @ printed - tau).max() > 0.5
    np.testing.assert_allclose(W @ phi, tau, rtol=0, atol=1e-12)


def _stacked_regressors(robot, samples=40, seed=7):
    rng = np.random.default_rng(seed)
    Ws, Ys = [], []
    for _ in range(samples):
        q, qd, qdd = rng.uniform(-3, 3, 2), rng.uniform(-3, 3, 2), rng.uniform(-5, 5, 2)
        Ws.append(book_regressor(q, qd, qdd))
        Ys.append(regressor(robot, q, qd, qd, qdd))  # Craig's W = Y(q, q̇, q̇, q̈)
    return np.vstack(Ws), np.vstack(Ys)


def _relative_residual(Y, columns):
    X, *_ = np.linalg.lstsq(Y, columns, rcond=None)
    return np.linalg.norm(Y @ X - columns, axis=0) / np.linalg.norm(columns, axis=0)


@pytest.mark.book
@pytest.mark.parametrize("a1, a2", [(1.0, 1.0), (1.7, 0.6)])
def test_hand_regressor_columns_in_engine_regressor_span(a1, a2):
    """W's columns, stacked over random motions, against the span of the engine's Y.

    Seven columns (w·1, w·2, w·4 and the four friction columns) lie in it. w·3 (φ3 = m2a1a2) and
    w·5 (φ5 = m2a2) do not, one by one: every rigid arm has φ3 = a1 φ5, so only a1 w·3 + w·5
    is a rigid-body regressor column. The book's 9 parameters therefore span one direction more
    than the rigid-body family (rank [Y W] = rank Y + 1); W φ is in the span for every physical φ.
    """
    robot = two_link_planar(a1=a1, a2=a2)
    W, Y = _stacked_regressors(robot)
    inside = [0, 1, 3, 5, 6, 7, 8]
    assert _relative_residual(Y, W[:, inside]).max() < 1e-10
    assert _relative_residual(Y, a1 * W[:, 2] + W[:, 4]).max() < 1e-10
    assert _relative_residual(Y, W[:, [2, 4]]).min() > 1e-2
    rank_Y = np.linalg.matrix_rank(Y)
    assert np.linalg.matrix_rank(np.hstack([Y, W])) == rank_Y + 1
    tau = W @ book_parameters(a1=a1, a2=a2, m1=0.8, m2=2.3, v1=0.4, k1=1.0, v2=2.0, k2=0.3)
    assert _relative_residual(Y, tau) < 1e-10


def test_book_regressor_rejects_bad_shapes():
    with pytest.raises(ValueError, match="qd must have shape"):
        book_regressor(np.zeros(2), np.zeros(3), np.zeros(2))


# --- ex. 3.3-1 numeric sanity values (m = a = 1, g = 9.8, |θ| ≤ π/2; notes-ch2-3.md) ------------
@pytest.fixture(scope="module")
def ex331():
    robot = two_link_planar("ex3.3-1")
    grid = np.linspace(-math.pi / 2, math.pi / 2, 61)  # contains 0 and ±π/2
    return robot, grid


@pytest.mark.book
def test_ex331_inertia_eigenvalues_and_one_norm(ex331):
    robot, grid = ex331
    eig, norm1 = [], []
    for t2 in grid:
        M = inertia(robot, np.array([0.0, t2]))
        eig.extend(np.linalg.eigvalsh(M))
        norm1.append(np.abs(M).sum(axis=0).max())
    assert min(eig) == pytest.approx(3 - 2 * math.sqrt(2), abs=1e-12)
    assert max(eig) == pytest.approx(3 + 2 * math.sqrt(2), abs=1e-12)
    assert min(norm1) == pytest.approx(4.0, abs=1e-12)  # tight lower bound (m1+m2)a1² + 2m2a2²
    assert max(norm1) == pytest.approx(7.0, abs=1e-12)  # (3.163) m2 = (m1+m2)a1² + 2m2a2² + 3m2a1a2
    assert min(norm1) >= 1.0  # (3.164) m1 = (m1+m2)a1² + m2a2² − 2m2a1a2 = 1 holds (loosely)


@pytest.mark.book
def test_ex331_coriolis_bound_vb(ex331):
    """sup ‖V‖₁ / ‖q̇‖₁² = v_b = m2a1a2 = 1 (3.165)."""
    robot, grid = ex331
    ratios = []
    for t2 in grid:
        for phi in np.linspace(0, 2 * math.pi, 73):
            qd = np.array([math.cos(phi), math.sin(phi)])
            V = coriolis_vector(robot, np.array([0.0, t2]), qd)
            ratios.append(np.abs(V).sum() / np.abs(qd).sum() ** 2)
    assert max(ratios) == pytest.approx(1.0, abs=1e-12)


@pytest.mark.book
def test_ex331_gravity_bound(ex331):
    """max ‖G‖₁ = 39.2 = (m1+m2)g a1 + 2m2 g a2 (the g_b the book leaves unstated)."""
    robot, grid = ex331
    norms = [np.abs(gravity(robot, np.array([t1, t2]))).sum() for t1 in grid for t2 in grid]
    assert max(norms) == pytest.approx(39.2, abs=1e-12)


# --- named parameter sets -------------------------------------------------------------------------
@pytest.mark.book
def test_ex441_numbers():
    """notes-ch4.md §0.3: at q = 0, M = [[5, 2], [2, 1]], G = [29.4, 9.8]."""
    robot = two_link_planar("ex4.4-1")
    np.testing.assert_allclose(inertia(robot, np.zeros(2)), [[5, 2], [2, 1]], atol=1e-12)
    np.testing.assert_allclose(gravity(robot, np.zeros(2)), [29.4, 9.8], atol=1e-12)


@pytest.mark.book
@pytest.mark.parametrize("name", sorted(PARAMETER_SETS))
def test_every_parameter_set_builds_the_closed_form(name):
    robot = two_link_planar(name)
    p = {"m1": 1.0, "m2": 1.0, "a1": 1.0, "a2": 1.0, **PARAMETER_SETS[name].values}
    q, qd = np.array([0.4, -0.9]), np.array([1.1, 0.6])
    np.testing.assert_allclose(inertia(robot, q), M_book(p, q), atol=1e-12)
    np.testing.assert_allclose(coriolis_vector(robot, q, qd), V_book(p, q, qd), atol=1e-12)
    np.testing.assert_allclose(gravity(robot, q), G_book(p, q), atol=1e-12)
    assert any(tag in PARAMETER_SETS[name].source for tag in ("ex.", "problem", "ch."))
    assert name in robot.source


@pytest.mark.book
def test_parameter_set_numbers():
    ex621 = two_link_planar("ex6.2-1")
    assert [L.mass for L in ex621.links] == [0.8, 2.3]
    est = two_link_planar("ex6.2-1-estimate")
    assert [L.mass for L in est.links] == [0.85, 2.2]
    ex731 = two_link_planar("ex7.3-1")
    np.testing.assert_allclose(friction(ex731, np.array([0.5, -2.0])), [1.5, -6.0])
    sat = two_link_planar("ex4.4-4c")
    assert [L.taulim for L in sat.links] == [35.0, 35.0]
    ex331 = two_link_planar("ex3.3-1")
    np.testing.assert_allclose(ex331.qlim, [[-math.pi / 2, math.pi / 2]] * 2)
    assert [L.a for L in two_link_planar("ex4.2-1").links] == [2.0, 2.0]
    drive = two_link_planar("prob4.4-8")
    assert [(L.motor_inertia, L.gear_ratio) for L in drive.links] == [(0.1, 10.0)] * 2


@pytest.mark.book
def test_problem_444_is_a_one_kg_tip_payload():
    """Problem 4.4-4's m2 = 2 kg is the ex. 4.4-1 arm carrying 1 kg at the tip."""
    loaded, payload = two_link_planar("prob4.4-4"), two_link_planar("ex4.4-1").with_payload(1.0)
    q, qd = np.array([0.3, 1.2]), np.array([-0.5, 0.9])
    np.testing.assert_allclose(inertia(loaded, q), inertia(payload, q), atol=1e-12)
    np.testing.assert_allclose(coriolis(loaded, q, qd), coriolis(payload, q, qd), atol=1e-12)
    np.testing.assert_allclose(gravity(loaded, q), gravity(payload, q), atol=1e-12)


def test_keywords_override_the_parameter_set():
    robot = two_link_planar("ex6.2-1", m2=3.0)
    assert [L.mass for L in robot.links] == [0.8, 3.0]
    np.testing.assert_allclose(book_parameters("ex6.2-1", m2=3.0)[1], 3.0)


def test_registry_builds_the_arm():
    robot = get("two_link", parameter_set="ex6.2-1")
    assert robot.name == "two_link_planar" and robot.joint_types == "RR"
    assert robot.links[1].mass == 2.3


@pytest.mark.parametrize(
    "kwargs, field",
    [
        (dict(m1=-1.0), "m1"),
        (dict(a2=0.0), "a2"),
        (dict(g=float("nan")), "g"),
        (dict(v1=-0.1), "v1"),
        (dict(parameter_set="ex9.9-9"), "parameter_set"),
        (dict(taulim=0.0), "taulim"),
    ],
)
def test_bad_parameters_name_the_field(kwargs, field):
    with pytest.raises(ModelError, match=field):
        two_link_planar(**kwargs)
