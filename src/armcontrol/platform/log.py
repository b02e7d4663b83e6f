"""Logging that loses nothing: every servo cycle to an MCAP file, flushed at a fixed interval.

**Format.** MCAP (https://mcap.dev), the container of ROS 2 bags, read by Foxglove, the
``mcap`` command line and the ``mcap`` Python package. One file per run, with these channels
(message encoding ``json``, schema encoding ``jsonschema``: every message is a JSON object that
any tool reads without generated code; Foxglove plots ``/leader/servo.q[0]`` directly):

==================  ==========================================================================
topic               one message per …
==================  ==========================================================================
``/<arm>/servo``    servo cycle of manipulator ``<arm>``: :data:`SERVO_SCHEMA`
``/events``         event (faults, safe actions, swaps, gripper, start, shutdown, logging
                    paused and resumed): :data:`EVENT_SCHEMA`
``/status``         ``status_interval`` seconds: every object's status (:data:`STATUS_SCHEMA`)
``/config``         run: the configuration the platform was started with
==================  ==========================================================================

A servo message holds ``t`` (servo time k·T [s]), ``t_robot`` (the robot's own clock since
the loop started), ``seq`` (the robot's sample number), ``lateness`` (cycle start − its
deadline [s]), ``cycle_time`` (read → write [s]), ``mode`` (0 running, 1 swapping, 2 hold,
3 damped stop, 4 stopping), ``blend`` (the swap's weight s), ``fault`` (0, or the code of
:mod:`~armcontrol.platform.safety`), ``dropped`` (cycles so far without a new sample),
``fresh`` (1: a new sample this cycle), and the arrays ``q``, ``qd``, ``q_ref``, ``qd_ref``,
``qdd_ref``, ``torque`` (n each), ``tool`` (the tool position, when the safety checks a
workspace) and ``state`` (the controller's internal state z_k). A value that is not a number
(NaN) is written as ``null``.

Why JSON and not a binary schema: the files must open in the common tools as they are, and
MCAP's tools decode JSON, ROS and protobuf only; a ROS or protobuf schema would bring a
dependency and generated code for a few dozen numbers. The encoding (tens of µs a row) runs in
the writer process, never in the servo loop's; the chunk compression (zstd) shrinks the text
several-fold.

**Logging on and off.** The logger's commands ``pause`` and ``resume`` (token needed) leave
the servo rows of the time between out of the file: the events ``log.paused`` and
``log.resumed`` name each arm's row where the gap starts and ends, the rows on either side keep
their sequence numbers (row k of the run has ``sequence`` k), and events and status are
recorded throughout, so a paused log is an ordinary MCAP file with a hole in its servo topics.
The commands only set a flag and note a row number; the rows of the gap are read out of the
ring by the feeding thread and dropped, so the servo loop does nothing different.

**Crash safety.** The servo loop writes rows into a ring (:class:`~armcontrol.platform.loop.
LogRing`); a thread of the platform wakes every ``flush_interval`` (0.1 s) and sends the new
rows (raw float64) and events down a pipe to the writer process (:class:`DataLogger`), which
encodes them, appends them and ends the MCAP chunk (``Writer.flush``: the chunk, its message
index, the stream flushed to the operating system; ``fsync = true`` also forces it to the
disk). If the platform is killed (SIGKILL included) the writer sees the pipe close, writes what
it has and closes the file; if the writer itself is killed, the file's chunks are complete up to
the last flush — at most ``flush_interval`` plus one cycle of data lost — but the summary and
footer of a clean :meth:`~mcap.writer.Writer.finish` are missing. :func:`read_log` reads such a
file record by record and stops at the first incomplete record; ``LogData.complete`` says
whether the footer was there.
"""

from __future__ import annotations

import json
import math
import os
import struct
import threading
import time
from collections import deque
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..config.fields import Choice, Flag, Real, Text
from ..config.issues import MISSING
from .objects import FunctionalObject, register_class

if TYPE_CHECKING:
    import subprocess

_NUM = {"type": ["number", "null"]}
_ARR = {"type": "array", "items": _NUM}

