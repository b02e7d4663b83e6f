"""The live page: a running platform seen and commanded through its control socket (QMotor and
the Scene Viewer of ch. 10).

The page is a client of the control socket (:mod:`armcontrol.platform.control_socket`) and of
nothing else: it runs in its own process (``armcontrol ui --attach HOST:PORT``, or started by
``armcontrol platform --ui``), so its threads never share an interpreter with the servo loop,
and the loop never waits for it — the socket copies rows out of the loop's log ring on its own
thread, and this page reads them into its own buffer (:class:`~.signals.SignalBuffer`):

- one thread per arm reads the socket's stream of servo rows (``/stream``, server-sent
  events, ``stream_rate`` a second, every ``stride``-th row so that the plots hold ``samples``
  rows a second, only the signals the page plots, as base64 float64 bytes: the cheapest
  answer the socket makes, see :mod:`~armcontrol.platform.signal_rows`); one thread polls
  ``/status`` and ``/events`` once a second; a third redraws: the arms (measured q, and the
  reference q_d as a translucent arm) ``rate`` times a second, the plots ``plot_rate`` times
  a second;
- every browser gets its own panel (viser per-client GUI): the token typed into one browser
  authorises that browser only. Without a token the panel is read-only (its command widgets
  are disabled) except the e-stop, which the socket accepts from anyone.

The panel of each manipulator: status and error, the controller's gains (edited as numbers,
lists or matrices; ``set_gains`` builds a new controller with them, checked by its own checks,
and swaps it in at a sample boundary, or the socket answers why not: the answer is shown);
manual move (one slider per joint: on release the arm holds and moves to the sliders' pose
through its trajectory generator); the teach pendant (a gravity-compensation mode, poses
recorded from the measured q, listed, deleted, replayed through the trajectory generator).
Above them: the token, E-STOP, Start (a ``--wait`` run), Stop motion, logging; below: every
object's interactive commands, and the recent events.

**Gravity compensation.** The teach pendant's switch sends the manipulator's
``gravity_compensation`` command: the platform swaps in τ = Ĝ(q) (+ friction and damping as
its configuration says) through the blended swap, so the arm may be moved by hand; switching
off, the platform brings the reference to the measured pose and swaps the previous controller
back, so the arm does not spring back to where it was.
"""

from __future__ import annotations

import json
import math
import threading
import time
import urllib.error
import urllib.request
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from .. import signal_rows
from .geometry import arm_geometry
from .plots import SignalPlot
from .scene import ArmScene
from .signals import SIGNALS, SignalBuffer

if TYPE_CHECKING:
    from ...model.robot import Robot

#: Commands that get their own widgets (not repeated in the generic "commands" folders).
SPECIAL = {"status", "gains", "set_gains", "set_controller", "estop"}
PLOT_SIGNALS = ("error", "q", "q_ref", "torque", "qd", "lateness", "tool", "state")
#: The servo signals the page asks the socket for (the error is q_ref − q).
STREAM_FIELDS = ("q", "q_ref", "qd", "torque", "tool", "lateness", "state")


class Connection:
    """The control socket's JSON requests; never raises: ``(status, payload)``, status 0 when
    the socket cannot be reached (the payload's ``error`` says why)."""

    def __init__(self, url: str, timeout: float = 5.0):
        self.url = url.rstrip("/")
        self.timeout = timeout

    def request(self, method: str, path: str, body=None, token: str | None = None):
        data = None if body is None else json.dumps(body).encode()
        req = urllib.request.Request(self.url + path, data=data, method=method)
        req.add_header("Content-Type", "application/json")
        if token:
            req.add_header("Authorization", f"Bearer {token}")
        try:
            with urllib.request.urlopen(req, timeout=self.timeout) as r:
                return r.status, json.loads(r.read() or b"{}")
        except urllib.error.HTTPError as exc:
            try:
                return exc.code, json.loads(exc.read() or b"{}")
            except ValueError:
                return exc.code, {"error": f"HTTP {exc.code}"}
        except (OSError, ValueError) as exc:  # refused, reset, timed out, not JSON
            return 0, {"error": f"the platform cannot be reached at {self.url}: {exc}"}

    def get(self, path: str):
        return self.request("GET", path)

    def stream(self, path: str, stop: threading.Event | None = None):
        """The server-sent events of ``path``: yields (event, payload) until the stream ends
        or ``stop`` is set; raises OSError when the socket cannot be reached."""
        from ..control_socket import server_sent_events

        with urllib.request.urlopen(self.url + path, timeout=self.timeout) as r:
            yield from server_sent_events(r, stop)

    def command(self, obj: str, command: str, args: dict | None, token: str | None):
        body = {"object": obj, "command": command, "args": args or {}}
        return self.request("POST", "/command", body, token)


