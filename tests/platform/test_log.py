"""The MCAP log: every cycle, readable by the mcap package, and readable when cut short."""

from __future__ import annotations

import shutil

import numpy as np
import pytest
from core_helpers import two_link, with_log

from armcontrol.platform.config import build_platform
from armcontrol.platform.log import SERVO_SCHEMA, log_result, plot, read_log, summary


@pytest.fixture(scope="module")
def logged(tmp_path_factory):
    path = tmp_path_factory.mktemp("log") / "run.mcap"
    plat = build_platform(with_log(two_link(), path))
    arm = plat.manager.get("arm")
    with plat:
        arm.move_to([0.9, -0.5], duration=0.6)
        assert arm.wait(30.0)
    first, rows = arm.loop.log.read(0)
    return path, arm, rows


@pytest.mark.slow
def test_every_cycle_is_in_the_log(logged):
    path, arm, rows = logged
    data = read_log(path)
    assert data.complete and data.problem is None
    s = data.servo("arm")
    assert s["t"].size == rows.shape[0] == arm.loop.log.count
    for name in ("q", "qd", "q_ref", "torque"):
        assert np.array_equal(s[name], arm.loop.log.field(rows, name))
    assert np.array_equal(s["lateness"], arm.loop.log.field(rows, "lateness"))
    assert set(SERVO_SCHEMA["properties"]) <= set(data.topics["/arm/servo"][0])
    kinds = [e["kind"] for e in data.events]
    assert "platform.start" in kinds and "stop" in kinds
    assert data.topics["/config"][0]["arm"]["class"] == "TwoLink"
    assert data.topics["/status"], "no status messages"
    res = log_result(data, "arm")
    assert res.q.shape == (rows.shape[0], 2)


def test_the_mcap_package_reads_it(logged):
    from mcap.reader import make_reader

    path, arm, rows = logged
    with open(path, "rb") as f:
        reader = make_reader(f)
        topics = {ch.topic for ch in reader.get_summary().channels.values()}
        count = sum(1 for _ in reader.iter_messages(topics=["/arm/servo"]))
    assert {"/arm/servo", "/events", "/status", "/config"} <= topics
    assert count == rows.shape[0]


def test_a_log_cut_short_is_read_up_to_its_last_whole_chunk(logged, tmp_path):
    """A file cut at any point (a writer killed mid-write) is read up to its last whole
    chunk: a prefix of the messages, in order."""
    path, arm, rows = logged
    data = path.read_bytes()
    full = read_log(path)
    n_full = len(full.topics["/arm/servo"])
    seen = []
    for frac in (0.9, 0.6, 0.35):
        cut = tmp_path / f"cut{frac}.mcap"
        cut.write_bytes(data[: int(len(data) * frac)])
        part = read_log(cut)
        assert not part.complete and part.problem
        msgs = part.topics.get("/arm/servo", [])
        assert 0 < len(msgs) <= n_full
        assert msgs == full.topics["/arm/servo"][: len(msgs)]  # a prefix, in order
        seen.append(len(msgs))
    assert seen == sorted(seen, reverse=True)


@pytest.mark.slow
def test_summary_and_plot(logged, tmp_path):
    path, arm, rows = logged
    text = summary(path)
    assert "complete" in text and f"{rows.shape[0]} cycles" in text and "lateness" in text
    copy = tmp_path / "copy.mcap"
    shutil.copy(path, copy)
    png = plot(copy)
    assert png.exists() and png.stat().st_size > 10_000


@pytest.mark.slow
def test_a_file_that_is_not_mcap_is_refused_by_the_command_line(tmp_path):
    """Garbage or an empty file is not "an interrupted log": exit 2 naming the file."""
    import subprocess
    import sys

    for name, content in (("garbage.mcap", b"not a log at all"), ("empty.mcap", b"")):
        path = tmp_path / name
        path.write_bytes(content)
        out = subprocess.run(
            [sys.executable, "-m", "armcontrol", "log", "summary", str(path)],
            capture_output=True, text=True, timeout=120,
        )  # fmt: skip
        assert out.returncode == 2, out
        assert str(path) in out.stderr and "not an MCAP log" in out.stderr
        assert "Traceback" not in out.stderr
