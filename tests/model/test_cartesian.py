"""Task-space dynamics (§3.5): M', N', V'_m and the corrected skew identity (T3.15)."""

import numpy as np
import pytest

from armcontrol.model import inverse_dynamics
from armcontrol.model.cartesian import task_space_dynamics
from armcontrol.model.kinematics import jacobian, jacobian_dot

from arms_for_tests import random_arm


def _arm(seed):
    return random_arm(seed, n=6, joints="RRRRRR", friction=True)


def _state(seed):
    rng = np.random.default_rng(seed)
    return rng.uniform(-1.5, 1.5, 6), rng.uniform(-1, 1, 6), rng.uniform(-2, 2, 6)


@pytest.mark.parametrize("seed", range(4))
def test_task_space_dynamics_reproduce_joint_dynamics(seed):
    """τ = Jᵀ(M'ÿ + N') equals M q̈ + N for ÿ = J q̈ + J̇ q̇ (3.237)–(3.241)."""
    robot = _arm(seed)
    q, qd, qdd = _state(seed)
    ts = task_space_dynamics(robot, q, qd)
    ydd = ts.jacobian @ qdd + ts.jacobian_dot @ qd
    F = ts.inertia @ ydd + ts.nonlinear
    np.testing.assert_allclose(
        ts.jacobian.T @ F, inverse_dynamics(robot, q, qd, qdd), rtol=1e-8, atol=1e-8
    )
    np.testing.assert_allclose(ts.inertia, ts.inertia.T, atol=1e-9 * np.abs(ts.inertia).max())
    assert np.linalg.eigvalsh(ts.inertia)[0] > 0


@pytest.mark.parametrize("seed", range(4))
def test_task_space_skew_identity_and_the_printed_form(seed):
    """S' = Ṁ' − 2V'_m is skew (3.246); the printed S' = J⁻ᵀ S J⁻¹ (3.248) is not S'.

    The corrected form S' = J⁻ᵀ S J⁻¹ + X − Xᵀ, X = M' J̇ J⁻¹ holds.
    """
    robot = _arm(seed)
    q, qd, _ = _state(seed)
    h = 1e-6
    ts = task_space_dynamics(robot, q, qd)
    Mp_dot = (
        task_space_dynamics(robot, q + h * qd, qd).inertia
        - task_space_dynamics(robot, q - h * qd, qd).inertia
    ) / (2 * h)
    Sp = Mp_dot - 2 * ts.coriolis
    scale = np.abs(Mp_dot).max()
    np.testing.assert_allclose(Sp + Sp.T, 0, atol=1e-6 * scale)
    from armcontrol.model import coriolis, inertia

    Md = (inertia(robot, q + h * qd) - inertia(robot, q - h * qd)) / (2 * h)
    S = Md - 2 * coriolis(robot, q, qd)
    Jinv = np.linalg.inv(jacobian(robot, q))
    printed = Jinv.T @ S @ Jinv
    assert np.abs(Sp - printed).max() > 1e-3 * scale
    X = ts.inertia @ jacobian_dot(robot, q, qd) @ Jinv
    np.testing.assert_allclose(Sp, printed + X - X.T, atol=1e-6 * scale)


def test_non_square_task_jacobian_is_refused():
    with pytest.raises(ValueError, match="square Jacobian"):
        task_space_dynamics(random_arm(1, n=4), np.zeros(4), np.zeros(4))
