"""The compiled packets (hardware/wire.py) and socket calls (hardware/udp.py) against the
protocol's Python pack/unpack and the socket module: the same bytes, the same refusals."""

from __future__ import annotations

import socket

import numpy as np
import pytest

from armcontrol.jit import kernel
from armcontrol.platform.hardware import protocol as pr
from armcontrol.platform.hardware import udp, wire

pytestmark = pytest.mark.skipif(not udp.AVAILABLE, reason="Linux only")


@kernel
def _pack_state(buf, flags, seq, echo_seq, stamp, echo_stamp, echo_age, sample, t, arrays):
    return wire.pack_state(buf, flags, seq, echo_seq, stamp, echo_stamp, echo_age, sample, t,
                           arrays[0], arrays[1], arrays[2], arrays[3], arrays[4])  # fmt: skip


def test_state_packet_is_the_protocols_bytes_and_reads_back():
    rng = np.random.default_rng(3)
    arrays = (rng.normal(size=6), rng.normal(size=6), np.zeros(0), rng.normal(size=6),
              rng.normal(size=2))  # fmt: skip
    buf = np.zeros(2048, dtype=np.uint8)
    seq, echo = (1 << 32) + 5, 77
    nb = _pack_state(buf, pr.POWERED | pr.BRAKED, seq, echo, 1.25, 0.5, 1e-4, 3 + (1 << 33),
                     0.003, arrays)  # fmt: skip
    header = pr.Header(pr.PacketType.STATE, seq, 1.25, pr.POWERED | pr.BRAKED, echo, 0.5, 1e-4)
    state = pr.State(3 + (1 << 33), 0.003, *arrays)
    assert bytes(buf[:nb]) == pr.pack(header, state)
    counts = np.array([6, 6, 0, 6, 2], dtype=np.int64)
    assert wire.state_ok(buf, nb, counts)
    assert not wire.state_ok(buf, nb - 8, counts)
    assert not wire.state_ok(buf, nb, np.array([6, 6, 1, 6, 1], dtype=np.int64))
    assert wire.state_sample(buf) == (3 + (1 << 33), 0.003)
    values = np.zeros(20)
    wire.state_into(buf, values)
    assert np.array_equal(values, np.concatenate(arrays))
    bad = buf.copy()
    bad[0] = ord("X")
    assert not wire.state_ok(bad, nb, counts)
    bad = buf.copy()
    udp_put = np.array([np.nan]).view(np.uint8)
    bad[16:24] = udp_put  # a NaN stamp: unpack refuses it too
    assert not wire.state_ok(bad, nb, counts)
    with pytest.raises(pr.ProtocolError):
        pr.unpack(bytes(bad[:nb]))


def test_command_packet_is_the_protocols_bytes_and_reads_back():
    u = np.array([1.5, -2.0, 3.25])
    buf = np.zeros(512, dtype=np.uint8)
    nb = wire.pack_command(buf, 9, 4, 2.5, 1.5, 3e-5, u)
    header = pr.Header(pr.PacketType.COMMAND, 9, 2.5, 0, 4, 1.5, 3e-5)
    assert bytes(buf[:nb]) == pr.pack(header, u)
    assert wire.command_ok(buf, nb, 3) and not wire.command_ok(buf, nb, 2)
    out = np.zeros(3)
    wire.command_into(buf, out)
    assert np.array_equal(out, u)
    data = pr.pack(pr.Header(pr.PacketType.CONTROL, 1, 0.0), pr.Control(pr.Op.POWER_ON))
    buf[: len(data)] = np.frombuffer(data, dtype=np.uint8)
    assert not wire.command_ok(buf, len(data), 3)


@kernel
def _exchange(fd_a, fd_b, out, inbuf, addr):
    """a sends ``out`` to b (connected), b peeks, then takes it with its sender's address."""
    sent = udp.send(fd_a, out, out.shape[0])
    ready = udp.poll_in(fd_b, 1.0)
    peek = udp.recv(fd_b, inbuf, udp.MSG_PEEK | udp.MSG_DONTWAIT)
    got = udp.recvfrom(fd_b, inbuf, udp.MSG_DONTWAIT, addr)
    empty = udp.recv(fd_b, inbuf, udp.MSG_DONTWAIT)
    err = udp.errno()
    idle = udp.poll_in(fd_b, 0.001)
    back = udp.sendto(fd_b, inbuf, got, addr)
    return sent, ready, peek, got, empty, err, idle, back


def test_socket_calls_send_peek_receive_and_answer_the_sender():
    a = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    b = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    try:
        b.bind(("127.0.0.1", 0))
        a.bind(("127.0.0.1", 0))
        a.connect(b.getsockname())
        out = np.arange(100, dtype=np.uint8)
        inbuf = np.zeros(2048, dtype=np.uint8)
        addr = np.zeros(16, dtype=np.uint8)
        sent, ready, peek, got, empty, err, idle, back = _exchange(
            a.fileno(), b.fileno(), out, inbuf, addr
        )
        assert (sent, ready, peek, got, empty, err, idle, back) == (
            100,
            1,
            100,
            100,
            -1,
            udp.EAGAIN,
            0,
            100,
        )
        assert np.array_equal(inbuf[:100], out)
        assert udp.sockaddr_of(a.getsockname()).tobytes() == addr.tobytes()
        a.settimeout(1.0)
        assert a.recv(2048) == out.tobytes()
    finally:
        a.close()
        b.close()
