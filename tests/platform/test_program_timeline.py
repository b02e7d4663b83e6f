"""The program's timeline: the reference is a function of servo time and of the program alone.

A ``[program]``'s steps are due at servo times of their own (config.run_program): the first at
``platform.program_start``, a waiting motion's successor at the motion's planned end, a
gripper's successor ``delay`` later. The trajectory generator holds the reference until the
sample a motion is due at and plans it there, and blends only goals of one group (one program
time). So however the program's thread and the generator's thread are scheduled, the
reference q_d(k·T) of every sample k is the same; on backend (a) (stepped: its plant advances
one period per cycle) the plant's q(k·T) is then the same too, to the bit.

Here the same program runs three times: as it is, with a random sleep of up to 30 ms injected
before every program step (the program thread late), and with one of up to 25 ms before every
pass of the generator's thread (lookahead 0.25 s: the references are still written before the
servo needs them; with the default 50 ms a loaded machine's scheduling alone can exceed it).
Expected values: derived in the test from the program (the due samples) and from the first run
(bit-identical repeats).
"""

from __future__ import annotations

import os
import random
import signal
import threading
import time

import numpy as np
import pytest
from core_helpers import servo_time, two_link, wait_for

from armcontrol.platform import objects, rtclock
from armcontrol.platform.config import build_platform
from armcontrol.platform.loop import RUN
from armcontrol.platform.motion import TrajectoryGenerator

START = 0.5  # program_start [s] (more than the lookahead: the first step is queued in time)
DELAY = 0.15  # the gripper's delay [s]
LOOKAHEAD = 0.25  # the generator's lookahead [s]
A, B, C, D = [0.6, -0.3], [0.9, 0.2], [0.5, 0.6], [0.2, 0.3]


def program_config() -> dict:
    data = two_link()
    data["platform"] = {"program_start": START}
    data["gripper"] = {"class": "DefaultGripper", "manipulator": "arm", "delay": DELAY}
    # the generator writes the references LOOKAHEAD ahead of the servo: its thread may be that
    # late (the injected delay included) before the servo runs out of references
    data["tragen"] = {"class": "DefaultTrajectoryGenerator", "lookahead": LOOKAHEAD}
    data["arm"]["trajectory_generator"] = "tragen"
    data["program"] = {
        "steps": [
            {"object": "arm", "command": "move_to", "args": {"q": A}},
            {"object": "gripper", "command": "close"},
            # B, C queued for one program time: one group, passed as via points
            {"object": "arm", "command": "move_to", "args": {"q": B}, "wait": False},
            {"object": "arm", "command": "move_to", "args": {"q": C}},
            {"sleep": 0.1},
            {"object": "arm", "command": "move_to", "args": {"q": D}},
            {"object": "gripper", "command": "open"},
        ]
    }
    return data


def run_once():
    plat = build_platform(program_config())
    arm = plat.manager.get("arm")
    with plat:
        status = plat.run_program()
        _, rows = arm.loop.log.read(0)
        field = lambda name: arm.loop.log.field(rows, name)  # noqa: E731
        out = {n: field(n) for n in ("t", "q", "q_ref", "qd_ref", "mode")}
    out["status"] = status
    out["fault"] = plat.fault
    out["late"] = list(arm.tragen.late_starts)
    out["moves_done"] = arm.tragen.moves_done
    out["events"] = [e["kind"] for e in plat.manager.events]
    return out


def running_prefix(r, upto: int):
    """The rows of samples 0 … upto − 1 (backend a logs every sample, in order)."""
    k = np.rint(r["t"] / np.min(np.diff(r["t"]))).astype(int)
    assert np.array_equal(k[:upto], np.arange(upto)), "backend (a) logs one row per sample"
    assert np.all(r["mode"][:upto] == RUN)
    return slice(0, upto)


def move_starts(qd_ref):
    moving = np.any(np.abs(qd_ref) > 1e-12, axis=1)
    return [int(k) for k in np.flatnonzero(moving[1:] & ~moving[:-1]) + 1]


