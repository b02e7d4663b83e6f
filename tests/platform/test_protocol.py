"""The socket robot's packets: every type survives pack → unpack unchanged, and a datagram that
is not a whole, well-formed packet is refused with a message saying what is wrong."""

from __future__ import annotations

import json
import struct

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from armcontrol.platform.hardware import protocol as pr
from armcontrol.platform.hardware.protocol import (
    Ack,
    Control,
    Header,
    Op,
    PacketType,
    ProtocolError,
    State,
    pack,
    unpack,
)

finite = st.floats(allow_nan=False, allow_infinity=False, width=64)
anyfloat = st.floats(allow_nan=True, allow_infinity=True, width=64)
seqs = st.integers(0, 2**32 - 1)


def header(kind, **fields):
    base = dict(seq=7, stamp=1.25, flags=0, echo_seq=3, echo_stamp=0.5, echo_age=1e-4)
    return Header(kind, **{**base, **fields})


def same_floats(a, b) -> bool:
    """Bitwise equal (NaN payloads and signed zeros included)."""
    return np.asarray(a, "<f8").tobytes() == np.asarray(b, "<f8").tobytes()


@given(
    n=st.integers(1, 12),
    extras=st.tuples(st.integers(0, 12), st.integers(0, 6), st.integers(0, 24)),
    data=st.data(),
    sample=st.integers(0, 2**64 - 1),
    t=finite,
    seq=seqs,
    echo_seq=seqs,
    flags=st.integers(0, 15),
)
def test_state_round_trip(n, extras, data, sample, t, seq, echo_seq, flags):
    arrays = {
        name: np.array(data.draw(st.lists(anyfloat, min_size=size, max_size=size)))
        for name, size in zip(
            ("q", "qd", "current", "force", "extra"), (n, n, *extras), strict=True
        )
    }
    h = header(PacketType.STATE, seq=seq, echo_seq=echo_seq, flags=flags)
    p = unpack(pack(h, State(sample, t, **arrays)))
    assert p.header == h and p.type is PacketType.STATE
    assert p.body.sample == sample and p.body.t == t
    for name, a in arrays.items():
        assert same_floats(getattr(p.body, name), a), name


def test_nan_in_q_is_carried_not_refused():
    """The robot reports what it measured, NaN included (the loop's safety decides)."""
    q = np.array([0.1, np.nan, 0.3])
    p = unpack(pack(header(PacketType.STATE), State(5, 0.005, q, np.zeros(3), *[np.zeros(0)] * 3)))
    assert np.isnan(p.body.q[1]) and p.body.q[0] == 0.1 and p.body.current.size == 0


@given(u=st.lists(anyfloat, min_size=0, max_size=40), seq=seqs)
def test_command_round_trip(u, seq):
    p = unpack(pack(header(PacketType.COMMAND, seq=seq), np.array(u)))
    assert p.header.seq == seq and same_floats(p.body, np.array(u))


@given(op=st.sampled_from(list(Op)), args=st.tuples(finite, finite, finite))
def test_control_round_trip(op, args):
    p = unpack(pack(header(PacketType.CONTROL), Control(op, args)))
    assert p.body == Control(op, args)


@pytest.mark.slow
@given(op=st.sampled_from(list(Op)), ok=st.booleans(), message=st.text(max_size=200))
def test_ack_round_trip(op, ok, message):
    assert unpack(pack(header(PacketType.ACK), Ack(op, ok, message))).body == Ack(op, ok, message)


def test_hello_describe_bye_round_trip():
    assert unpack(pack(header(PacketType.HELLO))).body is None
    d = {"n": 6, "command_interface": "torque", "state_interfaces": ["position", "velocity"]}
    assert unpack(pack(header(PacketType.DESCRIBE), d)).body == d
    assert unpack(pack(header(PacketType.BYE), "shutting down — bye")).body == "shutting down — bye"


def test_sequence_numbers_wrap_modulo_2_32():
    p = unpack(pack(header(PacketType.HELLO, seq=2**32 + 5, echo_seq=2**33 + 1)))
    assert (p.header.seq, p.header.echo_seq) == (5, 1)
    assert pr.seq_after(0, 2**32 - 1) and not pr.seq_after(2**32 - 1, 0)
    assert pr.seq_after(10, 3) and not pr.seq_after(3, 10) and not pr.seq_after(4, 4)
    assert pr.seq_not_before(4, 4) and not pr.seq_not_before(3, 4)


def test_header_is_the_documented_40_bytes():
    data = pack(header(PacketType.COMMAND, seq=9, flags=2), np.array([1.5, -2.0]))
    magic, version, kind, flags, length, seq, echo_seq, stamp, echo_stamp, echo_age = (
        struct.unpack_from("<2sBBHHIIddd", data)
    )
    assert (magic, version, kind, flags, seq, echo_seq) == (b"AC", 1, 4, 2, 9, 3)
    assert (stamp, echo_stamp, echo_age) == (1.25, 0.5, 1e-4)
    assert length == len(data) - 40 == 8 + 16
    assert struct.unpack_from("<H6xdd", data, 40) == (2, 1.5, -2.0)


def good_packets() -> list[bytes]:
    z = np.zeros(0)
    return [
        pack(header(PacketType.HELLO)),
        pack(header(PacketType.DESCRIBE), {"n": 2}),
        pack(header(PacketType.STATE), State(1, 0.001, np.ones(2), np.ones(2), z, np.ones(3), z)),
        pack(header(PacketType.COMMAND), np.ones(6)),
        pack(header(PacketType.CONTROL), Control(Op.DROPOUT, (0.1, 0.0, 0.0))),
        pack(header(PacketType.ACK), Ack(Op.POWER_ON, True, "")),
        pack(header(PacketType.BYE), "bye"),
    ]