def parse_value(text: str):
    """A gain or argument typed in the page: JSON (a number, a list, a table) or, failing
    that, the text itself; None for an empty field."""
    text = text.strip()
    if not text:
        return None
    try:
        return json.loads(text)
    except ValueError:
        return text


def show_value(value) -> str:
    return json.dumps(value) if not isinstance(value, str) else value


@dataclass(eq=False)
class ArmView:
    """One manipulator of the platform on the page."""

    name: str
    robot: Robot
    live: ArmScene
    reference: ArmScene
    buffer: SignalBuffer
    commands: set[str]
    next_row: int | None = None
    fields: dict = field(default_factory=dict)
    poses: list[np.ndarray] = field(default_factory=list)
    status: dict = field(default_factory=dict)


def _signal_columns(fields) -> dict[str, tuple[int, int]]:
    return {name: (int(o), int(w)) for name, o, w in fields}


class LivePage:
    """The live page of a platform (module docstring).

    Parameters
    ----------
    server : viser.ViserServer
    url : str
        The control socket, ``http://host:port``.
    token : str, optional
        Authorises every browser (default: each types it).
    scenery : dict arm name → :class:`~.replay.Scenery`, optional
        Workspace boxes and walls to draw for an arm whose status does not carry them (a
        platform older than the ``safety`` entry of a manipulator's status).
    rate, plot_rate : float
        Scene and plot redraws per second.
    samples : float
        Servo rows a second the plots hold (every ``round(servo rate / samples)``-th row of
        the loop): every row the socket sends is interpreter time in the servo loop's process
        (benchmarks/bench_ui.py measures what the page costs the loop).
    stream_rate : float
        Events a second of the socket's stream of rows.
    status_every : float
        Seconds between polls of ``/status`` and ``/events``.
    history : float
        Seconds of signals kept for the plots.
    """

    def __init__(self, server, url: str, *, token: str | None = None, scenery=None,
                 rate: float = 30.0, plot_rate: float = 5.0, samples: float = 100.0,
                 stream_rate: float = 10.0, status_every: float = 1.0,
                 history: float = 60.0):  # fmt: skip
        from ...model.arms import get

        self.server = server
        self.conn = Connection(url)
        self.default_token = token
        self.rate, self.plot_rate = float(rate), float(plot_rate)
        self.samples, self.stream_rate = float(samples), float(stream_rate)
        self.status_every = float(status_every)
        code, objects = self.conn.get("/objects")
        if code != 200:
            raise ConnectionError(objects.get("error", f"/objects answered {code}"))
        code, status = self.conn.get("/status")
        if code != 200:
            raise ConnectionError(status.get("error", f"/status answered {code}"))
        self.objects = objects
        self.status = status
        self.events: list[dict] = []
        self.next_event = 0
        self.reachable = True
        self.arms: dict[str, ArmView] = {}
        for name, obj in objects.items():
            st = status["objects"].get(name, {})
            commands = {c["name"] for c in obj["commands"]}
            if not {"move_to", "set_gains"} <= commands or not st.get("arm"):
                continue
            robot = get(st["arm"])
            geometry = arm_geometry(robot)
            samples_per_s = self.samples
            self.arms[name] = ArmView(
                name, robot,
                ArmScene(server, geometry, name=name),
                ArmScene(server, geometry, name=f"{name}_reference", opacity=0.25,
                         colour=(90, 150, 255)),
                SignalBuffer(_widths(robot.n), capacity=int(history * samples_per_s) + 1,
                             labels=_labels(robot)),
                commands,
            )  # fmt: skip
        if not self.arms:
            raise ConnectionError("the platform has no manipulator to show")
        from .replay import Scenery

        for name, arm in self.arms.items():  # the platform's own limits, from its status
            table = status["objects"].get(name, {}).get("safety")
            drawn = Scenery.from_safety(table) if table else (scenery or {}).get(name)
            if drawn is not None:
                drawn.draw(server, arm.live.geometry.reach, prefix=f"/safety/{name}")
        reach = max(a.live.geometry.reach for a in self.arms.values())
        server.scene.add_grid("/ground", width=2.5 * reach, height=2.5 * reach, cell_size=0.25,
                              section_size=1.0)  # fmt: skip
        cam = server.initial_camera
        centre = np.array([0.0, 0.0, 0.4 * reach])
        cam.look_at = centre
        cam.position = centre + np.array([1.4, -1.4, 0.9]) * reach
        cam.up = (0.0, 0.0, 1.0)
        self.panels: dict[int, ClientPanel] = {}
        self._panels_lock = threading.Lock()
        self._stop = threading.Event()
        self.rows_read = 0
        server.on_client_connect(self._connect)
        server.on_client_disconnect(self._disconnect)
        self._threads = [
            threading.Thread(
                target=self._stream_signals, args=(arm,), name=f"ui-{arm.name}", daemon=True
            )
            for arm in self.arms.values()
        ] + [  # fmt: skip
            threading.Thread(target=self._poll_status, name="ui-status", daemon=True),
            threading.Thread(target=self._redraw, name="ui-redraw", daemon=True),
        ]
        for t in self._threads:
            t.start()

    # --- browsers -------------------------------------------------------------------------
    def _connect(self, client) -> None:
        panel = ClientPanel(self, client)
        with self._panels_lock:
            self.panels[client.client_id] = panel

    def _disconnect(self, client) -> None:
        with self._panels_lock:
            self.panels.pop(client.client_id, None)

    def _each_panel(self):
        with self._panels_lock:
            return list(self.panels.values())

    # --- polling --------------------------------------------------------------------------
    def _stream_url(self, arm: ArmView) -> str:
        servo = self.status["objects"].get(arm.name, {}).get("servo") or {}
        stride = max(1, round(float(servo.get("rate") or 1000.0) / self.samples))
        since = "" if arm.next_row is None else f"&since={arm.next_row}"
        return (f"/stream?object={arm.name}&rate={self.stream_rate:g}&stride={stride}"
                f"&format=b64&fields={','.join(STREAM_FIELDS)}{since}")  # fmt: skip

    def _stream_signals(self, arm: ArmView) -> None:
        """The arm's rows from the socket's stream, into its buffer; reconnects (from the
        next row not yet taken) when the stream breaks."""
        while not self._stop.is_set():
            try:
                for _event, payload in self.conn.stream(self._stream_url(arm), self._stop):
                    self._take_rows(arm, payload)
            except Exception:  # the platform gone or restarting: try again
                pass
            self._stop.wait(1.0)

    def _take_rows(self, arm: ArmView, data: dict) -> None:
        """A block of rows (a /signals or stream payload, either encoding) into the buffer."""
        first = int(data.get("first", 0))
        if data.get("fields"):
            arm.fields = _signal_columns(data["fields"])
        r = signal_rows.decode(data)
        if arm.next_row is not None and r.shape[0]:  # rows already taken (a reconnect)
            stride = int(data.get("stride", 1))
            index = first + (-first) % stride + stride * np.arange(r.shape[0])
            r = r[index >= arm.next_row]
        arm.next_row = int(data.get("next", arm.next_row or 0))
        if not r.shape[0] or not arm.fields:
            return
        f = arm.fields

        def col(name):
            o, w = f[name]
            return r[:, o : o + w]

        values = {name: col(name) for name in ("q", "q_ref", "qd", "torque", "tool", "lateness")
                  if name in f}  # fmt: skip
        if "q" in values and "q_ref" in values:
            values["error"] = values["q_ref"] - values["q"]
        if "state" in f:
            z = col("state")[:, : arm.buffer.widths["state"]]
            pad = arm.buffer.widths["state"] - z.shape[1]  # a loop with a smaller state cap
            values["state"] = np.pad(z, ((0, 0), (0, pad)), constant_values=np.nan) if pad else z
        arm.buffer.append(col("t")[:, 0], values)
        self.rows_read += r.shape[0]

    def _poll_status(self) -> None:
        while not self._stop.wait(self.status_every):
            code, status = self.conn.get("/status")
            self.reachable = code == 200
            if code == 200:
                self.status = status
                for name, arm in self.arms.items():
                    arm.status = status["objects"].get(name, {})
                code, ev = self.conn.get(f"/events?since={self.next_event}")
                if code == 200:
                    self.events.extend(ev.get("events", []))
                    self.events = self.events[-50:]
                    self.next_event = int(ev.get("next", self.next_event))
            for panel in self._each_panel():
                panel.show_status()

    def _redraw(self) -> None:
        last_plot = 0.0
        while not self._stop.wait(1.0 / self.rate):
            for arm in self.arms.values():
                q = arm.buffer.latest("q")
                if q is not None:
                    arm.live.set_q(q)
                qr = arm.buffer.latest("q_ref")
                if qr is not None:
                    arm.reference.set_q(qr)
            now = time.monotonic()
            if now - last_plot >= 1.0 / self.plot_rate:
                last_plot = now
                for panel in self._each_panel():
                    panel.show_plot()

    # --- commands (the panels call these with their browser's token) ----------------------
    def command(self, obj: str, command: str, args: dict | None, token: str | None):
        """(ok, message, payload) of a command sent with ``token``."""
        code, payload = self.conn.command(obj, command, args, token)
        if code == 200:
            return True, "done", payload.get("result")
        reason = payload.get("error", f"answer {code}")
        return False, reason, payload

    def measured_q(self, arm: str) -> np.ndarray | None:
        return self.arms[arm].buffer.latest("q")

    def close(self) -> None:
        self._stop.set()
        for t in self._threads:
            t.join(timeout=3.0)


