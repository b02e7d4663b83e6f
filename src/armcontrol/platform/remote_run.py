"""Many servo cycles against the robot process in one compiled call, the GIL released.

The servo loop's Python cycle against :class:`~armcontrol.platform.hardware.remote.
RemoteRobot` costs ~200 µs read → write (``select``, ``recv``, ``unpack``, ``pack``, ``send``
and the loop's own bookkeeping, each waiting its turn for the interpreter lock). For a robot
with its own clock (backend c) under compiled laws, :func:`run_remote` runs the cycle as the
Python loop does — wait for the deadline, take the states waiting (``recv`` on the socket's fd,
:mod:`~armcontrol.platform.hardware.udp`), wait at most ``read_timeout`` for a new one
(``ppoll``), the phase lock (``rephases``), :func:`~armcontrol.platform.loop.cycle`, the
COMMAND sent (the protocol's bytes, :mod:`~armcontrol.platform.hardware.wire`), the deadline
monitor — in machine code, and keeps the RemoteRobot's link state (sequence numbers, echoes,
round trips, counts: its ``_lk`` array) as its Python handler would.

It returns to Python (:data:`REASONS`, those of :mod:`~armcontrol.platform.stepped_run` and
more) for anything else, which the Python path then handles on its ordinary code: a datagram
that is not a plain STATE (any other type, a malformed one, flags other than "powered", an
older or a late sample: it is left in the robot's ``_stash`` for its handler); a cycle without
a new sample that reaches ``max_dropped`` or the watchdog; no packet for ``link_timeout``; a
socket error; a fault of the cycle's checks, an overrun past the deadline tolerance, a
reference underrun (the cycle is redone in Python, the loop's state untouched); a request from
another thread; the batch's end.

The time base is the robot's, as on the Python path (:mod:`~armcontrol.platform.loop`): the
deadline index j (``ls[S_J]``, the wall clock's: deadline t₀ + j·T) is not the cycle index i
(``shared[I]``, the sample's: t = i·T, reference row i). A cycle that starts more than one
period late skips the missed deadlines (j only); the cycle that answers robot sample k runs the
law at t = (k − k₀)·T with reference row k − k₀ (k₀: ``ls[S_SEQ0]``, the loop's ``seq0``); a
cycle without a new sample answers nothing (``dropped``, j + 1, no log row, no command). The
phase lock counts a late sample (after 0.3 T) or none towards a relock; after five in a row t₀
moves by the last late one's delay − 0.1 T, or by 0.5 T after none.
"""

from __future__ import annotations

from numba import types

from ..jit import kernel
from .hardware import remote as rm
from .hardware.protocol import POWERED, SEQ_MODULUS
from .hardware.udp import EAGAIN, EINTR, MSG_DONTWAIT, errno, get_f64, poll_in, recv, send
from .hardware.wire import (
    header_echo_seq,
    header_flags,
    header_seq,
    pack_command,
    state_into,
    state_ok,
    state_sample,
)
from .loop import MON_BLEND, _cycle, record_lateness
from .rtclock import monotonic, wait_until
from .safety import OK

#: Why :func:`run_remote` returned (the first six as stepped_run's; OVERRUN also for a cycle
#: more than one period late): a datagram for Python; a stale cycle that needs the loop's
#: checks; no packet for the link timeout; a socket error (the robot's ``compiled_done``
#: turns it into a lost link).
END, WAKE, OVERRUN, UNDERRUN, FAULT, SWAPPED, PACKET, STALE, LINK, SOCKET = range(10)
REASONS = ("end", "wake", "overrun", "underrun", "fault", "swapped", "packet", "stale", "link",
           "socket")  # fmt: skip

#: ``ls`` entries: the loop's state that the Python path keeps in locals.
(S_T0, S_BLOCKED, S_STALE, S_LAST_FRESH, S_AGE_MIN, S_REPHASES, S_DROPPED, S_LAST_SEQ, S_J,
 S_SEQ0) = range(10)  # fmt: skip
LOOP_SIZE = 10
_HALF = SEQ_MODULUS // 2


@kernel(inline="always")
def _after(a, b):
    """seq_after: ``a`` comes after ``b`` modulo 2³²."""
    d = (a - b) % SEQ_MODULUS
    return 0 < d < _HALF


