"""Torque filtering (book (6.127)–(6.137), corrected): W_f φ = f*τ on any arm.

The two signals the filter needs are checked against the model's M, V_m, G, F directly (exact
identities, any arm), then the whole filter against f*τ along simulated trajectories: offline
with a first-order hold (O(h²), proven by halving h) and in the loop of the composite law
(test_composite.py, exact). The printed (6.133) without −Ṁq̇ is shown to fail on the two-link arm.
"""

import numpy as np
import pytest

from armcontrol.control.adaptive.parametrisation import LinearParametrisation
from armcontrol.control.adaptive.slotine_li import SlotineLi
from armcontrol.control.adaptive.torque_filtering import TorqueFilter, first_order_hold_filter
from armcontrol.examples import chapter6_single_link as setup
from armcontrol.model import coriolis, friction, gravity, inertia, regressor
from armcontrol.model.arms import get
from armcontrol.model.arms.two_link import two_link_planar
from armcontrol.sim import RigidArm, simulate
from armcontrol.trajectory import Sinusoid

from arms_for_tests import random_arm, random_state

ARMS = [
    two_link_planar("ex6.2-1").replace_link(0, viscous=0.7, coulomb=0.2),
    get("cylindrical"),
    random_arm(3, n=3, friction=True),
    random_arm(5, n=5, friction=True),
]


@pytest.mark.parametrize("robot", ARMS, ids=lambda r: r.name)
def test_filter_inputs_are_momentum_and_remainder(robot):
    """Y_p φ = M q̇ and Y_g φ = G + F − V_mᵀ q̇ (Ṁ = V_m + V_mᵀ) for random states."""
    par = LinearParametrisation.full(robot)
    filt = TorqueFilter.create(par, 2.0)
    theta = par.theta_of(robot)
    for seed in range(5):
        q, qd, _ = random_state(robot, seed)
        Yp, Yg = filt.filter_inputs(q, qd)
        ext = np.append(theta, 1.0)
        M, Vm = inertia(robot, q), coriolis(robot, q, qd)
        np.testing.assert_allclose(Yp @ ext, M @ qd, atol=1e-10)
        np.testing.assert_allclose(
            Yg @ ext, gravity(robot, q) + friction(robot, qd) - Vm.T @ qd, atol=1e-9
        )
        np.testing.assert_allclose(filt.momentum_regressor(q, qd), Yp, atol=1e-12)


def test_single_link_filter_is_the_book_regressor():
    """(6.151): Y_p = [q̇, 0], Y_g = [0, q̇], so W_f = [ḟ*q̇, f*q̇] with f = a/(s+a)."""
    robot = setup.arm()
    filt = TorqueFilter.create(setup.mass_and_viscous(robot), 1.0)
    Yp, Yg = filt.filter_inputs([0.3], [0.7])
    np.testing.assert_allclose(Yp, [[0.7, 0.0, 0.0]], atol=1e-14)
    np.testing.assert_allclose(Yg, [[0.0, 0.7, 0.0]], atol=1e-14)


def test_first_order_hold_is_exact_for_linear_input():
    t = np.linspace(0.0, 3.0, 31)
    u = 2.0 * t - 1.0  # z' = a(u − z), z(0) = 0  ⇒  z = u − 2/a + (1 + 2/a) e^{−at}
    a = 3.0
    z = first_order_hold_filter(t, u, a, 0.0)
    exact = 2.0 * t - 1.0 - 2.0 / a + (1.0 + 2.0 / a) * np.exp(-a * t)
    np.testing.assert_allclose(z, exact, atol=1e-13)


def _record(robot, par, dt, duration=0.6):
    n = robot.n
    law = SlotineLi.create(par, 2.0, 10.0, 5.0, par.theta_of(robot) * 0.7)
    ref = Sinusoid.create(np.zeros(n), amplitude=0.5, period=3.0)
    return simulate(
        RigidArm(robot),
        law,
        ref,
        duration,
        q0=0.1 * np.ones(n),
        qd0=0.4 * np.ones(n),
        output_interval=dt,
        substeps=2,
    )


@pytest.mark.parametrize("robot", ARMS[:3], ids=lambda r: r.name)
def test_filtered_regressor_equals_filtered_torque_offline(robot):
    """W_f θ + w_f0 = f*τ along a closed-loop run from q̇(0) ≠ 0; O(h²) offline error."""
    par = LinearParametrisation.link_masses(robot)
    filt = TorqueFilter.create(par, 2.0)
    theta = par.theta_of(robot)
    errors = []
    for dt in (2e-3, 1e-3):
        res = _record(robot, par, dt)
        W, w0, tf = filt.filter_samples(res.t, res.q, res.qd, res.torque)
        errors.append(np.abs(np.einsum("kij,j->ki", W, theta) + w0 - tf).max())
        scale = np.abs(tf).max()
    assert errors[1] < 1e-4 * scale
    assert 3.0 < errors[0] / errors[1] < 5.0  # second order: the error is discretisation only


def test_printed_filter_without_mdot_term_fails_on_two_link():
    """(6.133) filters V_m q̇ + G instead of G − V_mᵀq̇: wrong when M depends on q (item 43)."""
    robot = two_link_planar("ex6.2-1")
    par = LinearParametrisation.link_masses(robot)
    filt = TorqueFilter.create(par, 1.0)
    theta = par.theta_of(robot)
    res = _record(robot, par, 1e-3)
    W, w0, tf = filt.filter_samples(res.t, res.q, res.qd, res.torque)
    phi = par.phi(theta)
    z = np.zeros(2)
    Yp = np.array([filt.momentum_regressor(q, v) for q, v in zip(res.q, res.qd, strict=True)])
    p = Yp @ np.append(theta, 1.0)
    rest = np.array(
        [regressor(robot, q, v, v, z) @ phi for q, v in zip(res.q, res.qd, strict=True)]
    )
    printed = (p - first_order_hold_filter(res.t, p, 1.0, p[0])) + first_order_hold_filter(
        res.t, rest, 1.0, z
    )
    correct = np.abs(np.einsum("kij,j->ki", W, theta) + w0 - tf).max()
    wrong = np.abs(printed - tf).max()
    assert wrong > 100 * correct


def test_initial_state_and_outputs():
    robot = two_link_planar("ex6.2-1")
    par = LinearParametrisation.link_masses(robot)
    filt = TorqueFilter.create(par, 1.5)
    x0 = filt.initial_state([0.1, 0.2], [0.3, -0.4])
    assert x0.shape == (filt.size,) and len(filt.state_names()) == filt.size
    W, w0, tf = filt.outputs(x0, [0.1, 0.2], [0.3, -0.4])
    np.testing.assert_allclose(W, 0.0, atol=1e-14)  # W_f(0) = 0 = τ_f(0)
    np.testing.assert_allclose(tf, 0.0)


def test_rejects_bad_input():
    par = setup.mass_and_viscous(setup.arm())
    with pytest.raises(ValueError, match="bandwidth"):
        TorqueFilter.create(par, 0.0)
    filt = TorqueFilter.create(par, 1.0)
    with pytest.raises(ValueError, match="filter state"):
        filt.split(np.zeros(3))
    with pytest.raises(ValueError, match="q, qd, tau"):
        filt.filter_samples([0.0, 1.0], np.zeros((2, 1)), np.zeros((2, 1)), np.zeros((3, 1)))
