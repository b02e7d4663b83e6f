"""Backends (a) and (b) driven by the same controller object give the same trajectory.

SimulatedRobot integrates armcontrol's rigid arm with RK4 (5 steps per 1 ms period, the
command held); MuJoCoRobot gives MuJoCo the same Robot (``mujoco_model``: M and the bias forces
equal armcontrol's to rounding, tests/model/test_mjcf.py) and the same RK4 with the same step,
the command in ``qfrc_applied``. Both are then the same arithmetic on the same ODE up to the
order of floating-point operations inside M(q)⁻¹(u − bias): each step differs by rounding,
≈ cond(M)·ε·|q̈|h² ≲ 1e-15 rad here (cond M(q0) ≈ 7e4, ε = 2.2e-16, |q̈| ≲ 1e2 rad/s²,
h = 2e-4 s), and the closed loop is stable, so the rounding does not grow: the tolerance is
1e-12 rad (measured: 2e-16 rad). A real modelling difference is far larger: one RK4 step per
period instead of five moves MuJoCo's run by ~1e-10 rad, the PUMA's Coulomb friction (MuJoCo's
soft frictionloss against armcontrol's F_c sgn q̇) by ~5e-2 rad; the test checks both, so it
tells the same model from a near one.
"""

from __future__ import annotations

import time

import numpy as np
import pytest

from armcontrol.control import Measurement, PDGravity
from armcontrol.model import gravity, inertia
from armcontrol.model.arms import get
from armcontrol.model.arms.puma560 import nominal_configuration
from armcontrol.model.kinematics import fkine, jacobian
from armcontrol.platform.hardware.interface import CommandRejected
from armcontrol.platform.hardware.simulated import SimulatedRobot
from armcontrol.sim.plants import RigidArm
from armcontrol.trajectory import Reference

pytest.importorskip("mujoco")
from armcontrol.platform.hardware.mujoco_robot import MuJoCoRobot  # noqa: E402

pytestmark = pytest.mark.oracle

ARM = get("puma560", friction=False)
Q0 = nominal_configuration()
GOAL = Q0 + np.array([0.2, -0.2, 0.3, 0.1, -0.2, 0.3])
TOLERANCE = 1e-12  # rad (module docstring)
EMPTY = np.zeros(0)


def controller(robot=ARM, wn: float = 30.0) -> PDGravity:
    m = np.diag(inertia(robot, Q0))
    return PDGravity.create(robot, np.diag(wn**2 * m), np.diag(2 * wn * m))


def run(hw, ctl, steps: int = 1000, goal=GOAL) -> np.ndarray:
    """connect, power, brakes off, then read → torque → write ``steps`` times; q at k = 0…steps."""
    ref = Reference(goal, np.zeros(goal.size), np.zeros(goal.size))
    hw.connect()
    hw.enable_power()
    hw.set_brakes(False)
    q = []
    for _ in range(steps):
        s = hw.read()
        q.append(s.q)
        hw.write(ctl.torque(s.t, Measurement(s.q, s.qd), ref, EMPTY))
    q.append(hw.read().q)
    return np.array(q)


@pytest.mark.slow
def test_simulated_and_mujoco_agree_under_the_same_controller():
    ctl = controller()
    a = run(SimulatedRobot(RigidArm(ARM), Q0), ctl)
    b = run(MuJoCoRobot(ARM, Q0, period=1e-3, substeps=5), ctl)
    assert np.max(np.abs(a[0] - GOAL)) == pytest.approx(0.3)
    assert np.max(np.abs(a[-1] - GOAL)) < 1e-4  # PD + gravity reached the set point
    assert np.max(np.abs(a - b)) <= TOLERANCE
    # the tolerance tells near models from the same: one RK4 step per period, or friction
    c = run(MuJoCoRobot(ARM, Q0, period=1e-3, substeps=1), ctl)
    assert np.max(np.abs(a - c)) > TOLERANCE
    rough = get("puma560")  # with its joint friction, viscous and Coulomb
    e = run(SimulatedRobot(RigidArm(rough), Q0), controller(rough))
    f = run(MuJoCoRobot(rough, Q0, period=1e-3, substeps=5), controller(rough))
    assert np.max(np.abs(e - f)) > 1e-4


def test_timestep_gives_the_substeps():
    hw = MuJoCoRobot(ARM, Q0, period=1e-3, timestep=2e-4)
    assert hw.substeps == 5
    with pytest.raises(ValueError, match="whole number of timesteps"):
        MuJoCoRobot(ARM, Q0, period=1e-3, timestep=3e-4)
    with pytest.raises(ValueError, match="substeps or timestep"):
        MuJoCoRobot(ARM, Q0, substeps=5, timestep=2e-4)
    with pytest.raises(ValueError, match="q0 must be 6"):
        MuJoCoRobot(ARM, Q0[:5])


@pytest.mark.parametrize("make", ["simulated", "mujoco"])
def test_power_and_brakes_act_alike(make):
    hw = SimulatedRobot(RigidArm(ARM), Q0) if make == "simulated" else MuJoCoRobot(ARM, Q0)
    with pytest.raises(CommandRejected, match="connect"):
        hw.read()
    hw.connect()
    with pytest.raises(CommandRejected, match="power is off"):
        hw.write(np.zeros(6))
    hw.enable_power()
    with pytest.raises(CommandRejected, match="brakes are engaged"):
        hw.write(np.zeros(6))
    for _ in range(50):  # braked: held still, time goes on
        hw.idle()
    s = hw.read()
    np.testing.assert_array_equal(s.q, Q0)
    assert s.seq == 50 and s.t == pytest.approx(0.05)
    hw.disable_power()
    hw.set_brakes(False)  # power off, brakes released: the arm falls under gravity
    for _ in range(100):
        hw.idle()
    s = hw.read()
    assert np.max(np.abs(s.q - Q0)) > 1e-3 and not hw.powered


