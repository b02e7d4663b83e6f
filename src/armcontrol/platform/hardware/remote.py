"""Backend (c): a robot in another process, reached over a loopback UDP socket.

:class:`RemoteRobot` is the client of :mod:`armcontrol.platform.robot_server`; the packets are
those of :mod:`~armcontrol.platform.hardware.protocol`. It has no thread: :meth:`~RemoteRobot.
read` takes every datagram waiting in the socket (non-blocking) and keeps the newest state,
waiting at most its ``timeout`` for one when none is there, so a read never blocks the loop
longer than the loop allows. The robot's own sample number is ``StateSample.seq`` (a state
older than the newest is dropped), its own clock ``StateSample.t``.

The link is lost (:class:`~.interface.LinkLost`, and lost for good) when no packet has come for
``link_timeout`` seconds, when the server said BYE, or when the socket reports an error (a
datagram to a closed port: the server's process is gone). Power and brakes are CONTROL packets,
acknowledged by the server and resent until they are; the client mirrors the server's power,
brake and watchdog flags from the first state made after its last control, so a robot whose
own watchdog switched the power off refuses :meth:`~RemoteRobot.write` with a message saying so
(:attr:`~RemoteRobot.robot_fault`).

Every state echoes the newest packet the server had received when it made the state, so the
client measures, on its own clock alone, the *wire* round trip (the two datagrams) and the
*response* time (a command sent → the first state made after it arrived; up to one robot
period more): :meth:`~RemoteRobot.round_trip`. :func:`measure_round_trip` runs N such exchanges
against a server and returns the statistics (the benchmark's helper).
"""

from __future__ import annotations

import functools
import os
import select
import socket
import threading
import time
from dataclasses import dataclass
from typing import Any, cast

import numpy as np

from . import protocol as pr
from .interface import CommandRejected, HardwareFault, HardwareInterface, LinkLost, StateSample
from .udp import ArrayCell

#: Entries of ``RemoteRobot._lk`` (float64), the link state the compiled exchange
#: (:mod:`~armcontrol.platform.remote_run`) shares: the client's seq; the newest packet's
#: seq, stamp and arrival; the last packet's arrival; the newest state's sample number and
#: robot time; its flags and echo; the newest command's seq; counts (on time, stale, states,
#: lost); the newest echo measured and round trips; the seq of the last control; a datagram
#: the compiled side left for Python (length, arrival); a socket error's errno.
(K_SEQ, K_RX_SEQ, K_RX_STAMP, K_RX_TIME, K_LAST_RX, K_SAMPLE, K_SAMPLE_T, K_FLAGS, K_ECHO_SEQ,
 K_CMD_SEQ, K_ON_TIME, K_STALE, K_STATES, K_LOST, K_ECHO, K_TRIPS, K_SYNC, K_STASH, K_STASH_T,
 K_ERRNO) = range(20)  # fmt: skip
LINK_SIZE = 20


def _locked(method):
    """The method under the robot's lock (:class:`RemoteRobot`: one thread at a time)."""

    @functools.wraps(method)
    def locked(self, *args, **kwargs):
        with self._lock:
            return method(self, *args, **kwargs)

    return locked


@dataclass(frozen=True)
class Stats:
    """Statistics of a sample of durations [s]."""

    count: int
    median: float
    p99: float
    p999: float
    max: float
    mean: float

    @classmethod
    def of(cls, values) -> Stats:
        v = np.asarray(values, dtype=float)
        if v.size == 0:
            return cls(0, *([float("nan")] * 5))
        p50, p99, p999 = np.percentile(v, [50, 99, 99.9])
        top, mean = float(v.max()), float(v.mean())
        return cls(int(v.size), float(p50), float(p99), float(p999), top, mean)

    def __str__(self) -> str:
        us = lambda x: f"{x * 1e6:.0f} µs"  # noqa: E731
        return (
            f"median {us(self.median)}, p99 {us(self.p99)}, p99.9 {us(self.p999)}, "
            f"max {us(self.max)} (n = {self.count})"
        )


@dataclass(frozen=True)
class RoundTrip:
    """Round trips measured from echoed time stamps (module docstring).

    wire : the two datagrams alone (the time the server held the command is taken out);
    response : command sent → the first state made after it arrived.
    states, lost : states received, and datagrams of the server missing (gaps in its seq).
    on_time, stale : states received after a command was written that the robot made with the
        client's newest command in hand, and those it made before that command arrived (the
        command missed its period: the robot held the one before).
    """

    wire: Stats
    response: Stats
    states: int
    lost: int
    on_time: int = 0
    stale: int = 0