#: JSON Schema of a ``/<arm>/servo`` message.
SERVO_SCHEMA = {
    "title": "armcontrol.ServoCycle",
    "description": "one servo cycle of the armcontrol platform (SI units, radians)",
    "type": "object",
    "properties": {
        "t": {**_NUM, "description": "servo time k·T [s]"},
        "t_robot": {**_NUM, "description": "the robot's clock since the loop started [s]"},
        "seq": {**_NUM, "description": "the robot's sample number"},
        "lateness": {**_NUM, "description": "cycle start minus its deadline [s]"},
        "cycle_time": {**_NUM, "description": "read to write [s]"},
        "mode": {**_NUM, "description": "0 running, 1 swapping, 2 hold, 3 damped stop, 4 stopping"},
        "blend": {**_NUM, "description": "weight of the new controller during a swap"},
        "fault": {**_NUM, "description": "0, or the fault code of armcontrol.platform.safety"},
        "dropped": {**_NUM, "description": "cycles so far without a new sample"},
        "fresh": {**_NUM, "description": "1 when this cycle had a new sample"},
        "q": {**_ARR, "description": "measured joint positions [rad or m]"},
        "qd": {**_ARR, "description": "measured joint velocities"},
        "q_ref": {**_ARR, "description": "reference q_d"},
        "qd_ref": {**_ARR, "description": "reference q̇_d"},
        "qdd_ref": {**_ARR, "description": "reference q̈_d"},
        "torque": {**_ARR, "description": "the torque (or voltage) written [N m]"},
        "tool": {**_ARR, "description": "tool position [m] (when a workspace is checked)"},
        "state": {**_ARR, "description": "the controller's internal state z_k"},
    },
}
#: JSON Schema of an ``/events`` message.
EVENT_SCHEMA = {
    "title": "armcontrol.Event",
    "type": "object",
    "properties": {
        "n": {"type": "integer", "description": "event number"},
        "wall": {"type": "number", "description": "wall clock [s since the epoch]"},
        "t": {**_NUM, "description": "servo time [s], when the event belongs to an arm"},
        "source": {"type": "string"},
        "kind": {"type": "string", "description": "e.g. fault.torque, safe, swap.done"},
        "message": {"type": "string"},
    },
}
STATUS_SCHEMA = {"title": "armcontrol.Status", "type": "object"}
CONFIG_SCHEMA = {"title": "armcontrol.Config", "type": "object"}

LOGGER = {
    "path": Text(MISSING, "the MCAP file", suffixes=(".mcap",)),
    "flush_interval": Real(0.1, "the writer flushes a chunk this often [s]", gt=0),
    "compression": Choice(("zstd", "lz4", "none"), "zstd", "chunk compression"),
    "fsync": Flag(False, "also force every flush to the disk (survives a power cut)"),
    "status_interval": Real(1.0, "a /status message this often [s]", gt=0),
}


def _clean(values: list) -> list:
    return [None if v != v else v for v in values]


def encode_rows(rows: np.ndarray, fields) -> list[bytes]:
    """The JSON of every log row (:data:`SERVO_SCHEMA`)."""
    out = []
    plan = [(name, o, w, w == 1 and name not in ("tool", "state")) for name, o, w in fields]
    for r in rows.tolist():
        d = {}
        for name, o, w, scalar in plan:
            if scalar:
                v = r[o]
                d[name] = None if v != v else v
            elif name == "state":
                seg = r[o : o + w]
                m = len(seg)
                while m and seg[m - 1] != seg[m - 1]:
                    m -= 1
                d[name] = seg[:m]
            elif name == "tool":
                seg = r[o : o + w]
                d[name] = [] if seg[0] != seg[0] else seg
            else:
                d[name] = _clean(r[o : o + w])
        out.append(json.dumps(d, separators=(",", ":")).encode())
    return out


