"""Classical independent-joint PD/PID with gear ratio (book §4.4.6, (4.92)–(4.105), corrected).

* PD on the ex. 4.4-1 two-link arm at a set point leaves the gravity offset N² K_p e = G(q_d − e)
  (joint units), which shrinks with k_p and stays inside (4.97); PID removes it (ex. 4.4-4).
* On one joint with J θ̈ + B θ̇ = v (4.93): k_i above the Routh limit (B + k_v) k_p / J (4.102)
  is refused, just below it the loop is stable (simulated), just above it it grows, and at the
  limit the cubic (4.101) has a pair on the imaginary axis.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from armcontrol.control import ClassicalJointPD, ClassicalJointPID, Measurement
from armcontrol.control.classical_joint import (
    pid_characteristic_polynomial,
    reflected_inertia,
    require_stable_ki,
    routh_ki_limit,
)
from armcontrol.model import Link, Robot, gravity
from armcontrol.model.arms import get
from armcontrol.sim import RigidArm, simulate
from armcontrol.trajectory import Reference

ROBOT = get("two_link", parameter_set="ex4.4-1")
SET_POINT = np.array([0.3, 0.2])
GEAR = 2.0
# |G1| ≤ (m1 + m2) g a1 + m2 g a2, |G2| ≤ m2 g a2 (Table 3.3.1's g_b, per joint)
GRAVITY_BOUND = np.array([39.2, 9.8])
TIGHT = dict(method="DOP853", rtol=1e-10, atol=1e-10, output_interval=0.01)


def set_point(t, order=0):
    return Reference(SET_POINT, np.zeros(2), np.zeros(2))


def gravity_offset(kp_joint: float) -> np.ndarray:
    """The rest point of joint-side PD against gravity: k_p e = G(q_d − e) (fixed point)."""
    e = np.zeros(2)
    for _ in range(200):
        e = gravity(ROBOT, SET_POINT - e) / kp_joint
    return e


def motor_gains(kp: float) -> tuple[float, float]:
    """k_v for ζ ≈ 1 on the heaviest reflected inertia M11 ≤ 5 / N² (motor side)."""
    return kp, 2.0 * np.sqrt(kp * 5.0 / GEAR**2)


@pytest.mark.slow
def test_pd_gravity_offset_shrinks_with_kp_and_obeys_the_bound():
    offsets = []
    for kp in (100.0, 400.0, 1600.0):
        kp, kv = motor_gains(kp)
        ctl = ClassicalJointPD.create(2, kp, kv, gear_ratio=GEAR)
        r = simulate(RigidArm(ROBOT), ctl, set_point, 4.0, q0=np.zeros(2), **TIGHT)
        e = r.error[-1]
        np.testing.assert_allclose(e, gravity_offset(GEAR**2 * kp), rtol=1e-5)
        assert np.all(np.abs(e) <= ctl.gravity_offset_bound(GRAVITY_BOUND))
        assert np.all(e > 0)  # the arm sags below the set point: a DC error
        offsets.append(e)
    offsets = np.array(offsets)
    assert np.all(np.diff(offsets, axis=0) < 0)
    np.testing.assert_allclose(offsets[0] / offsets[2], 16.0, rtol=0.05)  # ∝ 1/k_p


@pytest.mark.slow
def test_pid_removes_the_gravity_offset():
    kp, kv = motor_gains(100.0)
    limit = routh_ki_limit(kp, kv, reflected_inertia([5.0, 1.0], GEAR))
    ctl = ClassicalJointPID.create(
        2, kp, kv, 300.0, gear_ratio=GEAR, inertia=reflected_inertia([5.0, 1.0], GEAR)
    )
    assert np.all(300.0 < limit)
    r = simulate(RigidArm(ROBOT), ctl, set_point, 6.0, q0=np.zeros(2), **TIGHT)
    assert np.max(np.abs(r.error[-1])) < 1e-5
    # the integrator carries gravity: N² k_i ε = G(q_d) at rest
    np.testing.assert_allclose(
        GEAR**2 * 300.0 * r.controller_state[-1], gravity(ROBOT, SET_POINT), rtol=1e-4
    )


# one joint about a vertical axis (no gravity torque): J = 1 kg m², b = 0.5 N m s, gear N = 2
ONE_JOINT = Robot(links=(Link(joint="R", a=1.0, mass=1.0, viscous=0.5, name="joint"),), name="j")
J_MOTOR = reflected_inertia(1.0, GEAR)[0]
B_MOTOR = reflected_inertia(0.5, GEAR)[0]
KP1, KV1 = 100.0, 5.0


def step(t, order=0):
    return Reference(np.array([0.1]), np.zeros(1), np.zeros(1))


def envelope_ratio(ki: float) -> float:
    """max|e| over [5, 6] s divided by max|e| over [0.5, 1.5] s, for a 0.1 rad step."""
    ctl = ClassicalJointPID(  # the constructor does not check stability; create() does
        kp=np.array([KP1]), kv=np.array([KV1]), ki=np.array([ki]), gear_ratio=np.array([GEAR]),
        n=1,
    )  # fmt: skip
    r = simulate(RigidArm(ONE_JOINT), ctl, step, 6.0, q0=np.zeros(1), **TIGHT)
    early = np.max(np.abs(r.error[(r.t >= 0.5) & (r.t <= 1.5)]))
    late = np.max(np.abs(r.error[r.t >= 5.0]))
    return late / early


@pytest.mark.slow
def test_routh_limit_refuses_unstable_ki_and_separates_decay_from_growth():
    limit = routh_ki_limit(KP1, KV1, J_MOTOR, B_MOTOR)
    assert limit == pytest.approx((0.125 + 5.0) * 100.0 / 0.25)
    with pytest.raises(ValueError, match="Routh"):
        ClassicalJointPID.create(
            1, KP1, KV1, 1.02 * limit, gear_ratio=GEAR, inertia=J_MOTOR, damping=B_MOTOR
        )
    ClassicalJointPID.create(
        1, KP1, KV1, 0.98 * limit, gear_ratio=GEAR, inertia=J_MOTOR, damping=B_MOTOR
    )
    assert envelope_ratio(0.95 * limit) < 0.5
    assert envelope_ratio(1.05 * limit) > 2.0
    roots = np.roots(pid_characteristic_polynomial(KP1, KV1, limit, J_MOTOR, B_MOTOR))
    pair = roots[np.abs(roots.imag) > 1e-6]
    np.testing.assert_allclose(pair.real, 0.0, atol=1e-9)
    # at the boundary Δ_c = (s² + k_p/J)(J s + B + k_v): the pair is ±j√(k_p/J)
    np.testing.assert_allclose(np.abs(pair.imag), np.sqrt(KP1 / J_MOTOR), rtol=1e-9)


@given(st.floats(1.0, 1e4), st.floats(0.1, 100.0), st.floats(0.01, 10.0), st.floats(0, 5.0))
def test_routh_limit_is_the_hurwitz_boundary(kp, kv, J, B):
    """Roots of (4.101) are in the open left half plane iff k_i is inside the Routh range."""
    limit = routh_ki_limit(kp, kv, J, B)
    for factor, stable in ((0.9, True), (1.1, False)):
        roots = np.roots(pid_characteristic_polynomial(kp, kv, factor * limit, J, B))
        assert bool(np.all(roots.real < 0)) is stable
    with pytest.raises(ValueError, match="joint 1"):
        require_stable_ki(1.1 * limit, kp, kv, J, B)
    with pytest.raises(ValueError, match="Routh"):
        require_stable_ki(-1.0, kp, kv, J, B)


@given(st.integers(0, 10_000))
def test_gear_ratio_maps_motor_gains_to_joint_gains(seed):
    """τ = N v, v = k_p N e + k_v N ė (+ k_i N ε): on the joint side gains N² k."""
    rng = np.random.default_rng(seed)
    q, qd, eps = rng.uniform(-2, 2, (3, 2))
    ref = Reference(*rng.uniform(-2, 2, (3, 2)))
    N, kp, kv, ki = np.array([3.0, 0.5]), np.array([50.0, 20.0]), np.array([7.0, 2.0]), 4.0
    e, ed = ref.q - q, ref.qd - qd
    pd = ClassicalJointPD.create(2, kp, kv, gear_ratio=N)
    pid = ClassicalJointPID.create(2, kp, kv, ki, gear_ratio=N)
    meas = Measurement(q, qd)
    np.testing.assert_allclose(pd.torque(0, meas, ref, np.zeros(0)), N**2 * (kp * e + kv * ed))
    np.testing.assert_allclose(pid.torque(0, meas, ref, eps), N**2 * (kp * e + kv * ed + ki * eps))
    np.testing.assert_allclose(pid.state_rate(0, meas, ref, eps), e)


def test_bad_input_is_refused_with_the_field_named():
    with pytest.raises(ValueError, match="gear_ratio"):
        ClassicalJointPD.create(2, 100.0, 20.0, gear_ratio=0.0)
    with pytest.raises(ValueError, match="kp"):
        ClassicalJointPD.create(2, [100.0, 1.0, 2.0], 20.0)
    with pytest.raises(ValueError, match="inertia"):
        ClassicalJointPID.create(2, 100.0, 20.0, 10.0, inertia=-1.0)
