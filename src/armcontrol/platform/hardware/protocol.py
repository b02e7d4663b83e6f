"""The socket robot's protocol: small binary datagrams over UDP on loopback (backend c).

A robot server (:mod:`armcontrol.platform.robot_server`) owns its clock and its plant; a client
(:class:`~armcontrol.platform.hardware.remote.RemoteRobot`) drives it. Every datagram is one
packet: a 40-byte header, then a payload whose layout depends on the type. All numbers are
little-endian; floats are IEEE-754 float64.

Header (every packet)::

    offset size  type     field
    0      2     bytes    magic       b"AC"
    2      1     uint8    version     1
    3      1     uint8    type        1 HELLO, 2 DESCRIBE, 3 STATE, 4 COMMAND, 5 CONTROL,
                                      6 ACK, 7 BYE
    4      2     uint16   flags       STATE: bit 0 powered, 1 braked, 2 watchdog fault,
                                      3 a fault injection active; 0 otherwise
    6      2     uint16   length      payload bytes after the header
    8      4     uint32   seq         the sender's packet number (1, 2, …, modulo 2³²)
    12     4     uint32   echo_seq    seq of the last packet received from the peer (0: none)
    16     8     float64  stamp       the sender's clock when it made this packet [s]
    24     8     float64  echo_stamp  the peer's stamp of packet echo_seq (its clock) [s]
    32     8     float64  echo_age    the sender's time from receiving echo_seq to ``stamp`` [s]

The echo gives the round trip on the client's clock alone: a state packet that echoes command
c arrives at time r, so the *response time* (command sent → a state made after it arrived) is
r − echo_stamp and the *wire round trip* (the two datagrams alone) is r − echo_stamp −
echo_age. Neither side needs the other's clock.

Payloads::

    type       layout
    HELLO      empty (client → server: connect; answered by DESCRIBE)
    DESCRIBE   UTF-8 JSON object: n, command_interface, state_interfaces, period, watchdog,
               arm, arm_options, robot, protocol (server → client)
    STATE      uint64 sample (robot sample number k), float64 t (robot time k·T),
               uint8 ×5 counts (q, qd, current, force, extra), 3 pad bytes, then the five
               float64 arrays back to back (24 + 8·Σcounts bytes; server → client)
    COMMAND    uint16 count, 6 pad bytes, count float64 (the torques or voltages, held by the
               robot until the next command; client → server)
    CONTROL    uint8 op, 7 pad bytes, float64 ×3 arguments (client → server), ops:
               1 power on, 2 power off, 3 brakes on, 4 brakes off,
               10 dropout (duration), 11 stuck (duration), 12 nan (count, joint or −1 for all),
               13 late (delay, duration), 14 exit, 15 clear (end every injected fault)
    ACK        uint8 op, uint8 status (0 done, 1 refused), 6 pad bytes, UTF-8 message
               (server → client; echo_seq names the CONTROL acknowledged)
    BYE        UTF-8 reason (either side: the link is closed)

:func:`pack` builds a packet and :func:`unpack` reads one; a datagram that is not a whole,
well-formed packet of this version raises :class:`ProtocolError` saying what is wrong.
Why UDP: a lost or late state is worth nothing once a newer one exists, so the link must never
retransmit or queue behind a lost datagram (TCP's head-of-line blocking); on loopback a
datagram is one system call each way. CONTROL packets, which must not be lost, are
acknowledged and resent by the client (the server answers a repeated seq without acting again).
"""

from __future__ import annotations

import json
import math
import struct
from dataclasses import dataclass
from enum import IntEnum
from typing import Any, cast

import numpy as np

MAGIC = b"AC"
VERSION = 1
HEADER = struct.Struct("<2sBBHHIIddd")
STATE_HEAD = struct.Struct("<Qd5B3x")
COMMAND_HEAD = struct.Struct("<H6x")
CONTROL_BODY = struct.Struct("<B7xddd")
ACK_HEAD = struct.Struct("<BB6x")
#: The largest payload one UDP datagram holds (65 507 bytes) less the header.
MAX_PAYLOAD = 65507 - HEADER.size
#: The longest array a STATE packet carries (its counts are uint8).
MAX_ARRAY = 255
SEQ_MODULUS = 1 << 32


