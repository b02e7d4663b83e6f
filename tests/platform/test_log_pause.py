"""Logging off and on (the logger's ``pause`` / ``resume``): the gap in the servo rows is exactly
the rows between the two events, every other row is there, and the file is a complete MCAP."""

from __future__ import annotations

import numpy as np
from core_helpers import two_link, wait_for, with_log

from armcontrol.platform.config import build_platform
from armcontrol.platform.control_socket import Client, ControlSocket
from armcontrol.platform.log import read_log


def test_pause_and_resume_leave_a_gap_between_two_events(tmp_path):
    path = tmp_path / "run.mcap"
    plat = build_platform(with_log(two_link(), path))
    arm = plat.manager.get("arm")
    with plat, ControlSocket(plat.manager) as sock:
        client, anyone = Client(sock.url, sock.token), Client(sock.url)
        arm.move_to([0.9, -0.5], duration=1.0)
        assert wait_for(lambda: arm.loop.cycle_index > 200)
        code, answer = anyone.command("log", "pause")
        assert code == 401 and "token" in answer["error"]  # it changes what is recorded
        code, paused = client.command("log", "pause", reason="test")
        assert code == 200 and paused["result"]["logging"] is False, paused
        a = paused["result"]["rows"]["arm"]
        assert client.get("/status")[1]["objects"]["log"]["logging"] is False
        assert wait_for(lambda: arm.loop.log.count > a + 300)
        code, again = client.command("log", "pause")
        assert code == 200 and again["result"]["changed"] is False  # already paused
        code, resumed = client.command("log", "resume")
        assert code == 200 and resumed["result"]["logging"] is True
        b = resumed["result"]["rows"]["arm"]
        assert b > a + 300
        assert arm.wait(30.0)
    total = arm.loop.log.count  # the loop has ended: every row it wrote
    data = read_log(path)
    assert data.complete and data.problem is None
    kinds = [e["kind"] for e in data.events]
    assert kinds.count("log.paused") == 1 and kinds.count("log.resumed") == 1, kinds
    ev = {e["kind"]: e for e in data.events}
    assert f"row {a}" in ev["log.paused"]["message"] and "test" in ev["log.paused"]["message"]
    assert f"row {b}" in ev["log.resumed"]["message"]
    t = data.servo("arm")["t"]
    k = np.rint(t / arm.loop.T).astype(int)  # row k of the run is servo time k·T
    assert np.array_equal(k, np.r_[0:a, b:total]), (a, b, total, k[:3], k[-3:])
    assert ev["log.paused"]["t"] <= t[a - 1] + 2 * arm.loop.T  # the event at the gap's start
    # the mcap package's own reader agrees on the count (a valid file with a hole)
    from mcap.reader import make_reader

    with open(path, "rb") as f:
        count = sum(1 for _ in make_reader(f).iter_messages(topics=["/arm/servo"]))
    assert count == total - (b - a)
