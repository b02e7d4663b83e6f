"""Ex. 4.5-1, digital PD computed torque: sample period and position-only sensing.

Tests marked "book" check what the book states (T = 5 ms ≈ continuous; T = 0.1 s a sustained
oscillation; position-only: larger initial transient, otherwise comparable). The others check
what a correct implementation gives (the z = −1 pole, the filter-pole mapping, own numbers).
"""

from dataclasses import replace

import numpy as np
import pytest

from armcontrol.control import PD
from armcontrol.examples import chapter4_setup as setup
from armcontrol.examples import run
from armcontrol.examples.ex_4_5_1 import error_poles, filter_alpha, intersample_error
from armcontrol.model.arms import get as get_arm
from armcontrol.sim import RigidArm, Sensors, simulate
from armcontrol.trajectory import Sinusoid

pytestmark = pytest.mark.book


@pytest.fixture(scope="module")
def outcome():
    return run("4.5-1", quick=True)


def test_book_T_5ms_close_to_continuous(outcome):
    """Book: at T = 5 ms the error is very small, very similar to ex. 4.4-1."""
    cont, fast = outcome.results["continuous"], outcome.results["t_5_ms"]
    np.testing.assert_allclose(fast.t, cont.t)
    assert np.max(np.abs(fast.error - cont.error)) < 2e-3  # vs a 0.1 rad initial error
    late = fast.t >= 8.0
    assert np.abs(fast.error[late]).max() < 2e-4
    assert outcome.statement("t_5_ms_like_continuous").reproduced


def test_book_T_100ms_sustained_period_2T_oscillation(outcome):
    """Book: T = 0.1 s gives a limit cycle in the torque. Correct implementation: the torque
    deviation from the T = 5 ms run flips sign every sample (pole z = −1) and does not decay."""
    slow, fast = outcome.results["t_100_ms"], outcome.results["t_5_ms"]
    d = slow.torque[:, 1] - fast.torque[::20, 1]
    late, mid = slow.t >= 8.0, (slow.t >= 5.0) & (slow.t < 6.0)
    s = np.sign(d[late])
    assert np.all(s[1:] * s[:-1] < 0)
    assert np.abs(d[late]).max() > 10.0  # N·m, against τ2 of 7.5…11.9 N·m at T = 5 ms
    assert np.abs(d[late]).max() / np.abs(d[mid]).max() == pytest.approx(1.0, abs=0.15)
    assert outcome.statement("t_100_ms_limit_cycle").reproduced


def test_correct_implementation_pole_at_minus_one():
    """Derived: the sampled PD-CT error loop has poles 0.5 and −1 at T = 0.1 s, inside the unit
    circle for T = 5 ms, and one outside beyond T = 0.1 s."""
    np.testing.assert_allclose(np.sort(error_poles(0.1)), [-1.0, 0.5], atol=1e-12)
    assert np.max(np.abs(error_poles(5e-3))) < 1.0
    assert np.max(np.abs(error_poles(0.11))) > 1.0


def test_book_position_only_larger_initial_transient_comparable_afterwards(outcome):
    """Book: position-only sensing gives a larger initial error transient than (a), otherwise
    comparable performance."""
    a, b = outcome.results["t_5_ms"], outcome.results["position_only"]
    first = a.t <= 1.0
    assert np.abs(b.error[first, 0]).max() > 1.03 * np.abs(a.error[first, 0]).max()
    late = a.t >= 8.0
    assert np.abs(b.error[late]).max() < 1.5 * np.abs(a.error[late]).max()
    assert b.qd_measured[0] == pytest.approx([0.0, 0.0])  # zeroed at IK = 0
    assert outcome.statement("position_only_transient").reproduced


def test_filter_pole_mapping():
    """Correct implementation: ν = α/(1 + α) = 0.1 ⇔ α = 1/9; the sensor filter's step response
    decays by ν per sample."""
    alpha = filter_alpha(0.1)
    assert alpha == pytest.approx(1 / 9)
    assert alpha / (1 + alpha) == pytest.approx(0.1)
    with pytest.raises(ValueError, match="filter pole"):
        filter_alpha(1.0)


def test_the_error_filter_hands_the_law_the_filtered_reference_velocity():
    """The second filter (on e) via D[q_d]: a ramp q_d = t gives d_k = 1 − ν^k (d_0 = 0); with
    the arm at rest at 0, a PD law with K_p = 0, K_v = 1 returns ė_k = D[q_d]_k − v_k = d_k."""
    ramp = Sinusoid.create([0.0, 0.0], 1e3, 2e6)  # ≈ q_d = 2π·1e3/2e6 · t over 1 s: a ramp
    slope = ramp(0.0).qd[0]
    arm = replace(get_arm("two_link"), gravity=np.zeros(3))
    sensors = Sensors(velocity="difference", filter_alpha=1 / 9, error_filter=True)
    res = simulate(RigidArm(arm), PD.create(2, 0.0, 1.0, allow_unstable=True), ramp, 0.05,
                   period=0.01, q0=[0.0, 0.0], sensors=sensors)  # fmt: skip
    d = res.torque_commanded[:6, 0] + res.qd_measured[:6, 0]
    np.testing.assert_allclose(d, slope * (1 - 0.1 ** np.arange(6)), rtol=1e-5)
    np.testing.assert_allclose(res.qd_ref[:, 0], slope)  # the result logs the true reference


def test_intersample_error_is_logged_at_every_rk_step(outcome):
    """The T = 0.1 s run keeps the state at every 5 ms step; its sample instants are the
    logged samples."""
    slow = outcome.results["t_100_ms"]
    t, e = intersample_error(slow, setup.reference())
    assert t.size == 20 * (len(slow) - 1)
    np.testing.assert_allclose(t[::20], slow.t[:-1], atol=1e-12)
    np.testing.assert_allclose(e[::20], slow.error[:-1], atol=1e-12)


def test_own_numbers_torque_swing_and_4_115(outcome):
    """Own numbers (notes §2 'computed here'): τ2 swing at T = 0.1 s, and the (4.115) variant
    larger but not divergent (the book's 'does not work' is not asserted)."""
    slow = outcome.results["t_100_ms"]
    late = slow.t >= 8.0
    assert slow.torque[late, 1].min() == pytest.approx(-15.4, abs=0.3)
    assert slow.torque[late, 1].max() == pytest.approx(34.2, abs=0.3)
    two = outcome.results["position_only"]
    one = outcome.results["position_only_4_115"]
    steady = two.t >= 8.0
    assert np.abs(one.error[steady]).max() > 3 * np.abs(two.error[steady]).max()
    assert outcome.all_reproduced