class ProtocolError(ValueError):
    """A datagram that is not a well-formed packet of this protocol (the message says why)."""


class PacketType(IntEnum):
    HELLO = 1
    DESCRIBE = 2
    STATE = 3
    COMMAND = 4
    CONTROL = 5
    ACK = 6
    BYE = 7


class Op(IntEnum):
    POWER_ON = 1
    POWER_OFF = 2
    BRAKES_ON = 3
    BRAKES_OFF = 4
    DROPOUT = 10
    STUCK = 11
    NAN = 12
    LATE = 13
    EXIT = 14
    CLEAR = 15


# STATE flags
POWERED = 1
BRAKED = 2
WATCHDOG_FAULT = 4
INJECTING = 8

#: The faults a client may inject: name → (op, the keyword arguments in argument order, with
#: their defaults; None: required).
FAULTS: dict[str, tuple[Op, tuple[tuple[str, float | None], ...]]] = {
    "dropout": (Op.DROPOUT, (("duration", None),)),
    "stuck": (Op.STUCK, (("duration", None),)),
    "nan": (Op.NAN, (("count", 1.0), ("joint", -1.0))),
    "late": (Op.LATE, (("delay", None), ("duration", None))),
    "exit": (Op.EXIT, ()),
    "clear": (Op.CLEAR, ()),
}


@dataclass(frozen=True)
class Header:
    """The fields every packet starts with (module docstring)."""

    type: PacketType
    seq: int
    stamp: float
    flags: int = 0
    echo_seq: int = 0
    echo_stamp: float = 0.0
    echo_age: float = 0.0


@dataclass(frozen=True)
class State:
    """A STATE payload: robot sample ``sample`` at robot time ``t``; arrays may be empty."""

    sample: int
    t: float
    q: np.ndarray
    qd: np.ndarray
    current: np.ndarray
    force: np.ndarray
    extra: np.ndarray


@dataclass(frozen=True)
class Control:
    """A CONTROL payload: ``op`` and its three arguments."""

    op: Op
    args: tuple[float, float, float] = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class Ack:
    """An ACK payload: the op acknowledged, whether it was done, and why not."""

    op: Op
    ok: bool
    message: str = ""


Body = dict[str, Any] | State | np.ndarray | Control | Ack | str | None
"""What :attr:`Packet.body` holds; which one is fixed by the header's type."""


@dataclass(frozen=True)
class Packet:
    """One decoded packet: ``header`` and ``body`` (None for HELLO; a dict for DESCRIBE;
    :class:`State`; the command ndarray; :class:`Control`; :class:`Ack`; the BYE reason)."""

    header: Header
    body: Body = None

    @property
    def type(self) -> PacketType:
        return self.header.type


def _floats(a, name: str) -> bytes:
    v = np.ascontiguousarray(a if a is not None else (), dtype="<f8").reshape(-1)
    if v.size > MAX_ARRAY:
        raise ProtocolError(f"{name} has {v.size} entries; a STATE packet carries at most 255")
    return v.tobytes()


