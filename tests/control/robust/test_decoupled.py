"""Decoupled design (§5.4, Ex 5.4-1) on an arm with constant diagonal M.

The library has no five-bar model; the Cartesian PP arm (M = diag(m1, m2), V = 0, G = [m1 g, 0])
has the structure (5.152)–(5.153) the example assumes, so the law is tested on it.
"""

import numpy as np
import pytest
from scipy.linalg import expm

from armcontrol.control.robust.decoupled import DecoupledPD, require_decoupled
from armcontrol.model.arms import get
from armcontrol.model.arms.cartesian_pp import cartesian_pp
from armcontrol.model.arms.two_link import two_link_planar
from armcontrol.sim import RigidArm, simulate
from armcontrol.trajectory import Sinusoid


def test_require_decoupled():
    arm = cartesian_pp(m1=2.0, m2=1.5)
    m = require_decoupled(arm, np.random.default_rng(1).uniform(-1, 1, (10, 2)))
    assert np.allclose(m, np.diag([2.0, 1.5]))
    with pytest.raises(ValueError, match="not diagonal"):
        require_decoupled(two_link_planar("ex5.2-1"), [[0.1, 0.2]])


@pytest.mark.slow
@pytest.mark.parametrize("zeta", [0.5, 1.0])
def test_error_dynamics_are_exactly_linear(zeta):
    """Notes §4 item 24: ë + K_v ė + K_p e = 0 exactly, against expm of the error system."""
    arm = cartesian_pp(m1=2.0, m2=1.5)
    ctrl = DecoupledPD.natural_frequency(arm, omega_n=6.0, zeta=zeta)
    assert np.allclose(ctrl.kp, 36 * np.eye(2)) and np.allclose(ctrl.kv, 12 * zeta * np.eye(2))
    ref = Sinusoid.create([0.2, -0.1], 0.3, 3.0, phase=[0.0, 1.0])
    q0, qd0 = np.array([0.0, 0.1]), np.array([0.2, 0.0])
    res = simulate(RigidArm(arm), ctrl, ref, 1.0, q0=q0, qd0=qd0, output_interval=2e-3,
                   substeps=1)  # fmt: skip
    r0 = ref(0.0)
    x0 = np.concatenate([r0.q - q0, r0.qd - qd0])
    a = ctrl.error_system_matrix()
    expected = np.array([expm(a * t) @ x0 for t in res.t])[:, :2]
    assert np.max(np.abs(res.error - expected)) < 1e-8


def test_named_cartesian_arm_and_validation():
    ctrl = DecoupledPD.for_robot(get("cartesian_pp"), 25.0, 10.0)
    assert np.allclose(ctrl.mass, [1.0, 1.0])
    with pytest.raises(ValueError, match="mass"):
        DecoupledPD.create([1.0, -1.0], lambda q: np.zeros(2), 1.0, 1.0)
    with pytest.raises(ValueError, match="diagonal"):
        DecoupledPD.create([[1.0, 0.1], [0.1, 1.0]], lambda q: np.zeros(2), 1.0, 1.0)
    with pytest.raises(ValueError, match="omega_n"):
        DecoupledPD.natural_frequency(get("cartesian_pp"), -1.0)
