"""K_d sgn(r) and K_d sat(r/φ) added to Slotine–Li (ex. 6.7-2, (6.178)–(6.185))."""

import numpy as np
import pytest
from adaptive_setup import MASSES, SINE, TRUE

from armcontrol.control.adaptive.robust_term import SwitchingTerm
from armcontrol.control.adaptive.slotine_li import ModifiedSlotineLi, SlotineLi
from armcontrol.sim import RigidArm, simulate

TD = np.array([2.0, 1.0])  # (6.177)


def test_switching_term_values():
    sgn = SwitchingTerm.create(3.0, 2)
    sat = SwitchingTerm.create([3.0, 1.0], 2, boundary=0.1)
    assert sgn.torque([0.2, -1e-6]) == pytest.approx([3.0, -3.0])
    assert sgn.torque([0.0, 0.0]) == pytest.approx([0.0, 0.0])
    assert sat.torque([0.05, -0.5]) == pytest.approx([1.5, -1.0])
    with pytest.raises(ValueError, match="boundary"):
        SwitchingTerm.create(3.0, 2, boundary=0.0)
    with pytest.raises(ValueError, match="kd"):
        SwitchingTerm.create([1, 2, 3], 2)


@pytest.fixture(scope="module")
def runs():
    plant = RigidArm(TRUE, disturbance=lambda t: np.tile(TD, (np.size(t), 1)))
    kw = dict(q0=[0, 0], qd0=[0, 0], output_interval=2e-2, substeps=10)
    laws = {
        "plain": SlotineLi.create(MASSES, 2.5, 10, 20, theta0=[0, 0]),
        "sat": ModifiedSlotineLi.create(MASSES, 2.5, 10, 20, theta0=[0, 0],
                                        robust_term=SwitchingTerm.create(3.0, 2, boundary=0.01)),
    }  # fmt: skip
    return {k: simulate(plant, c, SINE, 9.0, **kw) for k, c in laws.items()}


@pytest.mark.slow
def test_disturbance_spoils_plain_tracking_inside_the_residual_set(runs):
    """(6.175)–(6.176): ‖r‖ ultimately ≲ ‖T_d‖/λ_min(K_v) = 0.2236 but e does not → 0."""
    res = runs["plain"]
    late = res.t >= 6
    r = (res.qd_ref - res.qd) + 2.5 * (res.q_ref - res.q)
    assert np.linalg.norm(r[late], axis=1).max() < np.linalg.norm(TD) / 10
    assert np.abs(res.error[late]).max() > 5e-3


@pytest.mark.slow
def test_boundary_layer_term_rejects_the_disturbance(runs):
    """k_d = 3 > max|T_di| = 2: |r_i| ultimately O(φ), far below the plain law's error."""
    res = runs["sat"]
    late = res.t >= 6
    r = (res.qd_ref - res.qd) + 2.5 * (res.q_ref - res.q)
    assert np.abs(r[late]).max() < 2 * 0.01  # O(φ)
    assert np.abs(res.error[late]).max() < 0.2 * np.abs(runs["plain"].error[late]).max()
    assert np.all(np.isfinite(res.controller_state)) and np.abs(res.controller_state).max() < 50
