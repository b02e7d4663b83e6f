"""The control socket: loopback only, read-only without the token, gains checked, e-stop."""

from __future__ import annotations

import pytest
from core_helpers import two_link, wait_for

from armcontrol.platform.config import build_platform
from armcontrol.platform.control_socket import Client, ControlSocket


def test_a_non_loopback_bind_is_refused():
    plat = build_platform(two_link(), simulation=True)
    with pytest.raises(ValueError, match="not a loopback address"):
        ControlSocket(plat.manager, "0.0.0.0")
    sock = ControlSocket(plat.manager, "127.0.0.1")
    sock.close()


@pytest.fixture
def running():
    plat = build_platform(two_link())
    plat.start()
    sock = ControlSocket(plat.manager).start()
    try:
        yield plat, sock, Client(sock.url, sock.token), Client(sock.url)
    finally:
        sock.close()
        plat.shutdown()


@pytest.mark.slow
def test_status_and_objects_need_no_token(running):
    plat, sock, _, anonymous = running
    code, status = anonymous.get("/status")
    assert code == 200 and status["objects"]["arm"]["state"] == "running"
    code, objects = anonymous.get("/objects")
    names = {c["name"]: c for c in objects["arm"]["commands"]}
    assert names["move_to"]["moves"] and not names["status"]["moves"]
    code, gains = anonymous.get("/gains?object=arm")
    assert code == 200 and gains["controller"]["kp"] == 100.0


@pytest.mark.slow
def test_moving_needs_the_token(running):
    plat, sock, client, anonymous = running
    code, body = anonymous.command("arm", "move_to", q=[0.5, 0.0])
    assert code == 401 and "token" in body["error"]
    bad = Client(sock.url, "not-the-token")
    assert bad.command("arm", "move_to", q=[0.5, 0.0])[0] == 401
    code, body = client.command("arm", "move_to", q=[0.5, 0.0])
    assert code == 200 and body["result"]["goal"] == [0.5, 0.0]
    arm = plat.manager.get("arm")
    assert arm.wait(30.0)
    assert abs(arm.loop.last.q[0] - 0.5) < 1e-2
    code, body = client.command("arm", "move_to", q=[0.5])
    assert code == 400 and "must be 2 finite numbers" in body["error"]


def test_gain_changes_are_checked_by_the_controller(running):
    plat, sock, client, anonymous = running
    assert anonymous.command("arm", "set_gains", gains={"kp": 50.0})[0] == 401
    code, body = client.command("arm", "set_gains", gains={"kp": -5.0})
    assert code == 400 and "arm.controller.kp = -5.0" in body["error"]
    code, body = client.command("arm", "set_gains", gains={"kq": 5.0})
    assert code == 400 and "unknown key" in body["error"]
    code, body = client.command("arm", "set_gains", gains={"kp": 64.0})
    assert code == 200, body
    arm = plat.manager.get("arm")
    assert wait_for(lambda: arm.loop.slot_b is None and arm.loop.slot.controller.kp[0, 0] == 64)
    assert anonymous.get("/gains?object=arm")[1]["controller"]["kp"] == 64.0


def test_signals_stream_and_events(running):
    plat, sock, client, anonymous = running
    code, first = anonymous.get("/signals?object=arm&max=50")
    assert code == 200 and len(first["rows"]) <= 50
    names = [f[0] for f in first["fields"]]
    assert names[:2] == ["t", "t_robot"] and "q" in names
    arm = plat.manager.get("arm")
    assert wait_for(lambda: arm.loop.log.count > first["next"] + 20)
    code, more = anonymous.get(f"/signals?object=arm&since={first['next']}&max=500")
    assert more["first"] == first["next"] and len(more["rows"]) >= 20
    t = [r[0] for r in more["rows"]]
    assert t == sorted(t)
    code, ev = anonymous.get("/events?since=0")
    assert any(e["kind"] == "platform.start" for e in ev["events"])
    assert anonymous.get("/nowhere")[0] == 404


def test_estop_from_any_client(running):
    plat, sock, client, anonymous = running
    code, body = anonymous.estop("test")
    assert code == 200 and body["stopped"] == ["arm"]
    assert plat.manager.wait_shutdown(30.0)
    assert plat.fault["kind"] == "estop"
