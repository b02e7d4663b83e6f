"""The robot server's ticks in one compiled call, the GIL released (backend c, robot side).

:meth:`~armcontrol.platform.hardware.socket_robot.RobotServer.serve` ticks in Python at
~100 µs of interpreter a tick (select, recvfrom, unpack, the plant's step, pack, sendto); a
Python tick of the robot that the interpreter holds up (its garbage collector, the signal
machinery) delays the state the servo loop waits for. :func:`serve_ticks` runs the plain
ticks in machine code: wait for the deadline (``ppoll`` on the socket to ``spin`` before it,
then non-blocking reads), take each COMMAND of the connected client as it comes (stamped on
arrival, held), advance the plant the periods due (catch-up as the Python tick does), send the
STATE — the bytes :func:`~armcontrol.platform.hardware.protocol.pack` makes
(:mod:`~armcontrol.platform.hardware.wire`). It returns to Python (:data:`REASONS`) whenever
Python's tick is needed, having taken nothing it does not handle: a datagram that is not a
well-formed COMMAND of the client (peeked, left in the socket for the Python handler: HELLO,
CONTROL, BYE, a refused packet), a signal (SIGTERM: ``ppoll`` returns EINTR), the watchdog
due (after the tick's steps: Python fires it and finishes the tick), a fault injection
(never entered while one is active), the end of the batch (``until``).
"""

from __future__ import annotations

import math

from numba import types

from ...jit import kernel
from ..rtclock import monotonic
from .plant_step import advance_at, derivative_at, outputs_at
from .protocol import BRAKED, POWERED, WATCHDOG_FAULT
from .udp import (
    AVAILABLE,
    EAGAIN,
    EINTR,
    MSG_DONTWAIT,
    MSG_PEEK,
    get_f64,
    poll_in,
    recv,
    recvfrom,
    sendto,
    sockaddr_of,
)
from .udp import errno as sock_errno
from .wire import command_into, command_ok, header_seq, pack_state

#: Why :func:`serve_ticks` returned: the batch is over (``until``); a datagram for Python;
#: a signal; the watchdog is due (the tick's steps done, its state not sent).
END, PACKET, SIGNAL, WATCHDOG = 0, 1, 2, 3
REASONS = ("end", "packet", "signal", "watchdog")

#: ``link`` entries (float64) the Python server shares: see :func:`serve_ticks`.
(L_SEQ, L_RX_SEQ, L_RX_STAMP, L_RX_TIME, L_LAST_KICK, L_DEADLINE, L_TICKS, L_OVERRUNS,
 L_MAX_LATENESS, L_NOW) = range(10)  # fmt: skip
LINK_SIZE = 10


@kernel(inline="always")
def _take(fd, buf, src, client, n, u, link, live, now):
    """Take the waiting datagram if it is a well-formed COMMAND of the client (a held command
    when ``live``); 1 taken, 0 none waiting, −1 one for Python, −2 a signal."""
    got = recvfrom(fd, buf, MSG_PEEK | MSG_DONTWAIT, src)  # type: ignore[call-arg, var-annotated]
    if got < 0:
        e = sock_errno()
        if e == EAGAIN:
            return 0
        if e == EINTR:
            return -2
        return 1  # an ICMP error of an earlier send (the call cleared it): go on, as Python
    for i in range(client.shape[0]):
        if src[i] != client[i]:
            return -1
    if not command_ok(buf, got, n):
        return -1
    recv(fd, buf, MSG_DONTWAIT)
    link[L_RX_SEQ] = header_seq(buf)
    link[L_RX_STAMP] = get_f64(buf, 16)
    link[L_RX_TIME] = now
    if live:
        command_into(buf, u)
        link[L_LAST_KICK] = now
    return 1


@kernel(inline="always")
def _drain(fd, buf, src, client, n, u, link, live):
    while True:
        r = _take(fd, buf, src, client, n, u, link, live, monotonic())  # type: ignore[call-arg]
        if r != 1:
            return r


