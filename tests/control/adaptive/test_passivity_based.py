"""The passivity-based class (表 6.3), corrected signs (notes §5 #35–39).

K(s) = Λ is Slotine–Li exactly (ex. 6.4-2); the PID filter K(s) = Λ + Ψ/s (ex. 6.4-3) has
H(s) = diag[s/(s² + λs + ψ)] (6.109), V = ½rᵀMr + ½θ̃ᵀΓ⁻¹θ̃ non-increasing, e → 0; the passivity
integral ∫₀ᵗ −rᵀZθ̃ ≥ −½θ̃(0)ᵀΓ⁻¹θ̃(0) and r ∈ L2 (λ_min(K_v)∫‖r‖² ≤ V(0)) (notes §4 item 15),
also with Landau's proportional term F_p.
"""

import numpy as np
import pytest
from adaptive_setup import MASSES, SINE, THETA_TRUE, TRUE
from scipy.integrate import cumulative_simpson

from armcontrol.control.adaptive.passivity_based import PassivityBasedAdaptive
from armcontrol.control.adaptive.slotine_li import SlotineLi
from armcontrol.control.base import Measurement
from armcontrol.sim import RigidArm, simulate


@pytest.mark.slow
def test_static_filter_is_slotine_li():
    pb = PassivityBasedAdaptive.create(MASSES, 2.5, 10, 20, theta0=[0.3, 1.0])
    sl = SlotineLi.create(MASSES, 2.5, 10, 20, theta0=[0.3, 1.0])
    rng = np.random.default_rng(7)
    for _ in range(5):
        q, qd = rng.normal(size=(2, 2))
        m, ref, th = Measurement(q=q, qd=qd), SINE(rng.uniform(0, 6)), rng.normal(size=2)
        assert pb.torque(0, m, ref, th) == pytest.approx(sl.torque(0, m, ref, th))
        assert pb.state_rate(0, m, ref, th) == pytest.approx(sl.state_rate(0, m, ref, th))


def test_pid_filter_transfer_function():
    pb = PassivityBasedAdaptive.create(MASSES, [2.0, 3.0], 10, 20, psi=[4.0, 1.0])
    for s in (0.3j, 1 + 2j, 5.0):
        expected = np.diag([s / (s**2 + 2 * s + 4), s / (s**2 + 3 * s + 1)])
        assert np.allclose(pb.filter_transfer(s), expected)
    assert np.all(np.roots([1, 2, 4]).real < 0) and np.all(np.roots([1, 3, 1]).real < 0)


def _history(c, res):
    n = c.parametrisation.size
    V, P, rr = (np.empty(res.t.size) for _ in range(3))
    for k in range(res.t.size):
        m = Measurement(q=res.q[k], qd=res.qd[k])
        ref = SINE(res.t[k])
        z = res.controller_state[k]
        V[k] = c.lyapunov(TRUE, m, ref, z, THETA_TRUE)
        P[k] = c.passivity_integrand(TRUE, m, ref, z, THETA_TRUE)
        r = c.filtered_error(m, ref, z)[0]
        rr[k] = r @ r
    theta_tilde0 = THETA_TRUE - res.controller_state[0, :n]
    beta = 0.5 * theta_tilde0 @ np.linalg.solve(c.gamma, theta_tilde0)
    integral = cumulative_simpson(P, x=res.t, initial=0.0)
    return V, integral, cumulative_simpson(rr, x=res.t, initial=0.0), beta


@pytest.mark.slow
@pytest.mark.parametrize("fp", [None, 0.05])
def test_pid_passivity_lyapunov_and_convergence(fp):
    c = PassivityBasedAdaptive.create(MASSES, 2.5, 10, 20, theta0=[0, 0], psi=4.0, fp=fp)
    res = simulate(RigidArm(TRUE), c, SINE, 6.0, q0=[0, 0], qd0=[0, 0],
                   output_interval=2e-3, substeps=2)  # fmt: skip
    V, passivity, r_l2, beta = _history(c, res)
    assert np.diff(V).max() <= 1e-9 * V[0]
    assert passivity.min() >= -beta * (1 + 1e-2)
    assert 10 * r_l2[-1] <= V[0] * (1 + 1e-3)
    assert np.abs(res.error[res.t >= 5]).max() < 0.05 * np.abs(res.error).max()  # e → 0
    if fp is None:  # ∫ −rᵀZθ̃ = ½θ̃(t)ᵀΓ⁻¹θ̃(t) − β exactly for the gradient law
        tt = THETA_TRUE - res.controller_state[:, :2]
        assert np.allclose(passivity, 0.5 * np.sum(tt * tt, axis=1) / 20 - beta, atol=1e-2 * beta)
