"""Replaying a finished simulation result in the page: the arm in 3-D and its plots.

``armcontrol ui RESULT.h5`` opens a :class:`~armcontrol.sim.result.Result` file: the arm follows
the measured q(t) (the reference arm, translucent, follows q_d(t)), the tool paths of both are
drawn, and a plot shows any of the result's signals from the start up to the replay time. Play,
pause, a time slider and the speed are in the panel; playback starts when the first browser
connects.
"""

from __future__ import annotations

import threading
import time
import tomllib
from dataclasses import dataclass, field

import numpy as np

from ...sim.result import Result
from .geometry import arm_geometry
from .plots import SignalPlot
from .scene import ArmScene, draw_path, draw_walls, draw_workspace
from .signals import Window, decimate

SPEEDS = ("0.1", "0.25", "0.5", "1", "2", "5")


@dataclass
class Scenery:
    """What is drawn beside the arms: the workspace box (min, max corners) and walls (k,4)."""

    box_min: np.ndarray | None = None
    box_max: np.ndarray | None = None
    walls: np.ndarray = field(default_factory=lambda: np.zeros((0, 4)))

    @classmethod
    def from_safety(cls, table: dict | None) -> Scenery:
        """From a platform ``safety`` table (``workspace = {min, max}``, ``walls = [{normal,
        offset}]``)."""
        table = table or {}
        box = table.get("workspace") or {}
        walls = [list(w["normal"]) + [float(w.get("offset", 0.0))]
                 for w in table.get("walls") or []]  # fmt: skip
        return cls(
            np.asarray(box["min"], dtype=float) if "min" in box else None,
            np.asarray(box["max"], dtype=float) if "max" in box else None,
            np.array(walls, dtype=float).reshape(-1, 4),
        )

    def draw(self, server, reach: float, prefix: str = "/safety") -> None:
        """Draw them under the scene-tree node ``prefix``."""
        centre = np.zeros(3)
        size = 2.0 * reach
        if self.box_min is not None and self.box_max is not None:
            draw_workspace(server, self.box_min, self.box_max, name=f"{prefix}/workspace")
            centre = (self.box_min + self.box_max) / 2
            size = 1.5 * float(np.max(self.box_max - self.box_min))
        if self.walls.shape[0]:
            draw_walls(server, self.walls, size, centre, name=f"{prefix}/walls")


def result_signals(result: Result) -> dict[str, tuple[np.ndarray, list[str]]]:
    """name → (values (N+1, m), channel labels) of the signals a result holds."""
    n = result.q.shape[1]
    joints = [f"joint {i + 1}" for i in range(n)]
    out = {
        "error": (result.error, joints),
        "q": (result.q, joints),
        "q_ref": (result.q_ref, joints),
        "qd": (result.qd, joints),
        "torque": (result.torque, joints),
    }
    if np.any(result.torque_commanded != result.torque):
        out["torque_commanded"] = (result.torque_commanded, joints)
    p = result.controller_state.shape[1] if result.controller_state.ndim == 2 else 0
    if p:
        names = list(result.state_names) or [f"z[{i + 1}]" for i in range(p)]
        out["state"] = (result.controller_state, names[:p])
    return out


def robot_of_result(result: Result, arm: str | None = None):
    """(robot, URDF path or None) of a result: ``arm`` (a named arm or a .urdf file) when
    given, else the ``[robot]`` section of the job configuration the result records, else its
    robot's name."""
    from ...model.arms import ARMS, get
    from ...model.urdf import load_urdf

    if arm is not None:
        if arm.endswith(".urdf"):
            return load_urdf(arm), arm
        return get(arm), None
    config = result.info.get("config")
    if config:
        section = tomllib.loads(config).get("robot", {})
        if "urdf" in section:
            kwargs = {k: section[k] for k in ("base_link", "tip_link", "gravity") if k in section}
            return load_urdf(section["urdf"], **kwargs), section["urdf"]
        if "arm" in section:
            return get(section["arm"], **section.get("options", {})), None
    name = result.info.get("robot")
    if name in ARMS:
        return get(name), None
    raise ValueError(
        "the result does not say which arm it ran (no job configuration in it): name one with "
        "--arm (a named arm, or a .urdf file)"
    )