def test_falling_arm_is_the_same_on_both():
    falls = []
    for hw in (SimulatedRobot(RigidArm(ARM), Q0), MuJoCoRobot(ARM, Q0)):
        hw.connect()
        hw.set_brakes(False)
        q = []
        for _ in range(300):
            hw.idle()
            q.append(hw.read().q)
        falls.append(np.array(q))
    assert np.max(np.abs(falls[0][-1] - Q0)) > 0.01
    assert np.max(np.abs(falls[0] - falls[1])) <= TOLERANCE


@pytest.mark.slow
def test_mujoco_wall_force_at_the_tool():
    """The two-link arm pushed by PD + gravity into a wall at x = 1.55 m: the force sensor
    reads the force the tool exerts on the wall (+x, into it), zero before contact, and at rest
    its joint torques J_pᵀ f balance the command less gravity (M q̈ + N + J_pᵀ f = τ, q̇ → 0)."""
    arm = get("two_link")
    wall = '<geom name="wall" type="box" pos="1.65 0 0" size="0.1 3 1"/>'
    hw = MuJoCoRobot(arm, [0.5, 0.5], contact=True, tool_radius=0.05, worldbody=wall)
    assert "force" in hw.state_interfaces
    assert "force" not in MuJoCoRobot(arm, [0.5, 0.5]).state_interfaces
    hw.connect()
    hw.enable_power()
    hw.set_brakes(False)
    s = hw.read()
    np.testing.assert_array_equal(s.force, np.zeros(3))
    goal = np.array([0.2, 0.4])  # tool at x = 1.81 m: behind the wall
    assert fkine(arm, goal)[0, 3] > 1.6
    for _ in range(4000):
        s = hw.read()
        u = 200.0 * (goal - s.q) - 30.0 * s.qd + gravity(arm, s.q)
        hw.write(u)
    s = hw.read()
    u = 200.0 * (goal - s.q) - 30.0 * s.qd + gravity(arm, s.q)
    assert np.max(np.abs(s.qd)) < 1e-3
    assert fkine(arm, s.q)[0, 3] == pytest.approx(1.5, abs=2e-3)  # tool sphere on the face
    f = s.force
    assert f[0] > 10.0 and abs(f[0]) > 10 * abs(f[1])
    np.testing.assert_allclose(jacobian(arm, s.q)[:3].T @ f, u - gravity(arm, s.q), rtol=1e-2)


@pytest.mark.slow
def test_a_toml_job_on_backend_mujoco_matches_backend_a(tmp_path):
    """``backend = "mujoco"`` in a job file: the platform runs computed torque on MuJoCo's
    two-link arm and gives backend (a)'s trajectory. Both robots are stepped (time = writes),
    so the reference samples, the controller and the servo schedule are the same; what
    differs is the ODE's arithmetic, to the tolerance of this module's docstring (1e-12 rad).

    The references must not depend on thread timing: the generator thread (100 Hz) writes them
    only ``lookahead`` ahead of the servo (0.05 s by default), and a servo cycle that finds no
    reference holds the last position at rest (a reference underrun), so a generator starved
    for > 50 ms on a loaded machine bent one run's path and not the other's (measured: 6 mrad
    once under load; 7 mrad with a 2 ms lookahead, ~460 underruns per run). Here the generator
    looks ahead past the whole trajectory, so it has written every reference before the servo
    loop starts (``reset`` fills to the lookahead), and each run is checked to have none."""
    import tomli_w

    from armcontrol.platform.config import load_platform
    from armcontrol.trajectory import QuinticViaPoints

    traj = QuinticViaPoints.create([0.0, 0.3, 0.6], [[0.1, 0.2], [0.5, -0.3], [0.8, -0.5]])
    duration = 0.6
    q = {}
    for backend in ("simulated", "mujoco"):
        job = {
            # every reference written before the servo starts (docstring)
            "tragen": {"class": "DefaultTrajectoryGenerator", "lookahead": duration + 0.1},
            "arm": {
                "class": "TwoLink",
                "backend": backend,
                "trajectory_generator": "tragen",
                "q0": [0.1, 0.2],
                "controller": {"type": "computed_torque", "kp": 100.0, "kv": 20.0},
                "safety": {"deadline_tolerance": 2.0, "watchdog": 0.5, "max_dropped": 200},
            },
        }
        path = tmp_path / f"{backend}.toml"
        path.write_text(tomli_w.dumps(job))
        plat = load_platform(path)
        arm = plat.manager.get("arm")
        arm.tragen.follow(traj)
        with plat:
            end = time.monotonic() + 120
            while arm.loop.cycle_index * arm.loop.T < duration + 0.01 and time.monotonic() < end:
                if arm.loop.done.is_set():
                    break
                time.sleep(0.01)
            status = arm.loop.status()
            robot = type(arm.hw).__name__
        assert plat.fault is None, plat.fault
        assert robot == ("MuJoCoRobot" if backend == "mujoco" else "SimulatedRobot")
        assert status["loop"] == "compiled"
        assert status["underruns"] == 0, status["underruns"]
        first, rows = arm.loop.log.read(0)
        assert first == 0
        q[backend] = arm.loop.log.field(rows, "q")[: int(round(duration / arm.loop.T)) + 1]
        if backend == "mujoco":  # MuJoCo is stepped from Python: no compiled run
            assert status["compiled_run"] == 0
    a, b = q["simulated"], q["mujoco"]
    assert a.shape == b.shape and np.max(np.abs(a[-1] - a[0])) > 0.5  # the arm moved
    assert np.max(np.abs(a - b)) <= TOLERANCE