def _widths(n: int) -> dict[str, int]:
    return {"q": n, "q_ref": n, "error": n, "qd": n, "torque": n, "lateness": 1, "tool": 3,
            "state": 8}  # fmt: skip


def _labels(robot) -> dict[str, list[str]]:
    joints = [f"joint {i + 1}" for i in range(robot.n)]
    return {"q": joints, "q_ref": joints, "error": joints, "qd": joints, "torque": joints,
            "lateness": ["lateness"], "tool": ["x", "y", "z"]}  # fmt: skip


def _slider_range(robot, i: int) -> tuple[float, float]:
    lo, hi = robot.qlim[i]
    wide = math.pi if robot.links[i].joint == "R" else 1.0
    return (float(lo) if math.isfinite(lo) else -wide, float(hi) if math.isfinite(hi) else wide)


class ClientPanel:
    """The panel of one browser (module docstring)."""

    def __init__(self, page: LivePage, client):
        self.page = page
        self.client = client
        self.token: str | None = page.default_token
        self.guarded: list = []  # widgets enabled only with a token
        self._texts: dict[int, str] = {}
        self._move_lock = threading.Lock()
        self._move_due: dict[str, float] = {}
        self._moved: dict[str, set[int]] = {}
        self._synced: set[str] = set()
        gui = client.gui
        title = page.status.get("platform", {}).get("title") or "armcontrol platform"
        self.header = gui.add_markdown(f"**{title}** at {page.conn.url}")
        self._platform_bar(gui)
        self.arm_panels = {name: self._arm_panel(gui, arm) for name, arm in page.arms.items()}
        self._plot_panel(gui)
        self._objects_panel(gui)
        self.events_md = gui.add_markdown("")
        self.set_authorised(self.token is not None)
        self.show_status()

    # --- helpers ----------------------------------------------------------------------------
    def _guard(self, handle):
        self.guarded.append(handle)
        return handle

    def _set_text(self, handle, text: str) -> None:
        if self._texts.get(id(handle)) != text:
            self._texts[id(handle)] = text
            handle.content = text

    def notify(self, ok: bool, title: str, body: str) -> None:
        try:
            self.client.add_notification(title, body, color="green" if ok else "red",
                                         auto_close_seconds=6.0)  # fmt: skip
        except Exception:  # a browser gone: nothing to tell
            pass

    def send(self, obj: str, command: str, args: dict | None = None, result_md=None):
        ok, message, payload = self.page.command(obj, command, args, self.token)
        text = f"{obj}.{command}: " + ("done" if ok else f"refused: {message}")
        if result_md is not None:
            self._set_text(result_md, ("✔ " if ok else "✘ ") + text)
        if not ok:
            self.notify(False, f"{obj}.{command} refused", message)
        return ok, message, payload

    def set_authorised(self, on: bool) -> None:
        for h in self.guarded:
            h.disabled = not on
        self._set_text(self.auth_md, "commands enabled (the token is checked by the platform "
                       "on every command)" if on else "**read-only**: type the token the "
                       "platform printed at start to command the arm")  # fmt: skip

    # --- the platform bar ---------------------------------------------------------------------
    def _platform_bar(self, gui) -> None:
        with gui.add_folder("Platform"):
            self.estop = gui.add_button("E-STOP", color="red")
            self.estop.on_click(lambda _: self._estop())
            self.start = self._guard(gui.add_button("Start"))
            self.start.on_click(lambda _: self._start())
            self.stop = self._guard(gui.add_button("Stop motion"))
            self.stop.on_click(lambda _: self._stop_motion())
            self.platform_md = gui.add_markdown("")
            self.token_box = gui.add_text("token", initial_value="")
            self.token_button = gui.add_button("Use token")
            self.token_button.on_click(lambda _: self._use_token())
            self.auth_md = gui.add_markdown("")
            logger = [n for n, o in self.page.objects.items() if o["class"] == "Logger"]
            self.logger = logger[0] if logger else None
            commands = set()
            if self.logger:
                commands = {c["name"] for c in self.page.objects[self.logger]["commands"]}
            self.log_switch: Any = None  # a viser checkbox, when there is a logger
            if {"pause", "resume"} <= commands:
                self.log_switch = self._guard(gui.add_checkbox("logging", initial_value=True))
                self.log_switch.on_update(self._logging)
            self.log_md = gui.add_markdown("")

    def _use_token(self) -> None:
        token = self.token_box.value.strip()
        self.token = token or None
        self.token_box.value = ""  # never left on the page
        self.set_authorised(self.token is not None)

    def _estop(self) -> None:
        code, payload = self.page.conn.request("POST", "/estop", {"reason": "e-stop (page)"})
        self.notify(code == 200, "E-STOP", "every manipulator stopped" if code == 200
                    else payload.get("error", str(code)))  # fmt: skip

    def _start(self) -> None:
        code, payload = self.page.conn.request("POST", "/start", {}, self.token)
        self.notify(code == 200, "start", "started" if code == 200
                    else payload.get("error", str(code)))  # fmt: skip

    def _stop_motion(self) -> None:
        for name in self.page.arms:
            self.send(name, "hold")

    def _logging(self, event) -> None:
        if event.client is None or self.logger is None:
            return
        on = bool(self.log_switch.value)
        self._log_switch_touched = time.monotonic()  # a status read before this is stale
        ok, message, _ = self.send(self.logger, "resume" if on else "pause",
                                   {"reason": "from the page"})  # fmt: skip
        self._log_switch_touched = time.monotonic()
        if not ok:
            self.log_switch.value = not on
        self._set_text(self.log_md, ("✔ logging " + ("resumed" if on else "paused")) if ok
                       else f"✘ logging not changed: {message}")  # fmt: skip

    # --- a manipulator ------------------------------------------------------------------------
    def _arm_panel(self, gui, arm: ArmView) -> dict:
        p: dict = {}
        robot = arm.robot
        with gui.add_folder(f"{arm.name} ({robot.name})"):
            p["status"] = gui.add_markdown("")
            with gui.add_folder("Gains", expand_by_default=True):
                p["controller_md"] = gui.add_markdown("")
                p["gains"] = {}
                p["gains_folder"] = gui.add_folder("values")
                p["apply"] = self._guard(gui.add_button("Apply gains"))
                p["apply"].on_click(lambda _, a=arm.name: self._apply_gains(a))
                p["gains_md"] = gui.add_markdown("")
            with gui.add_folder("Manual move", expand_by_default=True):
                q = self.page.measured_q(arm.name)
                p["sliders"] = []
                for i in range(robot.n):
                    lo, hi = _slider_range(robot, i)
                    unit = "rad" if robot.links[i].joint == "R" else "m"
                    value = float(np.clip(q[i], lo, hi)) if q is not None else (lo + hi) / 2
                    s = self._guard(
                        gui.add_slider(
                            f"q{i + 1} [{unit}]", min=lo, max=hi, step=0.001, initial_value=value
                        )
                    )
                    s.on_update(lambda e, a=arm.name, j=i: self._slider_moved(e, a, j))
                    p["sliders"].append(s)  # fmt: skip
                p["sync"] = gui.add_button("Sliders to the arm's pose")
                p["sync"].on_click(lambda _, a=arm.name: self._sync_sliders(a))
                p["move_md"] = gui.add_markdown("")
            with gui.add_folder("Teach pendant", expand_by_default=True):
                p["teach"] = self._guard(
                    gui.add_checkbox("gravity compensation", initial_value=False)
                )
                p["teach"].on_update(lambda e, a=arm.name: self._teach(e, a))
                p["record"] = self._guard(gui.add_button("Record pose"))
                p["record"].on_click(lambda _, a=arm.name: self._record(a))
                p["pose"] = gui.add_dropdown("pose", ("(none)",), initial_value="(none)")
                p["goto"] = self._guard(gui.add_button("Go to pose"))
                p["goto"].on_click(lambda _, a=arm.name: self._replay(a, selected=True))
                p["replay"] = self._guard(gui.add_button("Replay all poses"))
                p["replay"].on_click(lambda _, a=arm.name: self._replay(a, selected=False))
                p["delete"] = self._guard(gui.add_button("Delete pose"))
                p["delete"].on_click(lambda _, a=arm.name: self._delete(a))
                p["poses_md"] = gui.add_markdown("")
                p["teach_md"] = gui.add_markdown("")  # fmt: skip
        self._show_gains(arm.name, p)
        self._show_poses(arm.name, p)
        return p

    def _show_gains(self, name: str, p: dict | None = None) -> None:
        p = p or self.arm_panels[name]
        code, payload = self.page.conn.get(f"/gains?object={name}")
        if code != 200:
            self._set_text(p["controller_md"], f"gains unavailable: {payload.get('error')}")
            return
        table = payload.get("controller") or {}
        self._set_text(p["controller_md"], f"{payload.get('class', '')}: type "
                       f"`{table.get('type', '?')}`")  # fmt: skip
        keys = [k for k in table if k not in ("type", "model", "allow_unstable")]
        with p["gains_folder"]:
            for k in keys:
                if k in p["gains"]:
                    p["gains"][k].value = show_value(table[k])
                else:
                    box = self.client.gui.add_text(k, initial_value=show_value(table[k]))
                    self._guard(box).disabled = self.token is None
                    p["gains"][k] = box
        p["table"] = table

    def _apply_gains(self, name: str) -> None:
        p = self.arm_panels[name]
        table = p.get("table") or {}
        gains = {}
        for k, box in p["gains"].items():
            value = parse_value(box.value)
            if value is not None and value != table.get(k):
                gains[k] = value
        if not gains:
            self._set_text(p["gains_md"], "no gain changed")
            return
        ok, message, _ = self.send(name, "set_gains", {"gains": gains})
        shown = ", ".join(f"{k} = {show_value(v)}" for k, v in gains.items())
        if ok:
            self._set_text(p["gains_md"], f"✔ applied {shown} (swapped in at a sample boundary)")
        else:
            self._set_text(p["gains_md"], f"✘ {shown} refused: {message}")
        self._show_gains(name)

    def _slider_moved(self, event, name: str, joint: int) -> None:
        if event.client is None:  # set by the page itself (sync)
            return
        if self.token is None:  # read-only (viser leaves a disabled slider's number box open)
            self._set_text(self.arm_panels[name]["move_md"], "✘ read-only: no move without "
                           "the token")  # fmt: skip
            self._sync_sliders(name)
            return
        with self._move_lock:
            first = name not in self._move_due
            self._move_due[name] = time.monotonic() + 0.3
            self._moved.setdefault(name, set()).add(joint)
        if first:
            threading.Thread(target=self._move_when_released, args=(name,), daemon=True).start()

    def _move_when_released(self, name: str) -> None:
        """Wait until the sliders have rested 0.3 s, then hold and move: the joints whose
        sliders moved to the sliders' values, the others where the reference is."""
        while True:
            with self._move_lock:
                due = self._move_due[name]
                if time.monotonic() >= due:
                    del self._move_due[name]
                    moved = self._moved.pop(name, set())
                    break
            time.sleep(0.05)
        p = self.arm_panels[name]
        buf = self.page.arms[name].buffer
        base = buf.latest("q_ref")
        if base is None or not np.all(np.isfinite(base)):
            base = buf.latest("q")
        q = [float(s.value) if (i in moved or base is None) else float(base[i])
             for i, s in enumerate(p["sliders"])]  # fmt: skip
        self.send(name, "hold")
        ok, message, _ = self.send(name, "move_to", {"q": q})
        if ok:
            self._set_sliders(name, q)
        self._set_text(p["move_md"], f"✔ moving to {np.round(q, 3).tolist()}" if ok
                       else f"✘ move refused: {message}")  # fmt: skip

    def _sync_sliders(self, name: str) -> None:
        q = self.page.measured_q(name)
        if q is not None:
            self._set_sliders(name, q)

    def _set_sliders(self, name: str, q) -> None:
        for s, v in zip(self.arm_panels[name]["sliders"], q, strict=True):
            s.value = float(np.clip(v, s.min, s.max))

    # --- the teach pendant --------------------------------------------------------------------
    def _teach(self, event, name: str) -> None:
        if event.client is None:
            return
        arm = self.page.arms[name]
        p = self.arm_panels[name]
        on = bool(p["teach"].value)
        if "gravity_compensation" in arm.commands:
            ok, message, _ = self.send(name, "gravity_compensation", {"on": on})
        else:
            ok, message = False, f"{name} has no gravity_compensation command"
        text = ("gravity compensation on: the arm may be moved by hand" if on
                else "gravity compensation off: the controller is back")  # fmt: skip
        self._set_text(p["teach_md"], ("✔ " + text) if ok else f"✘ refused: {message}")
        if not ok:
            p["teach"].value = not on
        self._show_gains(name)

    def _record(self, name: str) -> None:
        q = self.page.measured_q(name)
        p = self.arm_panels[name]
        if q is None:
            self._set_text(p["teach_md"], "✘ no measurement yet")
            return
        self.page.arms[name].poses.append(np.array(q, dtype=float))
        for panel in self.page._each_panel():
            panel._show_poses(name)
        self._set_text(p["teach_md"], f"✔ recorded pose {len(self.page.arms[name].poses)}")

    def _pose_labels(self, name: str) -> list[str]:
        return [f"pose {i + 1}" for i in range(len(self.page.arms[name].poses))]

    def _show_poses(self, name: str, p: dict | None = None) -> None:
        p = p or self.arm_panels[name]
        poses = self.page.arms[name].poses
        labels = self._pose_labels(name)
        p["pose"].options = tuple(labels) or ("(none)",)
        if labels and p["pose"].value not in labels:
            p["pose"].value = labels[-1]
        lines = [
            f"{label}: {np.round(q, 3).tolist()}" for label, q in zip(labels, poses, strict=True)
        ]
        self._set_text(p["poses_md"], "  \n".join(lines) or "no pose recorded")  # fmt: skip

    def _delete(self, name: str) -> None:
        p = self.arm_panels[name]
        labels = self._pose_labels(name)
        if p["pose"].value in labels:
            del self.page.arms[name].poses[labels.index(p["pose"].value)]
            for panel in self.page._each_panel():
                panel._show_poses(name)

    def _replay(self, name: str, selected: bool) -> None:
        arm = self.page.arms[name]
        p = self.arm_panels[name]
        if p["teach"].value:
            self._set_text(p["teach_md"], "✘ leave gravity compensation before replaying")
            return
        labels = self._pose_labels(name)
        if selected:
            if p["pose"].value not in labels:
                self._set_text(p["teach_md"], "✘ no pose selected")
                return
            poses = [arm.poses[labels.index(p["pose"].value)]]
        else:
            poses = list(arm.poses)
        if not poses:
            self._set_text(p["teach_md"], "✘ no pose recorded")
            return
        for q in poses:
            ok, message, _ = self.send(name, "move_to", {"q": q.tolist()})
            if not ok:
                self._set_text(p["teach_md"], f"✘ replay refused: {message}")
                return
        self._set_text(p["teach_md"], f"✔ replaying {len(poses)} pose(s) through the "
                       "trajectory generator")  # fmt: skip
        self._set_sliders(name, poses[-1])

    # --- plots ------------------------------------------------------------------------------
    def _plot_panel(self, gui) -> None:
        arms = tuple(self.page.arms)
        with gui.add_folder("Plots"):
            self.plot_arm = gui.add_dropdown("arm", arms, initial_value=arms[0])
            self.plot_signal = gui.add_dropdown("signal", PLOT_SIGNALS, initial_value="error")
            self.plot_window = gui.add_number("window [s]", initial_value=10.0, min=0.5, step=0.5)
            self.plot_arm.on_update(lambda _: self._new_plot())
            self.plot_signal.on_update(lambda _: self._new_plot())
            self.plot_folder = gui.add_folder("chart")
            self.plot: SignalPlot | None = None
            self._plot_lock = threading.Lock()
            self._new_plot()

    def _new_plot(self) -> None:
        arm = self.page.arms[self.plot_arm.value]
        name = self.plot_signal.value
        with self._plot_lock:
            if self.plot is not None:
                self.plot.remove()
            with self.plot_folder:
                self.plot = SignalPlot(self.client.gui, name, arm.buffer.labels[name])
        self.show_plot()

    def show_plot(self) -> None:
        with self._plot_lock:
            if self.plot is None:
                return
            arm = self.page.arms[self.plot_arm.value]
            window = arm.buffer.window(self.plot.name, float(self.plot_window.value), 400)
            try:
                self.plot.show(window)
            except Exception:  # a browser gone mid-update
                pass

    # --- every object's commands ----------------------------------------------------------------
    def _objects_panel(self, gui) -> None:
        with gui.add_folder("Objects", expand_by_default=False):
            self.object_md = {}
            for name, obj in self.page.objects.items():
                with gui.add_folder(f"{name} ({obj['class']})", expand_by_default=False):
                    self.object_md[name] = gui.add_markdown("")
                    for cmd in obj["commands"]:
                        if cmd["name"] in SPECIAL:
                            continue
                        self._command_form(gui, name, cmd)

    def _command_form(self, gui, obj: str, cmd: dict) -> None:
        boxes = {}
        for arg, spec in cmd["arguments"].items():
            default = spec.get("default")
            boxes[arg] = gui.add_text(
                f"{cmd['name']}.{arg}",
                hint=spec.get("doc"),
                initial_value="" if default is None else show_value(default),
            )
            if cmd["moves"]:
                self._guard(boxes[arg])  # fmt: skip
        button = gui.add_button(cmd["name"], hint=cmd.get("doc"))
        if cmd["moves"]:
            self._guard(button)
        result = gui.add_markdown("")

        def run(_):
            args = {k: v for k, b in boxes.items() if (v := parse_value(b.value)) is not None}
            self.send(obj, cmd["name"], args, result_md=result)

        button.on_click(run)

    # --- status -------------------------------------------------------------------------------
    def show_status(self) -> None:
        page = self.page
        try:
            plat = page.status.get("platform", {})
            if not page.reachable:
                text = "**the platform cannot be reached** (it has ended, or the socket is down)"
            elif plat.get("fault"):
                f = plat["fault"]
                text = f"**FAULT** ({f.get('kind')}) in {f.get('source')}: {f.get('message')}"
            elif plat.get("done"):
                text = f"ended: {plat.get('shutdown') or 'shut down'}"
            else:
                text = "running" + (" (simulation)" if plat.get("simulation") else "")
            self._set_text(self.platform_md, f"platform: {text}")
            if self.logger:
                st = page.status["objects"].get(self.logger, {})
                extra = {k: st[k] for k in ("path", "rows_written", "rows_skipped", "rows_lost")
                         if k in st}  # fmt: skip
                note = "" if self.log_switch is not None else " (no on/off command)"
                on = st.get("logging", True)
                self._set_text(self.log_md, f"logging{note}: {st.get('state', '?')}"
                               f"{'' if on else ', **paused**'}; "
                               + ", ".join(f"{k} {v}" for k, v in extra.items()))  # fmt: skip
                fresh = time.monotonic() - getattr(self, "_log_switch_touched", -1e9) > 2.0
                if self.log_switch is not None and self.log_switch.value != on and fresh:
                    # another browser or client changed it (a status read within 2 s of this
                    # page's own switch may predate it: it would flip the switch back)
                    self.log_switch.value = on
            for name, arm in page.arms.items():
                self._set_text(self.arm_panels[name]["status"], _arm_status_text(arm.status))
                if name not in self._synced and page.measured_q(name) is not None:
                    self._sync_sliders(name)
                    self._synced.add(name)
            for name, md in self.object_md.items():
                st = page.status["objects"].get(name, {})
                err = st.get("error")
                self._set_text(md, f"state: {st.get('state', '?')}"
                               + (f"; error: {err['message']}" if err else ""))  # fmt: skip
            lines = [f"[{e.get('source')}] {e.get('kind')}: {e.get('message')}"
                     for e in page.events[-6:]]  # fmt: skip
            self._set_text(self.events_md, "**events**  \n" + "  \n".join(lines))
        except Exception:  # a browser gone mid-update: its panel is dropped on disconnect
            pass


