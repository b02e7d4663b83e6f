"""The remote robot's link timeout comes from the platform's TOML (``<arm>.link_timeout``):
checked where it is read (the field named in the error), passed to RemoteRobot, and it decides
whether a dropout of the robot's states loses the link."""

from __future__ import annotations

import pytest
from core_helpers import fifo, two_link, wait_for

from armcontrol.config.issues import ConfigError
from armcontrol.platform.config import build_platform


def remote_arm(address: str = "127.0.0.1:9", **arm) -> dict:
    return two_link(backend="remote", address=address, **arm)


def test_the_link_timeout_reaches_the_remote_robot():
    plat = build_platform(remote_arm(link_timeout=0.35, request_timeout=2.5))
    robot = plat.manager.get("arm")._make_robot()  # built, not connected
    assert robot.link_timeout == 0.35 and robot.timeout == 2.5
    plat = build_platform(remote_arm())
    robot = plat.manager.get("arm")._make_robot()
    assert robot.link_timeout == 0.1 and robot.timeout == 1.0  # the documented defaults


@pytest.mark.parametrize(
    ("arm", "field", "says"),
    [
        ({"link_timeout": -1.0}, "arm.link_timeout", "must be > 0"),
        ({"link_timeout": "long"}, "arm.link_timeout", "finite number"),
        ({"link_timeout": 0.0005}, "arm.link_timeout", "must exceed the servo period 0.001 s"),
        ({"request_timeout": 0}, "arm.request_timeout", "must be > 0"),
    ],
)
def test_a_bad_link_timeout_is_refused_naming_the_field(arm, field, says):
    with pytest.raises(ConfigError) as err:
        build_platform(remote_arm(**arm))
    text = str(err.value)
    assert field in text and says in text, text


def test_a_link_timeout_on_a_simulated_arm_is_refused():
    with pytest.raises(ConfigError, match=r"arm\.link_timeout.*backend 'remote' only"):
        build_platform(two_link(link_timeout=0.5))


def _dropout_fault(server, link_timeout: float | None):
    """Run against ``server``, drop its states for 0.3 s; the platform's fault (None: none)."""
    host, port = server.address
    arm = {} if link_timeout is None else {"link_timeout": link_timeout}
    plat = build_platform(
        remote_arm(f"{host}:{port}", safety={"watchdog": 2.0, "max_dropped": 5000}, **arm)
    )
    a = plat.manager.get("arm")
    with plat:
        assert wait_for(lambda: a.loop.cycle_index > 200, 60)
        a.inject("dropout", duration=0.3)
        wait_for(lambda: a.loop.done.is_set(), 1.5)  # the dropout and a margin
        fault = plat.fault
    return fault


@pytest.mark.slow
def test_a_dropout_shorter_than_the_configured_link_timeout_keeps_the_link(start_server):
    server = start_server(arm="two_link", rate=1000.0, q0=[0.1, 0.2], watchdog=2.0)
    fifo(server.pid)
    assert _dropout_fault(server, link_timeout=1.0) is None
    server = start_server(arm="two_link", rate=1000.0, q0=[0.1, 0.2], watchdog=2.0)
    fifo(server.pid)
    fault = _dropout_fault(server, link_timeout=None)  # the default 0.1 s: lost
    assert fault is not None and fault["kind"] == "link", fault
