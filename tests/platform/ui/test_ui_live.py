"""The live page's pieces that need no platform: values typed in the page, an unreachable
socket, the slider ranges, the status line."""

from __future__ import annotations

import socket

import numpy as np

from armcontrol.model.arms import get
from armcontrol.platform.ui.live import (
    Connection,
    _arm_status_text,
    _slider_range,
    parse_value,
    show_value,
)


def test_typed_values_are_json_or_text_and_shown_back_alike():
    assert parse_value(" 60 ") == 60 and parse_value("[1, 2.5]") == [1, 2.5]
    assert parse_value("[[1, 0], [0, 1]]") == [[1, 0], [0, 1]]
    assert parse_value("") is None and parse_value("fast") == "fast"
    for v in (60, 2.5, [1, 2], "fast"):
        assert parse_value(show_value(v)) == v


def test_an_unreachable_socket_answers_status_0_with_the_reason():
    with socket.socket() as s:  # a port nobody listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    code, payload = Connection(f"http://127.0.0.1:{port}", timeout=2.0).get("/status")
    assert code == 0 and "cannot be reached" in payload["error"]


def test_slider_ranges_are_the_joint_limits_or_a_turn():
    puma = get("puma560")
    assert np.allclose(_slider_range(puma, 0), puma.qlim[0])
    stanford = get("stanford")
    for i, link in enumerate(stanford.links):
        lo, hi = _slider_range(stanford, i)
        assert np.isfinite(lo) and np.isfinite(hi) and lo < hi
        if not np.isfinite(link.qlim[0]):
            assert (lo, hi) == ((-np.pi, np.pi) if link.joint == "R" else (-1.0, 1.0))


def test_status_text_names_state_mode_lateness_and_the_error():
    text = _arm_status_text({
        "state": "running", "backend": "remote",
        "servo": {"mode": "hold", "controller": "PD",
                  "deadline": {"cycles": 10, "late": 2, "missed": 1, "p99": 1.5e-4}},
        "error": {"kind": "torque", "message": "τ_2 over its limit"},
    })  # fmt: skip
    for part in ("running", "hold", "remote", "PD", "cycles 10", "missed 1", "150 µs",
                 "τ_2 over its limit"):  # fmt: skip
        assert part in text
    assert _arm_status_text({}) == "no status yet"


def test_streamed_rows_reach_the_buffer_once_across_a_reconnect():
    from types import SimpleNamespace

    from armcontrol.platform import signal_rows
    from armcontrol.platform.loop import LogRing
    from armcontrol.platform.ui.live import STREAM_FIELDS, ArmView, LivePage, _labels, _widths
    from armcontrol.platform.ui.signals import SignalBuffer

    robot = get("two_link")
    ring = LogRing(256, 2, 4)
    ring.data[:100] = np.random.default_rng(0).normal(size=(100, ring.data.shape[1]))
    ring.data[:100, 0] = np.arange(100) * 1e-3  # t = k·T
    ring.count = 100
    cols, fields = signal_rows.select(ring.fields, list(STREAM_FIELDS))

    def payload(since, end, stride=5):
        first, rows = ring.read(since, end - since)
        block = signal_rows.take(rows, first, cols, stride)
        return {"fields": fields, "first": first, "next": first + rows.shape[0],
                "stride": stride, **signal_rows.encode(block, "b64")}  # fmt: skip

    arm = ArmView("arm", robot, None, None, SignalBuffer(_widths(2), 100, _labels(robot)), set())
    page = SimpleNamespace(rows_read=0)
    LivePage._take_rows(page, arm, payload(0, 60))
    LivePage._take_rows(page, arm, payload(40, 100))  # a reconnect that overlaps: 40…59 again
    t = arm.buffer.window("q", None, 1000).t
    assert np.allclose(t, np.arange(0, 100, 5) * 1e-3)  # every 5th row, each once
    assert np.allclose(arm.buffer.latest("q"), ring.data[95, 10:12])