def encode_state(state: State) -> bytes:
    """The STATE payload of ``state`` (arrays of at most 255 entries each)."""
    parts = [
        _floats(getattr(state, name), name) for name in ("q", "qd", "current", "force", "extra")
    ]
    counts = [len(p) // 8 for p in parts]
    return STATE_HEAD.pack(int(state.sample), float(state.t), *counts) + b"".join(parts)


def control(fault: str, **arguments: float) -> Control:
    """The CONTROL that injects ``fault`` (a key of :data:`FAULTS`) with its arguments.

    Raises ValueError naming the fault or the argument that is wrong.
    """
    if fault not in FAULTS:
        raise ValueError(f"unknown fault {fault!r}; the faults are {', '.join(FAULTS)}")
    op, spec = FAULTS[fault]
    names = [name for name, _ in spec]
    unknown = sorted(set(arguments) - set(names))
    if unknown:
        allowed = ", ".join(names) if names else "none"
        raise ValueError(f"fault {fault!r} takes no argument {unknown[0]!r} (it takes {allowed})")
    args = []
    for name, default in spec:
        value = arguments.get(name, default)
        if value is None:
            raise ValueError(f"fault {fault!r} needs {name}=")
        try:
            value = float(value)
        except (TypeError, ValueError):
            raise ValueError(f"fault {fault!r}: {name} must be a number, got {value!r}") from None
        if not math.isfinite(value) or (value < 0 and name != "joint"):
            raise ValueError(f"fault {fault!r}: {name} must be a finite number ≥ 0, got {value!r}")
        if name in ("count", "joint") and value != int(value):
            raise ValueError(f"fault {fault!r}: {name} must be a whole number, got {value!r}")
        args.append(value)
    args += [0.0] * (3 - len(args))
    return Control(op, (args[0], args[1], args[2]))


def pack(header: Header, body: object = None) -> bytes:
    """The datagram of ``header`` with ``body`` (see :class:`Packet` for the body of each type).

    ``header.flags`` and the echo fields are sent as given; ``seq`` is taken modulo 2³².
    """
    kind = PacketType(header.type)
    if kind is PacketType.HELLO:
        payload = b""
    elif kind is PacketType.DESCRIBE:
        payload = json.dumps(body, separators=(",", ":"), default=str).encode()
    elif kind is PacketType.STATE:
        payload = encode_state(cast(State, body))
    elif kind is PacketType.COMMAND:
        u = np.ascontiguousarray(body, dtype="<f8").reshape(-1)
        payload = COMMAND_HEAD.pack(u.size) + u.tobytes()
    elif kind is PacketType.CONTROL:
        c = cast(Control, body)
        payload = CONTROL_BODY.pack(int(c.op), *map(float, c.args))
    elif kind is PacketType.ACK:
        a = cast(Ack, body)
        payload = ACK_HEAD.pack(int(a.op), 0 if a.ok else 1) + a.message.encode()
    else:  # BYE
        payload = (cast("str | None", body) or "").encode()
    if len(payload) > MAX_PAYLOAD:
        raise ProtocolError(f"a payload of {len(payload)} bytes exceeds {MAX_PAYLOAD}")
    return (
        HEADER.pack(
            MAGIC,
            VERSION,
            int(kind),
            int(header.flags),
            len(payload),
            int(header.seq) % SEQ_MODULUS,
            int(header.echo_seq) % SEQ_MODULUS,
            float(header.stamp),
            float(header.echo_stamp),
            float(header.echo_age),
        )  # fmt: skip
        + payload
    )


def _text(payload: bytes, what: str) -> str:
    try:
        return payload.decode()
    except UnicodeDecodeError as exc:
        raise ProtocolError(
            f"{what} is not UTF-8 text ({exc.reason} at byte {exc.start})"
        ) from None


def _op(code: int, what: str) -> Op:
    try:
        return Op(code)
    except ValueError:
        known = ", ".join(f"{o.value} {o.name.lower()}" for o in Op)
        raise ProtocolError(f"{what}: unknown op {code} (the ops are {known})") from None


def unpack(data: bytes) -> Packet:
    """The packet in datagram ``data``; :class:`ProtocolError` if it is not a whole,
    well-formed packet of this version."""
    data = bytes(data)
    if len(data) < HEADER.size:
        raise ProtocolError(
            f"a packet of {len(data)} bytes is too short: the header alone is {HEADER.size}"
        )
    magic, version, code, flags, length, seq, echo_seq, stamp, echo_stamp, echo_age = (
        HEADER.unpack_from(data)
    )
    if magic != MAGIC:
        raise ProtocolError(f"bad magic {magic!r} (an armcontrol robot packet starts {MAGIC!r})")
    if version != VERSION:
        raise ProtocolError(f"protocol version {version}; this side speaks version {VERSION}")
    try:
        kind = PacketType(code)
    except ValueError:
        raise ProtocolError(f"unknown packet type {code} (known: 1 … 7)") from None
    if len(data) - HEADER.size != length:
        raise ProtocolError(
            f"{kind.name} header says {length} payload bytes, the datagram has "
            f"{len(data) - HEADER.size}"
        )
    for name, value in (("stamp", stamp), ("echo_stamp", echo_stamp), ("echo_age", echo_age)):
        if not math.isfinite(value):
            raise ProtocolError(f"{kind.name} header field {name} is {value} (must be finite)")
    header = Header(kind, seq, stamp, flags, echo_seq, echo_stamp, echo_age)
    payload = data[HEADER.size :]
    return Packet(header, _body(kind, payload))


def _body(kind: PacketType, payload: bytes) -> Body:
    size = len(payload)
    if kind is PacketType.HELLO:
        if size:
            raise ProtocolError(f"HELLO has no payload, this one has {size} bytes")
        return None
    if kind is PacketType.DESCRIBE:
        try:
            body = json.loads(_text(payload, "DESCRIBE payload"))
        except json.JSONDecodeError as exc:
            raise ProtocolError(f"DESCRIBE payload is not JSON: {exc.msg} at {exc.pos}") from None
        if not isinstance(body, dict):
            kind_name = type(body).__name__
            raise ProtocolError(f"DESCRIBE payload must be a JSON object, got {kind_name}")
        return body
    if kind is PacketType.STATE:
        if size < STATE_HEAD.size:
            raise ProtocolError(
                f"STATE payload of {size} bytes is shorter than its {STATE_HEAD.size}-byte head"
            )
        sample, t, *counts = STATE_HEAD.unpack_from(payload)
        need = STATE_HEAD.size + 8 * sum(counts)
        if size != need:
            raise ProtocolError(
                f"STATE counts {tuple(counts)} (q, qd, current, force, extra) need {need} "
                f"payload bytes, the packet has {size}"
            )
        if counts[0] != counts[1]:
            raise ProtocolError(f"STATE carries {counts[0]} positions but {counts[1]} velocities")
        values = np.frombuffer(payload, dtype="<f8", offset=STATE_HEAD.size).astype(float)
        ends = np.cumsum(counts)
        q, qd, current, force, extra = np.split(values, ends[:-1])
        return State(sample, t, q, qd, current, force, extra)
    if kind is PacketType.COMMAND:
        if size < COMMAND_HEAD.size:
            raise ProtocolError(f"COMMAND payload of {size} bytes is shorter than its 8-byte head")
        (count,) = COMMAND_HEAD.unpack_from(payload)
        if size != COMMAND_HEAD.size + 8 * count:
            raise ProtocolError(
                f"COMMAND says {count} values ({COMMAND_HEAD.size + 8 * count} payload bytes), "
                f"the packet has {size}"
            )
        return np.frombuffer(payload, dtype="<f8", offset=COMMAND_HEAD.size).astype(float)
    if kind is PacketType.CONTROL:
        if size != CONTROL_BODY.size:
            raise ProtocolError(
                f"CONTROL payload must be {CONTROL_BODY.size} bytes, this one has {size}"
            )
        code, a, b, c = CONTROL_BODY.unpack(payload)
        if not all(math.isfinite(x) for x in (a, b, c)):
            raise ProtocolError(f"CONTROL arguments must be finite, got {(a, b, c)}")
        return Control(_op(code, "CONTROL"), (a, b, c))
    if kind is PacketType.ACK:
        if size < ACK_HEAD.size:
            raise ProtocolError(f"ACK payload of {size} bytes is shorter than its 8-byte head")
        code, status = ACK_HEAD.unpack_from(payload)
        if status not in (0, 1):
            raise ProtocolError(f"ACK status must be 0 (done) or 1 (refused), got {status}")
        message = _text(payload[ACK_HEAD.size :], "ACK message")
        return Ack(_op(code, "ACK"), status == 0, message)
    return _text(payload, "BYE reason")


def seq_after(a: int, b: int) -> bool:
    """Whether sequence number ``a`` comes after ``b`` (serial arithmetic modulo 2³²)."""
    return 0 < (a - b) % SEQ_MODULUS < SEQ_MODULUS // 2


def seq_not_before(a: int, b: int) -> bool:
    """``a`` is ``b`` or comes after it (modulo 2³²)."""
    return a == b or seq_after(a, b)
