"""The control socket's servo rows: only the fields asked for, every stride-th row, JSON or
base64 bytes (the same numbers), incremental reads, and the stream of server-sent events
(every row once, in order, no gap)."""

from __future__ import annotations

import threading
import urllib.error

import numpy as np
import pytest
from core_helpers import two_link, wait_for

from armcontrol.platform import signal_rows
from armcontrol.platform.config import build_platform
from armcontrol.platform.control_socket import Client, ControlSocket
from armcontrol.platform.loop import LogRing


@pytest.fixture(scope="module")
def running():
    plat = build_platform(two_link())
    plat.start()
    sock = ControlSocket(plat.manager).start()
    arm = plat.manager.get("arm")
    assert wait_for(lambda: arm.loop.log.count > 500)
    try:
        yield plat, sock, Client(sock.url), arm
    finally:
        sock.close()
        plat.shutdown()


def test_fields_stride_and_both_encodings_give_the_ring_s_numbers(running):
    plat, sock, client, arm = running
    since = arm.loop.log.count - 400
    code, js = client.get(f"/signals?object=arm&since={since}&max=40&fields=q,torque&stride=10")
    assert code == 200, js
    assert js["fields"] == [["t", 0, 1], ["q", 1, 2], ["torque", 3, 2]] and js["stride"] == 10
    code, b64 = client.get(
        f"/signals?object=arm&since={since}&max=40&fields=q,torque&stride=10&format=b64"
    )
    assert code == 200 and b64["shape"][1] == 5 and "rows" not in b64
    rows_json, rows_b64 = signal_rows.decode(js), signal_rows.decode(b64)
    assert np.array_equal(rows_json, rows_b64)  # the JSON prints floats exactly (repr)
    first, ring_rows = arm.loop.log.read(js["first"], js["next"] - js["first"])
    expect = ring_rows[(np.arange(first, first + ring_rows.shape[0]) % 10) == 0]
    assert rows_json.shape[0] == expect.shape[0] > 0
    assert np.array_equal(rows_json[:, 1:3], arm.loop.log.field(expect, "q"))
    assert np.array_equal(rows_json[:, 0], arm.loop.log.field(expect, "t"))
    assert np.all(np.rint(rows_json[:, 0] / arm.loop.T) % 10 == 0)  # row k at time k·T
    code, more = client.get(f"/signals?object=arm&since={js['next']}&max=5&fields=q")
    assert more["first"] == js["next"]  # incremental: from where the last read ended


@pytest.mark.parametrize(
    ("query", "says"),
    [
        ("fields=q,speed", "no signal 'speed'"),
        ("format=xml", "format must be one of json, b64"),
        ("stride=0", "stride must be"),
    ],
)
def test_a_bad_query_is_refused_naming_it(running, query, says):
    plat, sock, client, arm = running
    code, body = client.get(f"/signals?object=arm&{query}")
    assert code == 400 and says in body["error"], body


def test_json_rows_write_nan_as_null_and_are_made_in_pieces():
    ring = LogRing(64, 2, 2)
    ring.data[:40] = np.arange(40 * ring.data.shape[1]).reshape(40, -1) / 7.0
    ring.data[5, 3] = np.nan
    ring.count = 40
    first, rows = ring.read(0)
    text = signal_rows.json_rows(rows)
    import json

    back = json.loads(text)  # standard JSON: NaN would not parse in a browser
    assert "NaN" not in text and back[5][3] is None and len(back) == 40
    assert np.array_equal(np.array(back, dtype=float), rows, equal_nan=True)


def test_the_stream_sends_every_row_once_in_order(running):
    plat, sock, client, arm = running
    blocks = []
    for event, payload in client.stream("/stream?object=arm&rate=50&fields=q&format=b64"):
        assert event == "rows"
        blocks.append(payload)
        if len(blocks) == 6:
            break
    for a, b in zip(blocks, blocks[1:], strict=False):
        assert b["first"] == a["next"]  # no gap, no overlap
    t = np.concatenate([signal_rows.decode(p)[:, 0] for p in blocks])
    k = np.rint(t / arm.loop.T).astype(int)
    assert np.array_equal(k, np.arange(k[0], k[0] + k.size))


def test_a_stream_of_an_unknown_arm_is_refused_and_streams_end_with_the_socket(running):
    plat, sock, client, arm = running
    with pytest.raises(urllib.error.HTTPError) as err:
        next(client.stream("/stream?object=nobody"))
    assert err.value.code == 404
    own = ControlSocket(plat.manager).start()
    got, ended = [], threading.Event()

    def read():
        for _, p in Client(own.url, timeout=10.0).stream("/stream?object=arm&rate=20"):
            got.append(p)
        ended.set()

    threading.Thread(target=read, daemon=True).start()
    assert wait_for(lambda: len(got) >= 2, 30)
    own.close()
    assert ended.wait(10.0), "the stream did not end when its socket closed"
