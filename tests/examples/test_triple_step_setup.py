"""The triple-step set-up's disturbance has the sign of the paper's eq. (19), on τ and on q̈.

Eq. (19) writes ÿ = A ẏ + g₁ f₂ + B u + d: d *adds* to the input. The set-up adds d = 3 sin 2t
to every joint torque, τ = u + d, or (the "d on q̈" variant) to q̈. RigidArm subtracts its own
τ_d (M q̈ + N + τ_d = u), so these tests read the torque the plant actually applies — from the
acceleration it produces, through an inverse dynamics of the same arm — and the motion the
compiled integrator produces, against an independent integration of the intended equation.
"""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from armcontrol.control import Controller
from armcontrol.examples.triple_step import setup as S
from armcontrol.model import coriolis, gravity, inertia, inverse_dynamics
from armcontrol.model.arms.triple_step import PAPER_FRICTION_LAW, triple_step_arm
from armcontrol.sim import simulate
from armcontrol.trajectory import Sinusoid

ARM = triple_step_arm()
Q, QD, U = np.array([0.4, -0.3, 1.2]), np.array([0.5, -0.8, 0.3]), np.array([2.0, -5.0, 1.0])


def _d(t: float) -> np.ndarray:
    """d of §4.3, typed from the paper: 3 sin 2t on each joint."""
    return np.full(3, 3.0 * np.sin(2.0 * t))


def _acceleration(plant, t: float) -> np.ndarray:
    return plant.derivative(t, np.concatenate([Q, QD]), U)[3:]


@pytest.mark.parametrize("t", [0.3, 1.1, 2.5])
def test_the_applied_torque_is_u_plus_d(t):
    """τ applied = M q̈ + V_m q̇ + G + f(q̇) at the plant's own q̈ equals u + d(t), not u − d."""
    qdd = _acceleration(S.plant(disturbed=True), t)
    applied = inverse_dynamics(ARM, Q, QD, qdd) + PAPER_FRICTION_LAW(QD)
    np.testing.assert_allclose(applied, U + _d(t), rtol=1e-12, atol=1e-12)
    # without the disturbance the plant applies u itself
    qdd0 = _acceleration(S.plant(disturbed=False), t)
    np.testing.assert_allclose(
        inverse_dynamics(ARM, Q, QD, qdd0) + PAPER_FRICTION_LAW(QD), U, rtol=1e-12, atol=1e-12
    )


@pytest.mark.parametrize("t", [0.3, 1.1, 2.5])
def test_d_on_the_acceleration_adds_d_to_qdd(t):
    plain = _acceleration(S.plant(disturbed=False), t)
    disturbed = _acceleration(S.plant(disturbed=True, on="acceleration"), t)
    np.testing.assert_allclose(disturbed - plain, _d(t), rtol=1e-12, atol=1e-12)


class _Zero(Controller):
    def torque(self, t, measurement, reference, state):
        return np.zeros(3)


@pytest.mark.parametrize("on", ["torque", "acceleration"])
def test_the_simulated_motion_is_that_of_plus_d(on):
    """The compiled RK4 loop (its own copy of the sign logic) against solve_ivp of
    M q̈ + V_m q̇ + G + f(q̇) = u + d (on τ), or q̈ = M⁻¹(u − V_m q̇ − G − f) + d (on q̈), u = 0."""

    def rhs(t, x):
        q, qd = x[:3], x[3:]
        bias = coriolis(ARM, q, qd) @ qd + gravity(ARM, q) + PAPER_FRICTION_LAW(qd)
        if on == "torque":
            return np.concatenate([qd, np.linalg.solve(inertia(ARM, q), _d(t) - bias)])
        return np.concatenate([qd, np.linalg.solve(inertia(ARM, q), -bias) + _d(t)])

    duration = 0.4
    result = simulate(
        S.plant(disturbed=True, on=on),
        _Zero(),
        Sinusoid.create(Q, amplitude=0.0),
        duration,
        q0=Q,
        qd0=QD,
        period=1e-3,
        substeps=4,
    )
    exact = solve_ivp(rhs, (0.0, duration), np.concatenate([Q, QD]), rtol=1e-11, atol=1e-12)
    # RK4 with h = 0.25 ms is accurate to ~1e-9 rad here; a flipped sign moves q by ~0.1 rad
    np.testing.assert_allclose(result.q[-1], exact.y[:3, -1], atol=1e-6)
