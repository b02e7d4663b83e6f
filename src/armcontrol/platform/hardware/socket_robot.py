"""The robot side of backend (c): a SimulatedRobot served over UDP in real time.

:class:`RobotServer` owns its clock and its plant: a
:class:`~armcontrol.platform.hardware.simulated.SimulatedRobot` of a named arm (or of any
Plant) ticked every period T = 1/rate (the wait is a sleep to shortly before the deadline,
then a spin), the plant advanced one period per tick with the last command held (zero-order
hold), and a STATE packet (:mod:`~armcontrol.platform.hardware.protocol`) sent to the
connected client after every tick. A command that arrives between ticks k and k + 1 is applied
over the next period, so a client that answers each state within one period drives the plant
exactly as the simulator's digital loop does.

One client at a time (its HELLO connects it; another client is refused until it says BYE or
has been silent for ``client_timeout``). The robot's watchdog runs while the power is on and
the brakes are released: no command for ``watchdog`` seconds (default 0.05) switches the power
off and engages the brakes, and every following STATE carries the watchdog-fault flag until the
client switches the power on again. A server that falls more than ``max_catch_up`` periods
behind (the process was descheduled) advances the plant those periods at once, holding the
command, so its time stays k·T on the wall clock; beyond that it restarts its schedule and
counts an overrun.

Fault injection (CONTROL packets, for tests): ``dropout`` (no STATE for ``duration`` s),
``stuck`` (q reported frozen at its value for ``duration`` s while the plant moves; q̇ stays
true), ``nan`` (the next ``count`` STATEs carry NaN in q, in joint ``joint`` or all of them),
``late`` (every STATE sent ``delay`` s after it was made, for ``duration`` s: its echo then
shows the delay in the round trip), ``exit`` (``os._exit(1)`` at once, as a crash), ``clear``.

The plain ticks (a client connected, no fault injection active) run in machine code without
the GIL (:mod:`~armcontrol.platform.hardware.server_run`, ``compiled=True``, Linux): the same
schedule, packets and watchdog; every packet but the client's COMMANDs, and every tick around a
fault, is this module's Python. The process around it (command line, subprocess start) is
:mod:`armcontrol.platform.robot_server`.
"""

from __future__ import annotations

import gc
import ipaddress
import os
import select
import socket
import sys
import time
from collections import deque
from importlib import import_module
from typing import cast

import numpy as np

from . import server_run as sr
from .protocol import (
    BRAKED,
    INJECTING,
    POWERED,
    VERSION,
    WATCHDOG_FAULT,
    Ack,
    Header,
    Op,
    PacketType,
    ProtocolError,
    State,
    pack,
    unpack,
)
from .simulated import SimulatedRobot
from .udp import ArrayCell


