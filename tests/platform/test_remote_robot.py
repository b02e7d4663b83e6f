"""Backend (c): the robot in another process, driven through RemoteRobot on loopback.

Each test starts its own server (``start_server``, killed at teardown) and bounds every wait
(read timeouts, loops with a wall-clock limit, the conftest alarm). Nothing here asserts how
fast anything is: a fault is checked by what the client observes, not by when.
"""

from __future__ import annotations

import signal
import time

import numpy as np
import pytest

from armcontrol.control import Measurement, PDGravity
from armcontrol.model import inertia
from armcontrol.model.arms import get
from armcontrol.model.arms.puma560 import nominal_configuration
from armcontrol.platform.hardware.interface import CommandRejected, HardwareFault, LinkLost
from armcontrol.platform.hardware.remote import RemoteRobot, measure_round_trip
from armcontrol.platform.hardware.simulated import SimulatedRobot
from armcontrol.sim.plants import RigidArm
from armcontrol.trajectory import Reference

ARM = get("puma560", friction=False)
Q0 = nominal_configuration()
GOAL = Q0 + np.array([0.2, -0.2, 0.3, 0.1, -0.2, 0.3])
EMPTY = np.zeros(0)
#: Server options of the driving tests: a watchdog and a link timeout long enough for a loaded
#: machine's scheduling gaps (the watchdog test uses the default 0.05 s).
SERVER = dict(arm="puma560", arm_options={"friction": False}, watchdog=0.25)
LINK = 1.0


def pd_gravity(wn: float = 30.0) -> PDGravity:
    """PD + gravity with K_p = ω_n² diag M(q0), K_v = 2 ω_n diag M(q0) (ω_n T = 0.03)."""
    m = np.diag(inertia(ARM, Q0))
    ctl = PDGravity.create(ARM, np.diag(wn**2 * m), np.diag(2 * wn * m))
    ctl.torque(0.0, Measurement(Q0, np.zeros(6)), Reference(GOAL, 0 * GOAL, 0 * GOAL), EMPTY)
    return ctl  # its law is compiled now, before any power is on


def connected(server, **options) -> RemoteRobot:
    robot = RemoteRobot(
        server.address, 6, link_timeout=options.pop("link_timeout", LINK), **options
    )
    robot.connect()
    return robot


def drive(robot: RemoteRobot, ctl, samples: int, *, wall: float = 20.0, goal=GOAL, record=None):
    """read → controller.torque → write until ``samples`` robot samples have passed (or ``wall``
    seconds); every new sample is appended to ``record`` as (sample, echo seq, flags)."""
    ref = Reference(goal, np.zeros(6), np.zeros(6))
    first = None
    end = time.monotonic() + wall
    sent = {}
    last = -1
    while time.monotonic() < end:
        s = robot.read(timeout=0.005)
        first = s.seq if first is None else first
        if record is not None and s.seq != last:
            record.append((s, robot.last_echo_seq, robot.robot_flags))
        last = s.seq
        if s.seq - first >= samples:
            return sent
        u = ctl.torque(s.t, Measurement(s.q, s.qd), ref, EMPTY)
        robot.write(u)
        sent[robot.last_command_seq] = u
    raise AssertionError(f"{samples} samples did not pass within {wall} s of wall time")


@pytest.mark.slow
def test_connect_checks_the_description(start_server):
    server = start_server(**SERVER)
    for kwargs, message in [
        (dict(n=5), "has 6 joints, the program expects 5"),
        (dict(n=6, command_interface="voltage"), "takes torque commands, the program writes"),
        (dict(n=6, state_interfaces=("position", "force")), "no force state"),
    ]:
        with pytest.raises(HardwareFault, match=message):
            RemoteRobot(server.address, link_timeout=LINK, **kwargs).connect()
    robot = connected(server)  # the refused clients said bye: the server takes a new one
    assert robot.description["arm"] == "puma560" and robot.period == pytest.approx(1e-3)
    assert robot.command_interface == "torque"
    assert robot.state_interfaces == ("position", "velocity")
    s = robot.read(timeout=0.1)
    np.testing.assert_array_equal(s.q, Q0)  # braked at q0 from the start
    assert s.current is None and s.force is None and s.extra is None
    robot.disconnect()
    robot.disconnect()  # idempotent


@pytest.mark.slow
def test_a_second_client_is_refused_while_the_first_drives(start_server):
    server = start_server(**SERVER)
    first = connected(server)
    with pytest.raises(LinkLost, match="busy"):
        RemoteRobot(server.address, 6).connect()
    assert first.read(timeout=0.1).seq >= 0
    first.disconnect()


