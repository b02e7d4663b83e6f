"""Switching σ-modification (6.189)–(6.190), notes §4 items 9, 20: continuity at φ₀ and 2φ₀,
and a parameter drift of the plain Slotine–Li law that the modification stops."""

import math

import numpy as np
import pytest
from adaptive_setup import MASSES, TRUE

from armcontrol.control.adaptive.sigma_modification import SwitchingSigma
from armcontrol.control.adaptive.slotine_li import ModifiedSlotineLi, SlotineLi
from armcontrol.sim import RigidArm, simulate
from armcontrol.trajectory import Sinusoid


def test_sigma_is_continuous_and_monotone():
    s = SwitchingSigma(sigma0=0.5, phi0=2.0)
    norms = np.linspace(0, 6, 601)
    values = np.array([s.sigma([x, 0.0]) for x in norms])
    assert np.all(np.diff(values) >= 0)
    assert s.sigma([2.0, 0]) == 0.0 and s.sigma([4.0, 0]) == pytest.approx(0.5)
    assert s.sigma([2.0 + 1e-9, 0]) == pytest.approx(0.0, abs=1e-8)
    assert s.sigma([4.0 - 1e-9, 0]) == pytest.approx(0.5, abs=1e-8)
    assert s.sigma([3.0, 0]) == pytest.approx(0.25)
    with pytest.raises(ValueError, match="phi0"):
        SwitchingSigma(0.5, -1.0)


def test_sigma_modification_stops_the_drift_of_the_plain_law():
    """Parameter drift (§6.7, (6.176)): set-point q_d = (π/2, 0), where Y(q_d) = 0, and
    T_d = (2, 1). Driving e → 0 needs Y(q)θ̂ = T_d with Y(q) → 0, so the plain law's ‖θ̂‖
    grows without bound (measured: 8.1, 9.8, 11.0, 11.9 over successive 10 s windows); the
    switching σ-modification (φ₀ = 3 > ‖θ*‖ = 2.44) holds ‖θ̂‖ at 3.16, inside [φ₀, 2φ₀]."""
    plant = RigidArm(TRUE, disturbance=lambda t: np.tile([2.0, 1.0], (np.size(t), 1)))
    ref = Sinusoid.create([math.pi / 2, 0.0], 0.0, 1.0)
    sigma = SwitchingSigma(sigma0=1.0, phi0=3.0)
    laws = {
        "plain": SlotineLi.create(MASSES, 2.5, 10, 20),
        "sigma": ModifiedSlotineLi.create(MASSES, 2.5, 10, 20, sigma_modification=sigma),
    }
    peaks = {}
    for name, c in laws.items():
        res = simulate(plant, c, ref, 40.0, q0=[math.pi / 2, 0], qd0=[0, 0],
                       output_interval=5e-2, substeps=5)  # fmt: skip
        norm = np.linalg.norm(res.controller_state, axis=1)
        peaks[name] = np.array(
            [norm[(res.t >= a) & (res.t < a + 10)].max() for a in (0, 10, 20, 30)]
        )
        assert np.abs(res.error).max() < 0.2  # the other signals stay bounded
    assert np.all(np.diff(peaks["plain"]) > 0.5)  # drifting
    assert peaks["plain"][-1] > 11.0
    assert np.ptp(peaks["sigma"]) < 1e-2 and peaks["sigma"].max() <= 2 * sigma.phi0
