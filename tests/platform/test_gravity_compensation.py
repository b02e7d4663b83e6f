"""The manipulator's ``gravity_compensation`` command on backend (a): τ = Ĝ(q) (+ damping as
configured), swapped in through the blended swap; a released arm stays where it is, a push
moves it, leaving the mode keeps the pose."""

from __future__ import annotations

import numpy as np
import pytest
from core_helpers import RELAXED, wait_for

from armcontrol.config.issues import ConfigError
from armcontrol.control import Measurement
from armcontrol.control.gravity_compensation import GravityCompensation
from armcontrol.model import friction, gravity, inertia
from armcontrol.model.arms import get
from armcontrol.model.arms.puma560 import nominal_configuration
from armcontrol.platform.config import build_platform
from armcontrol.platform.hardware.simulated import SimulatedRobot
from armcontrol.sim.plants import RigidArm
from armcontrol.trajectory import Reference

ARM = get("puma560", friction=False)  # no friction: nothing but the controller holds it up
Q0 = nominal_configuration()
RATE = 500.0


class Push:
    """τ_d on one joint while the robot's clock is in [start, end) (the book's sign
    M q̈ + N + τ_d = u: a negative τ_d pushes the joint forward)."""

    def __init__(self, n: int):
        self.n, self.start, self.end, self.torque = n, np.inf, np.inf, np.zeros(n)

    def __call__(self, t):
        on = (t >= self.start) & (t < self.end)
        return on[:, None] * self.torque[None, :]


def platform(push: Push | None = None, **gc):
    data = {
        "puma": {
            "class": "Puma560",
            "arm_options": {"friction": False},
            "rate": RATE,
            "q0": Q0.tolist(),
            "controller": {"type": "computed_torque", "kp": 100.0, "kv": 20.0},
            "gravity_compensation": gc,
            "safety": dict(RELAXED),
        }
    }
    plat = build_platform(data)
    arm = plat.manager.get("puma")
    plant = RigidArm(ARM, disturbance=push)
    arm.use_hardware(SimulatedRobot(plant, Q0, period=1.0 / RATE, substeps=2))
    return plat, arm


def servo_wait(arm, seconds: float) -> None:
    """Wait ``seconds`` of servo time (bounded in wall time)."""
    k = arm.loop.cycle_index + int(seconds * RATE)
    assert wait_for(lambda: arm.loop.cycle_index >= k or arm.loop.done.is_set(), 60 + 5 * seconds)
    assert not arm.loop.done.is_set(), arm.loop.fault


def test_the_law_is_the_gravity_torque_plus_damping_and_friction():
    q, qd = Q0 + 0.1, np.linspace(-0.5, 0.5, 6)
    z = np.zeros(6)
    ref = Reference(q + 1.0, z, z)  # the reference is not used
    plain = GravityCompensation.create(ARM)
    assert np.allclose(plain.torque(0.0, Measurement(q, qd), ref, z[:0]), gravity(ARM, q))
    damped = GravityCompensation.create(ARM, damping=[1, 2, 3, 4, 5, 6])
    tau = damped.torque(0.0, Measurement(q, qd), ref, z[:0])
    assert np.allclose(tau, gravity(ARM, q) - np.arange(1, 7) * qd)
    rough = get("puma560")  # with friction F_v q̇ + F_d sgn q̇ (3.150)-(3.152)
    full = GravityCompensation.create(rough, friction=1.0)
    tau = full.torque(0.0, Measurement(q, qd), ref, z[:0])
    free = GravityCompensation.create(rough).torque(0.0, Measurement(q, qd), ref, z[:0])
    assert np.allclose(free, gravity(rough, q))
    assert np.allclose(tau - free, friction(rough, qd)) and np.any(friction(rough, qd) != 0)


@pytest.mark.parametrize(
    ("gc", "field"),
    [
        ({"damping": -1.0}, "puma.gravity_compensation.damping"),
        ({"friction": 1.5}, "puma.gravity_compensation.friction"),
        ({"type": "pd"}, "puma.gravity_compensation.type"),
        ({"kp": 3.0}, "puma.gravity_compensation"),
        ({"damping": 4.0}, "puma.gravity_compensation.damping"),  # joint 6: K_d T/M₆₆ = 200
    ],
)
def test_a_bad_gravity_compensation_table_is_refused_naming_the_field(gc, field):
    with pytest.raises(ConfigError) as err:
        platform(**gc)
    assert field in str(err.value), str(err.value)


@pytest.mark.slow
def test_a_released_arm_stays_and_a_push_moves_it():
    """Drift bound 1e-6 rad over 2 s of servo time with the exact model (Ĝ = G; what remains is
    the velocity left by the swap and the torque held over each period). The push: τ_d on
    joint 2 for 0.2 s against K_d = ω diag M(q₀), ω = 10 rad/s; the momentum balance
    ∫K_d q̇ dt = ∫−τ_d dt gives Δq₂ ≈ 0.2 |τ_d| / K_d,22 = 0.1 rad (the coupling through M(q)
    and V_m shifts it: ±30 %)."""
    push = Push(6)
    plat, arm = platform(push)
    with plat:
        servo_wait(arm, 0.5)
        assert arm.call("gravity_compensation", {"on": True})["changed"]
        st = arm.status()
        assert st["gravity_compensation"] and st["controller"]["type"] == "gravity_compensation"
        servo_wait(arm, 0.2)  # the blend is over
        assert arm.status()["servo"]["controller"] == "GravityCompensation"
        q_release = arm.loop.last.q.copy()
        servo_wait(arm, 2.0)
        drift = np.max(np.abs(arm.loop.last.q - q_release))
        print(f"drift over 2 s: {drift:.2e} rad")
        assert drift < 1e-6, drift
        assert not arm.call("gravity_compensation", {"on": True})["changed"]  # already on
        assert arm.call("gravity_compensation", {"on": False})["changed"]
        assert arm.status()["controller"]["type"] == "computed_torque"
    # with damping, a push moves it by the momentum balance, then it rests where it was put
    kd = 10.0 * np.diag(inertia(ARM, Q0))
    plat, arm = platform(push, damping=kd.tolist())
    with plat:
        servo_wait(arm, 0.5)
        arm.call("gravity_compensation", {"on": True})
        servo_wait(arm, 0.2)
        q_before = arm.loop.last.q.copy()
        t = arm.hw.t
        push.torque = np.array([0.0, -0.5 * kd[1], 0, 0, 0, 0])  # 0.2 s: Δq₂ ≈ 0.1 rad
        push.start, push.end = t + 0.1, t + 0.3
        servo_wait(arm, 2.0)  # time constant M₂₂/K_d,22 = 0.1 s
        q_put = arm.loop.last.q.copy()
        moved = q_put[1] - q_before[1]
        print(f"joint 2 moved {moved:.4f} rad (momentum balance: 0.1)")
        assert 0.07 < moved < 0.13, moved
        assert np.max(np.abs(arm.loop.last.qd)) < 5e-3
        servo_wait(arm, 1.0)
        assert np.max(np.abs(arm.loop.last.q - q_put)) < 2e-3
        # leaving the mode: the reference goes to the measured pose first: no spring back
        arm.call("gravity_compensation", {"on": False})
        servo_wait(arm, 1.0)
        assert np.max(np.abs(arm.loop.last.q - q_put)) < 5e-3, arm.loop.last.q - q_put
