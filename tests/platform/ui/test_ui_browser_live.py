"""The live page in headless Chromium, attached to the platform driving the separate-process
robot: the scene (with the workspace and the wall the platform's status carries) and a plot
update, a gain change is applied, a bad gain refused, logging is switched off and on (the log
has the gap and the two events), a joint moves with its slider, gravity compensation is
switched on and off, a pose is recorded and replayed, the e-stop ends in the safe state the
platform's log records, and nothing moves or changes without the token.

Three processes besides the browser: the robot server (its own clock and plant), ``armcontrol
platform`` (servo loop, control socket, MCAP log) and the page, started as ``armcontrol
platform --ui`` starts it (:func:`armcontrol.platform.ui.launch.start_page`).
"""

from __future__ import annotations

import os
import re
import time

import numpy as np
import pytest
from uitools import (
    PLOTS_JS,
    changed_pixels,
    close_scene_tree,
    field,
    open_page,
    poll,
    scene_pixels,
    scene_tree_nodes,
)

from armcontrol.platform.control_socket import Client
from armcontrol.platform.log import read_log
from armcontrol.platform.ui.launch import start_page
from armcontrol.platform.ui.live import Connection
from armcontrol.platform.ui.replay import replay_of_log

pytestmark = pytest.mark.slow

ERROR_PLOT = "tracking error e = q_d − q [rad]"

CONFIG = """
[platform]
control_socket = {{ port = 0 }}
title = "page test"

[leader]
class = "Puma560"
backend = "remote"
address = "{address}"
rate = 250.0
read_timeout = 2.0
arm_options = {{ friction = false }}
controller = {{ type = "computed_torque", kp = 100.0, kv = 20.0 }}

[leader.safety]
workspace = {{ min = [-1.2, -1.2, -0.2], max = [1.2, 1.2, 1.6] }}
walls = [{{ normal = [1, 0, 0], offset = 0.8 }}]
# two shared cores and a software-rendered browser: lenient timing, the safety logic unchanged
deadline_tolerance = 1.0
late_tolerance = 1.0
watchdog = 1.0
max_dropped = 500
"""


def _button(page, label: str):
    return page.get_by_role("button", name=label, exact=True)


def _q_now(client: Client) -> np.ndarray | None:
    code, data = client.get("/signals?object=leader&max=1")
    if code != 200 or not data.get("rows"):
        return None
    o, w = next((o, w) for name, o, w in data["fields"] if name == "q")
    return np.array(data["rows"][-1][o : o + w], dtype=float)


def _joint_reaches(client: Client, joint: int, value: float, timeout: float = 120.0) -> bool:
    return bool(poll(lambda: (q := _q_now(client)) is not None
                     and abs(q[joint] - value) < 0.02, timeout))  # fmt: skip