def _serve_ticks(
    fd, buf, src, client, out, link, u, zero, flags, period, spin, max_catch_up, watchdog,
    until, t0, plant, pparams, pwork, x, trace, dist, clock, h, substeps, accel_offset,
):  # fmt: skip
    """Ticks until a reason of :data:`REASONS`. ``link`` (float64, ``L_*``): the server's
    seq, the client's newest seq and stamp and its arrival, the last command's arrival, the
    next deadline, ticks, overruns, max lateness, the time of the return. ``flags`` (int64):
    powered, braked, watchdog fault — unchanged here (their changes are Python's). ``client``
    the client's sockaddr; ``u`` the held command; ``x``, ``clock`` the plant's state and
    (seq, t), advanced in place."""
    n = u.shape[0]
    powered, braked, fault = flags[0] != 0, flags[1] != 0, flags[2] != 0
    live = powered and not braked
    out_fn = outputs_at(plant[0], plant[1])
    adv_fn = advance_at(plant[2], plant[3])
    der_fn = derivative_at(plant[4], plant[5])
    bits = (POWERED if powered else 0) | (BRAKED if braked else 0)
    bits |= WATCHDOG_FAULT if fault else 0
    while True:
        deadline = link[L_DEADLINE]
        if deadline >= until:
            return END
        # the wait: ppoll to spin before the deadline, then non-blocking reads
        while True:
            now = monotonic()  # type: ignore[call-arg, var-annotated]  # a numba intrinsic
            remaining = deadline - now
            if remaining <= 0.0:
                break
            if remaining > spin:
                r = poll_in(fd, remaining - spin)
                if r < 0:
                    link[L_NOW] = monotonic()
                    return SIGNAL
                if r == 0:
                    continue
            r = _drain(fd, buf, src, client, n, u, link, live)
            if r == -1:
                link[L_NOW] = monotonic()
                return PACKET
            if r == -2:
                link[L_NOW] = monotonic()
                return SIGNAL
        now = monotonic()
        r = _drain(fd, buf, src, client, n, u, link, live)
        if r == -1 or r == -2:  # the whole tick in Python (from its wait, already over)
            link[L_NOW] = now
            return PACKET if r == -1 else SIGNAL
        lateness = now - deadline
        if lateness > link[L_MAX_LATENESS]:
            link[L_MAX_LATENESS] = lateness
        behind = int(math.floor(lateness / period))
        if behind > max_catch_up:
            link[L_OVERRUNS] += 1.0
            steps = 1
            link[L_DEADLINE] = now + period
        else:
            steps = 1 + behind
            link[L_DEADLINE] = deadline + steps * period
        for _ in range(steps):
            if braked:
                for i in range(accel_offset, 2 * accel_offset):
                    x[i] = 0.0
            else:
                adv_fn(der_fn, clock[1], x, u if powered else zero, dist, h, substeps,
                       pparams, pwork, trace)  # fmt: skip
            clock[0] += 1.0
            clock[1] = clock[0] * period
        link[L_TICKS] += steps
        if watchdog > 0.0 and live and now - link[L_LAST_KICK] > watchdog:
            link[L_NOW] = now
            return WATCHDOG
        now = monotonic()
        m = out_fn(clock[1], x, pparams, pwork)
        link[L_SEQ] += 1.0
        nb = pack_state(
            out, bits, link[L_SEQ], link[L_RX_SEQ], now - t0, link[L_RX_STAMP],
            now - link[L_RX_TIME], int(clock[0]), clock[1], m.q, m.qd, m.current, m.force,
            m.extra,
        )  # fmt: skip
        sendto(fd, out, nb, client)
    return END


_U8 = types.uint8[::1]
_A1 = types.float64[::1]
_IA = types.int64[::1]
_A2 = types.float64[:, ::1]
_I, _F = types.int64, types.float64
SERVE_SIGNATURE = _I(
    _I, _U8, _U8, _U8, _U8, _A1, _A1, _A1, _IA, _F, _F, _I, _F, _F, _F,  # link, schedule
    _IA, _A1, _A1, _A1, _A2, _A2, _A1, _F, _I, _I,  # plant
)  # fmt: skip
_compiled: list = []


def serve_ticks():
    """The compiled ticks (compiled when first asked for, then loaded from the disk cache)."""
    if not _compiled:
        _compiled.append(kernel(_serve_ticks, signature=SERVE_SIGNATURE))
    return _compiled[0]


__all__ = ["AVAILABLE", "LINK_SIZE", "REASONS", "serve_ticks", "sockaddr_of"]