@pytest.mark.slow
def test_the_reference_is_the_programs_whatever_the_threads_timing(monkeypatch):
    runs = [run_once()]
    rng = random.Random(7)
    call = objects.FunctionalObject.call

    def late_call(self, name, arguments=None):  # the program thread, late at every step
        time.sleep(rng.uniform(0.0, 0.03))
        return call(self, name, arguments)

    with monkeypatch.context() as m:
        m.setattr(objects.FunctionalObject, "call", late_call)
        runs.append(run_once())
    fill = TrajectoryGenerator._fill_to

    def late_fill(self, upto):  # the generator's thread, late at every pass
        if threading_name().endswith("-tg"):
            time.sleep(rng.uniform(0.0, 0.025))
        return fill(self, upto)

    with monkeypatch.context() as m:
        m.setattr(TrajectoryGenerator, "_fill_to", late_fill)
        runs.append(run_once())

    for r in runs:
        assert r["status"] == 0 and r["fault"] is None, r["fault"]
        assert r["late"] == [], f"a step came too late: {r['late']}"
        assert "program.late" not in r["events"]
        assert "reference.underrun" not in r["events"]
        assert r["moves_done"] == 3  # A; B and C blended into one; D
    # the program's end (the last gripper step's time) is the same sample in every run
    first = runs[0]
    starts = move_starts(first["qd_ref"])
    T = float(np.min(np.diff(first["t"])))
    # derived: the first motion is due at program_start; a motion's first sample is at rest,
    # so its first moving sample is the next one
    assert len(starts) == 3
    assert starts[0] == round(START / T) + 1
    # the blended B, C is due at A's planned end plus the gripper's delay; A's duration is the
    # rest-to-rest quintic's within V = 1 rad/s, A = 2 rad/s² (motion.py's formula, recomputed)
    dq = np.max(np.abs(np.subtract(A, [0.1, 0.2])))
    d_a = max(15 / 8 * dq / 1.0, np.sqrt(10 / np.sqrt(3) * dq / 2.0), 0.2)
    assert starts[1] == int(np.ceil((START + d_a + DELAY) / T - 1e-9)) + 1
    end = starts[2]
    while np.any(np.abs(first["qd_ref"][end]) > 1e-12):
        end += 1
    upto = end + round(DELAY / T)  # the samples up to the gripper's open
    for r in runs:
        assert move_starts(r["qd_ref"]) == starts
        s = running_prefix(r, upto)
        # the reference, and backend (a)'s plant, the same to the bit
        assert np.array_equal(r["q_ref"][s], first["q_ref"][s])
        assert np.array_equal(r["q"][s], first["q"][s])
    # blending: the via goal B is passed moving (within one sample's travel, at speed)
    speed = np.linalg.norm(first["qd_ref"], axis=1)
    near = int(np.argmin(np.linalg.norm(first["q_ref"][: starts[2]] - B, axis=1)))
    assert np.linalg.norm(first["q_ref"][near] - B) <= speed[near] * T
    assert speed[near] > 0.05


@pytest.mark.slow
def test_a_program_thread_later_than_the_lookahead_still_starts_on_time(monkeypatch):
    """The program's thread starts its steps 0.35 s late, more than START − LOOKAHEAD = 0.25 s:
    the generator, held to the first step's time before the servo started
    (config.hold_for_program), writes no hold past it, so the first move still starts at the
    sample after START (without the hold it would have written past START and the move would
    start late, a ``program.late`` event)."""
    from armcontrol.platform import config

    steps = config.run_steps

    def late_steps(*args, **kwargs):
        time.sleep(0.35)
        return steps(*args, **kwargs)

    monkeypatch.setattr(config, "run_steps", late_steps)
    r = run_once()
    assert r["status"] == 0 and r["fault"] is None, r["fault"]
    assert r["late"] == [] and "program.late" not in r["events"]
    T = float(np.min(np.diff(r["t"])))
    assert move_starts(r["qd_ref"])[0] == round(START / T) + 1


def threading_name() -> str:
    import threading

    return threading.current_thread().name


@pytest.mark.slow
def test_a_step_too_late_for_its_time_is_reported_and_the_timeline_follows():
    data = program_config()
    data["platform"] = {"program_start": 0.0}  # due before the servo's first sample is out
    data["program"]["steps"] = data["program"]["steps"][:2]
    plat = build_platform(data)
    arm = plat.manager.get("arm")
    with plat:
        assert plat.run_program() == 0
        events = [e for e in plat.manager.events if e["kind"] == "program.late"]
    assert plat.fault is None
    (due, start), *_ = arm.tragen.late_starts
    assert due == 0.0 and start > 0.0
    assert events and "late" in events[0]["message"]


def run_remote(compiled: bool, pause: float = 0.0):
    """The program on backend (c), its servo cycles compiled or Python's (``realtime.compiled``:
    the robot process's ticks too). With ``pause`` > 0 the robot process is stopped (SIGSTOP)
    for that long at servo time 1.0 s, mid-motion: it then catches up, its plant advanced the
    missed periods at once (the command held), and its next sample is that many periods on."""
    data = program_config()
    data["arm"]["backend"] = "remote"
    data["arm"]["robot_watchdog"] = 0.5
    data["arm"]["realtime"] = {"compiled": compiled}
    plat = build_platform(data)
    arm = plat.manager.get("arm")
    paused: list[float] = []

    def stop_robot():
        if wait_for(lambda: servo_time(arm) > 1.0 or arm.loop.done.is_set(), 60):
            os.kill(arm.process.pid, signal.SIGSTOP)
            try:
                time.sleep(pause)
            finally:
                os.kill(arm.process.pid, signal.SIGCONT)
            paused.append(servo_time(arm))

    with plat:
        if pause > 0:
            thread = threading.Thread(target=stop_robot, daemon=True)
            thread.start()
        assert plat.run_program() == 0
        if pause > 0:
            thread.join(60.0)
        _, rows = arm.loop.log.read(0)
        got = {n: arm.loop.log.field(rows, n) for n in ("t", "t_robot", "q", "q_ref", "mode")}
        status = arm.loop.status()
    assert plat.fault is None, plat.fault
    if pause > 0:
        assert paused, "the robot was not paused"
    return got, status


