"""The general regressor through LinearParametrisation reproduces the book's hand regressors.

Ex. 6.2-1 W (6.8)–(6.10) and ex. 6.3-1 Y (6.70)–(6.72), as corrected in notes-ch5-6 §5 #26, #34
(W12: l2²(q̈1+q̈2) and −l1l2S2q̇2²; Y12 Coriolis part −l1l2S2(q̇2 q̇_r1 + (q̇1+q̇2) q̇_r2); the
missing W21 = Y21 = 0, W22, Y22 derived in notes §0.4); payload and inertial parametrisations
reproduce the inverse dynamics of the PUMA 560.
"""

import numpy as np
import pytest

from armcontrol.control.adaptive.parametrisation import LinearParametrisation
from armcontrol.model import arms, two_velocity
from armcontrol.model.arms.two_link import two_link_planar

G, L1, L2 = 9.8, 1.0, 1.0


def hand_regressor(q, qd, v, a):
    """Y(q, q̇, v, a) for φ = [m1, m2] (notes §0.4, corrected (6.10), (6.72))."""
    c1, c2, s2, c12 = np.cos(q[0]), np.cos(q[1]), np.sin(q[1]), np.cos(q[0] + q[1])
    y11 = L1**2 * a[0] + G * L1 * c1
    y12 = (
        (L1**2 + L2**2 + 2 * L1 * L2 * c2) * a[0]
        + (L2**2 + L1 * L2 * c2) * a[1]
        - L1 * L2 * s2 * (qd[1] * v[0] + (qd[0] + qd[1]) * v[1])
        + G * (L1 * c1 + L2 * c12)
    )
    y22 = (L2**2 + L1 * L2 * c2) * a[0] + L2**2 * a[1] + L1 * L2 * s2 * qd[0] * v[0] + G * L2 * c12
    return np.array([[y11, y12], [0.0, y22]])


def craig_w12(q, qd, qdd):
    """W12 of (6.10) corrected: + l2²(q̈1+q̈2) and −l1l2S2(q̇2² + 2q̇1q̇2)."""
    c1, c2, s2, c12 = np.cos(q[0]), np.cos(q[1]), np.sin(q[1]), np.cos(q[0] + q[1])
    return (
        L2**2 * (qdd[0] + qdd[1])
        + L1**2 * qdd[0]
        + 2 * L1 * L2 * c2 * qdd[0]
        + L1 * L2 * c2 * qdd[1]
        - L1 * L2 * s2 * (qd[1] ** 2 + 2 * qd[0] * qd[1])
        + G * L1 * c1
        + G * L2 * c12
    )


@pytest.fixture(scope="module")
def masses():
    return LinearParametrisation.link_masses(two_link_planar("ex6.2-1"))


def test_link_masses_theta_is_the_books_phi(masses):
    assert masses.names == ("m_1", "m_2")
    assert masses.theta_of(two_link_planar("ex6.2-1")) == pytest.approx([0.8, 2.3])
    assert masses.theta_of(two_link_planar("ex6.2-1-estimate")) == pytest.approx([0.85, 2.2])
    assert np.allclose(masses.offset, 0.0)  # nothing known but the geometry


@pytest.mark.slow
@pytest.mark.book
def test_slotine_li_regressor_matches_hand_y(masses):
    rng = np.random.default_rng(1)
    for _ in range(20):
        q, qd, v, a = rng.normal(size=(4, 2)) * 2
        Y, tau0 = masses.regressor(q, qd, v, a)
        assert np.allclose(Y, hand_regressor(q, qd, v, a), atol=1e-10)
        assert np.allclose(tau0, 0.0)


@pytest.mark.book
def test_craig_regressor_matches_corrected_w(masses):
    """W(q, q̇, q̈) = Y(q, q̇, q̇, q̈); the printed W12 (l1²q̈2, +l1l2S2q̇2²) is wrong."""
    rng = np.random.default_rng(2)
    for _ in range(20):
        q, qd, qdd = rng.normal(size=(3, 2)) * 2
        W, _ = masses.regressor(q, qd, qd, qdd)
        assert W[0, 1] == pytest.approx(craig_w12(q, qd, qdd), abs=1e-10)
        assert W[1, 0] == 0.0
        printed = craig_w12(q, qd, qdd) - L2**2 * (qdd[0] + qdd[1]) + L1**2 * qdd[1]
        printed += 2 * L1 * L2 * np.sin(q[1]) * qd[1] ** 2
        assert abs(printed - W[0, 1]) > 1e-6  # the misprint is visible on random states


@pytest.mark.slow
def test_regressor_times_theta_is_the_dynamics(masses):
    robot = two_link_planar("ex6.2-1")
    rng = np.random.default_rng(3)
    q, qd, v, a = rng.normal(size=(4, 2))
    Y, tau0 = masses.regressor(q, qd, v, a)
    assert np.allclose(Y @ [0.8, 2.3] + tau0, two_velocity(robot, q, qd, v, a))


@pytest.mark.parametrize("kind", ["payload", "inertial"])
def test_puma_parametrisations_reproduce_inverse_dynamics(kind):
    puma = arms.get("puma560")
    if kind == "payload":
        par = LinearParametrisation.payload(puma)
        true = puma.with_payload(1.7)
        assert par.theta_of(true) == pytest.approx([1.7])
    else:
        par = LinearParametrisation.inertial(puma, links=[1, 2])
        true = puma.replace_link(2, mass=puma.links[2].mass * 1.3)
        assert par.size == 20
    theta = par.theta_of(true)
    rng = np.random.default_rng(4)
    for _ in range(5):
        q, qd, v, a = rng.normal(size=(4, 6))
        Y, tau0 = par.regressor(q, qd, v, a)
        assert Y.shape == (6, par.size)
        assert np.allclose(Y @ theta + tau0, two_velocity(true, q, qd, v, a), atol=1e-9)
