"""The replay page's model, without a browser: which arm, which signals, the arm at time t."""

from __future__ import annotations

import time

import numpy as np
import pytest

from armcontrol.model.urdf import shipped_path
from armcontrol.platform.ui.replay import ReplayPage, Scenery, result_signals, robot_of_result


def _wait(predicate, timeout=60.0, step=0.05):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if predicate():
            return True
        time.sleep(step)
    return predicate()


def test_the_arm_comes_from_the_recorded_job_or_the_arm_option(make_result):
    result = make_result(0.1)
    robot, urdf = robot_of_result(result)
    assert robot.name == "puma560" and urdf is None
    path = shipped_path("two_link")
    result.info["config"] = f'[robot]\nurdf = "{path}"\ngravity = [0.0, -9.8, 0.0]\n'
    robot, urdf = robot_of_result(result)
    assert urdf == str(path) and robot.n == 2 and np.allclose(robot.gravity, [0, -9.8, 0])
    robot, urdf = robot_of_result(result, "stanford")
    assert robot.name.lower().startswith("stanford") and urdf is None
    del result.info["config"]
    result.info.pop("robot")
    with pytest.raises(ValueError, match="--arm"):
        robot_of_result(result)


def test_signals_of_a_result_include_the_error_and_the_controller_state(make_result):
    result = make_result(0.1)
    signals = result_signals(result)
    assert {"error", "q", "q_ref", "qd", "torque", "state"} <= set(signals)
    values, labels = signals["error"]
    assert np.array_equal(values, result.q_ref - result.q) and len(labels) == 6
    assert signals["state"][1] == ["integral e1", "clock"]
    assert "torque_commanded" not in signals  # identical to the applied torque here


def test_scenery_from_a_safety_table():
    s = Scenery.from_safety(
        {"workspace": {"min": [-1, -1, 0], "max": [1, 1, 2]},
         "walls": [{"normal": [1, 0, 0], "offset": 0.5}]}
    )  # fmt: skip
    assert np.array_equal(s.box_min, [-1, -1, 0]) and s.walls.tolist() == [[1, 0, 0, 0.5]]
    assert Scenery.from_safety(None).box_min is None


@pytest.mark.slow
def test_replay_shows_the_sample_at_the_replay_time_and_plays_to_the_end(viser_server, make_result):
    result = make_result(1.0, period=1e-2)
    robot, _ = robot_of_result(result)
    scenery = Scenery(np.array([-1.0, -1, 0]), np.array([1.0, 1, 1.5]), np.array([[1, 0, 0, 0.5]]))
    page = ReplayPage(viser_server, result, robot, scenery=scenery)
    try:
        assert page.arm.node_names[0] == "/arms/puma560/link1"
        assert len(page.arm.node_names) == 6 and page.reference.root == "/arms/puma560_reference"
        page.seek(0.503)
        assert _wait(lambda: page.index == 50)
        assert np.array_equal(page.arm.q, result.q[50])
        assert np.array_equal(page.reference.q, result.q_ref[50])
        assert page.readout.content == "t = 0.500 s of 1.000 s"
        page.speed.value = "5"
        page.toggle()
        assert page.playing
        assert _wait(lambda: not page.playing)  # 0.5 s of run at 5×: stops at the end
        assert page.index == len(result) - 1 and np.array_equal(page.arm.q, result.q[-1])
        assert page.play_button.label == "Play"
        assert page.plot.points > 1  # the plot holds the run up to the end
        page.choice.value = "state"
        assert page.plot.name == "state" and page.plot.labels == ["integral e1", "clock"]
    finally:
        page.close()


def test_a_result_of_another_arm_is_refused(viser_server, make_result):
    from armcontrol.model.arms import get

    with pytest.raises(ValueError, match="6 joints"):
        ReplayPage(viser_server, make_result(0.1), get("two_link"))
