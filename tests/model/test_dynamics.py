"""Dynamics: agreement with Pinocchio, and the properties of table 3.1 on random arms."""

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

from armcontrol.model import (
    coriolis,
    coriolis_vector,
    forward_dynamics,
    forward_dynamics_crba,
    friction,
    gravity,
    inertia,
    inverse_dynamics,
    kinetic_energy,
    potential_energy,
    total_energy,
    two_velocity,
)
from armcontrol.model.arms import puma560

from arms_for_tests import random_arm, random_state
from oracles import to_pinocchio

RTOL = 1e-9


def rel_err(a, b):
    return np.max(np.abs(np.asarray(a) - np.asarray(b))) / max(1.0, np.max(np.abs(b)))


ORACLE_ARMS = {
    "puma560": lambda: puma560(friction=False),
    "random7-standard": lambda: random_arm(101),
    "random7-modified": lambda: random_arm(102, convention="modified"),
    "random7-PRPPRRP": lambda: random_arm(103, joints="PRPPRRP"),
}


@pytest.mark.oracle
@pytest.mark.parametrize("name", ORACLE_ARMS)
@pytest.mark.parametrize("seed", range(5))
def test_agrees_with_pinocchio(name, seed):
    robot = ORACLE_ARMS[name]()
    robot = robot.replace_link(robot.n - 1, armature=0.3 * seed)  # armature enters M and RNEA
    model = to_pinocchio(robot)
    model.armature = np.array([L.armature for L in robot.links])
    data = model.createData()
    q, qd, qdd = random_state(robot, seed)
    tau = pin.rnea(model, data, q, qd, qdd)
    assert rel_err(inverse_dynamics(robot, q, qd, qdd), tau) < RTOL
    M = pin.crba(model, data, q)
    M = np.triu(M) + np.triu(M, 1).T
    assert rel_err(inertia(robot, q), M) < RTOL
    assert rel_err(gravity(robot, q), pin.computeGeneralizedGravity(model, data, q)) < RTOL
    C = pin.computeCoriolisMatrix(model, data, q, qd)
    assert rel_err(coriolis_vector(robot, q, qd), C @ qd) < RTOL
    assert rel_err(coriolis(robot, q, qd), C) < RTOL  # Pinocchio's C is Christoffel-consistent
    assert rel_err(forward_dynamics(robot, q, qd, tau), pin.aba(model, data, q, qd, tau)) < RTOL


arm_seeds = st.integers(0, 10_000)
state_seeds = st.integers(0, 10_000)
sizes = st.integers(1, 7)


def _arm(seed, n, friction=False):
    joints = "".join(np.random.default_rng(seed).choice(["R", "P"], size=n))
    return random_arm(seed, n=n, joints=joints, friction=friction)


def _mdot(robot, q, qd, h=1e-6):
    """Ṁ = Σ ∂M/∂q_j q̇_j by central differences along q̇ (independent of V_m)."""
    return (inertia(robot, q + h * qd) - inertia(robot, q - h * qd)) / (2 * h)


@given(arm_seeds, sizes, state_seeds)
def test_inertia_is_symmetric_positive_definite(seed, n, s):
    robot = _arm(seed, n)
    q, _, _ = random_state(robot, s)
    M = inertia(robot, q)
    np.testing.assert_allclose(M, M.T, rtol=0, atol=1e-13 * np.abs(M).max())
    assert np.linalg.eigvalsh(M)[0] > 0


@given(arm_seeds, sizes, state_seeds)
def test_mdot_minus_two_vm_is_skew_symmetric(seed, n, s):
    """S = Ṁ − 2V_m, S + Sᵀ = 0 (table 3.1, (3.128)); also Ṁ = V_m + V_mᵀ."""
    robot = _arm(seed, n)
    q, qd, _ = random_state(robot, s)
    Md = _mdot(robot, q, qd)
    S = Md - 2 * coriolis(robot, q, qd)
    scale = max(1.0, np.abs(Md).max())
    np.testing.assert_allclose(S + S.T, 0, atol=1e-7 * scale)
    Vm = coriolis(robot, q, qd)
    np.testing.assert_allclose(Vm + Vm.T, Md, atol=1e-7 * scale)