@register_class("Logger")
class DataLogger(FunctionalObject):
    """The platform's log (module docstring). Stops last, so it records every object's stop.

    The JSON encoding and the MCAP writing run in a process of their own (``python -m
    armcontrol.platform.log``, :func:`writer_main`), fed through a pipe with the raw log rows
    (float64 bytes), the events and the status: encoding every cycle costs tens of µs a row,
    which in this process would hold the interpreter lock against the servo loop. A killed
    platform closes the pipe; the writer then writes what it has and closes the file.
    """

    CONFIG = LOGGER
    SHUTDOWN_ORDER = 90

    def __init__(self, name: str = "log", manager=None):
        super().__init__(name, manager)
        self._events: deque = deque()
        self._thread: threading.Thread | None = None
        self._stop = threading.Event()
        self._channels: dict[str, int] = {}
        self._next: dict[str, int] = {}
        self.rows_written = 0
        self.rows_lost = 0
        self.flushes = 0
        self.config_data: dict | None = None
        self._proc: subprocess.Popen | None = None
        #: servo topic → [first, end) row ranges left out of the log (end None: still paused).
        self._gaps: dict[str, list[list]] = {}
        self._gap_lock = threading.Lock()
        self.paused = False
        self.rows_skipped = 0
        self.add_command(
            "pause",
            self.pause,
            {"reason": Text("paused from the control socket", "why (recorded in the event)")},
            "stop recording servo rows (events and status still recorded; the file stays a "
            "valid MCAP); changes what is recorded, so it needs the token",
            moves=True,
        )
        self.add_command(
            "resume",
            self.resume,
            {"reason": Text("resumed from the control socket", "why (recorded in the event)")},
            "record servo rows again from the next cycle (needs the token)",
            moves=True,
        )

    def on_start(self) -> None:
        import subprocess
        import sys

        path = Path(self.config["path"])
        path.parent.mkdir(parents=True, exist_ok=True)
        self._proc = subprocess.Popen(
            [sys.executable, "-m", "armcontrol.platform.log"],
            stdin=subprocess.PIPE,
            stdout=subprocess.DEVNULL,
            stderr=None,
            close_fds=True,
        )
        assert self._proc.stdin is not None  # (stdin=PIPE)
        self._pipe = self._proc.stdin
        from .. import __version__

        self._send(
            OPEN,
            json.dumps(
                {
                    "path": str(path),
                    "compression": self.config.get("compression", "zstd"),
                    "fsync": bool(self.config.get("fsync", False)),
                    "version": __version__,
                    "started": time.time(),
                }
            ).encode(),
        )
        if self.config_data is not None:
            self._json("/config", time.time(), self.config_data)
        self._send(FLUSH, b"")
        if self.manager is not None:
            self._events.extend(list(self.manager.events))  # those before the log opened
            self.manager.listen(self._events.append)
        self._stop.clear()
        self._thread = threading.Thread(target=self._run, name="log-writer", daemon=True)
        self._thread.start()

    def _send(self, kind: int, payload: bytes) -> None:
        self._pipe.write(FRAME.pack(kind, len(payload)))
        self._pipe.write(payload)

    def _json(self, topic: str, wall: float, value) -> None:
        body = json.dumps({"topic": topic, "stamp": int(wall * 1e9)}).encode()
        data = json.dumps(value, default=str).encode()
        self._send(MESSAGE, struct.pack("<I", len(body)) + body + data)

    # --- the feeding thread -----------------------------------------------------------------------
    def _arms(self):
        from .manipulator import Manipulator

        return [] if self.manager is None else self.manager.of(Manipulator)

    def _run(self) -> None:
        from .loop import boost_thread

        boost_thread(min([a.helper_priority for a in self._arms()] or [0]))
        interval = float(self.config.get("flush_interval", 0.1))
        status_every = float(self.config.get("status_interval", 1.0))
        next_status = time.monotonic()
        try:
            while not self._stop.wait(interval):
                self._drain()
                if time.monotonic() >= next_status:
                    self._json("/status", time.time(), self.manager.status())
                    next_status = time.monotonic() + status_every
                self._send(FLUSH, b"")
                self._pipe.flush()
                self.flushes += 1
            self._drain()
            if self.manager is not None:
                self._json("/status", time.time(), self.manager.status())
            self._send(FINISH, b"")
            self._pipe.close()
            assert self._proc is not None  # started in on_start
            self._proc.wait(timeout=30.0)
        except Exception as exc:  # the writer died (disk full?): say so, never stop the loop
            self.fail(
                f"the log writer failed: {type(exc).__name__}: {exc}", kind="log", fatal=False
            )

    def _drain(self) -> None:
        for arm in self._arms():
            loop = arm.loop
            if loop is None:
                continue
            topic = f"/{arm.name}/servo"
            if topic not in self._channels:
                cid = len(self._channels)
                self._channels[topic] = cid
                self._next[topic] = 0
                with self._gap_lock:  # an arm that started while the log was paused
                    if self.paused and topic not in self._gaps:
                        self._gaps[topic] = [[0, None]]
                self._send(
                    CHANNEL,
                    json.dumps(
                        {
                            "id": cid,
                            "topic": topic,
                            "fields": loop.log.fields,
                            "metadata": {
                                "arm": arm.robot.name,
                                "n": str(arm.robot.n),
                                "period": repr(loop.T),
                            },
                        }
                    ).encode(),
                )
            since = self._next[topic]
            while True:
                first, rows = loop.log.read(since, limit=4000)
                if first > since:
                    self.rows_lost += first - since
                    self._events.append(
                        {
                            "n": 0,
                            "wall": time.time(),
                            "t": None,
                            "source": self.name,
                            "kind": "log.lost",
                            "message": f"{first - since} rows of {topic} were "
                            "overwritten before the writer read them",
                        }
                    )
                if rows.shape[0] == 0:
                    since = first
                    break
                base = loop.t0_wall if math.isfinite(loop.t0_wall) else time.time()
                kept = 0
                for a, b in self._kept(topic, first, rows.shape[0]):
                    piece = rows[a - first : b - first]
                    head = ROWS_HEAD.pack(self._channels[topic], a, base, rows.shape[1])
                    self._send(ROWS, head + np.ascontiguousarray(piece, dtype="<f8").tobytes())
                    kept += b - a
                self.rows_written += kept
                self.rows_skipped += rows.shape[0] - kept
                since = first + rows.shape[0]
            self._next[topic] = since
        while self._events:
            ev = self._events.popleft()
            self._json("/events", ev["wall"], ev)

    # --- logging on and off -------------------------------------------------------------------
    def _mark(self, kind: str, message: str, paused: bool) -> dict:
        """Open (``paused``) or close a gap at each arm's current row; the event ``kind``.

        Only flags and row numbers change here: the servo loop never waits for this, and the
        rows of the gap are read out of the ring by the feeding thread and dropped."""
        with self._gap_lock:
            if self.paused == paused:
                return {"logging": not paused, "changed": False}
            rows = {}
            t = None
            for arm in self._arms():
                loop = arm.loop
                if loop is None:
                    continue
                topic = f"/{arm.name}/servo"
                k = loop.log.count
                rows[arm.name] = k
                t = loop.cycle_index * loop.T if t is None else t
                gaps = self._gaps.setdefault(topic, [])
                if paused:
                    gaps.append([k, None])
                elif gaps and gaps[-1][1] is None:
                    gaps[-1][1] = k
            self.paused = paused
        where = ", ".join(f"{a} row {k}" for a, k in rows.items())
        if self.manager is not None:
            self.manager.event(
                kind, f"{message} (at {where})" if where else message, source=self.name, t=t
            )
        return {"logging": not paused, "changed": True, "rows": rows}

    def pause(self, reason: str = "paused") -> dict:
        """Stop recording servo rows: the event ``log.paused`` (the gap's first row per arm)."""
        return self._mark("log.paused", f"logging paused: {reason}", True)

    def resume(self, reason: str = "resumed") -> dict:
        """Record servo rows again: the event ``log.resumed`` (the gap's end row per arm)."""
        return self._mark("log.resumed", f"logging resumed: {reason}", False)

    def _kept(self, topic: str, first: int, count: int) -> list[tuple[int, int]]:
        """The [a, b) pieces of rows [first, first + count) outside every gap."""
        end = first + count
        with self._gap_lock:
            gaps = [(a, b) for a, b in self._gaps.get(topic, ())]
        pieces, k = [], first
        for a, b in gaps:
            b = end if b is None else b
            if b <= k or a >= end:
                continue
            if a > k:
                pieces.append((k, a))
            k = max(k, b)
        if k < end:
            pieces.append((k, end))
        return pieces

    def on_shutdown(self, reason: str) -> None:
        self._stop.set()

    def shutdown_done(self) -> bool:
        return self._thread is None or not self._thread.is_alive()

    def extra_status(self) -> dict:
        return dict(
            path=self.config.get("path"),
            rows_written=self.rows_written,
            rows_lost=self.rows_lost,
            flushes=self.flushes,
            logging=not self.paused,
            rows_skipped=self.rows_skipped,
        )