def test_no_server_is_link_lost():
    sock_port = _free_port()
    with pytest.raises(LinkLost, match="no robot"):
        RemoteRobot(("127.0.0.1", sock_port), 6, timeout=0.5).connect()


def _free_port() -> int:
    import socket

    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.mark.slow
def test_power_and_brakes(start_server):
    server = start_server(**SERVER)
    ctl = pd_gravity()
    robot = connected(server)
    with pytest.raises(CommandRejected, match="power is off"):
        robot.write(np.zeros(6))
    robot.enable_power()
    assert robot.powered and robot.braked
    with pytest.raises(CommandRejected, match="brakes are engaged"):
        robot.write(np.zeros(6))
    robot.set_brakes(False)
    assert not robot.braked
    with pytest.raises(CommandRejected, match="must have 6 entries"):
        robot.write(np.zeros(5))
    drive(robot, ctl, 20)
    assert robot.robot_flags == dict(
        powered=True, braked=False, watchdog_fault=False, injecting=False
    )
    robot.set_brakes(True)
    held = robot.read(timeout=0.1)
    for _ in range(20):  # brakes on, power on: the arm does not move
        s = robot.read(timeout=0.01)
    np.testing.assert_array_equal(s.q, held.q)
    assert robot.robot_flags["braked"] and robot.robot_flags["powered"]
    robot.disable_power()
    assert not robot.powered and robot.braked
    robot.read(timeout=0.05)
    assert robot.robot_flags == dict(
        powered=False, braked=True, watchdog_fault=False, injecting=False
    )
    robot.disconnect()


@pytest.mark.slow
def test_pd_gravity_holds_the_puma_through_the_socket(start_server):
    """0.5 s of PD + gravity from 0.3 rad away: the error falls below 1e-3 rad, and every
    period the client saw whole (samples k and k + 1 both received) is one SimulatedRobot step
    of the same plant under the command the robot echoed: the robot applies exactly what was
    written, held over the period (zero-order hold), with the same arithmetic."""
    server = start_server(**SERVER, q0=Q0)
    ctl = pd_gravity()
    robot = connected(server)
    robot.enable_power()
    robot.set_brakes(False)
    record = []
    sent = drive(robot, ctl, 500, record=record)
    final = record[-1][0]
    assert np.max(np.abs(final.q - GOAL)) < 1e-3
    assert np.max(np.abs(record[0][0].q - GOAL)) == pytest.approx(0.3, abs=1e-3)
    robot.disconnect()

    plant = RigidArm(ARM)
    sim = SimulatedRobot(plant, Q0)
    sim.connect()
    sim.enable_power()
    sim.set_brakes(False)
    checked = 0
    for (a, _, _), (b, echo, flags) in zip(record, record[1:], strict=False):
        if b.seq != a.seq + 1 or flags["braked"] or echo not in sent:
            continue  # not one whole period under a known command
        sim.x[:] = plant.initial_state(a.q, a.qd)
        sim.seq, sim.t = a.seq, a.t
        sim.write(sent[echo])
        s = sim.read()
        np.testing.assert_array_equal(s.q, b.q)
        np.testing.assert_array_equal(s.qd, b.qd)
        assert s.t == b.t
        checked += 1
    assert checked > 0


@pytest.mark.slow
def test_robot_watchdog_powers_off_when_commands_stop(start_server):
    server = start_server(arm="puma560", arm_options={"friction": False})  # watchdog 0.05 s
    robot = connected(server)
    assert robot.watchdog == 0.05
    ctl = pd_gravity()
    robot.enable_power()
    robot.set_brakes(False)
    drive(robot, ctl, 10, goal=Q0)
    assert not robot.robot_fault
    end = time.monotonic() + 10.0
    while not robot.robot_fault and time.monotonic() < end:  # no more commands
        robot.read(timeout=0.01)
    assert robot.robot_fault
    assert robot.robot_flags["watchdog_fault"] and not robot.robot_flags["powered"]
    assert robot.robot_flags["braked"] and not robot.powered
    with pytest.raises(CommandRejected, match="watchdog fired"):
        robot.write(np.zeros(6))
    robot.enable_power()  # acknowledges the fault
    robot.read(timeout=0.05)
    assert not robot.robot_fault and robot.powered and robot.braked
    robot.disconnect()


