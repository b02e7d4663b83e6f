"""Helpers of the page's tests: a result to replay, a command serving a page, reading the page.

(A module of its own, not the conftest, so the tests can import it by name.)
"""

from __future__ import annotations

import signal
import subprocess
import threading

import numpy as np


def synthetic_result(duration: float = 2.0, period: float = 1e-3, arm: str = "puma560"):
    """A Result of ``arm`` following sinusoids (no simulation: the page only shows it)."""
    from armcontrol.model.arms import get
    from armcontrol.model.arms.puma560 import nominal_configuration
    from armcontrol.sim.result import Result

    robot = get(arm)
    n = robot.n
    t = np.arange(0.0, duration + period / 2, period)
    centre = nominal_configuration() if arm == "puma560" else np.zeros(n)
    phase = np.arange(n)
    q_ref = centre + 0.5 * np.sin(2 * np.pi * t[:, None] / duration + phase)
    q = q_ref - 0.05 * np.exp(-3 * t)[:, None] * np.cos(phase + 1.0)
    qd = np.gradient(q, t, axis=0)
    torque = 10 * np.sin(3 * t[:, None] + phase)
    z = np.column_stack([np.cumsum(q_ref[:, 0] - q[:, 0]) * period, 0.1 * t])
    config = f'title = "synthetic"\n\n[robot]\narm = "{arm}"\n'
    return Result(
        t=t, state=np.hstack([q, qd]), q=q, qd=qd, q_measured=q, qd_measured=qd, q_ref=q_ref,
        qd_ref=np.gradient(q_ref, t, axis=0), qdd_ref=np.zeros_like(q), torque=torque,
        torque_commanded=torque, controller_state=z, state_names=["integral e1", "clock"],
        info={"status": "completed", "controller": "Synthetic", "config": config,
              "robot": arm, "title": f"synthetic {arm} run"},
    )  # fmt: skip


class Served:
    """A command serving a page in a child process: its URL, its output, stopped at teardown."""

    def __init__(self, argv: list[str], ready: str, timeout: float = 240.0, env=None):
        self.lines: list[str] = []
        self.proc = subprocess.Popen(
            argv, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env
        )
        self._url = threading.Event()
        self.url = None
        self._reader = threading.Thread(target=self._read, args=(ready,), daemon=True)
        self._reader.start()
        if not self._url.wait(timeout):
            self.stop()
            raise AssertionError(
                f"no {ready!r} line within {timeout} s; output:\n" + "\n".join(self.lines)
            )

    def _read(self, ready: str) -> None:
        for line in self.proc.stdout:
            self.lines.append(line.rstrip())
            if self.url is None and ready in line and "http://" in line:
                self.url = line[line.rindex("http://") :].split()[0]  # the last URL of the line
                self._url.set()

    def stop(self) -> int | None:
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(timeout=10)
        self._reader.join(timeout=5)
        return self.proc.returncode


# --- reading the page -------------------------------------------------------------------------
#: JS: the scene's WebGL canvas (the largest canvas), drawn into a small 2-D canvas, as a PNG
#: data URL (viser's canvas keeps its drawing buffer, so it can be read back).
SCENE_PIXELS_JS = """(size) => {
  const canvases = [...document.querySelectorAll('canvas')].filter(c => !c.closest('.u-wrap'));
  const c = canvases.sort((a, b) => b.width * b.height - a.width * a.height)[0];
  const small = document.createElement('canvas');
  small.width = size[0]; small.height = size[1];
  small.getContext('2d').drawImage(c, 0, 0, size[0], size[1]);
  return small.toDataURL('image/png');
}"""
#: JS: is the scene canvas a WebGL one?
WEBGL_JS = """() => {
  const canvases = [...document.querySelectorAll('canvas')].filter(c => !c.closest('.u-wrap'));
  const c = canvases.sort((a, b) => b.width * b.height - a.width * a.height)[0];
  if (!c) return null;
  const gl = c.getContext('webgl2') || c.getContext('webgl');
  return gl ? [c.width, c.height, gl.getParameter(gl.VERSION)] : null;
}"""
#: JS: the uPlot charts' canvases as data URLs (title → URL).
PLOTS_JS = """() => Object.fromEntries([...document.querySelectorAll('.uplot')].map(u => [
  (u.querySelector('.u-title') || {}).textContent || '',
  u.querySelector('canvas').toDataURL('image/png')]))"""


def data_url_pixels(url: str) -> np.ndarray:
    """The RGB pixels (h, w, 3) of a PNG data URL."""
    import base64
    import io

    from PIL import Image

    raw = base64.b64decode(url.split(",", 1)[1])
    return np.asarray(Image.open(io.BytesIO(raw)).convert("RGB")).astype(int)


def scene_pixels(page, size=(320, 200)) -> np.ndarray:
    return data_url_pixels(page.evaluate(SCENE_PIXELS_JS, list(size)))


def changed_pixels(a: np.ndarray, b: np.ndarray, threshold: int = 24) -> int:
    return int(np.count_nonzero(np.max(np.abs(a - b), axis=2) > threshold))


def poll(predicate, timeout: float, step: float = 0.25):
    """Call ``predicate`` until it returns a true value or ``timeout`` seconds pass; the last
    value (falsy on timeout)."""
    import time

    end = time.monotonic() + timeout
    value = predicate()
    while not value and time.monotonic() < end:
        time.sleep(step)
        value = predicate()
    return value


def open_page(browser, url: str, wait_for: str, timeout_ms: int = 180_000):
    """A 1024×700 page at ``url`` once ``wait_for`` (a text of the panel) is shown."""
    page = browser.new_page(viewport={"width": 1024, "height": 700}, device_scale_factor=1)
    page.set_default_timeout(timeout_ms)
    page.goto(url)
    page.get_by_text(wait_for).first.wait_for()
    return page


def scene_tree_nodes(page, *expand: str) -> set[str]:
    """Open the panel's scene tree, expand the nodes ``expand`` (in order) and return the
    names of every node it lists (the browser's own scene tree)."""
    toggle = page.locator(".tabler-icon-adjustments")
    if toggle.count() and toggle.first.is_visible():  # the panel shows the GUI: switch
        toggle.first.click()
        page.locator(".tabler-icon-arrow-back").first.wait_for()
    page.get_by_text("Scene tree").wait_for()
    for name in expand:
        row = page.locator(f'[data-scene-node="{name}"]')
        row.wait_for()
        row.click()
    return set(page.eval_on_selector_all(
        "[data-scene-node]", "rows => rows.map(r => r.getAttribute('data-scene-node'))"
    ))  # fmt: skip


def close_scene_tree(page) -> None:
    """Back from the scene tree to the panel's GUI."""
    page.locator(".tabler-icon-arrow-back").first.click()
    page.locator(".tabler-icon-adjustments").first.wait_for()


def field(page, label: str):
    """The input of the panel row labelled ``label`` (viser's text, number and slider rows;
    their labels are not bound to the inputs, so get_by_label cannot find them)."""
    return page.locator(
        f"xpath=//label[normalize-space()='{label}']/ancestor::div[.//input][1]"
        "//input[not(@type='hidden')]"
    ).first
