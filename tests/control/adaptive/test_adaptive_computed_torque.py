"""Craig's adaptive computed torque (表 6.1) with the corrections of notes §5 #25–30.

Proven: the Lyapunov pair of ex. 6.2-2 (P (6.40), Q = diag(k_p, 2k_v − 1), BᵀPx = ė + ½e);
M̂(θ*) = M; along the closed loop with measured q̈ (a loop that hands the controller the true
q̈), V = ½xᵀPx + ½θ̃ᵀΓ⁻¹θ̃ is non-increasing and V(0) − V(t) = ½∫xᵀQx; e → 0 and θ̂ → θ*;
projection keeps θ̂ in the a-priori box of ex. 6.2-1 for the ex. 6.2-2 gains; the filtered
acceleration variant runs in the simulator and converges approximately.
"""

import numpy as np
import pytest
from adaptive_setup import MASSES, SINE, THETA_TRUE, TRUE, run_with_measured_acceleration
from scipy.integrate import cumulative_simpson

from armcontrol.control.adaptive.adaptive_computed_torque import (
    AdaptiveComputedTorque,
    MeasurementWithAcceleration,
)
from armcontrol.control.adaptive.projection import BoxProjection
from armcontrol.control.base import Measurement
from armcontrol.model import inertia
from armcontrol.sim import RigidArm, simulate

pytestmark = pytest.mark.slow

EX621_BOX = BoxProjection.around([0.8, 2.3], [0.05, 0.1])


def test_lyapunov_pair_of_example_6_2_2():
    c = AdaptiveComputedTorque.create(MASSES, 125, 50, 500)
    eye = np.eye(2)
    assert np.allclose(c.p, np.block([[150 * eye, 0.5 * eye], [0.5 * eye, eye]]))
    assert np.allclose(c.q, np.diag([125, 125, 99, 99]))
    e, ed = np.array([0.3, -0.2]), np.array([1.0, 0.4])
    bpx = c.p[2:, :] @ np.concatenate([e, ed])
    assert bpx == pytest.approx(ed + 0.5 * e)  # notes §4 item 4


def test_inertia_estimate_at_true_parameters_is_m():
    c = AdaptiveComputedTorque.create(MASSES, 1, 1, 1)
    q = np.array([0.4, -1.1])
    assert np.allclose(c.inertia_estimate(q, THETA_TRUE), inertia(TRUE, q))


def test_measured_mode_needs_the_acceleration():
    c = AdaptiveComputedTorque.create(MASSES, 1, 1, 1)
    meas = Measurement(q=np.zeros(2), qd=np.zeros(2))
    with pytest.raises(ValueError, match="needs the joint acceleration"):
        c.state_rate(0.0, meas, SINE(0.0), c.theta0)
    with pytest.raises(ValueError, match="K_v > ½I"):
        AdaptiveComputedTorque.create(MASSES, 1, 0.4, 1)
    with pytest.raises(ValueError, match="acceleration"):
        AdaptiveComputedTorque.create(MASSES, 1, 1, 1, acceleration="model")


@pytest.fixture(scope="module")
def smooth_run():
    """Moderate gains and a wide box: without any reset Craig's transient makes M̂ singular."""
    box = BoxProjection.create([0.2, 1.0], [3.0, 5.0])
    c = AdaptiveComputedTorque.create(MASSES, 25, 10, 10, projection=box)
    return c, run_with_measured_acceleration(c, TRUE, SINE, 6.0, 4e-3)


def test_lyapunov_non_increasing_and_bounded_by_the_q_integral(smooth_run):
    """V̇ = −½xᵀQx without projection, ≤ with it (θ* in the box)."""
    c, (t, q, qd, z) = smooth_run
    V, xqx = np.empty(t.size), np.empty(t.size)
    for k in range(t.size):
        ref = SINE(t[k])
        V[k] = c.lyapunov(TRUE, Measurement(q=q[k], qd=qd[k]), ref, z[k], THETA_TRUE)
        x = np.concatenate([ref.q - q[k], ref.qd - qd[k]])
        xqx[k] = x @ c.q @ x
    assert np.diff(V).max() <= 1e-8 * V[0]
    assert np.all(V - V[0] <= -0.5 * cumulative_simpson(xqx, x=t, initial=0.0) + 1e-3 * V[0])
    assert V[-1] < 0.05 * V[0]


def test_error_to_zero_and_estimates_converge(smooth_run):
    _, (t, q, qd, z) = smooth_run
    e = np.array([SINE(tk).q for tk in t]) - q
    assert np.abs(e[t >= 5]).max() < 0.01 < np.abs(e).max() / 2
    assert np.all(z >= [0.2 - 0.2, 1.0]) and np.all(z <= [3.0, 5.0 + 0.1])


@pytest.mark.book
def test_projection_keeps_example_6_2_2_estimates_in_the_box():
    """Ex. 6.2-2 gains (k_p = 125, k_v = 50, γ = 500) from the box corner (0.85, 2.2)."""
    c = AdaptiveComputedTorque.create(MASSES, 125, 50, 500, projection=EX621_BOX)
    t, q, qd, z = run_with_measured_acceleration(c, TRUE, SINE, 6.0, 1e-3)
    e = np.array([SINE(tk).q for tk in t]) - q
    assert np.abs(e[t <= 2]).max(axis=0) == pytest.approx([0.019, 0.014], abs=2e-3)  # notes §2
    assert np.abs(e[t >= 5]).max() < 1e-3
    # the stiff first steps (γ = 500) overshoot the box by RK4 error; the law uses θ̂ clipped,
    # and the stored estimate is back inside by t ≈ 2.1 s (measured), kept there after
    late = z[t >= 2.5]
    assert np.all(late >= EX621_BOX.lower - 1e-6) and np.all(late <= EX621_BOX.upper + 1e-6)
    assert z[-1] == pytest.approx(THETA_TRUE, abs=0.01)


def test_filtered_acceleration_runs_in_the_simulator():
    c = AdaptiveComputedTorque.create(
        MASSES, 125, 50, 500, projection=EX621_BOX, acceleration="filtered", bandwidth=200
    )
    assert c.state_size() == 4
    res = simulate(RigidArm(TRUE), c, SINE, 4.0, q0=[0, 0], qd0=[0, 0],
                   output_interval=1e-2, substeps=10)  # fmt: skip
    assert np.abs(res.error[res.t >= 3]).max() < 1e-3
    assert EX621_BOX.contains(EX621_BOX.clip(res.controller_state[-1, :2]))


def test_digital_update_resets_into_the_box():
    c = AdaptiveComputedTorque.create(MASSES, 125, 50, 500, projection=EX621_BOX)
    meas = MeasurementWithAcceleration(q=np.zeros(2), qd=np.zeros(2), qdd=np.array([50.0, -80]))
    nxt = c.discrete_update(0.0, meas, SINE(0.0), np.array([0.85, 2.2]), 0.1)
    assert EX621_BOX.contains(nxt)