def _arm_status_text(st: dict) -> str:
    if not st:
        return "no status yet"
    servo = st.get("servo") or {}
    dl = servo.get("deadline") or {}
    err = st.get("error")
    parts = [
        f"state **{st.get('state', '?')}**",
        f"mode {servo.get('mode', '?')}",
        f"backend {st.get('backend', '?')}",
        f"controller {servo.get('controller', '?')}",
    ]
    if dl:
        p99 = dl.get("p99")
        parts.append(f"cycles {dl.get('cycles', 0)}, late {dl.get('late', 0)}, missed "
                     f"{dl.get('missed', 0)}" + (f", p99 lateness {1e6 * p99:.0f} µs"
                                                 if p99 is not None else ""))  # fmt: skip
    if err:
        parts.append(f"**error** ({err.get('kind')}): {err.get('message')}")
    return "  \n".join(parts)


def attach_main(args, refused) -> int:
    """``armcontrol ui --attach HOST:PORT`` (see :mod:`.command`)."""
    import sys
    import tomllib

    from .command import serve_until_stopped
    from .replay import Scenery
    from .server import start_server, url_of

    address = args.attach
    if not address.startswith("http"):
        host, _, port = address.rpartition(":")
        if not host or not port.isdigit():
            raise refused(f"--attach must be HOST:PORT, got {address!r}")
        address = f"http://{host}:{port}"
    code, payload = Connection(address).get("/objects")  # before serving anything
    if code != 200:
        raise refused(payload.get("error", f"{address}/objects answered {code}"))
    scenery = {}
    if getattr(args, "config", None):
        try:
            with open(args.config, "rb") as fh:
                data = tomllib.load(fh)
        except (OSError, tomllib.TOMLDecodeError) as exc:
            raise refused(f"--config {args.config}: {exc}") from None
        for name, table in data.items():
            if isinstance(table, dict) and isinstance(table.get("safety"), dict):
                scenery[name] = Scenery.from_safety(table["safety"])
    try:
        server = start_server(args.host, args.port, allow_remote=args.allow_remote)
    except (ValueError, OSError) as exc:
        raise refused(str(exc)) from None
    try:
        try:
            page = LivePage(server, address, token=args.token, scenery=scenery,
                            rate=getattr(args, "rate", 30.0))  # fmt: skip
        except ConnectionError as exc:
            raise refused(str(exc)) from None
        print(f"attached to {address} ({', '.join(page.arms)}) at {url_of(server)}", flush=True)
        if args.token:
            print("note: --token given: every browser that opens the page may command the arm",
                  file=sys.stderr)  # fmt: skip
        serve_until_stopped(args.duration)
        page.close()
    finally:
        server.stop()
    return 0


__all__ = ["ClientPanel", "Connection", "LivePage", "SIGNALS", "attach_main", "parse_value"]