# --- the writer process -------------------------------------------------------------------------
#: Frames on the pipe to the writer: (kind, payload length), then the payload.
FRAME = struct.Struct("<BI")
OPEN, CHANNEL, ROWS, MESSAGE, FLUSH, FINISH = 1, 2, 3, 4, 5, 6
#: A ROWS payload starts with: channel id, first row index, the loop's t₀ (wall), row width.
ROWS_HEAD = struct.Struct("<HQdI")


def writer_main(stream=None) -> int:
    """The writer process: frames from ``stream`` (stdin) to an MCAP file. At the end of the
    stream (FINISH, or the platform gone) the file is closed with its summary and footer."""
    import sys

    from mcap.writer import CompressionType, Writer

    stream = stream or sys.stdin.buffer
    writer: Any = None  # mcap's Writer and its file, from the OPEN frame on
    out: Any = None
    fields: dict[int, list] = {}
    channels: dict[int, int] = {}
    topics: dict[str, int] = {}
    fsync = False
    schemas: dict[str, int] = {}

    def read_exact(n: int) -> bytes | None:
        buf = b""
        while len(buf) < n:
            chunk = stream.read(n - len(buf))
            if not chunk:
                return None
            buf += chunk
        return buf

    def channel_for(topic: str) -> int:
        if topic not in topics:
            kind = {"/events": "event", "/status": "status", "/config": "config"}.get(
                topic, "status"
            )
            topics[topic] = writer.register_channel(
                topic=topic, message_encoding="json", schema_id=schemas[kind]
            )
        return topics[topic]

    def flush() -> None:
        if hasattr(writer, "flush"):
            writer.flush()
        else:  # mcap < 1.2: end the chunk by hand
            writer._Writer__finalize_chunk()
            writer._Writer__flush()
        out.flush()
        if fsync:
            os.fsync(out.fileno())

    try:
        while True:
            head = read_exact(FRAME.size)
            if head is None:
                break
            kind, length = FRAME.unpack(head)
            payload = read_exact(length) if length else b""
            if payload is None:
                break
            if kind == OPEN:
                cfg = json.loads(payload)
                fsync = cfg["fsync"]
                out = open(cfg["path"], "wb")
                comp = {
                    "zstd": CompressionType.ZSTD,
                    "lz4": CompressionType.LZ4,
                    "none": CompressionType.NONE,
                }[cfg["compression"]]
                writer = Writer(out, chunk_size=1 << 30, compression=comp)
                writer.start(profile="", library="armcontrol")
                for name, schema in (
                    ("servo", SERVO_SCHEMA),
                    ("event", EVENT_SCHEMA),
                    ("status", STATUS_SCHEMA),
                    ("config", CONFIG_SCHEMA),
                ):
                    schemas[name] = writer.register_schema(
                        name=str(schema["title"]),
                        encoding="jsonschema",
                        data=json.dumps(schema).encode(),
                    )
                writer.add_metadata(
                    "armcontrol", {"version": cfg["version"], "started": f"{cfg['started']:.6f}"}
                )
            elif kind == CHANNEL:
                ch = json.loads(payload)
                fields[ch["id"]] = [tuple(f) for f in ch["fields"]]
                channels[ch["id"]] = writer.register_channel(
                    topic=ch["topic"],
                    message_encoding="json",
                    schema_id=schemas["servo"],
                    metadata=ch["metadata"],
                )
            elif kind == ROWS:
                cid, first, base, width = ROWS_HEAD.unpack_from(payload)
                rows = np.frombuffer(payload, dtype="<f8", offset=ROWS_HEAD.size)
                rows = rows.reshape(-1, width)
                data = encode_rows(rows, fields[cid])
                t_col = rows[:, 0]
                ch = channels[cid]
                for k, msg in enumerate(data):
                    stamp = int((base + t_col[k]) * 1e9)
                    writer.add_message(ch, stamp, msg, stamp, sequence=(first + k) % (1 << 32))
            elif kind == MESSAGE:
                (n,) = struct.unpack_from("<I", payload)
                meta = json.loads(payload[4 : 4 + n])
                stamp = int(meta["stamp"])
                writer.add_message(channel_for(meta["topic"]), stamp, payload[4 + n :], stamp)
            elif kind == FLUSH:
                flush()
            elif kind == FINISH:
                break
    finally:
        if writer is not None:
            writer.finish()
            out.close()
    return 0