def replay_of_log(path, arm: str | None = None):
    """(result, robot, scenery, arm object name) of a platform log (MCAP): the servo rows of
    manipulator ``arm`` (default the first) as a Result (:func:`armcontrol.platform.log.
    log_result`), its arm and its workspace box and walls from the configuration the log
    records."""
    from ...model.arms import get
    from ..log import log_result, read_log
    from ..manipulator import Manipulator  # noqa: F401  (registers the manipulator classes)
    from ..objects import CLASSES

    data = read_log(path)
    if not data.arms:
        raise ValueError(f"{path} holds no servo channel (not a platform log?)")
    name = arm or data.arms[0]
    if name not in data.arms:
        raise ValueError(f"{path} has no manipulator {name!r}; manipulators: {data.arms}")
    configs = data.topics.get("/config") or [{}]
    table = configs[-1].get(name, {}) if isinstance(configs[-1], dict) else {}
    cls = CLASSES.get(table.get("class", ""))
    arm_name = table.get("arm") or getattr(cls, "ARM", None)
    if arm_name is None:
        raise ValueError(f"the log does not say which arm {name!r} is: no configuration in it")
    robot = get(arm_name, **table.get("arm_options", {}))
    result = log_result(data, name)
    result.info.setdefault("title", f"{name} ({arm_name}), platform log {path}")
    result.info.setdefault("status", "complete log" if data.complete else
                           f"log cut short: {data.problem}")  # fmt: skip
    return result, robot, Scenery.from_safety(table.get("safety")), name