class RemoteRobot(HardwareInterface):
    """The robot served at ``address`` (host, port), which must have ``n`` joints.

    Parameters
    ----------
    address : (host, port) of the robot server.
    n : joints the program expects (connect refuses another robot; None: the robot's).
    timeout : seconds connect and each power/brake/fault request wait for the server's answer.
    link_timeout : seconds without any packet after which the link is lost.
    command_interface : "torque" or "voltage" if the program needs one (None: the robot's).
    state_interfaces : state interfaces the program needs (connect refuses a robot without).
    history : how many round trips :meth:`round_trip` keeps (the newest).

    Thread-safe: every public method takes the robot's lock (re-entrant), so the servo
    thread's read/write, a status thread's :meth:`round_trip` or :attr:`robot_flags` and a
    request from another thread (power, brakes, :meth:`inject`) never interleave on the socket
    or on the state they share (sequence counter, newest sample, acknowledgements). A request
    holds the lock until its ACK (one round trip), so the servo loop sends its own
    (``ServoLoop.run_in_loop``) rather than be held up by another thread's.
    """

    _seq = ArrayCell("_lk", K_SEQ, int)
    _rx_seq = ArrayCell("_lk", K_RX_SEQ, int)
    _rx_stamp = ArrayCell("_lk", K_RX_STAMP)
    _rx_time = ArrayCell("_lk", K_RX_TIME)
    _last_rx = ArrayCell("_lk", K_LAST_RX)
    _flags = ArrayCell("_lk", K_FLAGS, int)
    last_echo_seq = ArrayCell("_lk", K_ECHO_SEQ, int)
    last_command_seq = ArrayCell("_lk", K_CMD_SEQ, int)
    _on_time = ArrayCell("_lk", K_ON_TIME, int)
    _stale = ArrayCell("_lk", K_STALE, int)
    _states = ArrayCell("_lk", K_STATES, int)
    _lost_packets = ArrayCell("_lk", K_LOST, int)
    _echo = ArrayCell("_lk", K_ECHO, int)
    _trips = ArrayCell("_lk", K_TRIPS, int)
    _sync_seq = ArrayCell("_lk", K_SYNC, int)

    def __init__(
        self,
        address,
        n: int | None,
        *,
        timeout: float = 2.0,
        link_timeout: float = 0.1,
        command_interface: str | None = None,
        state_interfaces=("position", "velocity"),
        history: int = 1 << 16,
    ):
        host, port = address
        self.address = (str(host), int(port))
        if n is not None and (int(n) != n or n < 1):
            raise ValueError(f"n must be a whole number of joints ≥ 1 or None, got {n!r}")
        for label, value in (("timeout", timeout), ("link_timeout", link_timeout)):
            if not (np.isfinite(value) and value > 0):
                raise ValueError(f"{label} must be a positive number of seconds, got {value!r}")
        if command_interface not in (None, "torque", "voltage"):
            raise ValueError(
                f"command_interface must be 'torque', 'voltage' or None, got {command_interface!r}"
            )
        # None only until connect() reads n from the server's DESCRIBE (n=None given here)
        self.n = cast(int, None if n is None else int(n))
        self.timeout = float(timeout)
        self.link_timeout = float(link_timeout)
        self._want_command = command_interface
        self._want_states = tuple(state_interfaces or ())
        if command_interface:
            self.command_interface = command_interface
        self._history = int(history)
        self._lock = threading.RLock()
        self._lk = np.zeros(LINK_SIZE)
        self._stash = np.zeros(65536, dtype=np.uint8)
        self._counts = np.full(5, -1, dtype=np.int64)  # the link's state layout (first state)
        self._vals = np.zeros(0)
        self._sock: socket.socket | None = None
        self._powered = False
        self._braked = True
        self.description: dict[str, Any] = {}

    # --- the link ------------------------------------------------------------------------------
    def _reset(self) -> None:
        self._lk[:] = 0.0
        self._counts[:] = -1
        self._seq = 0
        self._rx_seq = 0
        self._rx_stamp = 0.0
        self._rx_time = time.perf_counter()
        self._last_rx = self._rx_time
        self._lost: str | None = None
        self._sample: StateSample | None = None
        self._new = False
        self._acks: dict[int, pr.Ack] = {}
        self._sync_seq = 0
        self._fault = False
        self._flags = 0
        self._echo = 0
        self._wire = np.zeros(self._history)
        self._response = np.zeros(self._history)
        self._trips = 0
        self._states = 0
        self._lost_packets = 0
        self._on_time = self._stale = 0
        self.rejected = 0
        #: seq of the newest command written, and the echo_seq of the newest state: the
        #: state was made with that command in hand when the second is not before the first.
        self.last_command_seq = 0
        self.last_echo_seq = 0

    @_locked
    def connect(self) -> None:
        """HELLO, check the DESCRIBE (n, command and state interfaces), wait for a state."""
        if self._sock is not None:
            return
        self._reset()
        sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        sock.connect(self.address)
        sock.setblocking(False)
        self._sock = sock
        try:
            self._handshake()
        except BaseException:
            if self._lost is None:  # let the server go at once (it would refuse others a while)
                try:
                    self._send(pr.PacketType.BYE, "the client refused the robot")
                except LinkLost:
                    pass
            self._close()
            raise

    def _handshake(self) -> None:
        where = f"{self.address[0]}:{self.address[1]}"
        deadline = time.perf_counter() + self.timeout
        while not self.description:
            self._send(pr.PacketType.HELLO)
            self._wait(min(deadline, time.perf_counter() + 0.2), lambda: bool(self.description))
            if self._lost is not None:
                raise LinkLost(f"no robot at {where}: {self._lost}")
            if not self.description and time.perf_counter() >= deadline:
                raise LinkLost(f"no robot server answered at {where} within {self.timeout} s")
        d = self.description
        problems = []
        if self.n is None and isinstance(d.get("n"), int):
            self.n = d["n"]
        if d.get("n") != self.n:
            problems.append(f"it has {d.get('n')} joints, the program expects {self.n}")
        ci = d.get("command_interface")
        if self._want_command and ci != self._want_command:
            problems.append(f"it takes {ci} commands, the program writes {self._want_command}")
        have = tuple(d.get("state_interfaces", ()))
        missing = [s for s in self._want_states if s not in have]
        if missing:
            problems.append(f"it has no {', '.join(missing)} state (it has {', '.join(have)})")
        if problems:
            raise HardwareFault(
                f"the robot at {where} ({d.get('arm', '?')}) does not fit: {'; '.join(problems)}"
            )
        self.command_interface = cast(str, ci)  # as the server says (it always does)
        self.state_interfaces = have
        self.period = float(d.get("period", 0.0))
        self.watchdog = float(d.get("watchdog", 0.0))
        if not self._wait(deadline, lambda: self._sample is not None):
            raise LinkLost(f"the robot at {where} sent no state within {self.timeout} s")

    @_locked
    def disconnect(self) -> None:
        """Power off (brakes on) if the link still works, BYE, close. Idempotent."""
        if self._sock is None:
            return
        try:
            if self._lost is None:
                self.disable_power()
                self._send(pr.PacketType.BYE, "the client disconnected")
        except HardwareFault:
            pass
        finally:
            self._close()

    def _close(self) -> None:
        if self._sock is not None:
            self._sock.close()
            self._sock = None
        self._powered = False
        self._braked = True

    def __enter__(self) -> RemoteRobot:
        self.connect()
        return self

    def __exit__(self, *exc) -> None:
        self.disconnect()

    def _require_connected(self) -> None:
        if self._sock is None:
            raise CommandRejected(
                f"the remote robot at {self.address[0]}:{self.address[1]} is not connected: "
                "connect() first"
            )

    def _check_link(self, now: float) -> None:
        if self._lost is None and now - self._last_rx > self.link_timeout:
            self._poll()  # datagrams may be waiting (the caller did not read for a while)
        if self._lost is None and now - self._last_rx > self.link_timeout:
            self._lost = (
                f"no packet from the robot at {self.address[0]}:{self.address[1]} for "
                f"{now - self._last_rx:.3f} s (link timeout {self.link_timeout} s)"
            )
        if self._lost is not None:
            self._powered = False
            self._braked = True
            raise LinkLost(self._lost)

    # --- datagrams -----------------------------------------------------------------------------
    def _send(self, kind: pr.PacketType, body=None) -> tuple[int, bytes]:
        self._seq += 1
        now = time.perf_counter()
        age = now - self._rx_time
        header = pr.Header(kind, self._seq, now, 0, self._rx_seq, self._rx_stamp, age)
        data = pr.pack(header, body)
        self._sendraw(data)
        return self._seq, data

    def _sendraw(self, data: bytes) -> None:
        assert self._sock is not None  # only called when connected
        try:
            self._sock.send(data)
        except OSError as exc:
            self._lost = self._lost or f"the robot's socket failed ({exc.strerror or exc})"
            raise LinkLost(self._lost) from None

    def _poll(self) -> None:
        """Handle every datagram waiting (never blocks): first the one the compiled exchange
        left (``_stash``), then the socket's."""
        if self._lk[K_STASH] > 0:
            data = self._stash[: int(self._lk[K_STASH])].tobytes()
            self._lk[K_STASH] = 0
            self._handle(data, float(self._lk[K_STASH_T]))
        sock = self._sock
        assert sock is not None  # only called when connected
        while True:
            try:
                data = sock.recv(65536)
            except (BlockingIOError, InterruptedError):
                return
            except OSError as exc:  # ECONNREFUSED: nothing listens at the server's port now
                self._lost = self._lost or (
                    f"the robot server at {self.address[0]}:{self.address[1]} is gone "
                    f"({exc.strerror or exc})"
                )
                return
            self._handle(data, time.perf_counter())

    def _wait(self, deadline: float, done) -> bool:
        """Handle datagrams until ``done()`` or ``deadline`` (perf_counter) or a lost link."""
        self._poll()
        sock = cast(socket.socket, self._sock)  # connected: _poll asserted it
        while not done() and self._lost is None:
            remaining = deadline - time.perf_counter()
            if remaining <= 0:
                break
            select.select([sock], [], [], remaining)
            self._poll()
        return bool(done())

    def _handle(self, data: bytes, now: float) -> None:
        try:
            packet = pr.unpack(data)
        except pr.ProtocolError:
            self.rejected += 1
            return
        h = packet.header
        self._last_rx = now
        if self._rx_seq and pr.seq_after(h.seq, self._rx_seq):
            self._lost_packets += (h.seq - self._rx_seq - 1) % pr.SEQ_MODULUS
        if not self._rx_seq or pr.seq_after(h.seq, self._rx_seq):
            self._rx_seq, self._rx_stamp, self._rx_time = h.seq, h.stamp, now
        kind = packet.type
        if kind is pr.PacketType.STATE:
            self._state(h, cast(pr.State, packet.body), now)
        elif kind is pr.PacketType.ACK:
            self._acks[h.echo_seq] = cast(pr.Ack, packet.body)
        elif kind is pr.PacketType.DESCRIBE:
            self.description = cast("dict[str, Any]", packet.body)
        elif kind is pr.PacketType.BYE:
            self._lost = self._lost or f"the robot server said bye: {packet.body}"

    def _state(self, h: pr.Header, s: pr.State, now: float) -> None:
        if self._sample is not None and s.sample <= self._sample.seq:
            return  # older than the newest: reordered or late
        self._states += 1
        opt = lambda a: a if a.size else None  # noqa: E731
        self._sample = StateSample(
            s.t, int(s.sample), s.q, s.qd, opt(s.current), opt(s.force), opt(s.extra)
        )
        self._keep_layout(s)
        self._new = True
        self._flags = h.flags
        self.last_echo_seq = h.echo_seq
        if self.last_command_seq:
            if pr.seq_not_before(h.echo_seq, self.last_command_seq):
                self._on_time += 1
            else:
                self._stale += 1
        if pr.seq_not_before(h.echo_seq, self._sync_seq):
            self._powered = bool(h.flags & pr.POWERED)
            self._braked = bool(h.flags & pr.BRAKED)
            self._fault = bool(h.flags & pr.WATCHDOG_FAULT)
        if h.echo_seq and pr.seq_after(h.echo_seq, self._echo):
            self._echo = h.echo_seq
            i = self._trips % self._history
            self._response[i] = now - h.echo_stamp
            self._wire[i] = now - h.echo_stamp - h.echo_age
            self._trips += 1

    # --- the compiled exchange (platform/remote_run.py) ------------------------------------------
    def _keep_layout(self, s: pr.State) -> None:
        """The newest state's sample number, time and arrays where the compiled exchange
        reads and writes them (``_lk``, ``_vals``, in the layout ``_counts``)."""
        counts = [a.size for a in (s.q, s.qd, s.current, s.force, s.extra)]
        if self._counts[0] < 0:
            self._counts[:] = counts
            self._vals = np.zeros(sum(counts))
        self._lk[K_SAMPLE] = s.sample
        self._lk[K_SAMPLE_T] = s.t
        if list(self._counts) == counts:
            self._vals[:] = np.concatenate([s.q, s.qd, s.current, s.force, s.extra])

    def compiled_link(self) -> dict | None:
        """What the compiled exchange needs (the socket's fd and the shared arrays), or None
        when the next cycles need Python: not connected, the link lost, a datagram left
        for Python, or the newest state not plain (its flags other than powered alone: brakes,
        the watchdog fault, a fault injection)."""
        if (
            self._sock is None
            or self._lost is not None
            or self._sample is None
            or self._lk[K_STASH] > 0
            or self._flags != pr.POWERED
            or self._fault
            or self._counts[0] != self.n
        ):
            return None
        return dict(fd=self._sock.fileno(), lk=self._lk, stash=self._stash, vals=self._vals,
                    counts=self._counts, response=self._response, wire=self._wire)  # fmt: skip

    def compiled_done(self) -> None:
        """After a compiled exchange: the newest sample as a StateSample, a socket error as a
        lost link (the messages of :meth:`_poll` and :meth:`_sendraw`)."""
        lk = self._lk
        if self._sample is not None and int(lk[K_SAMPLE]) != self._sample.seq:
            n = self.n
            v = self._vals.copy()
            c = np.cumsum(self._counts)
            opt = lambda a: a if a.size else None  # noqa: E731
            self._sample = StateSample(
                float(lk[K_SAMPLE_T]), int(lk[K_SAMPLE]), v[:n], v[n : 2 * n],
                opt(v[c[1] : c[2]]), opt(v[c[2] : c[3]]), opt(v[c[3] : c[4]]),
            )  # fmt: skip
            self._new = True
        if lk[K_ERRNO] != 0:
            e = int(lk[K_ERRNO])
            lk[K_ERRNO] = 0
            self._lost = self._lost or (
                f"the robot server at {self.address[0]}:{self.address[1]} is gone "
                f"({os.strerror(e)})"
            )

    # --- the hardware interface --------------------------------------------------------------
    @_locked
    def read(self, timeout: float = 0.0) -> StateSample:
        """The newest state; the previous one again (same seq) if none came within
        ``timeout`` s. LinkLost when the link is gone (module docstring)."""
        self._require_connected()
        self._new = False
        if timeout > 0:
            self._wait(time.perf_counter() + timeout, lambda: self._new)
        else:
            self._poll()
        self._check_link(time.perf_counter())
        assert self._sample is not None  # connect() waited for the first state
        return self._sample

    @_locked
    def write(self, command) -> None:
        """Send the command (n,); the robot holds it until the next one."""
        self._require_connected()
        self._check_link(time.perf_counter())
        if self._fault:
            raise CommandRejected(
                f"the robot's watchdog fired (no command for {self.watchdog} s): its power is "
                "off and its brakes on; enable_power() to drive it again"
            )
        u = self._check_command(command)
        self.last_command_seq = self._send(pr.PacketType.COMMAND, u)[0]

    @_locked
    def _request(self, op: pr.Op, args=(0.0, 0.0, 0.0)) -> None:
        """Send CONTROL ``op`` and wait for its ACK, resending it every 50 ms (same seq)."""
        self._require_connected()
        self._check_link(time.perf_counter())
        seq, data = self._send(pr.PacketType.CONTROL, pr.Control(op, tuple(args)))
        if op is pr.Op.EXIT:
            return  # the server ends at once: there is no answer
        deadline = time.perf_counter() + self.timeout
        while True:
            if self._wait(min(deadline, time.perf_counter() + 0.05), lambda: seq in self._acks):
                break
            if self._lost is not None:
                raise LinkLost(self._lost)
            if time.perf_counter() >= deadline:
                raise HardwareFault(
                    f"the robot did not answer {op.name.lower()} within {self.timeout} s"
                )
            self._sendraw(data)
        ack = self._acks.pop(seq)
        if not ack.ok:
            raise CommandRejected(f"the robot refused {op.name.lower()}: {ack.message}")
        self._sync_seq = seq

    @_locked
    def enable_power(self) -> None:
        """Amplifiers on (the robot's watchdog fault is cleared; the brakes stay as they are)."""
        self._request(pr.Op.POWER_ON)
        self._powered = True
        self._fault = False

    @_locked
    def disable_power(self) -> None:
        """Amplifiers off, brakes on. On a lost link only the client's view changes (the
        robot's own watchdog switches it off)."""
        try:
            if self._sock is not None:
                self._request(pr.Op.POWER_OFF)
        except LinkLost:
            pass
        finally:
            self._powered = False
            self._braked = True

    @_locked
    def set_brakes(self, engaged: bool) -> None:
        """Engage (True) or release (False) the brakes."""
        if engaged:
            try:
                self._request(pr.Op.BRAKES_ON)
            except LinkLost:
                if self._sock is None:
                    raise
            finally:
                self._braked = True
        else:
            self._request(pr.Op.BRAKES_OFF)
            self._braked = False

    # --- beyond the interface ----------------------------------------------------------------
    def inject(self, fault: str, **arguments: float) -> None:
        """Ask the server to inject ``fault`` (protocol.FAULTS: dropout, stuck, nan, late,
        exit, clear) with its arguments (duration, count, joint, delay)."""
        c = pr.control(fault, **arguments)
        self._request(c.op, c.args)

    @property
    @_locked
    def robot_fault(self) -> bool:
        """Whether the robot's own watchdog has switched its power off (until enable_power)."""
        return self._fault

    @property
    @_locked
    def robot_flags(self) -> dict:
        """The newest state's flags: powered, braked, watchdog fault, injecting."""
        f = getattr(self, "_flags", 0)
        return {
            "powered": bool(f & pr.POWERED),
            "braked": bool(f & pr.BRAKED),
            "watchdog_fault": bool(f & pr.WATCHDOG_FAULT),
            "injecting": bool(f & pr.INJECTING),
        }

    @_locked
    def reset_round_trip(self) -> None:
        """Forget the round trips (and the counts) so far, to measure one phase of a run."""
        self._trips = 0
        self._on_time = self._stale = self._states = self._lost_packets = 0

    @_locked
    def round_trip(self) -> RoundTrip:
        """Statistics of the round trips measured so far (the newest ``history``)."""
        k = min(self._trips, self._history)
        return RoundTrip(
            Stats.of(self._wire[:k]), Stats.of(self._response[:k]), self._states,
            self._lost_packets, self._on_time, self._stale,
        )  # fmt: skip