# --- reading ------------------------------------------------------------------------------------
@dataclass
class LogData:
    """A log read back: the decoded messages per topic, the metadata, and whether the file was
    closed cleanly (``complete``) or ends in an incomplete record (``problem`` says where)."""

    path: str
    topics: dict[str, list] = field(default_factory=dict)
    metadata: dict[str, dict] = field(default_factory=dict)
    complete: bool = False
    problem: str | None = None
    chunks: int = 0

    @property
    def arms(self) -> list[str]:
        return [t[1:-6] for t in self.topics if t.endswith("/servo")]

    @property
    def events(self) -> list[dict]:
        return self.topics.get("/events", [])

    def servo(self, arm: str | None = None) -> dict[str, np.ndarray]:
        """Arrays of the servo messages of ``arm`` (the first arm by default): one row per
        cycle; ``state`` padded with NaN to the longest state logged."""
        arms = self.arms
        if not arms:
            raise KeyError(f"{self.path} has no servo channel")
        name = arms[0] if arm is None else arm
        msgs = self.topics.get(f"/{name}/servo")
        if msgs is None:
            raise KeyError(f"{self.path} has no servo channel for {name!r}; arms: {arms}")
        out: dict[str, np.ndarray] = {}
        if not msgs:
            return out
        for key in msgs[0]:
            if key == "state" or key == "tool":
                width = max((len(m.get(key) or []) for m in msgs), default=0)
                a = np.full((len(msgs), width), np.nan)
                for i, m in enumerate(msgs):
                    v = m.get(key) or []
                    a[i, : len(v)] = np.array(v, dtype=float)
                out[key] = a
            elif isinstance(msgs[0][key], list):
                out[key] = np.array([m[key] for m in msgs], dtype=float)
            else:
                out[key] = np.array([m[key] for m in msgs], dtype=float)
        return out