@given(arm_seeds, sizes, state_seeds)
def test_vm_is_the_christoffel_matrix(seed, n, s):
    """(V_m)_kj = Σ_i v_ijk q̇_i with v_ijk from finite-difference ∂M/∂q (3.142)–(3.144)."""
    robot = _arm(seed, n)
    q, qd, _ = random_state(robot, s)
    h = 1e-6
    dM = np.array(
        [(inertia(robot, q + h * e) - inertia(robot, q - h * e)) / (2 * h) for e in np.eye(n)]
    )  # dM[i] = ∂M/∂q_i
    # v_ijk = ½(∂m_kj/∂q_i + ∂m_ki/∂q_j − ∂m_ij/∂q_k)
    v = 0.5 * (np.einsum("ikj->ijk", dM) + np.einsum("jki->ijk", dM) - np.einsum("kij->ijk", dM))
    Vm = np.einsum("ijk,i->kj", v, qd)
    np.testing.assert_allclose(coriolis(robot, q, qd), Vm, atol=1e-7 * max(1, np.abs(Vm).max()))


@given(arm_seeds, sizes, state_seeds)
def test_vm_is_symmetric_in_its_two_velocities(seed, n, s):
    """V_m(q, x) y = V_m(q, y) x, the property that singles out the Christoffel factorisation."""
    robot = _arm(seed, n)
    q, x, y = random_state(robot, s)
    np.testing.assert_allclose(
        coriolis(robot, q, x) @ y,
        coriolis(robot, q, y) @ x,
        atol=1e-12 * max(1, np.abs(x).max() * np.abs(y).max()) * 100,
    )


@given(arm_seeds, sizes, state_seeds)
def test_two_velocity_form_and_inverse_dynamics(seed, n, s):
    robot = _arm(seed, n, friction=True)
    q, qd, qdd = random_state(robot, s)
    v = np.cos(np.arange(n) + s)
    expected = (
        inertia(robot, q) @ qdd
        + coriolis(robot, q, qd) @ v
        + gravity(robot, q)
        + friction(robot, qd)
    )
    np.testing.assert_allclose(two_velocity(robot, q, qd, v, qdd), expected, rtol=1e-10, atol=1e-10)
    np.testing.assert_allclose(
        two_velocity(robot, q, qd, qd, qdd),
        inverse_dynamics(robot, q, qd, qdd),
        rtol=1e-12,
        atol=1e-12,
    )


@given(arm_seeds, sizes, state_seeds)
def test_forward_dynamics_inverts_inverse_dynamics(seed, n, s):
    robot = _arm(seed, n, friction=True)
    q, qd, qdd = random_state(robot, s)
    tau = inverse_dynamics(robot, q, qd, qdd)
    np.testing.assert_allclose(forward_dynamics(robot, q, qd, tau), qdd, rtol=1e-8, atol=1e-8)