def measure_round_trip(
    address=None,
    exchanges: int = 5000,
    *,
    arm: str = "puma560",
    rate: float = 1000.0,
    q0=None,
    wn: float = 20.0,
    link_timeout: float = 0.5,
    **server_options,
) -> RoundTrip:
    """Round trips of ``exchanges`` command/state exchanges (read the new state → torque →
    write) with the robot at ``address``, or with a server it starts (``arm``, ``rate``,
    ``q0``, ``server_options`` as :func:`~armcontrol.platform.robot_server.start_robot_server`)
    and stops. The exchanges are a servo loop's: the arm is held at its first measured pose by
    PD plus gravity on the arm the robot describes, K_p = ω_n² diag M(q), K_v = 2 ω_n diag M(q)
    (zero torque for an arm this process cannot build).
    """
    from ..robot_server import start_robot_server

    if address is None:
        with start_robot_server(arm, rate, q0, **server_options) as server:
            return measure_round_trip(server.address, exchanges, wn=wn, link_timeout=link_timeout)
    from ...model.arms import get
    from ...model.dynamics import gravity, inertia

    robot = RemoteRobot(address, None, link_timeout=link_timeout)
    robot.connect()
    try:
        d = robot.description
        try:
            model = get(d.get("arm", ""), **d.get("arm_options", {}))
        except Exception:  # an arm this process cannot build: zero torque
            model = None
        period = robot.period or 1e-3
        sample = robot.read(timeout=2 * period)
        hold = np.array(sample.q)
        if model is not None:
            m = np.diag(inertia(model, hold))
            kp, kv = wn**2 * m, 2.0 * wn * m
            gravity(model, hold)  # compiled (or loaded) before the power is on
        robot.enable_power()
        robot.set_brakes(False)
        robot.reset_round_trip()
        for _ in range(exchanges):
            sample = robot.read(timeout=2 * period)
            if model is None:
                u = np.zeros(robot.n)
            else:
                u = kp * (hold - sample.q) - kv * sample.qd + gravity(model, sample.q)
            robot.write(u)
        return robot.round_trip()
    finally:
        robot.disconnect()