@pytest.mark.parametrize("index", range(7))
def test_every_truncation_and_every_extension_is_refused(index):
    data = good_packets()[index]
    unpack(data)
    for cut in range(len(data)):
        with pytest.raises(ProtocolError, match="too short|says|payload|head"):
            unpack(data[:cut])
    with pytest.raises(ProtocolError, match="says"):
        unpack(data + b"\0")


def with_header(data: bytes, **fields) -> bytes:
    values = list(struct.unpack_from("<2sBBHHIIddd", data))
    names = ["magic", "version", "type", "flags", "length", "seq", "echo_seq", "stamp"]
    names += ["echo_stamp", "echo_age"]
    for key, value in fields.items():
        values[names.index(key)] = value
    return struct.pack("<2sBBHHIIddd", *values) + data[40:]


def raw(kind: PacketType, payload: bytes) -> bytes:
    """A header of type ``kind`` (otherwise valid) before ``payload`` as given."""
    head = struct.pack("<2sBBHHIIddd", b"AC", 1, int(kind), 0, len(payload), 1, 0, 0.0, 0.0, 0.0)
    return head + payload


MALFORMED = [
    (b"", "0 bytes is too short"),
    (with_header(pack(header(PacketType.HELLO)), magic=b"XY"), "bad magic b'XY'"),
    (
        with_header(pack(header(PacketType.HELLO)), version=2),
        "version 2; this side speaks version 1",
    ),
    (with_header(pack(header(PacketType.HELLO)), type=9), "unknown packet type 9"),
    (with_header(pack(header(PacketType.HELLO)), type=0), "unknown packet type 0"),
    (with_header(pack(header(PacketType.HELLO)), stamp=float("nan")), "stamp is nan"),
    (with_header(pack(header(PacketType.HELLO)), echo_age=float("inf")), "echo_age is inf"),
    (raw(PacketType.HELLO, b"x"), "HELLO has no payload"),
    (raw(PacketType.DESCRIBE, b"{n: 6"), "DESCRIBE payload is not JSON"),
    (raw(PacketType.DESCRIBE, json.dumps([6]).encode()), "must be a JSON object"),
    (raw(PacketType.DESCRIBE, b"\xff"), "not UTF-8"),
    (raw(PacketType.STATE, b"\0" * 10), "shorter than its 24-byte head"),
    (raw(PacketType.STATE, struct.pack("<Qd5B3x", 1, 0.0, 2, 2, 0, 0, 0)), "need 56"),
    (
        raw(PacketType.STATE, struct.pack("<Qd5B3x", 1, 0.0, 2, 1, 0, 0, 0) + b"\0" * 24),
        "2 positions but 1 velocities",
    ),
    (raw(PacketType.COMMAND, b"\0" * 3), "shorter than its 8-byte head"),
    (raw(PacketType.COMMAND, struct.pack("<H6x", 3) + b"\0" * 16), "says 3 values"),
    (raw(PacketType.CONTROL, b"\0" * 31), "must be 32 bytes"),
    (raw(PacketType.CONTROL, struct.pack("<B7xddd", 99, 0, 0, 0)), "unknown op 99"),
    (raw(PacketType.CONTROL, struct.pack("<B7xddd", 10, float("nan"), 0, 0)), "finite"),
    (raw(PacketType.ACK, struct.pack("<BB6x", 1, 2)), "status must be 0"),
    (raw(PacketType.ACK, struct.pack("<BB6x", 77, 0)), "ACK: unknown op 77"),
    (raw(PacketType.BYE, b"\xc3("), "BYE reason is not UTF-8"),
]


@pytest.mark.parametrize("data, message", MALFORMED, ids=[m for _, m in MALFORMED])
def test_malformed_packets_are_refused_saying_why(data, message):
    with pytest.raises(ProtocolError, match=message.replace("(", r"\(").replace("[", r"\[")):
        unpack(data)


def test_pack_refuses_an_array_too_long_for_its_count():
    with pytest.raises(ProtocolError, match="extra has 256 entries"):
        pack(header(PacketType.STATE), State(0, 0.0, np.ones(1), np.ones(1), np.ones(0),
                                             np.ones(0), np.ones(256)))  # fmt: skip


def test_fault_controls_are_checked():
    assert pr.control("dropout", duration=0.2) == Control(Op.DROPOUT, (0.2, 0.0, 0.0))
    assert pr.control("nan") == Control(Op.NAN, (1.0, -1.0, 0.0))
    assert pr.control("nan", count=3, joint=2) == Control(Op.NAN, (3.0, 2.0, 0.0))
    assert pr.control("late", delay=0.01, duration=1) == Control(Op.LATE, (0.01, 1.0, 0.0))
    assert pr.control("exit") == Control(Op.EXIT)
    for kwargs, message in [
        (dict(fault="smoke"), "unknown fault 'smoke'"),
        (dict(fault="dropout"), "needs duration="),
        (dict(fault="stuck", duration=-1), "finite number ≥ 0"),
        (dict(fault="late", delay=0.1), "needs duration="),
        (dict(fault="nan", count=1.5), "whole number"),
        (dict(fault="nan", count="many"), "must be a number"),
        (dict(fault="exit", duration=1), "takes no argument 'duration'"),
        (dict(fault="dropout", duration=float("inf")), "finite"),
    ]:
        fault = kwargs.pop("fault")
        with pytest.raises(ValueError, match=message):
            pr.control(fault, **kwargs)