@pytest.mark.slow
def test_dropout_stalls_the_sequence_then_it_resumes(start_server):
    server = start_server(**SERVER)
    robot = connected(server, link_timeout=2.0)
    before = robot.read(timeout=0.1).seq
    robot.inject("dropout", duration=0.6)
    stalled = robot.read(timeout=0.01).seq  # a state made before the dropout may still come
    seen = set()
    end = time.monotonic() + 0.2
    while time.monotonic() < end:
        seen.add(robot.read(timeout=0.01).seq)
    assert seen == {stalled} and stalled >= before
    end = time.monotonic() + 10.0
    s = robot.read(timeout=0.01)
    while s.seq == stalled and time.monotonic() < end:
        s = robot.read(timeout=0.01)
    assert s.seq > stalled + 1  # resumed, with the robot's samples of the gap missing
    robot.disconnect()


@pytest.mark.slow
def test_a_dropout_longer_than_the_link_timeout_loses_the_link(start_server):
    server = start_server(**SERVER)
    robot = connected(server, link_timeout=0.1)
    robot.inject("dropout", duration=5.0)
    end = time.monotonic() + 10.0
    with pytest.raises(LinkLost, match=r"no packet .* \(link timeout 0.1 s\)"):
        while time.monotonic() < end:
            robot.read(timeout=0.01)
    with pytest.raises(LinkLost):  # for good
        robot.read()
    robot.disconnect()


@pytest.mark.slow
def test_stuck_encoder_reports_a_constant_q_while_the_arm_moves(start_server):
    server = start_server(**SERVER)
    ctl = pd_gravity()
    robot = connected(server)
    robot.enable_power()
    robot.set_brakes(False)
    drive(robot, ctl, 5)
    robot.inject("stuck", duration=0.15)
    record = []
    drive(robot, ctl, 60, record=record)
    stuck = [(s, flags) for s, _, flags in record if flags["injecting"]]
    assert len(stuck) >= 5
    qs = np.array([s.q for s, _ in stuck])
    assert np.all(qs == qs[0])  # the reported q is frozen
    qds = np.array([s.qd for s, _ in stuck])
    assert np.max(np.abs(qds)) > 0.1  # while the true velocity is not zero: the arm moves
    later = []
    drive(robot, ctl, 300, record=later)
    assert not later[-1][2]["injecting"]
    assert np.max(np.abs(later[-1][0].q - qs[0])) > 0.01  # q reported again, moved on
    robot.disconnect()


def new_samples(robot: RemoteRobot, count: int, wall: float = 10.0) -> list:
    """The next ``count`` new samples the client reads (each read returns the newest)."""
    out = []
    last = robot.read().seq
    end = time.monotonic() + wall
    while len(out) < count and time.monotonic() < end:
        s = robot.read(timeout=0.01)
        if s.seq != last:
            out.append(s)
            last = s.seq
    return out


@pytest.mark.slow
def test_nan_in_q_for_the_next_states(start_server):
    """The next ``count`` states carry NaN in q (one joint, or all with joint -1); a client
    reads the newest state only, so it sees some of them, never a NaN after them."""
    server = start_server(**SERVER)
    robot = connected(server)
    robot.read(timeout=0.1)
    robot.inject("nan", count=20, joint=2)
    record = new_samples(robot, 60)
    bad = [i for i, s in enumerate(record) if np.isnan(s.q).any()]
    assert bad and all(np.isnan(record[i].q[2]) for i in bad)
    assert all(np.isfinite(np.delete(record[i].q, 2)).all() for i in bad)
    assert bad == list(range(bad[0], bad[-1] + 1)) and len(bad) <= 20  # one run, then none
    assert np.isfinite(record[-1].q).all()
    robot.inject("nan", count=20)  # joint -1: every joint
    record = new_samples(robot, 40)
    bad = [s for s in record if np.isnan(s.q).any()]
    assert bad and all(np.isnan(s.q).all() for s in bad)
    assert np.isfinite(record[-1].q).all()
    robot.disconnect()


@pytest.mark.slow
def test_late_states_grow_the_round_trip(start_server):
    """A state sent ``delay`` s after it was made cannot arrive sooner: every round trip
    measured while the fault lasts is at least the delay."""
    delay = 0.05
    server = start_server(**SERVER)
    ctl = pd_gravity()
    robot = connected(server)
    robot.enable_power()
    robot.set_brakes(False)
    drive(robot, ctl, 200, goal=Q0)
    before = robot.round_trip()
    robot.inject("late", delay=delay, duration=0.4)
    robot.reset_round_trip()
    drive(robot, ctl, 300, goal=Q0)
    during = robot.round_trip()
    assert during.wire.count >= 10
    assert during.wire.median >= delay and during.response.median >= delay
    assert during.wire.median > before.wire.median
    robot.inject("clear")
    robot.disconnect()


