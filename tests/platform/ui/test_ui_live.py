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
