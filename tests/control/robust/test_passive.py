"""Direct passive controller (thm 5.3-1): passivity, tracking, set-point convergence."""

import math

import numpy as np
import pytest

from armcontrol.control.robust.passive import PassiveController, desired_velocity_term
from armcontrol.model.arms.two_link import two_link_planar
from armcontrol.sim import RigidArm, simulate
from armcontrol.trajectory import Sinusoid


@pytest.fixture(scope="module")
def arm():
    return two_link_planar("ex5.2-1")


def _reference():
    return Sinusoid.create([0.0, 0.0], 1.0, 2 * math.pi, phase=[0.0, 0.5 * math.pi])


def test_from_filter_gains_and_validation(arm):
    c = PassiveController.from_filter(arm, 5.0, 20.0)
    assert np.allclose(c.kp, 100.0 * np.eye(2)) and np.allclose(c.kv, 20.0 * np.eye(2))
    with pytest.raises(ValueError, match="lam"):
        PassiveController.from_filter(arm, 0.0, 20.0)
    with pytest.raises(ValueError, match="u2"):
        PassiveController.create(arm, 1.0, 1.0, u2=3.0)


@pytest.mark.slow
def test_lyapunov_function_decreases_with_u2_zero(arm):
    """V = ½ėᵀMė + ½eᵀK_pe, V̇ = −ėᵀK_vė ≤ 0 (exact model, u2 = 0), from a nonzero error."""
    ctrl = PassiveController.from_filter(arm, 5.0, 20.0)
    res = simulate(RigidArm(arm), ctrl, _reference(), 3.0, q0=[0.4, 0.5], qd0=[0.0, 0.5],
                   output_interval=1e-3, substeps=2)  # fmt: skip
    e, ed = res.error, res.qd_ref - res.qd
    v = np.array([ctrl.lyapunov(q, a, b) for q, a, b in zip(res.q, e, ed, strict=True)])
    assert np.all(np.diff(v) <= 1e-10)
    # V̇ = −ėᵀK_vė (central differences, interior points)
    vdot = (v[2:] - v[:-2]) / (res.t[2:] - res.t[:-2])
    dissipation = -20.0 * np.sum(ed[1:-1] ** 2, axis=1)
    assert np.max(np.abs(vdot - dissipation)) < 1e-3 * max(1.0, np.abs(dissipation).max())
    assert v[-1] < 1e-2 * v[0]


@pytest.mark.slow
def test_zero_initial_error_stays_zero_with_u2_zero(arm):
    ctrl = PassiveController.from_filter(arm, 5.0, 20.0)
    res = simulate(RigidArm(arm), ctrl, _reference(), 2.0, q0=[0.0, 1.0], qd0=[1.0, 0.0],
                   output_interval=2e-3, substeps=1)  # fmt: skip
    assert np.abs(res.error).max() < 1e-9


def test_tracking_with_u2_desired_velocity_is_bounded(arm):
    """Ex 5.3-1: u2 = q̇_d ∉ L2, yet ‖e‖ stays of order ‖u2‖/K_p."""
    ctrl = PassiveController.from_filter(arm, 5.0, 20.0, desired_velocity_term)
    res = simulate(RigidArm(arm), ctrl, _reference(), 4.0, q0=[0.0, 1.0], qd0=[1.0, 0.0],
                   output_interval=2e-3, substeps=1)  # fmt: skip
    assert 1e-3 < np.abs(res.error).max() < 0.03


def test_set_point_error_converges(arm):
    """q̇_d = 0, gravity compensated: LaSalle ⇒ e → 0 (table 5.3.1)."""
    ctrl = PassiveController.create(arm, 30.0, 10.0)
    ref = Sinusoid.create([0.5, -0.3], 0.0, 1.0)  # constant q_d
    res = simulate(RigidArm(arm), ctrl, ref, 6.0, q0=[0.0, 0.0], qd0=[0.0, 0.0],
                   output_interval=2e-3, substeps=1)  # fmt: skip
    e0 = np.abs(res.error[0]).max()
    assert np.abs(res.error[-1]).max() < 5e-3 * e0
    assert np.abs(res.qd[-1]).max() < 1e-2