@kernel(inline="always")
def _take(fd, rx, lk, stash, vals, counts, response, wire, cycle_now, age_min, late_tol):
    """Handle one waiting datagram: 1 a plain STATE taken, 0 none waiting, PACKET one left
    in ``stash`` for Python, SOCKET an error (its errno in lk)."""
    got = recv(fd, rx, MSG_DONTWAIT)  # type: ignore[call-arg, var-annotated]  # a numba intrinsic
    if got < 0:
        e = errno()
        if e == EAGAIN or e == EINTR:
            return 0
        lk[rm.K_ERRNO] = e
        return SOCKET
    now = monotonic()
    plain = state_ok(rx, got, counts) and header_flags(rx) == POWERED
    if plain:
        sample, t = state_sample(rx)
        plain = sample > lk[rm.K_SAMPLE]
        age = cycle_now - t
        plain = plain and age - min(age_min, age) <= late_tol
    if not plain:
        for j in range(got):
            stash[j] = rx[j]
        lk[rm.K_STASH] = got
        lk[rm.K_STASH_T] = now
        return PACKET
    # the header, as RemoteRobot._handle
    seq = header_seq(rx)
    lk[rm.K_LAST_RX] = now
    rx_seq = lk[rm.K_RX_SEQ]
    if rx_seq != 0 and _after(seq, int(rx_seq)):
        lk[rm.K_LOST] += (seq - int(rx_seq) - 1) % SEQ_MODULUS
    if rx_seq == 0 or _after(seq, int(rx_seq)):
        lk[rm.K_RX_SEQ] = seq
        lk[rm.K_RX_STAMP] = get_f64(rx, 16)
        lk[rm.K_RX_TIME] = now
    # the state, as RemoteRobot._state (flags: powered alone, as the robot's already)
    lk[rm.K_STATES] += 1.0
    sample, t = state_sample(rx)
    lk[rm.K_SAMPLE] = sample
    lk[rm.K_SAMPLE_T] = t
    state_into(rx, vals)
    echo = header_echo_seq(rx)
    lk[rm.K_FLAGS] = POWERED
    lk[rm.K_ECHO_SEQ] = echo
    cmd = int(lk[rm.K_CMD_SEQ])
    if cmd != 0:
        if echo == cmd or _after(echo, cmd):
            lk[rm.K_ON_TIME] += 1.0
        else:
            lk[rm.K_STALE] += 1.0
    if echo != 0 and _after(echo, int(lk[rm.K_ECHO])):
        lk[rm.K_ECHO] = echo
        cap = response.shape[0]
        k = int(lk[rm.K_TRIPS]) % cap
        echo_stamp = get_f64(rx, 24)
        response[k] = now - echo_stamp
        wire[k] = now - echo_stamp - get_f64(rx, 32)
        lk[rm.K_TRIPS] += 1.0
    return 1


@kernel(inline="always")
def _drain(fd, rx, lk, stash, vals, counts, response, wire, cycle_now, age_min, late_tol):
    while True:
        r = _take(fd, rx, lk, stash, vals, counts, response, wire, cycle_now, age_min, late_tol)
        if r != 1:
            return r


_cycle_k = kernel(_cycle)