@pytest.mark.parametrize("forward", [forward_dynamics, forward_dynamics_crba])
@given(arm_seeds, sizes, state_seeds)
def test_forward_and_inverse_dynamics_share_the_friction_switch(forward, seed, n, s):
    """Both default to friction on; with_friction=False leaves F(q̇) out of both, so each
    inverts the other under either setting, and the frictionless q̈ is M⁻¹(τ − V_m q̇ − G)."""
    robot = _arm(seed, n, friction=True)
    q, qd, qdd = random_state(robot, s)
    tau = inverse_dynamics(robot, q, qd, qdd)
    np.testing.assert_array_equal(
        forward(robot, q, qd, tau), forward(robot, q, qd, tau, with_friction=True)
    )
    for wf in (True, False):
        tau = inverse_dynamics(robot, q, qd, qdd, with_friction=wf)
        np.testing.assert_allclose(
            forward(robot, q, qd, tau, with_friction=wf), qdd, rtol=1e-8, atol=1e-8
        )
    tau = np.sin(np.arange(n) + s)
    rhs = tau - coriolis(robot, q, qd) @ qd - gravity(robot, q)
    np.testing.assert_allclose(
        forward(robot, q, qd, tau, with_friction=False),
        np.linalg.solve(inertia(robot, q), rhs),
        rtol=1e-8,
        atol=1e-8,
    )
    np.testing.assert_allclose(
        forward(robot, q, qd, tau),
        np.linalg.solve(inertia(robot, q), rhs - friction(robot, qd)),
        rtol=1e-8,
        atol=1e-8,
    )
    # the switch leaves the robot's own friction in place (the kernels read it from the chain)
    assert np.all(friction(robot, qd) != 0)


@given(arm_seeds, sizes, state_seeds)
def test_gravity_is_gradient_of_potential_energy(seed, n, s):
    """G = ∂P/∂q (3.90)."""
    robot = _arm(seed, n)
    q, _, _ = random_state(robot, s)
    h = 1e-6
    grad = np.array(
        [
            (potential_energy(robot, q + h * e) - potential_energy(robot, q - h * e)) / (2 * h)
            for e in np.eye(n)
        ]
    )
    np.testing.assert_allclose(gravity(robot, q), grad, atol=1e-6 * max(1, np.abs(grad).max()))


def test_friction_is_dissipative_with_sign_zero_at_rest():
    robot = random_arm(7, n=4, friction=True)
    assert np.all(friction(robot, np.zeros(4)) == 0.0)  # sgn(0) = 0 (3.152)
    rng = np.random.default_rng(0)
    for _ in range(100):
        qd = rng.normal(size=4)
        assert qd @ friction(robot, qd) >= 0.0  # (3.191)


def _simulate(robot, q0, qd0, T, torque=None):
    n = robot.n

    def f(t, x):
        tau = np.zeros(n) if torque is None else torque(t, x)
        return np.concatenate([x[n:], forward_dynamics(robot, x[:n], x[n:], tau)])

    return solve_ivp(
        f,
        (0, T),
        np.concatenate([q0, qd0]),
        method="DOP853",
        rtol=1e-11,
        atol=1e-11,
        dense_output=True,
    )


@pytest.mark.parametrize("seed, n", [(21, 3), (22, 5), (23, 7)])
def test_energy_is_conserved_in_free_frictionless_motion(seed, n):
    """K + P constant when τ = 0, F = 0 (§3.3.5); tolerance 1e-7 of the energy scale."""
    robot = _arm(seed, n)
    q0, qd0, _ = random_state(robot, seed)
    sol = _simulate(robot, q0, 0.5 * qd0, 1.0)
    H = [total_energy(robot, x[:n], x[n:]) for x in sol.y.T]
    scale = max(1.0, kinetic_energy(robot, q0, 0.5 * qd0), abs(potential_energy(robot, q0)))
    assert np.ptp(H) < 1e-7 * scale


def test_power_balance_with_torque():
    """d/dt(K + P) = q̇ᵀτ  (3.188) with S skew: ΔH = ∫ q̇ᵀτ dt."""
    robot = _arm(31, 4)
    n = robot.n
    torque = lambda t, x: np.sin(3 * t + np.arange(n))
    q0, qd0, _ = random_state(robot, 1)
    sol = _simulate(robot, q0, qd0, 1.0, torque)
    ts = np.linspace(0, 1, 2001)
    X = sol.sol(ts)
    power = np.array([X[n:, k] @ torque(t, X[:, k]) for k, t in enumerate(ts)])
    work = np.trapezoid(power, ts)
    dH = total_energy(robot, X[:n, -1], X[n:, -1]) - total_energy(robot, q0, qd0)
    assert abs(dH - work) < 1e-5 * max(1.0, abs(work))