class RobotServer:
    """The robot ``robot`` (a SimulatedRobot, not yet connected) served over UDP.

    Parameters
    ----------
    robot : SimulatedRobot
        The plant and its period T (one tick each).
    host, port : where to listen (port 0: an ephemeral port; :meth:`open` returns the address).
    watchdog : seconds without a command, power on and brakes released, before the robot
        switches the power off (0: no watchdog).
    spin : seconds before each deadline spent polling instead of sleeping.
    allow_remote : accept a non-loopback ``host``.
    client_timeout : seconds of silence after which another client may take over.
    max_catch_up : periods a late tick may make up at once before the schedule restarts.
    name : the arm's name, sent in DESCRIBE.
    info : further DESCRIBE entries (JSON values: how the plant was built).
    compiled : run the plain ticks in machine code (module docstring; False: every tick in
        Python).
    """

    seq = ArrayCell("_link", sr.L_SEQ, int)
    rx_seq = ArrayCell("_link", sr.L_RX_SEQ, int)
    rx_stamp = ArrayCell("_link", sr.L_RX_STAMP)
    rx_time = ArrayCell("_link", sr.L_RX_TIME)
    last_kick = ArrayCell("_link", sr.L_LAST_KICK)
    deadline = ArrayCell("_link", sr.L_DEADLINE)
    ticks = ArrayCell("_link", sr.L_TICKS, int)
    overruns = ArrayCell("_link", sr.L_OVERRUNS, int)
    max_lateness = ArrayCell("_link", sr.L_MAX_LATENESS)

    def __init__(
        self,
        robot: SimulatedRobot,
        *,
        host: str = "127.0.0.1",
        port: int = 0,
        watchdog: float = 0.05,
        spin: float = 2e-4,
        allow_remote: bool = False,
        client_timeout: float = 1.0,
        max_catch_up: int = 50,
        name: str = "",
        info: dict | None = None,
        compiled: bool = True,
    ):
        if not isinstance(robot, SimulatedRobot):
            raise TypeError(f"robot must be a SimulatedRobot, got {type(robot).__name__}")
        for label, value in (("watchdog", watchdog), ("spin", spin)):
            if not (np.isfinite(value) and value >= 0):
                raise ValueError(f"{label} must be a number of seconds ≥ 0, got {value!r}")
        self.robot = robot
        self.period = robot.period
        self.host = check_host(host, allow_remote)
        self.port = int(port)
        self.watchdog = float(watchdog)
        self.spin = float(spin)
        self.client_timeout = float(client_timeout)
        self.max_catch_up = int(max_catch_up)
        self.name = name or getattr(getattr(robot.plant, "robot", None), "name", "plant")
        self.info = dict(info or {})
        self.compiled = bool(compiled) and sr.AVAILABLE
        self._link = np.zeros(sr.LINK_SIZE)
        self.sock: socket.socket | None = None
        self._stop = False
        self.compiled_ticks = 0  # ticks the compiled run served
        # statistics of the schedule (ticks, overruns, max_lateness: in ``_link``)
        self.rejected = 0

    # --- set-up ------------------------------------------------------------------------------
    def open(self) -> tuple[str, int]:
        """Connect the plant (compile its kernels) and bind the socket; the bound address."""
        robot = self.robot
        robot.connect()
        self._first_step()
        self.n = robot.n
        self.u = np.zeros(self.n)
        sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        sock.bind((self.host, self.port))
        sock.setblocking(False)
        self.sock = sock
        self.address = sock.getsockname()
        self.t0 = time.perf_counter()
        self._reset_session(None)
        self._ticks = sr.serve_ticks() if self.compiled else None  # compiled (or loaded) now
        self._stepper = robot.compiled_stepper() if self.compiled else None
        if self._stepper is None:
            self._ticks = None
        else:
            self._out = np.zeros(65536, dtype=np.uint8)
            self._in = np.zeros(65536, dtype=np.uint8)
            self._src = np.zeros(16, dtype=np.uint8)
            self._zero = np.zeros(robot._input_size())
            self._flags = np.zeros(3, dtype=np.int64)
        return self.address

    def _first_step(self) -> None:
        """Take the first powered step now, on a throwaway robot of the same plant: the
        plant's kernels are compiled (or loaded) before the first client's period."""
        robot = self.robot
        warm = SimulatedRobot(robot.plant, robot.q0, robot.period, robot.substeps)
        warm.connect()
        warm.enable_power()
        warm.set_brakes(False)
        warm.write(np.zeros(robot.n))
        warm.idle()

    def _reset_session(self, client) -> None:
        self.client = client
        self._client_addr = None if client is None else sr.sockaddr_of(client)
        self.seq = 0
        self.rx_seq = 0
        self.rx_stamp = 0.0
        self.rx_time = time.perf_counter()
        self.last_kick = self.rx_time
        self.control_seq = None
        self.control_ack = b""
        self.fault = False
        self.dropout_until = self.stuck_until = self.late_until = -1.0
        self.stuck_q: np.ndarray | None = None
        self.nan_left = 0
        self.nan_joint = -1
        self.late_delay = 0.0
        self.late_queue: deque[tuple[float, bytes]] = deque()

    def describe(self) -> dict:
        """The DESCRIBE payload: what the client checks before it drives the robot."""
        return {
            "n": self.n,
            "command_interface": self.robot.command_interface,
            "state_interfaces": list(self.robot.state_interfaces),
            "period": self.period,
            "watchdog": self.watchdog,
            "arm": self.name,
            "protocol": VERSION,
            **self.info,
        }

    def stop(self) -> None:
        """Ask :meth:`serve` to return after the current tick (safe from a signal handler)."""
        self._stop = True

    def close(self, reason: str = "the robot server is shutting down") -> None:
        """Power off, brakes on, BYE to the client, socket closed. Idempotent."""
        self.robot.disable_power()
        if self.sock is None:
            return
        if self.client is not None:
            self._send(PacketType.BYE, reason, self.client)
        self.sock.close()
        self.sock = None

    # --- the schedule ------------------------------------------------------------------------
    def serve(self, duration: float | None = None) -> None:
        """Tick at the robot's rate until :meth:`stop` (or ``duration`` seconds)."""
        if self.sock is None:
            self.open()
        gc.collect()
        gc.freeze()  # nothing allocated so far is ever scanned again: shorter, rarer pauses
        start = time.perf_counter()
        end = None if duration is None else start + duration
        self.deadline = start + self.period
        while not self._stop and (end is None or self.deadline < end):
            if self._ticks is not None and self._plain():
                self._serve_compiled(end)
            else:
                self._tick()

    def _plain(self) -> bool:
        """Whether the next ticks can run compiled: a client, no fault injection active."""
        now = time.perf_counter()
        return (
            self.client is not None
            and now >= self.dropout_until
            and now >= self.stuck_until
            and now >= self.late_until
            and self.nan_left == 0
            and not self.late_queue
        )

    def _serve_compiled(self, end: float | None) -> None:
        """Compiled ticks for at most 0.25 s (or to ``end``); then what Python must do."""
        robot = self.robot
        ticks, st, sock, k = self._ticks, self._stepper, self.sock, robot._kernels
        # serve() runs this only with both compiled (open() set them) and the socket open
        assert ticks is not None and st is not None and sock is not None and k is not None
        until = time.perf_counter() + 0.25
        until = until if end is None else min(until, end)
        self._flags[:] = (robot.powered, robot.braked, self.fault)
        ticks0 = self.ticks
        reason = ticks(
            sock.fileno(), self._in, self._src, self._client_addr, self._out, self._link,
            self.u, self._zero, self._flags, self.period, self.spin, self.max_catch_up,
            self.watchdog, until, self.t0, st["plant"], st["params"], st["work"], st["x"],
            st["trace"], st["dist"], st["clock"], st["h"], st["substeps"],
            k.acceleration_offset,
        )  # fmt: skip
        self.compiled_ticks += self.ticks - ticks0
        if reason == sr.WATCHDOG:  # the tick's steps are done: Python finishes it
            self._end_tick(self._link[sr.L_NOW])
        elif reason == sr.PACKET:
            self._drain(time.perf_counter())
        # END, SIGNAL: the serve loop checks the stop flag (the signal's handler ran)

    def _tick(self) -> None:
        """One tick in Python: wait, the periods due, the watchdog, the state."""
        period = self.period
        deadline = self.deadline
        self._wait(deadline)
        now = time.perf_counter()
        lateness = now - deadline
        self.max_lateness = max(self.max_lateness, lateness)
        behind = int(lateness // period)
        if behind > self.max_catch_up:
            self.overruns += 1
            steps, self.deadline = 1, now + period
        else:
            steps = 1 + behind
            self.deadline = deadline + steps * period
        self._drain(now)
        for _ in range(steps):
            self._step()
        self.ticks += steps
        self._end_tick(now)

    def _end_tick(self, now: float) -> None:
        self._check_watchdog(now)
        now = time.perf_counter()  # the state is made now, after the plant's step
        self._send_state(now)
        self._flush_late(now)

    def _wait(self, deadline: float) -> None:
        """Handle packets as they come until ``deadline``: select until ``spin`` before it,
        then poll (the client's commands are stamped on arrival either way)."""
        sock = self.sock
        assert sock is not None  # open
        while True:
            now = time.perf_counter()
            remaining = deadline - now
            if remaining <= 0:
                return
            if remaining > self.spin or self.client is None:
                ready, _, _ = select.select([sock], [], [], max(remaining - self.spin, 0.0))
                if ready:
                    self._drain(time.perf_counter())
            else:
                self._drain(now)

    def _drain(self, now: float) -> None:
        sock = self.sock
        assert sock is not None  # open
        while True:
            try:
                data, addr = sock.recvfrom(65536)
            except (BlockingIOError, InterruptedError):
                return
            except OSError:  # an ICMP error of an earlier send: the client is gone
                continue
            self._handle(data, addr, time.perf_counter())

    def _step(self) -> None:
        robot = self.robot
        if robot.powered and not robot.braked:
            robot.write(self.u)
        else:
            robot.idle()

    def _check_watchdog(self, now: float) -> None:
        robot = self.robot
        if (
            self.watchdog > 0
            and robot.powered
            and not robot.braked
            and now - self.last_kick > self.watchdog
        ):
            robot.disable_power()
            self.u[:] = 0.0
            self.fault = True
            print(
                f"robot server: watchdog: no command for {now - self.last_kick:.3f} s "
                f"(limit {self.watchdog} s): power off, brakes on",
                file=sys.stderr,
                flush=True,
            )

    # --- packets out ---------------------------------------------------------------------------
    def _header(self, kind: PacketType, now: float, flags: int = 0) -> Header:
        self.seq += 1
        return Header(
            kind, self.seq, now - self.t0, flags, self.rx_seq, self.rx_stamp, now - self.rx_time
        )

    def _send(self, kind: PacketType, body, addr, now: float | None = None) -> bytes:
        now = time.perf_counter() if now is None else now
        data = pack(self._header(kind, now), body)
        self._sendto(data, addr)
        return data

    def _sendto(self, data: bytes, addr) -> None:
        assert self.sock is not None  # open
        try:
            self.sock.sendto(data, addr)
        except OSError:  # the client's socket is gone or full: a lost datagram
            pass

    def _send_state(self, now: float) -> None:
        if self.client is None or now < self.dropout_until:
            return
        robot = self.robot
        sample = robot.read()
        q = sample.q
        injecting = now < self.dropout_until or now < self.late_until
        if now < self.stuck_until:
            assert self.stuck_q is not None  # set with stuck_until
            q = self.stuck_q
            injecting = True
        if self.nan_left > 0:
            q = np.array(q)
            if 0 <= self.nan_joint < q.size:
                q[self.nan_joint] = np.nan
            else:
                q[:] = np.nan
            self.nan_left -= 1
            injecting = True
        flags = (
            (POWERED if robot.powered else 0)
            | (BRAKED if robot.braked else 0)
            | (WATCHDOG_FAULT if self.fault else 0)
            | (INJECTING if injecting else 0)
        )
        empty = np.zeros(0)
        body = State(
            sample.seq, sample.t, q, sample.qd,
            empty if sample.current is None else sample.current,
            empty if sample.force is None else sample.force,
            empty if sample.extra is None else sample.extra,
        )  # fmt: skip
        data = pack(self._header(PacketType.STATE, now, flags), body)
        if now < self.late_until or self.late_queue:
            delay = self.late_delay if now < self.late_until else 0.0
            self.late_queue.append((now + delay, data))
        else:
            self._sendto(data, self.client)

    def _flush_late(self, now: float) -> None:
        queue = self.late_queue
        while queue and queue[0][0] <= now:
            self._sendto(queue.popleft()[1], self.client)

    # --- packets in ----------------------------------------------------------------------------
    def _handle(self, data: bytes, addr, now: float) -> None:
        try:
            packet = unpack(data)
        except ProtocolError as exc:
            self.rejected += 1
            if self.rejected <= 10:
                print(f"robot server: a packet from {addr} refused: {exc}", file=sys.stderr)
            return
        kind = packet.type
        if kind is PacketType.HELLO:
            self._hello(packet, addr, now)
            return
        if addr != self.client:
            self._sendto(
                pack(Header(PacketType.BYE, 0, now - self.t0), "not connected: send HELLO first"),
                addr,
            )
            return
        self._note(packet, now)
        if kind is PacketType.COMMAND:
            self._command(cast(np.ndarray, packet.body), now)
        elif kind is PacketType.CONTROL:
            self._control(packet, now)
        elif kind is PacketType.BYE:
            self._safe()
            self.client = None
        # a client sends nothing else; anything else is ignored

    def _note(self, packet, now: float) -> None:
        self.rx_seq = packet.header.seq
        self.rx_stamp = packet.header.stamp
        self.rx_time = now

    def _hello(self, packet, addr, now: float) -> None:
        current = self.client
        if current is not None and addr != current and now - self.rx_time < self.client_timeout:
            self._sendto(
                pack(
                    Header(PacketType.BYE, 0, now - self.t0),
                    f"busy: the robot is driven by {current[0]}:{current[1]}",
                ),
                addr,
            )
            return
        if addr != current:
            self._safe()
            self._reset_session(addr)
        self._note(packet, now)
        self._send(PacketType.DESCRIBE, self.describe(), addr, now)

    def _safe(self) -> None:
        self.robot.disable_power()
        self.u[:] = 0.0

    def _command(self, u: np.ndarray, now: float) -> None:
        robot = self.robot
        if u.shape != (self.n,):
            self.rejected += 1
            if self.rejected <= 10:
                print(
                    f"robot server: a command of {u.size} values refused ({self.n} expected)",
                    file=sys.stderr,
                )
            return
        if robot.powered and not robot.braked:
            self.u[:] = u
            self.last_kick = now

    def _control(self, packet, now: float) -> None:
        seq = packet.header.seq
        if seq == self.control_seq:  # a resend: the first one was done; answer again
            self._sendto(self.control_ack, self.client)
            return
        op, (a, b, _) = packet.body.op, packet.body.args
        ok, message = True, ""
        robot = self.robot
        if op is Op.EXIT:
            os._exit(1)
        elif op is Op.POWER_ON:
            robot.enable_power()
            self.fault = False
            self.u[:] = 0.0
        elif op is Op.POWER_OFF:
            self._safe()
        elif op is Op.BRAKES_ON:
            robot.set_brakes(True)
        elif op is Op.BRAKES_OFF:
            robot.set_brakes(False)
            self.u[:] = 0.0
            self.last_kick = now
        elif op is Op.DROPOUT:
            self.dropout_until = now + a
        elif op is Op.STUCK:
            self.stuck_until = now + a
            self.stuck_q = np.array(robot.read().q)
        elif op is Op.NAN:
            self.nan_left, self.nan_joint = int(a), int(b)
        elif op is Op.LATE:
            self.late_delay, self.late_until = a, now + b
        elif op is Op.CLEAR:
            self.dropout_until = self.stuck_until = self.late_until = -1.0
            self.nan_left = 0
        else:  # pragma: no cover - every Op is handled above
            ok, message = False, f"op {op.name} is not a control this robot does"
        self.control_seq = seq
        self.control_ack = self._send(PacketType.ACK, Ack(op, ok, message), self.client, now)


# --- construction from options ---------------------------------------------------------------
def check_host(host: str, allow_remote: bool = False) -> str:
    """``host`` as an IPv4 address; ValueError for a non-loopback one unless ``allow_remote``."""
    try:
        address = socket.gethostbyname(host)
    except OSError as exc:
        raise ValueError(f"host {host!r} does not resolve: {exc}") from None
    if not ipaddress.ip_address(address).is_loopback and not allow_remote:
        raise ValueError(
            f"host {host!r} ({address}) is not a loopback address: whatever can move the arm is "
            "reached on loopback only (pass --allow-remote to serve it elsewhere)"
        )
    return address


def build_plant(arm: str = "puma560", arm_options: dict | None = None, plant: str | None = None):
    """(plant, info): a RigidArm of the named arm, or what ``plant`` ("module:function",
    called with ``arm_options``) returns; ``info`` says how (DESCRIBE's ``arm`` — the name
    :func:`armcontrol.model.arms.get` knows, or the plant function —, ``arm_options`` and
    ``robot``, the Robot's own name)."""
    from ...model.arms import get
    from ...sim.plants import Plant, RigidArm

    options = dict(arm_options or {})
    if plant:
        module, sep, func = plant.partition(":")
        if not sep:
            raise ValueError(f"--plant must read MODULE:FUNCTION, got {plant!r}")
        made = getattr(import_module(module), func)(**options)
        if not isinstance(made, Plant):
            raise ValueError(f"{plant} returned a {type(made).__name__}, not an armcontrol Plant")
        name = getattr(getattr(made, "robot", None), "name", None)
        return made, {"arm": plant, "arm_options": options, "robot": name, "plant": plant}
    robot = get(arm, **options)
    return RigidArm(robot), {"arm": arm, "arm_options": options, "robot": robot.name}


def default_q0(plant) -> np.ndarray:
    """The PUMA 560's nominal pose for a PUMA, else zeros."""
    robot = getattr(plant, "robot", None)
    if robot is not None and robot.name == "puma560":
        from ...model.arms.puma560 import nominal_configuration

        return nominal_configuration()
    return np.zeros(plant.n)