class ReplayPage:
    """A result replayed in a viser server (see the module docstring).

    Parameters
    ----------
    server : viser.ViserServer
    result : Result
    robot : Robot
        The arm the result ran (n joints = the result's).
    urdf : path, optional
        Its URDF, to draw its meshes.
    scenery : Scenery, optional
    rate : float
        Scene updates per second while playing (plots: at most 10 per second).
    """

    def __init__(self, server, result: Result, robot, *, urdf=None, scenery: Scenery | None = None,
                 title: str | None = None, rate: float = 30.0):  # fmt: skip
        if result.q.shape[1] != robot.n:
            raise ValueError(
                f"the result has {result.q.shape[1]} joints, the arm {robot.name} has {robot.n}"
            )
        if len(result) < 2:
            raise ValueError("the result holds fewer than two samples: nothing to replay")
        self.server = server
        self.result = result
        self.t = np.asarray(result.t, dtype=float)
        self.signals = result_signals(result)
        self.rate = float(rate)
        geometry = arm_geometry(robot, urdf)
        self.geometry = geometry
        self.notes = list(geometry.notes)
        self.arm = ArmScene(server, geometry, name=robot.name, q=result.q[0])
        self.reference = ArmScene(
            server,
            geometry,
            name=f"{robot.name}_reference",
            opacity=0.25,
            colour=(90, 150, 255),
            q=result.q_ref[0],
        )
        self._paths(robot)
        (scenery or Scenery()).draw(server, geometry.reach)
        server.scene.add_grid("/ground", width=2.5 * geometry.reach, height=2.5 * geometry.reach,
                              cell_size=0.25, section_size=1.0)  # fmt: skip
        self._camera()

        self._lock = threading.Lock()
        self.time = float(self.t[0])
        self.playing = False
        self.started = False
        self.index = 0
        self.frames_shown = 0
        self._stop = threading.Event()
        self._build_gui(title or result.info.get("title") or robot.name)
        self._show(0, plots=True)
        server.on_client_connect(self._on_connect)
        self._thread = threading.Thread(target=self._run, name="armcontrol-replay", daemon=True)
        self._thread.start()

    # --- scene ----------------------------------------------------------------------------
    def _paths(self, robot) -> None:
        from ...model.kinematics import fkine_path

        stride = max(1, len(self.result) // 2000)
        q = self.result.q[::stride]
        qr = self.result.q_ref[::stride]
        ok = np.all(np.isfinite(q), axis=1)
        thickness = 0.003 * self.geometry.reach
        if ok.any():
            draw_path(self.server, fkine_path(robot, q[ok])[:, :3, 3], "/paths/tool",
                      colour=(222, 120, 40), thickness=thickness)  # fmt: skip
        ok = np.all(np.isfinite(qr), axis=1)
        if ok.any():
            draw_path(self.server, fkine_path(robot, qr[ok])[:, :3, 3], "/paths/reference",
                      colour=(90, 150, 255), thickness=thickness)  # fmt: skip

    def _camera(self) -> None:
        r = self.geometry.reach
        J = self.geometry.frames(self.result.q[0])
        centre = np.mean(J[:, :3, 3], axis=0)
        cam = self.server.initial_camera
        cam.look_at = centre
        cam.position = centre + np.array([1.1, -1.1, 0.7]) * r
        cam.up = (0.0, 0.0, 1.0)

    # --- panel ----------------------------------------------------------------------------
    def _build_gui(self, title: str) -> None:
        gui = self.server.gui
        info = self.result.info
        status = info.get("status", "")
        lines = [f"**{title}**", f"{self.arm.geometry.robot.name}, {self.robot_n} joints"]
        if info.get("controller"):
            lines.append(f"controller {info['controller']}")
        if status:
            lines.append(f"status: {status}")
        for note in self.notes:
            lines.append(f"note: {note}")
        gui.add_markdown("  \n".join(lines))
        with gui.add_folder("Replay"):
            self.play_button = gui.add_button("Play")
            self.play_button.on_click(lambda _: self.toggle())
            self.rewind_button = gui.add_button("To start")
            self.rewind_button.on_click(lambda _: self.seek(float(self.t[0])))
            t0, t1 = float(self.t[0]), float(self.t[-1])
            step = float(np.min(np.diff(self.t))) if len(self.t) > 1 else 1e-3
            self.slider = gui.add_slider("time [s]", min=t0, max=t1, step=max(step, 1e-6),
                                         initial_value=t0)  # fmt: skip
            self.slider.on_update(self._on_slider)
            self.speed = gui.add_dropdown("speed", SPEEDS, initial_value="1")
            self.loop = gui.add_checkbox("loop", initial_value=False)
            self.show_arm = gui.add_checkbox("show arm", initial_value=True)
            self.show_arm.on_update(lambda _: self.arm.set_visible(self.show_arm.value))
            self.show_reference = gui.add_checkbox("show reference arm", initial_value=True)
            self.show_reference.on_update(
                lambda _: self.reference.set_visible(self.show_reference.value)
            )
            self.readout = gui.add_markdown(self._time_text(t0))
        with gui.add_folder("Plot"):
            names = tuple(self.signals)
            self.choice = gui.add_dropdown("signal", names, initial_value=names[0])
            self.choice.on_update(lambda _: self._replot())
            self.window_s = gui.add_number("window [s] (0: from the start)", initial_value=0.0,
                                           min=0.0, step=0.1)  # fmt: skip
            self.window_s.on_update(lambda _: self._refresh())
            self.plot_folder = gui.add_folder("chart")
            self.plot: SignalPlot | None = None
            self._replot()

    def _time_text(self, t: float) -> str:
        return f"t = {t:.3f} s of {self.t[-1]:.3f} s"

    @property
    def robot_n(self) -> int:
        return self.arm.geometry.robot.n

    def _replot(self) -> None:
        name = self.choice.value
        with self._lock:
            if self.plot is not None:
                self.plot.remove()
            with self.plot_folder:
                self.plot = SignalPlot(self.server.gui, name, self.signals[name][1])
            self._show(self.index, plots=True, force=True)

    def _refresh(self) -> None:
        with self._lock:
            self._show(self.index, plots=True)

    # --- playback -------------------------------------------------------------------------
    def toggle(self) -> None:
        with self._lock:
            if not self.playing and self.time >= self.t[-1]:
                self.time = float(self.t[0])
            self.playing = not self.playing
            self.started = True
        self.play_button.label = "Pause" if self.playing else "Play"

    def seek(self, t: float) -> None:
        with self._lock:
            self.time = float(np.clip(t, self.t[0], self.t[-1]))

    def _on_slider(self, event) -> None:
        if event.client is not None:  # a person moved it (the replay thread sets it too)
            self.seek(self.slider.value)

    def _on_connect(self, client) -> None:
        if not self.started:
            self.toggle()

    def _index(self, t: float) -> int:
        return int(np.clip(np.searchsorted(self.t, t, side="right") - 1, 0, len(self.t) - 1))

    def _show(self, k: int, *, plots: bool, force: bool = False) -> None:
        r = self.result
        if force or k != self.index or self.frames_shown == 0:
            self.arm.set_q(r.q[k])
            self.reference.set_q(r.q_ref[k])
            self.frames_shown += 1
        self.index = k
        if plots and self.plot is not None:
            values, labels = self.signals[self.plot.name]
            t, y = self.t[: k + 1], values[: k + 1]
            seconds = float(self.window_s.value)
            if seconds > 0:
                keep = t >= t[-1] - seconds
                t, y = t[keep], y[keep]
            t, y = decimate(t, y, 600)
            self.plot.show(Window(t, y, labels))

    def _run(self) -> None:
        last = time.monotonic()
        last_plot = 0.0
        shown_plot = -1
        shown_time = -1
        while not self._stop.wait(1.0 / self.rate):
            now = time.monotonic()
            dt, last = now - last, now
            with self._lock:
                finished = False
                if self.playing:
                    self.time += dt * float(self.speed.value)
                    if self.time >= self.t[-1]:
                        if self.loop.value:
                            self.time = float(self.t[0])
                        else:
                            self.time = float(self.t[-1])
                            finished = True
                t = self.time
                k = self._index(t)
                plot_due = (now - last_plot >= 0.1 or finished) and k != shown_plot
                try:
                    self._show(k, plots=plot_due)
                except Exception:  # a client gone mid-update: the next frame retries
                    continue
                if plot_due:
                    last_plot, shown_plot = now, k
                if finished:  # only once the last sample is shown: a reader sees it at once
                    self.playing = False
                    self.play_button.label = "Play"
            if k != shown_time:
                self.slider.value = float(self.t[k])
                self.readout.content = self._time_text(float(self.t[k]))
                shown_time = k

    def close(self) -> None:
        self._stop.set()
        self._thread.join(timeout=2.0)