@pytest.mark.slow
@pytest.mark.parametrize("how", ["exit", "sigkill"])
@pytest.mark.parametrize("writing", [True, False], ids=["writing", "reading"])
def test_a_dead_server_is_link_lost(start_server, how, writing):
    """The server crashes (injected os._exit(1), or SIGKILL): a client that writes gets the
    socket's error at once, one that only reads loses the link after link_timeout."""
    server = start_server(**SERVER)
    ctl = pd_gravity()
    robot = connected(server, link_timeout=0.2)
    robot.enable_power()
    robot.set_brakes(False)
    drive(robot, ctl, 10, goal=Q0)
    if how == "exit":
        robot.inject("exit")
    else:
        server.process.send_signal(signal.SIGKILL)
    ref = Reference(Q0, np.zeros(6), np.zeros(6))
    end = time.monotonic() + 10.0
    with pytest.raises(LinkLost) as lost:
        while time.monotonic() < end:
            s = robot.read(timeout=0.005)
            if writing:
                robot.write(ctl.torque(s.t, Measurement(s.q, s.qd), ref, EMPTY))
    message = str(lost.value)
    assert "is gone" in message or "link timeout 0.2 s" in message
    if not writing:
        assert "link timeout 0.2 s" in message
    assert server.process.wait(10) != 0
    assert not robot.powered and robot.braked
    robot.disconnect()


@pytest.mark.slow
def test_a_terminated_server_says_bye(start_server):
    server = start_server(**SERVER)
    robot = connected(server)
    server.terminate()
    end = time.monotonic() + 10.0
    with pytest.raises(LinkLost, match="said bye: the robot server is shutting down"):
        while time.monotonic() < end:
            robot.read(timeout=0.01)
    assert server.process.returncode == 0
    assert "ticks" in server.output


@pytest.mark.slow
def test_measure_round_trip(start_server):
    server = start_server(**SERVER)
    rt = measure_round_trip(server.address, 300)
    assert rt.wire.count > 0 and rt.response.count == rt.wire.count
    assert 0 < rt.wire.median <= rt.response.median  # the server's hold is taken out
    assert rt.states >= rt.wire.count
    assert 0 < rt.on_time + rt.stale <= rt.states


@pytest.mark.slow
def test_concurrent_use_from_several_threads(start_server):
    """The servo thread reads and writes while a status thread reads the round trips and flags
    and a third thread sends requests (CONTROL, answered by ACK): every packet the client
    sends has its own sequence number (two threads that both incremented the counter before
    either sent would share one, and the server would drop the second as old), every request
    is answered, the states the servo thread sees never go back, and nothing raises."""
    import sys
    import threading

    server = start_server(**SERVER)
    ctl = pd_gravity()  # compiled before the power is on
    robot = connected(server)
    robot.enable_power()
    robot.set_brakes(False)
    ref = Reference(Q0, np.zeros(6), np.zeros(6))
    sent: list[int] = []
    real_send = robot._send

    def send(kind, body=None):
        out = real_send(kind, body)
        sent.append(out[0])
        return out

    robot._send = send
    errors: list[BaseException] = []
    stop = threading.Event()
    seqs: list[int] = []
    answered = []

    def servo():
        try:
            end = time.monotonic() + 1.5
            while time.monotonic() < end:
                s = robot.read(timeout=2e-3)
                seqs.append(s.seq)
                meas = Measurement(np.array(s.q), np.array(s.qd))
                robot.write(ctl.torque(0.0, meas, ref, EMPTY))
        except BaseException as exc:  # noqa: BLE001 - reported below
            errors.append(exc)
        finally:
            stop.set()

    def status():
        try:
            while not stop.is_set():
                rt = robot.round_trip()
                assert rt.wire.count == 0 or np.isfinite(rt.wire.median)
                assert isinstance(robot.robot_flags, dict) and not robot.robot_fault
                time.sleep(2e-4)
        except BaseException as exc:  # noqa: BLE001
            errors.append(exc)

    def requests():
        try:
            while not stop.is_set():
                robot.inject("clear")
                answered.append(True)
                time.sleep(2e-3)
        except BaseException as exc:  # noqa: BLE001
            errors.append(exc)

    old = sys.getswitchinterval()
    sys.setswitchinterval(1e-5)  # the threads interleave often
    try:
        threads = [threading.Thread(target=f) for f in (servo, status, requests)]
        for t in threads:
            t.start()
        for t in threads:
            t.join(30)
    finally:
        sys.setswitchinterval(old)
        robot._send = real_send
        robot.disconnect()
    assert not errors, errors
    assert len(answered) >= 3 and len(seqs) > 100
    assert np.all(np.diff(seqs) >= 0)
    assert len(sent) == len(set(sent)), "two packets shared a sequence number"
