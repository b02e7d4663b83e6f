"""`armcontrol ui RESULT.h5` in headless Chromium: the scene renders the arm, a plot updates.

The command runs as a child process (the user's command line), the page is opened by the
Debian ``chromium`` through Playwright, and a screenshot is written to the test's tmp dir.
"""

from __future__ import annotations

import re
import time

import pytest
from uitools import (
    PLOTS_JS,
    WEBGL_JS,
    changed_pixels,
    close_scene_tree,
    open_page,
    poll,
    scene_pixels,
    scene_tree_nodes,
)

pytestmark = pytest.mark.slow

ERROR_PLOT = "tracking error e = q_d − q [rad]"


def _button(page, label: str):
    return page.get_by_role("button", name=label, exact=True)


def _pause(page) -> None:
    """Stop the playback (it started when the page connected), whatever its state."""
    state = poll(lambda: "Pause" if _button(page, "Pause").count() else (
        "Play" if _button(page, "Play").count() else None), 60)  # fmt: skip
    if state == "Pause":
        _button(page, "Pause").click()
    _button(page, "Play").wait_for()


def test_replay_page_renders_the_arm_and_its_plot_follows_the_replay(
    browser, serve, make_result, tmp_path
):
    path = tmp_path / "result.h5"
    make_result(3.0, period=1e-2).save(path)
    served = serve(
        ["ui", str(path), "--port", "0", "--speed", "0.5", "--workspace=-0.8,-0.8,0,0.8,0.8,1.4",
         "--wall=1,0,0,0.6", "--for", "550"],
        ready="replaying",
    )  # fmt: skip
    t0 = time.monotonic()
    say = lambda what: print(f"{time.monotonic() - t0:6.1f} s  {what}", flush=True)
    page = open_page(browser, served.url, "Replay")
    say("page open")

    # the scene is a WebGL canvas, and the browser's scene tree holds the arm's joint frames,
    # its reference arm, the workspace and the wall
    assert page.evaluate(WEBGL_JS) is not None
    nodes = scene_tree_nodes(page, "/arms", "/arms/puma560", "/safety")
    frames = {f"/arms/puma560/link{i}" for i in range(1, 7)}
    assert frames <= nodes, sorted(nodes)
    assert {"/arms/puma560_reference", "/safety/workspace", "/safety/walls"} <= nodes
    say("scene tree read")
    close_scene_tree(page)
    _button(page, "To start").wait_for()

    # the arm is drawn: hiding both arms changes the rendered pixels, showing them restores
    _pause(page)
    _button(page, "To start").click()
    page.get_by_text("t = 0.000 s of 3.000 s").wait_for()
    say("paused at 0")
    shown = scene_pixels(page)
    page.get_by_label("show arm").uncheck()
    page.get_by_label("show reference arm").uncheck()
    hidden = poll(lambda: changed_pixels(shown, scene_pixels(page)) > 150, 120)
    assert hidden, "hiding the arms did not change the rendered scene"
    page.get_by_label("show arm").check()
    page.get_by_label("show reference arm").check()
    back = poll(lambda: changed_pixels(shown, scene_pixels(page)) < 40, 120)
    assert back, "showing the arms again did not restore the scene"

    say("render checked")
    # the plot follows the replay: unchanged while paused at t = 0, redrawn once it plays
    before = poll(lambda: page.evaluate(PLOTS_JS).get(ERROR_PLOT), 60)
    assert before, page.evaluate(PLOTS_JS).keys()
    assert poll(lambda: page.evaluate(PLOTS_JS)[ERROR_PLOT] == before, 5)
    _button(page, "Play").click()
    assert poll(lambda: page.evaluate(PLOTS_JS)[ERROR_PLOT] != before, 120), "plot not redrawn"
    page.get_by_text(re.compile(r"^t = (?!0\.000)\d+\.\d{3} s of 3\.000 s$")).wait_for()

    say("plot checked")
    shot = tmp_path / "replay.png"
    page.screenshot(path=str(shot), timeout=240_000)
    print(f"screenshot: {shot}")
    say("screenshot")
    assert shot.stat().st_size > 10_000
    assert served.stop() == 0, "\n".join(served.lines)