def same_reference_at_the_robots_samples(ref, got, compiled: bool, status):
    """Each cycle's time is its sample's (the log's t equals t_robot, rows strictly in order),
    and at every sample both runs have, the reference is backend (a)'s to the bit; returns
    (the samples of backend c, their rows, backend a's rows at those samples)."""
    # both are k·T (the loop's count, the robot's clock since cycle 0): equal to rounding
    assert np.allclose(got["t"], got["t_robot"], rtol=0, atol=1e-9)
    T = float(np.min(np.diff(ref["t"])))
    kc = np.rint(got["t"] / T).astype(int)
    assert np.all(np.diff(kc) >= 1)
    ka = np.rint(ref["t"] / T).astype(int)
    run_a, run_c = ref["mode"] == RUN, got["mode"] == RUN
    common, xa, xc = np.intersect1d(ka[run_a], kc[run_c], return_indices=True)
    xa, xc = np.flatnonzero(run_a)[xa], np.flatnonzero(run_c)[xc]
    assert np.array_equal(ref["q_ref"][xa], got["q_ref"][xc])
    if compiled and rtclock.AVAILABLE:  # the cycles ran compiled, not on the Python path
        assert status["compiled_run"] > 0.5 * status["cycle"], status
    else:
        assert status["compiled_run"] == 0, status
    return kc, common, xa, xc


@pytest.mark.slow
@pytest.mark.parametrize("compiled", [True, False], ids=["compiled", "python"])
def test_a_robot_with_its_own_clock_gets_the_same_reference_at_its_own_samples(compiled):
    """Backend (c), a robot process with its own clock: each cycle's time is its sample's
    (the log's t equals t_robot, rows strictly in order, samples it made while the platform was
    late have no row), and at every sample both runs have, the reference is backend (a)'s to the
    bit, on the compiled servo cycles (remote_run.py) and on the Python path alike. The plants'
    paths may differ only by the robot's held commands (late ones): within 2e-3 rad here (own
    bound; measured ~1e-4 rad under load 10 on 2 cores)."""
    ref = run_once()
    got, status = run_remote(compiled)
    kc, common, xa, xc = same_reference_at_the_robots_samples(ref, got, compiled, status)
    # the loop, phase-locked to the robot's samples, answers most of them (a lock lost after
    # the read's timeout, half a period, left every second one unanswered: 50 %; a host's
    # stalls of a few ms leave a few per cent unanswered: measured 81-92 % of backend (a)'s
    # samples in a CI run on a virtual machine with steal time)
    assert kc.size > 0.75 * (kc[-1] + 1)
    assert common.size > 0.75 * np.count_nonzero(ref["mode"] == RUN)
    assert np.max(np.abs(ref["q"][xa] - got["q"][xc])) < 2e-3


@pytest.mark.slow
@pytest.mark.parametrize("compiled", [True, False], ids=["compiled", "python"])
def test_a_robot_that_catches_up_is_answered_at_its_own_time(compiled):
    """The robot process stopped for 40 ms mid-motion (SIGSTOP, then SIGCONT): the servo loop
    meets ~40 cycles without a new sample (answered with nothing), and then a sample ~40
    periods after the last one (the robot caught up, max_catch_up 50). The cycle that answers
    it runs at the robot's time (t = t_robot: the cycle index moves with the robot, not one
    on) with the reference row of that time (backend (a)'s q_ref at that sample, to the bit):
    pairing it with the loop's own count would put the reference ~40 periods behind it."""
    ref = run_once()
    got, status = run_remote(compiled, pause=0.04)
    kc, *_ = same_reference_at_the_robots_samples(ref, got, compiled, status)
    T = float(np.min(np.diff(ref["t"])))
    gap = int(np.max(np.diff(kc)))
    # the pause's samples: none made while stopped, then the catch-up's periods at once
    # (measured at least 0.04 / T; a loaded machine may stop the robot for longer)
    assert gap >= 0.75 * 0.04 / T, gap
    after = int(np.argmax(np.diff(kc))) + 1  # the first row after the pause
    assert got["mode"][after] == RUN
    assert status["dropped"] >= 5, status  # the cycles of the pause answered nothing