def log_result(data: LogData, arm: str | None = None):
    """The servo messages of ``arm`` as a :class:`~armcontrol.sim.result.Result` (the measured
    q, q̇ as the plant's state; rows with a fault code or in a safe mode are kept), so the
    simulator's metrics and figures apply to a platform run."""
    from ..sim.result import Result

    s = data.servo(arm)
    q, qd = s["q"], s["qd"]
    z = s.get("state")
    if z is None:
        z = np.zeros((q.shape[0], 0))
    return Result(
        t=s["t"],
        state=np.hstack([q, qd]),
        q=q,
        qd=qd,
        q_measured=q,
        qd_measured=qd,
        q_ref=s["q_ref"],
        qd_ref=s["qd_ref"],
        qdd_ref=s["qdd_ref"],
        torque=s["torque"],
        torque_commanded=s["torque"],
        controller_state=z,
        state_names=[f"z{i}" for i in range(z.shape[1])],
        info={"source": data.path, "platform": True, "complete": data.complete},
    )


#: The first bytes of every MCAP file (the MCAP specification's magic).
MCAP_MAGIC = b"\x89MCAP0\r\n"


def read_log(path) -> LogData:
    """Every message of an MCAP log, tolerating a missing summary and footer and a last record
    cut short (a killed process): reading stops there and ``problem`` says so."""
    from mcap.records import Channel, Chunk, DataEnd, Footer, Message, Metadata
    from mcap.stream_reader import StreamReader, breakup_chunk

    out = LogData(str(path))
    channels: dict[int, str] = {}

    def take(record):
        if isinstance(record, Channel):
            channels[record.id] = record.topic
            out.topics.setdefault(record.topic, [])
        elif isinstance(record, Message):
            topic = channels.get(record.channel_id, f"#{record.channel_id}")
            try:
                out.topics.setdefault(topic, []).append(json.loads(record.data))
            except ValueError:
                out.topics.setdefault(topic, []).append({"raw": record.data.hex()})
        elif isinstance(record, Metadata):
            out.metadata[record.name] = dict(record.metadata)

    with open(path, "rb") as f:
        head = f.read(len(MCAP_MAGIC))
        if head != MCAP_MAGIC:
            raise ValueError(
                f"{path}: not an MCAP log (it does not start with MCAP's magic bytes)"
                if head
                else f"{path}: empty file, not an MCAP log"
            )
        f.seek(0)
        reader = StreamReader(f, emit_chunks=True)
        try:
            for record in reader.records:
                if isinstance(record, Chunk):
                    for inner in breakup_chunk(record):
                        take(inner)
                    out.chunks += 1
                elif isinstance(record, Footer):
                    out.complete = True
                elif isinstance(record, DataEnd):
                    continue
                else:
                    take(record)
        except Exception as exc:  # a record cut short by a kill: everything before it is read
            out.problem = (
                f"the file ends inside a record after {out.chunks} complete chunks "
                f"({type(exc).__name__}); the process was probably killed"
            )
    if not out.complete and out.problem is None:
        out.problem = "no footer: the process did not close the log"
    return out


