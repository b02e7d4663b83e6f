"""The protocol's STATE and COMMAND packets built and checked in compiled code.

The same bytes as :func:`~armcontrol.platform.hardware.protocol.pack` and the same checks as
:func:`~armcontrol.platform.hardware.protocol.unpack` (``tests/platform/test_wire.py``
compares them), for the two packet types the servo exchange carries every period; every other
packet, and any datagram these checks refuse, is left to the Python side (the compiled runs
peek at a datagram before they take it). Offsets: the header table of
:mod:`~armcontrol.platform.hardware.protocol`.
"""

from __future__ import annotations

import math

import numpy as np

from ...jit import kernel
from .protocol import HEADER, VERSION, PacketType
from .udp import get_f64, get_u16, get_u32, put_f64, put_u16, put_u32, put_u64

HEAD = HEADER.size  # 40
STATE = int(PacketType.STATE)
COMMAND = int(PacketType.COMMAND)
_MAGIC0, _MAGIC1 = ord("A"), ord("C")
_VERSION = VERSION
_MOD = 1 << 32


@kernel(inline="always")
def put_header(buf, kind, flags, length, seq, echo_seq, stamp, echo_stamp, echo_age):
    """The 40-byte header; ``seq``/``echo_seq`` taken modulo 2³²."""
    buf[0] = _MAGIC0
    buf[1] = _MAGIC1
    buf[2] = _VERSION
    buf[3] = kind
    put_u16(buf, 4, np.uint16(flags))
    put_u16(buf, 6, np.uint16(length))
    put_u32(buf, 8, np.uint32(np.int64(seq) % _MOD))
    put_u32(buf, 12, np.uint32(np.int64(echo_seq) % _MOD))
    put_f64(buf, 16, stamp)
    put_f64(buf, 24, echo_stamp)
    put_f64(buf, 32, echo_age)


@kernel(inline="always")
def header_ok(buf, nbytes, kind):
    """Whether the ``nbytes`` in ``buf`` are a packet of type ``kind`` as ``unpack`` checks
    the header: magic, version, type, payload length, finite stamps."""
    if nbytes < HEAD:
        return False
    if buf[0] != _MAGIC0 or buf[1] != _MAGIC1 or buf[2] != _VERSION or buf[3] != kind:
        return False
    if np.int64(get_u16(buf, 6)) != nbytes - HEAD:
        return False
    for off in (16, 24, 32):
        if not math.isfinite(get_f64(buf, off)):
            return False
    return True


@kernel(inline="always")
def header_seq(buf):
    return np.int64(get_u32(buf, 8))


@kernel(inline="always")
def header_echo_seq(buf):
    return np.int64(get_u32(buf, 12))


@kernel(inline="always")
def header_flags(buf):
    return np.int64(get_u16(buf, 4))


@kernel
def pack_state(buf, flags, seq, echo_seq, stamp, echo_stamp, echo_age, sample, t, q, qd,
               current, force, extra):  # fmt: skip
    """A STATE packet into ``buf``; its length in bytes (arrays of at most 255 entries)."""
    o = HEAD
    put_u64(buf, o, np.uint64(sample))
    put_f64(buf, o + 8, t)
    buf[o + 16] = q.shape[0]
    buf[o + 17] = qd.shape[0]
    buf[o + 18] = current.shape[0]
    buf[o + 19] = force.shape[0]
    buf[o + 20] = extra.shape[0]
    buf[o + 21] = 0
    buf[o + 22] = 0
    buf[o + 23] = 0
    o += 24
    for a in (q, qd, current, force, extra):
        for i in range(a.shape[0]):
            put_f64(buf, o, a[i])
            o += 8
    put_header(buf, STATE, flags, o - HEAD, seq, echo_seq, stamp, echo_stamp, echo_age)
    return o


@kernel
def pack_command(buf, seq, echo_seq, stamp, echo_stamp, echo_age, u):
    """A COMMAND packet of torques ``u`` into ``buf``; its length in bytes."""
    n = u.shape[0]
    o = HEAD
    put_u16(buf, o, np.uint16(n))
    for i in range(6):
        buf[o + 2 + i] = 0
    o += 8
    for i in range(n):
        put_f64(buf, o, u[i])
        o += 8
    put_header(buf, COMMAND, 0, o - HEAD, seq, echo_seq, stamp, echo_stamp, echo_age)
    return o


@kernel
def command_ok(buf, nbytes, n):
    """Whether ``buf[:nbytes]`` is a well-formed COMMAND of ``n`` values."""
    if not header_ok(buf, nbytes, COMMAND):
        return False
    return nbytes == HEAD + 8 + 8 * n and np.int64(get_u16(buf, HEAD)) == n


@kernel
def command_into(buf, u):
    """The values of a COMMAND checked by :func:`command_ok` into ``u``."""
    for i in range(u.shape[0]):
        u[i] = get_f64(buf, HEAD + 8 + 8 * i)


@kernel
def state_ok(buf, nbytes, counts):
    """Whether ``buf[:nbytes]`` is a well-formed STATE whose five counts (q, q̇, current,
    force, extra) are ``counts`` (the ones the link's first state had)."""
    if not header_ok(buf, nbytes, STATE):
        return False
    need = HEAD + 24
    for j in range(5):
        if np.int64(buf[HEAD + 16 + j]) != counts[j]:
            return False
        need += 8 * counts[j]
    return nbytes == need


@kernel
def state_sample(buf):
    """(sample number, robot time) of a checked STATE."""
    return np.int64(get_u32(buf, HEAD)) + (np.int64(get_u32(buf, HEAD + 4)) << 32), get_f64(
        buf, HEAD + 8
    )


@kernel
def state_into(buf, values):
    """The five arrays of a checked STATE back to back into ``values`` (Σ counts)."""
    for i in range(values.shape[0]):
        values[i] = get_f64(buf, HEAD + 24 + 8 * i)


__all__ = [
    "HEAD",
    "command_into",
    "command_ok",
    "header_echo_seq",
    "header_flags",
    "header_ok",
    "header_seq",
    "pack_command",
    "pack_state",
    "put_header",
    "state_into",
    "state_ok",
    "state_sample",
]