def _run_remote(
    laws, a_buf, a_lay, b_buf, b_lay, blend0, blend_rate, max_step,
    fd, rx, tx, lk, stash, vals, counts, response, wire, ls,
    T, i_end, spin, tolerance, read_timeout, link_timeout, late_tol, max_dropped, watchdog,
    mode, refdata, shared, lim, mon, chain, logring, robot_t0, nan_fill, tau,
    mvalues, mbusy, mstat, late_threshold,
):  # fmt: skip
    """Cycles ``shared[I]`` … ``i_end − 1`` against the robot (module docstring); returns a
    reason of :data:`REASONS` with ``shared[I]`` the next cycle to run and ``ls`` the loop's
    state after the last cycle run or left unanswered (its deadline index ``ls[S_J]``)."""
    I, WAKE_, FILLED, COUNT = 0, 1, 2, 3
    n = tau.shape[0]
    s3 = 3 * n
    c0 = counts[0]
    c1 = c0 + counts[1]
    c2 = c1 + counts[2]
    c3 = c2 + counts[3]
    c4 = c3 + counts[4]
    blend = blend0
    cap_ref = refdata.shape[0]
    cap_log = logring.shape[0]
    while True:
        i = shared[I]
        if i >= i_end:
            return END
        if shared[WAKE_] != 0:
            return WAKE
        j = ls[S_J]
        deadline = ls[S_T0] + j * T
        now = wait_until(deadline, spin)
        lateness = now - deadline
        if lateness > tolerance:
            return OVERRUN
        if lateness > T:
            j += lateness // T  # missed deadlines are skipped on the wall clock
        # the measurement: every state waiting, then at most read_timeout for a new one
        age_min = ls[S_AGE_MIN]
        last_seq = ls[S_LAST_SEQ]
        r = _drain(fd, rx, lk, stash, vals, counts, response, wire, now, age_min, late_tol)
        if r != 0:
            return r
        if lk[rm.K_SAMPLE] == last_seq:
            until = monotonic() + read_timeout  # type: ignore[call-arg]  # a numba intrinsic
            while lk[rm.K_SAMPLE] == last_seq:
                remaining = until - monotonic()
                if remaining <= 0.0:
                    break
                if poll_in(fd, remaining) > 0:
                    r = _drain(fd, rx, lk, stash, vals, counts, response, wire, now, age_min,
                               late_tol)  # fmt: skip
                    if r != 0:
                        return r
        after = monotonic()  # type: ignore[call-arg, var-annotated]  # a numba intrinsic
        if after - lk[rm.K_LAST_RX] > link_timeout:
            return LINK
        fresh = lk[rm.K_SAMPLE] != last_seq
        t0 = ls[S_T0]
        blocked = ls[S_BLOCKED]
        stale = ls[S_STALE]
        last_fresh = ls[S_LAST_FRESH]
        rephases = ls[S_REPHASES]
        dropped = ls[S_DROPPED]
        # the phase lock (loop.py's): a sample later than 0.3 T into the cycle, or none within
        # the read's timeout, five times in a row: t0 moves to lock again
        if fresh:
            waited = after - now
            blocked = blocked + 1.0 if waited > 0.3 * T else 0.0
            shift = waited - 0.1 * T
        else:
            blocked += 1.0
            shift = 0.5 * T
        if blocked >= 5.0:
            t0 += shift
            blocked = 0.0
            rephases += 1.0
        if fresh:
            last_fresh = now
            stale = 0.0
            age_min = min(age_min, now - lk[rm.K_SAMPLE_T])
        else:
            stale += 1.0
            dropped += 1.0
            if stale >= max_dropped or now - last_fresh > watchdog:
                return STALE  # the loop's checks in Python (nothing counted here)
            # no new sample: nothing to answer (the robot holds its last command)
            ls[S_T0] = t0
            ls[S_BLOCKED] = blocked
            ls[S_STALE] = stale
            ls[S_REPHASES] = rephases
            ls[S_DROPPED] = dropped
            ls[S_J] = j + 1.0
            continue
        # the robot's clock is the time base: sample k is answered at t = (k − k₀)·T with
        # reference row k − k₀
        i = max(i, int(lk[rm.K_SAMPLE] - ls[S_SEQ0]))
        if i >= shared[FILLED]:
            return UNDERRUN
        k = shared[COUNT]
        status = _cycle_k(
            laws[0], laws[1], a_buf, a_lay, laws[2], laws[3], b_buf, b_lay, blend, blend_rate,
            max_step, i * T, T, lk[rm.K_SAMPLE_T] - robot_t0, vals[0:c0], vals[c0:c1],
            vals[c2:c3], vals[c1:c2], vals[c3:c4], 1, mode, refdata,
            i % cap_ref, lim, mon, chain, logring, k % cap_log, lk[rm.K_SAMPLE], lateness,
            dropped, nan_fill, tau,
        )  # fmt: skip
        if status != OK:
            return FAULT
        # the command, as RemoteRobot.write
        seq = lk[rm.K_SEQ] + 1.0
        sent_at = monotonic()
        nb = pack_command(tx, seq, lk[rm.K_RX_SEQ], sent_at, lk[rm.K_RX_STAMP],
                          sent_at - lk[rm.K_RX_TIME], tau)  # fmt: skip
        failed = send(fd, tx, nb) < 0
        if failed:
            lk[rm.K_ERRNO] = errno()
        lk[rm.K_SEQ] = seq
        lk[rm.K_CMD_SEQ] = seq
        end = monotonic()
        logring[k % cap_log, 4] = end - now
        shared[COUNT] = k + 1
        record_lateness(mstat, mvalues, mbusy, lateness, end - now, T, late_threshold)
        shared[I] = i + 1
        ls[S_T0] = t0
        ls[S_BLOCKED] = blocked
        ls[S_STALE] = stale
        ls[S_LAST_FRESH] = last_fresh
        ls[S_AGE_MIN] = age_min
        ls[S_REPHASES] = rephases
        ls[S_DROPPED] = dropped
        ls[S_LAST_SEQ] = lk[rm.K_SAMPLE]
        ls[S_J] = j + 1.0
        if failed:
            return SOCKET
        if blend >= 0.0:
            blend = mon[s3 + MON_BLEND]
            if blend >= 1.0:
                return SWAPPED
    return END


_I = types.int64
_F = types.float64
_A1 = types.float64[::1]
_A2 = types.float64[:, ::1]
_IA = types.int64[::1]
_U8 = types.uint8[::1]
REMOTE_SIGNATURE = _I(
    _IA, _A1, _IA, _A1, _IA, _F, _F, _F,  # laws, a, b, blend
    _I, _U8, _U8, _A1, _U8, _A1, _IA, _A1, _A1, _A1,  # the link, the loop's state
    _F, _I, _F, _F, _F, _F, _F, _F, _F,  # schedule, checks
    _I, types.float64[:, :, ::1], _IA, _A1, _A1, _A2, _A2, _F, _A1, _A1,  # mode … tau
    _A1, _A1, _A1, _F,  # monitor
)  # fmt: skip
_compiled: list = []


def run_remote():
    """The compiled run against the robot (compiled on first use, then loaded from the disk
    cache)."""
    if not _compiled:
        _compiled.append(kernel(_run_remote, signature=REMOTE_SIGNATURE))
    return _compiled[0]


__all__ = ["LOOP_SIZE", "REASONS", "REMOTE_SIGNATURE", "run_remote"]