def summary(path) -> str:
    """A text summary of a log: arms, duration, cycles, lateness, tracking, torques, events."""
    data = read_log(path)
    lines = [
        f"{path}: {'complete' if data.complete else 'INCOMPLETE'}"
        + (f" ({data.problem})" if data.problem else "")
    ]
    meta = data.metadata.get("armcontrol", {})
    if meta:
        lines.append(f"written by armcontrol {meta.get('version', '?')}")
    for topic, msgs in data.topics.items():
        lines.append(f"  {topic}: {len(msgs)} messages")
    for arm in data.arms:
        s = data.servo(arm)
        if not s:
            continue
        t = s["t"]
        lat = s["lateness"] * 1e6
        e = s["q_ref"] - s["q"]
        lines.append(f"\n{arm}: {t.size} cycles, servo time {t[0]:.4f} … {t[-1]:.4f} s")
        lines.append(
            f"  lateness [µs]: median {np.nanmedian(lat):.1f}, p99 {np.nanpercentile(lat, 99):.1f}"
            f", max {np.nanmax(lat):.1f}; cycles late by > one period: "
            f"{int(np.sum(s['lateness'] > np.median(np.diff(t)) if t.size > 1 else 0))}"
        )
        lines.append(
            f"  cycle time [µs]: median {np.nanmedian(s['cycle_time']) * 1e6:.1f}, "
            f"max {np.nanmax(s['cycle_time']) * 1e6:.1f}"
        )
        lines.append(
            f"  tracking error |q_d − q| max per joint: "
            f"{np.array2string(np.nanmax(np.abs(e), axis=0), precision=4)}"
        )
        lines.append(
            f"  |torque| max per joint: "
            f"{np.array2string(np.nanmax(np.abs(s['torque']), axis=0), precision=3)}"
        )
        faults = s["fault"][s["fault"] > 0]
        if faults.size:
            lines.append(f"  fault code {int(faults[0])} at t = {t[s['fault'] > 0][0]:.4f} s")
    ev = data.events
    if ev:
        lines.append(f"\nevents ({len(ev)}):")
        for e in ev[-30:]:
            when = f"t = {e['t']:.4f} s" if isinstance(e.get("t"), int | float) else "—"
            lines.append(
                f"  [{e.get('source', '')}] {e.get('kind', '')}: {e.get('message', '')} ({when})"
            )
    return "\n".join(lines)


def plot(path, out=None) -> Path:
    """A PNG of every arm's tracking errors, torques and lateness (events marked); returns its
    path (default: the log's name with ``.png``)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    data = read_log(path)
    arms = data.arms
    if not arms:
        raise ValueError(f"{path} has no servo data to plot")
    out = Path(out) if out is not None else Path(path).with_suffix(".png")
    fig, axes = plt.subplots(3, len(arms), figsize=(8 * len(arms), 9), squeeze=False, sharex="col")
    for c, arm in enumerate(arms):
        s = data.servo(arm)
        t = s["t"]
        ax = axes[0, c]
        e = s["q_ref"] - s["q"]
        for j in range(e.shape[1]):
            ax.plot(t, e[:, j], lw=0.8, label=f"e{j + 1}")
        ax.set_ylabel("q_d − q [rad]")
        ax.set_title(f"{arm}" + ("" if data.complete else " (log incomplete)"))
        ax.legend(fontsize=7, ncol=3)
        ax = axes[1, c]
        for j in range(s["torque"].shape[1]):
            ax.plot(t, s["torque"][:, j], lw=0.8, label=f"τ{j + 1}")
        ax.set_ylabel("torque [N m]")
        ax.legend(fontsize=7, ncol=3)
        ax = axes[2, c]
        ax.plot(t, s["lateness"] * 1e6, lw=0.6, color="k")
        ax.set_ylabel("lateness [µs]")
        ax.set_xlabel("servo time [s]")
        ax.set_yscale("symlog", linthresh=10)
        for ev in data.events:
            if ev.get("source") == arm and isinstance(ev.get("t"), int | float):
                for a in axes[:, c]:
                    a.axvline(ev["t"], color="r", lw=0.6, alpha=0.6)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


if __name__ == "__main__":
    import sys

    sys.exit(writer_main())


__all__ = [
    "EVENT_SCHEMA",
    "SERVO_SCHEMA",
    "DataLogger",
    "LogData",
    "encode_rows",
    "log_result",
    "plot",
    "read_log",
    "summary",
    "writer_main",
]
