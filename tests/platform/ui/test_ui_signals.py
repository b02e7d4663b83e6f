"""The buffer the plots read: a ring of the newest samples, decimated windows."""

from __future__ import annotations

import threading

import numpy as np

from armcontrol.platform.ui.signals import SignalBuffer, decimate


def test_decimate_keeps_the_newest_sample_and_at_most_max_points():
    t = np.arange(1001.0)
    y = np.column_stack([t, -t])
    td, yd = decimate(t, y, 100)
    assert td.shape[0] <= 100 and td[-1] == 1000.0 and yd[-1, 1] == -1000.0
    assert np.all(np.diff(td) > 0)
    same_t, same_y = decimate(t[:50], y[:50], 100)
    assert same_t.shape[0] == 50 and np.array_equal(same_y, y[:50])


def test_ring_keeps_the_newest_capacity_samples_in_order():
    buf = SignalBuffer({"q": 2, "lateness": 1}, capacity=100)
    for block in range(7):
        t = np.arange(block * 40, (block + 1) * 40, dtype=float)
        buf.append(t, {"q": np.column_stack([t, 2 * t])})  # no lateness: NaN
    w = buf.window("q", max_points=1000)
    assert w.t.shape[0] == 100
    assert np.array_equal(w.t, np.arange(180.0, 280.0))
    assert np.array_equal(w.values[:, 1], 2 * w.t)
    assert np.all(np.isnan(buf.window("lateness").values))
    assert np.array_equal(buf.latest("q"), [279.0, 558.0])
    last5 = buf.window("q", seconds=4.0)
    assert np.array_equal(last5.t, [275.0, 276.0, 277.0, 278.0, 279.0])
    assert w.labels == ["q[1]", "q[2]"]


def test_a_block_larger_than_the_ring_keeps_its_newest_part():
    buf = SignalBuffer({"e": 1}, capacity=10)
    t = np.arange(25.0)
    buf.append(t, {"e": t[:, None]})
    w = buf.window("e")
    assert np.array_equal(w.t, np.arange(15.0, 25.0)) and buf.count == 10


def test_reader_never_sees_a_torn_window_while_a_writer_appends():
    """Every window is a consistent copy: each sample's value equals its time (the writer
    writes t and the value together), whatever the interleaving."""
    buf = SignalBuffer({"v": 1}, capacity=500)
    done = threading.Event()

    def write():
        k = 0
        while not done.is_set() and k < 200_000:
            t = np.arange(k, k + 37, dtype=float)
            buf.append(t, {"v": t[:, None]})
            k += 37

    writer = threading.Thread(target=write)
    writer.start()
    try:
        for _ in range(300):
            w = buf.window("v", max_points=10_000)
            assert np.array_equal(w.t, w.values[:, 0])
            if w.t.size > 1:
                assert np.all(np.diff(w.t) == 1.0)
    finally:
        done.set()
        writer.join(timeout=10)
    assert not writer.is_alive()
