"""The robot server's command line and subprocess: options checked before anything runs
(non-loopback refused, bad arms and vectors named), any Plant through --plant, a clean stop."""

from __future__ import annotations

import argparse
import os
import re
import textwrap

import pytest

from armcontrol.platform.hardware.remote import RemoteRobot, measure_round_trip
from armcontrol.platform.hardware.socket_robot import check_host
from armcontrol.platform.robot_server import (
    add_subparser,
    main,
    parse_options,
    start_robot_server,
)


@pytest.mark.parametrize("host", ["127.0.0.1", "localhost", "127.0.0.2"])
def test_loopback_hosts_are_accepted(host):
    assert check_host(host).startswith("127.")


@pytest.mark.parametrize("host", ["0.0.0.0", "8.8.8.8"])
def test_other_hosts_need_allow_remote(host):
    with pytest.raises(ValueError, match="not a loopback address.*--allow-remote"):
        check_host(host)
    assert check_host(host, allow_remote=True) == host


@pytest.mark.parametrize(
    "argv, message",
    [
        (["--host", "0.0.0.0"], "not a loopback address"),
        (["--arm", "no_such_arm"], "unknown arm 'no_such_arm'"),
        (["--q0", "1 2 3"], "--q0 must be 6 finite numbers"),
        (["--q0", "1 2 x 4 5 6"], "--q0 must be 6 numbers"),
        (["--rate", "0"], "--rate must be a positive number"),
        (["--watchdog", "-1"], "watchdog must be a number of seconds ≥ 0"),
        (["--arm-option", "friction"], "must read KEY=VALUE"),
        (["--plant", "armcontrol"], "MODULE:FUNCTION"),
        (["--plant", "armcontrol.model.arms:get", "--arm-option", "name='two_link'"], "not an"),
        (["--priority", "-1"], "--priority must be a whole number from 0 to 99, got -1"),
        (["--priority", "100"], "--priority must be a whole number from 0 to 99, got 100"),
    ],
)
def test_bad_options_are_refused_before_anything_runs(argv, message, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("armcontrol robot-server: ") and message in err


def test_arm_options_are_literals():
    assert parse_options(["friction=false", "variant='consistent'", "m1=2.5", "x=abc"]) == dict(
        friction=False, variant="consistent", m1=2.5, x="abc"
    )
    assert parse_options(None) == {}


def test_the_subcommand_registers():
    parser = argparse.ArgumentParser(prog="armcontrol")
    add_subparser(parser.add_subparsers(dest="command"))
    args = parser.parse_args(["robot-server", "--arm", "two_link", "--port", "0", "--rate", "500"])
    assert (args.arm, args.port, args.rate, args.watchdog) == ("two_link", 0, 500.0, 0.05)
    assert args.func.__name__ == "run"


@pytest.mark.slow
def test_a_failing_start_reports_the_server_output():
    with pytest.raises(RuntimeError, match=r"ended \(exit 2\)(.|\n)*unknown arm 'nope'"):
        start_robot_server("nope", startup_timeout=60.0)
    with pytest.raises(TypeError, match="unknown options"):
        start_robot_server(colour="red")


@pytest.mark.slow
def test_any_plant_through_plant_option(tmp_path, monkeypatch, start_server):
    (tmp_path / "my_plants.py").write_text(
        textwrap.dedent(
            """
            from armcontrol.model.arms import get
            from armcontrol.sim.plants import RigidArm

            def planar(m1=1.0):
                return RigidArm(get("two_link", m1=m1))
            """
        )
    )
    monkeypatch.setenv("PYTHONPATH", str(tmp_path))
    server = start_server(plant="my_plants:planar", arm_options={"m1": 2.0}, q0=[0.1, 0.2])
    robot = RemoteRobot(server.address, 2, link_timeout=1.0)
    robot.connect()
    d = robot.description
    assert d["n"] == 2 and d["robot"] == "two_link_planar" and d["arm"] == "my_plants:planar"
    assert d["arm_options"] == {"m1": 2.0}
    assert list(robot.read(timeout=0.1).q) == [0.1, 0.2]
    robot.disconnect()


@pytest.mark.slow
def test_duration_ends_the_server_cleanly(start_server):
    server = start_server(arm="two_link", duration=0.3, rate=500.0)
    assert server.process.wait(30) == 0
    assert "listening on 127.0.0.1:" in server.output
    assert "robot server:" in server.output and "ticks" in server.output


def test_a_bad_priority_is_refused_before_the_server_starts():
    with pytest.raises(ValueError, match="--priority must be a whole number from 0 to 99"):
        start_robot_server("two_link", priority=2.5)


def _fifo_permitted() -> bool:
    """Whether this process may take SCHED_FIFO (root, or CAP_SYS_NICE / an rtprio limit)."""
    if not hasattr(os, "sched_setscheduler"):
        return False
    old = (os.sched_getscheduler(0), os.sched_getparam(0))
    try:
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(1))
    except OSError:
        return False
    os.sched_setscheduler(0, *old)
    return True


def test_priority_asks_sched_fifo_for_the_server(start_server):
    server = start_server(arm="two_link", rate=500.0, priority=7)
    if _fifo_permitted():
        assert os.sched_getscheduler(server.pid) == os.SCHED_FIFO
        assert os.sched_getparam(server.pid).sched_priority == 7
        assert "SCHED_FIFO 7)" in server.output
    else:  # refused: said so, and the server runs on the ordinary scheduler
        assert "SCHED_FIFO 7 refused" in server.output
        assert os.sched_getscheduler(server.pid) != os.SCHED_FIFO


@pytest.mark.slow
@pytest.mark.parametrize("python_ticks", [False, True])
def test_a_driven_robot_ticks_compiled_unless_told_not_to(start_server, python_ticks):
    """A client's command/state exchanges are served by the compiled ticks (server_run.py),
    every state answered; --python-ticks serves them all in Python, the same exchanges."""
    server = start_server(arm="puma560", rate=1000.0, python_ticks=python_ticks)
    rt = measure_round_trip(server.address, 300, link_timeout=1.0)
    assert rt.states >= 300 and rt.lost == 0 and rt.on_time > 0
    assert server.terminate() == 0
    m = re.search(r"robot server: (\d+) ticks \((\d+) compiled\)", server.output)
    assert m is not None, server.output
    ticks, compiled = int(m.group(1)), int(m.group(2))
    assert ticks >= 300
    assert compiled == 0 if python_ticks else 0 < compiled <= ticks