def test_live_page_commands_the_platform_on_the_remote_robot(
    browser, serve, start_server, tmp_path
):
    robot = start_server(arm="puma560", rate=250.0, watchdog=2.0, arm_options={"friction": False})
    try:  # as the platform does for a robot process it starts (where permitted)
        os.sched_setscheduler(robot.pid, os.SCHED_FIFO, os.sched_param(20))
    except (AttributeError, OSError):
        pass
    cfg = tmp_path / "platform.toml"
    cfg.write_text(CONFIG.format(address=f"{robot.address[0]}:{robot.address[1]}"))
    log = tmp_path / "run.mcap"
    platform = serve(["platform", "--config", str(cfg), "--log", str(log)], ready="control socket")
    token = next(line.split("token")[1].split()[0] for line in platform.lines if "token" in line)
    anyone = Client(platform.url)  # no token
    operator = Client(platform.url, token)
    # no --config: the page draws the workspace and the wall from the platform's status
    page_process = start_page(platform.url, port=0, extra=["--rate", "5"])
    try:
        t0 = time.monotonic()
        say = lambda what: print(f"{time.monotonic() - t0:6.1f} s  {what}", flush=True)
        page = open_page(browser, page_process.url, "platform: running")
        say("page open")

        # --- the scene: the arm, its reference, the workspace box and the wall ----------------
        nodes = scene_tree_nodes(page, "/arms", "/arms/leader", "/safety", "/safety/leader")
        assert {f"/arms/leader/link{i}" for i in range(1, 7)} <= nodes, sorted(nodes)
        assert {"/arms/leader_reference", "/safety/leader/workspace",
                "/safety/leader/walls"} <= nodes, sorted(nodes)  # fmt: skip
        close_scene_tree(page)
        _button(page, "E-STOP").wait_for()
        say("scene tree read")

        # --- a live plot: redrawn as the platform's signals arrive, with nobody touching it ---
        first = poll(lambda: page.evaluate(PLOTS_JS).get(ERROR_PLOT), 60)
        assert first, page.evaluate(PLOTS_JS).keys()
        assert poll(lambda: page.evaluate(PLOTS_JS)[ERROR_PLOT] != first, 120), "plot frozen"
        say("live plot")

        # --- without the token: read-only page, and the socket refuses every moving command --
        assert _button(page, "Apply gains").is_disabled()
        assert _button(page, "Record pose").is_disabled()
        q_start = _q_now(operator)
        field(page, "q1 [rad]").fill("0.5")  # the slider's number box (viser leaves it open)
        field(page, "q1 [rad]").press("Enter")
        page.get_by_text("read-only: no move without the token").wait_for()
        assert not poll(lambda: abs(_q_now(operator)[0] - q_start[0]) > 0.02, 3), "it moved"
        assert not _button(page, "E-STOP").is_disabled()  # stopping is everyone's right
        code, objects = anyone.get("/objects")
        assert code == 200
        moving = [(o, c["name"]) for o, d in objects.items() for c in d["commands"] if c["moves"]]
        assert ("leader", "set_gains") in moving and ("leader", "move_to") in moving
        for obj, cmd in moving:
            code, answer = anyone.command(obj, cmd, token=False)
            assert code == 401 and "token" in answer["error"], (obj, cmd, code, answer)
        assert Connection(platform.url).request("POST", "/start", {})[0] == 401
        # a wrong token typed in the page: the command is sent, the platform refuses it, the
        # page says why
        field(page, "token").fill("not-the-token")
        _button(page, "Use token").click()
        page.get_by_text(re.compile("^commands enabled")).wait_for()
        field(page, "kp").fill("50")
        _button(page, "Apply gains").click()
        page.get_by_text(re.compile(r"kp = 50 refused: .*needs the token")).wait_for()
        assert operator.get("/gains?object=leader")[1]["controller"]["kp"] == 100.0
        say("refusals without the token")

        # --- with the token: a gain change applied, a bad gain refused with the reason -------
        field(page, "token").fill(token)
        _button(page, "Use token").click()
        field(page, "kp").fill("60")
        _button(page, "Apply gains").click()
        page.get_by_text(re.compile(r"applied kp = 60")).wait_for()
        assert operator.get("/gains?object=leader")[1]["controller"]["kp"] == 60
        events = operator.get("/events?since=0")[1]["events"]
        assert any(e["kind"] == "swap.done" for e in events), events
        field(page, "kp").fill("-5")
        _button(page, "Apply gains").click()
        page.get_by_text(re.compile(r"kp = -5 refused: .*must be > 0")).wait_for()
        assert operator.get("/gains?object=leader")[1]["controller"]["kp"] == 60
        say("gains")

        # --- logging off and on from the page: a gap in the log between two events ---------
        page.get_by_label("logging", exact=True).uncheck()
        page.get_by_text(re.compile(r"logging paused")).wait_for()
        assert operator.get("/status")[1]["objects"]["log"]["logging"] is False
        count = lambda: operator.get("/status")[1]["objects"]["leader"]["servo"]["cycle"]  # noqa: E731
        c0 = count()
        assert poll(lambda: count() > c0 + 100, 60)  # a gap of more than 100 cycles
        page.get_by_label("logging", exact=True).check()
        page.get_by_text(re.compile(r"logging resumed")).wait_for()
        assert operator.get("/status")[1]["objects"]["log"]["logging"] is True
        say("logging off and on")

        # --- manual move: joint 1 follows its slider through the trajectory generator --------
        before = scene_pixels(page)
        field(page, "q1 [rad]").fill("0.3")
        field(page, "q1 [rad]").press("Enter")
        page.get_by_text(re.compile("moving to")).wait_for()
        assert _joint_reaches(operator, 0, 0.3), _q_now(operator)
        q_moved = _q_now(operator)
        assert np.allclose(q_moved[1:], q_start[1:], atol=0.02), (q_start, q_moved)
        assert poll(lambda: changed_pixels(before, scene_pixels(page)) > 100, 120), "scene still"
        say("manual move")

        # --- teach pendant: gravity compensation on and off, record, move away, replay -------
        page.get_by_label("gravity compensation").check()
        page.get_by_text(re.compile("gravity compensation on")).wait_for()
        st = operator.get("/status")[1]["objects"]["leader"]
        assert st["gravity_compensation"] and st["controller"]["type"] == "gravity_compensation"
        page.get_by_label("gravity compensation").uncheck()
        page.get_by_text(re.compile("gravity compensation off")).wait_for()
        assert operator.get("/gains?object=leader")[1]["controller"]["kp"] == 60
        assert not operator.get("/status")[1]["objects"]["leader"]["gravity_compensation"]
        _button(page, "Record pose").click()
        page.get_by_text(re.compile(r"^pose 1: \[0\.[23]")).wait_for()
        field(page, "q1 [rad]").fill("-0.2")
        field(page, "q1 [rad]").press("Enter")
        assert _joint_reaches(operator, 0, -0.2), _q_now(operator)
        _button(page, "Replay all poses").click()
        page.get_by_text(re.compile("replaying 1 pose")).wait_for()
        assert _joint_reaches(operator, 0, 0.3), _q_now(operator)
        say("teach pendant")

        shot = tmp_path / "live.png"
        page.screenshot(path=str(shot), timeout=240_000)
        print(f"screenshot: {shot}")
        assert shot.stat().st_size > 10_000

        # --- e-stop from the page: the platform takes the safe action, logs it, ends ---------
        _button(page, "E-STOP").click()
        platform.proc.wait(timeout=120)
        assert platform.proc.returncode == 1, "\n".join(platform.lines)
        assert any("FAULT (estop)" in line for line in platform.lines), platform.lines
        say("e-stop")
    finally:
        page_process.stop()
    data = read_log(log)
    kinds = [e["kind"] for e in data.events]
    assert "fault.estop" in kinds, kinds
    safe = [e for e in data.events if e["kind"].startswith("safe")]
    assert safe and "zero torque" in safe[0]["message"], data.events
    assert data.servo("leader")["q"].shape[0] > 0
    # the logging switch: exactly the rows between the two events are missing
    ev = {e["kind"]: e for e in data.events}
    assert "log.paused" in ev and "log.resumed" in ev, kinds
    a = int(re.search(r"leader row (\d+)", ev["log.paused"]["message"]).group(1))
    b = int(re.search(r"leader row (\d+)", ev["log.resumed"]["message"]).group(1))
    # the log holds the servo rows 0 … a−1, then b, b+1 …: logged row a−1 is followed by ring
    # row b, at least (b − a) periods T = 1/250 s later (a robot with its own clock skips the
    # cycles a loaded machine misses, which only lengthens a step), and no other step is as long
    t = data.servo("leader")["t"]
    steps = np.diff(t)
    assert b - a > 100 and t[a] - t[a - 1] >= (b - a) / 250.0 - 1e-9, (a, b, t[a - 1], t[a])
    assert np.delete(steps, a - 1).max() < (b - a) / 250.0, (a, b)
    # the same log replays in the page (armcontrol ui RUN.mcap): its arm and its scenery
    result, arm, scenery, name = replay_of_log(log)
    assert name == "leader" and arm.n == 6 and result.q.shape[1] == 6 and len(result) > 100
    assert scenery.walls.tolist() == [[1.0, 0.0, 0.0, 0.8]]
    assert np.array_equal(scenery.box_min, [-1.2, -1.2, -0.2])
