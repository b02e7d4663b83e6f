"""The servo loop: any armcontrol controller, unchanged, at a fixed rate against a robot.

**Schedule.** Cycle i has the absolute deadline t₀ + i·T (T = 1/rate, 1 kHz by default). The
loop thread sleeps until ``spin`` seconds before the deadline, then spins on
``time.perf_counter`` until it: a sleep alone wakes 50–100 µs late on Linux (timer slack,
scheduling), a spin alone burns a core. On Linux the thread asks, where permitted, for
``SCHED_FIFO`` (``priority``), a CPU of its own (``cpu``) and 1 ns timer slack; none is needed.
While the loop runs the interpreter's switch interval is lowered (``switch_interval``, 100 µs)
so that no other Python thread holds the GIL for long when the loop wakes. A robot with its own
clock (backend c) is served phase-locked: t₀ is set just after a state arrives (after the
power-on, whose acknowledgement comes at any phase), so every cycle reads a sample made shortly
before it; when five samples in a row arrive later than 0.3 T into the cycle or not within
the read's timeout (the robot's schedule restarted, the clocks drift), t₀ moves to lock again
(``rephases`` in the status). A
cycle that starts after its successor's deadline has missed deadlines: a robot with its own
clock skips them on the wall clock (the next cycle is on the grid again); a stepped robot
(backends a and b: the plant advances one period per write, whatever the wall clock does) never
skips, so its run is the simulator's however late the cycles were.

**The time base is the robot's.** The cycle that answers the robot's sample k runs the law at
t = (k − k₀)·T with reference row k − k₀ (k₀: the sample of cycle 0), so the reference is paired
with the sample of the same time whatever the wake-ups did: a skipped deadline, a rephase or a
robot that caught up after being descheduled moves the cycle index with the robot (the log's
``t`` equals its ``t_robot``), and a cycle without a new sample answers nothing (counted in
``dropped``; the robot holds its last command). Pairing a sample with the reference of the
loop's own wall-clock count instead put the reference up to the skipped periods ahead of the
arm (a kick of K_p·q̇·ΔT) whenever the loop was late. A stepped robot's sample k is cycle k.

**One compiled call per cycle.** The measured Python call costs (``SimulatedRobot.read``
12 µs, ``Trajectory.__call__`` 22 µs, ``law.measured`` 8 µs) leave no room for a chain of
Python calls at 4 kHz, so one numba function, :func:`cycle`, does the measurement packing, the
checks of :mod:`~armcontrol.platform.safety`, the law, the state update and the log row. The
law is called exactly as the simulator's digital loop calls it (:mod:`armcontrol.sim.
digital_loop`): ``law(t_k, T, Measured(q, q̇, NaN, force, current, extra), reference_k, z_k,
params, work)``, then z_{k+1} = z_k + T·ż (``update="rate"``) or the law's next state
(``"next"``). The law reaches the compiled cycle as a first-class function built from its two
machine-code addresses (:func:`law_address`): passing the numba dispatcher itself costs ~50 µs
a call (numba resolves its compiled address on every call), the addresses cost nothing, and
the cycle is compiled once, cached on disk, for every law. A plain-Python controller (no
compiled law) is called through its Python methods, ``controller.torque`` and
``discrete_update``, and its torque goes through the same compiled checks.

**Many cycles in one compiled call** (backend a). For a stepped
:class:`~armcontrol.platform.hardware.simulated.SimulatedRobot` under compiled laws, the loop
hands the cycles to :mod:`~armcontrol.platform.stepped_run`: the wait (clock_nanosleep and a
spin on CLOCK_MONOTONIC), the plant's outputs, :func:`cycle`, the plant's period and the
deadline monitor run in machine code without the GIL, for up to 0.25 s at a time; it returns
to this Python loop for a request from another thread (the ``shared`` mailbox that
:meth:`ServoLoop.stop`, ``estop``, ``swap`` and ``run_in_loop`` set), a fault or an overrun (the
Python path then redoes that very cycle, so every fault takes the path it always took), a
reference underrun or the end of a swap's blend. Measured on the PUMA 560: read → write 100+ µs
from Python, ~20 µs compiled (``benchmarks/bench_platform.py``). Against the robot process
(backend c) :mod:`~armcontrol.platform.remote_run` does the same on the robot's time base: both
indices (i, the sample's; j, the wall clock's deadline) and k₀ (``seq0``) go in and come back
through its state array, so both paths pair a sample with the same reference row.

**Never waiting for the slow.** The references come from a ring the trajectory generator fills
ahead (:class:`RefRing`); the cycle writes its log row into a ring (:class:`LogRing`) that the
log writer, the control socket and the plots read from their own threads; the loop never
takes a lock, never does I/O other than the robot's, and never allocates a Python object it
could avoid.

**Swaps.** :meth:`ServoLoop.swap` replaces the controller while the arm moves: both laws run
and the torque is blended, τ = (1 − s)τ_old + s·τ_new, with s raised each sample by
Δs = min(T/blend_time, max_step / ‖τ_new − τ_old‖_∞) (computed in the cycle from the two
torques of that very sample). The swap's own contribution to a sample's torque change,
Δs·(τ_new − τ_old), is therefore at most ``max_step`` N m per sample on every joint, and the
blend lasts at least ``blend_time``.
"""

from __future__ import annotations

import math
import os
import sys
import threading
import time
from dataclasses import dataclass
from typing import Any

import numpy as np
from numba import types
from numba.core import cgutils
from numba.core.extending import intrinsic

from ..control.base import Measurement
from ..control.law import LAW_SIGNATURE, LAW_TYPE, Law, Measured
from ..jit import compile_notice, kernel
from ..trajectory.reference import Reference
from .hardware.interface import HardwareFault, LinkLost
from .safety import (
    BAD_SHAPE,
    CONTROLLER,
    DEADLINE,
    DROPPED,
    ESTOP,
    HARDWARE,
    LATE,
    LIMIT_HEAD,
    LINK,
    NAN,
    OK,
    POSITION,
    ROBOT,
    STUCK,
    TORQUE_LIMIT,
    TORQUE_NOT_FINITE,
    VELOCITY,
    WORKSPACE,
    Fault,
    SafetyConfig,
    damped_stop_law,
    damped_stop_params,
    fault_message,
    hold_law,
    hold_params,
    tool_position,
    workspace_violation,
)

# --- the law as a first-class function of two addresses --------------------------------------


@intrinsic
def law_at(typingctx, c_addr, jit_addr):
    """The law whose cfunc wrapper and numba entry point are at these addresses, as a value of
    :data:`~armcontrol.control.law.LAW_TYPE` (numba's FunctionModel: c_addr, py_addr, jit_addr)."""
    sig = LAW_TYPE(types.int64, types.int64)

    def codegen(context, builder, signature, args):
        fn = cgutils.create_struct_proxy(LAW_TYPE)(context, builder)
        voidptr = context.get_value_type(types.voidptr)
        fn.c_addr = builder.inttoptr(args[0], voidptr)
        fn.jit_addr = builder.inttoptr(args[1], voidptr)
        fn.py_addr = cgutils.get_null_value(voidptr)
        return fn._getvalue()

    return sig, codegen


def law_address(law: Law) -> tuple[int, int]:
    """(cfunc wrapper address, numba entry address) of ``law``'s kernel compiled for the law
    signature. The caller keeps ``law`` alive while the addresses are used."""
    from numba.experimental.function_type import _get_jit_address, _get_wrapper_address

    law.compile()
    c = _get_wrapper_address(law.kernel, LAW_SIGNATURE)
    j = _get_jit_address(law.kernel, LAW_SIGNATURE)
    if c <= 0 or j <= 0:
        raise RuntimeError(f"law {law.label}: no compiled code for the law signature")
    return int(c), int(j)


@kernel
def given_torque_law(t, period, measured, reference, state, params, work):
    """The law of a plain-Python controller inside the compiled cycle: the torque the Python
    side computed this sample, stored in ``params``."""
    return params, state


# --- layouts ---------------------------------------------------------------------------------
#: Entries of a log row before the per-joint blocks.
HEAD_FIELDS = (
    "t",
    "t_robot",
    "seq",
    "lateness",
    "cycle_time",
    "mode",
    "blend",
    "fault",
    "dropped",
    "fresh",
)
HEAD = len(HEAD_FIELDS)
#: Per-joint blocks of a log row, in order, each n wide; then "tool" (3) and "state" (p_cap).
JOINT_BLOCKS = ("q", "qd", "q_ref", "qd_ref", "qdd_ref", "torque")
#: Rows of every reference sample in the reference ring: q_d, q̇_d, q̈_d, q⃛_d, q_d⁽⁴⁾, q_d⁽⁵⁾.
REF_ROWS = 6
#: Loop modes (the log's "mode").
RUN, BLEND, HOLD, DAMP, STOPPING, BRAKED = 0, 1, 2, 3, 4, 5
MODE_NAMES = {
    RUN: "running",
    BLEND: "swapping",
    HOLD: "hold",
    DAMP: "damped stop",
    STOPPING: "stopping",
    BRAKED: "braked",
}
#: slot layout entries: params, work, state sizes, reference rows, update code, needs q̈,
#: logged state entries.
_P, _W, _S, _ROWS, _UPD, _ACC, _LOG = 0, 1, 2, 3, 4, 5, 6
#: code 3: a "next" law that advances z in place (``Law.in_place``, armcontrol.control.law;
#: the slot's z_next then keeps z_k's logged entries for the log row, nothing is copied back);
#: a log row holds the law's ``logged_state`` entries of z_k
UPDATE_CODES = {"none": 0, "rate": 1, "next": 2}
IN_PLACE = 3
#: monitor array: prev q (n), stuck counts (n), prev q̇ (n), then these scalars.
MON_JOINT, MON_VALUE, MON_HAVE_PREV, MON_BLEND, MON_DIFF = 0, 1, 2, 3, 4
MON_SCALARS = 5


def log_fields(n: int, p_cap: int) -> list[tuple[str, int, int]]:
    """(name, first column, width) of every field of a log row."""
    out = [(name, i, 1) for i, name in enumerate(HEAD_FIELDS)]
    o = HEAD
    for name in JOINT_BLOCKS:
        out.append((name, o, n))
        o += n
    out.append(("tool", o, 3))
    o += 3
    out.append(("state", o, p_cap))
    return out


def row_width(n: int, p_cap: int) -> int:
    return HEAD + len(JOINT_BLOCKS) * n + 3 + p_cap


# --- the compiled cycle ------------------------------------------------------------------------
@kernel(inline="always")
def _law_views(buf, lay, n):
    P, W, p, rows = lay[_P], lay[_W], lay[_S], lay[_ROWS]
    o = P + W
    params = buf[0:P]
    work = buf[P:o]
    z = buf[o : o + p]
    zn = buf[o + p : o + 2 * p]
    ref = buf[o + 2 * p : o + 2 * p + rows * n].reshape((rows, n))
    return params, work, z, zn, ref


@kernel(inline="always")
def _run_law(c, j, buf, lay, t, T, meas, ref_row, qdd, nan):
    """(status, tau) of one law: the law once, its state update into zn (a second call with the
    estimated q̈ for a law that reads it), shapes checked."""
    n = meas.q.shape[0]
    params, work, z, zn, ref = _law_views(buf, lay, n)
    rows = lay[_ROWS]
    p = lay[_S]
    for r in range(rows):
        for i in range(n):
            ref[r, i] = ref_row[r, i]
    law = law_at(c, j)  # type: ignore[call-arg, var-annotated]  # a numba intrinsic
    if lay[_UPD] == IN_PLACE:  # the log row's z_k, before the law advances z
        for i in range(lay[_LOG]):
            zn[i] = z[i]
    tau, out = law(t, T, meas, ref, z, params, work)
    if tau.shape[0] != n or out.shape[0] != p:
        return BAD_SHAPE, tau
    upd = lay[_UPD]
    if upd != 0 and lay[_ACC] != 0:
        tau_copy = tau.copy()
        m2 = Measured(meas.q, meas.qd, qdd, meas.force, meas.current, meas.extra)
        _, out = law(t, T, m2, ref, z, params, work)
        if out.shape[0] != p:
            return BAD_SHAPE, tau_copy
        tau = tau_copy
    if upd == 1:
        for i in range(p):
            zn[i] = z[i] + T * out[i]
    elif upd == 2:
        for i in range(p):
            zn[i] = out[i]
    return OK, tau


@kernel(inline="always")
def _commit(buf, lay):
    P, W, p = lay[_P], lay[_W], lay[_S]
    o = P + W
    if lay[_UPD] == IN_PLACE:
        return
    for i in range(p):
        buf[o + i] = buf[o + p + i]


_I = types.int64
_F = types.float64
_A1 = types.float64[::1]
_A2 = types.float64[:, ::1]
_A3 = types.float64[:, :, ::1]
_IA = types.int64[::1]
CYCLE_SIGNATURE = _I(
    _I,
    _I,
    _A1,
    _IA,
    _I,
    _I,
    _A1,
    _IA,
    _F,
    _F,
    _F,
    _F,
    _F,
    _F,
    _A1,
    _A1,
    _A1,
    _A1,
    _A1,
    _I,
    _I,
    _A3,
    _I,
    _A1,
    _A1,
    _A2,
    _A2,
    _I,
    _F,
    _F,
    _F,
    _A1,
    _A1,
)


def _cycle(
    a_c,
    a_j,
    a_buf,
    a_lay,
    b_c,
    b_j,
    b_buf,
    b_lay,
    blend,
    blend_rate,
    max_step,
    t,
    T,
    t_robot,
    q,
    qd,
    force,
    current,
    extra,
    fresh,
    mode,
    refring,
    ref_i,
    lim,
    mon,
    chain,
    logring,
    log_i,
    seq,
    lateness,
    dropped,
    nan_fill,
    tau_out,
):
    """One servo sample: checks, law(s), state update, log row. Returns a fault code (0: OK).

    ``blend`` ≥ 0 (the previous blend weight; −1: no swap) runs law b too and mixes the
    torques (module docstring); the new weight is left in ``mon``. ``mode`` ≥ HOLD (a safe
    action): limit checks off, torque saturated. The fault's joint and value are left in
    ``mon`` (MON_JOINT, MON_VALUE after 3n entries).
    """
    n = q.shape[0]
    row = logring[log_i]
    width = row.shape[0]
    o_q = HEAD
    o_qd = o_q + n
    o_qr = o_qd + n
    o_qdr = o_qr + n
    o_qddr = o_qdr + n
    o_tau = o_qddr + n
    o_tool = o_tau + n
    o_z = o_tool + 3
    ref_row = refring[ref_i]
    row[0] = t
    row[1] = t_robot
    row[2] = seq
    row[3] = lateness
    row[4] = np.nan
    row[5] = mode
    row[6] = blend
    row[7] = 0.0
    row[8] = dropped
    row[9] = fresh
    for i in range(n):
        row[o_q + i] = q[i]
        row[o_qd + i] = qd[i]
        row[o_qr + i] = ref_row[0, i]
        row[o_qdr + i] = ref_row[1, i]
        row[o_qddr + i] = ref_row[2, i]
        row[o_tau + i] = 0.0
        tau_out[i] = 0.0
    for a in range(3):
        row[o_tool + a] = np.nan
    for i in range(o_z, width):
        row[i] = np.nan
    s3 = 3 * n
    safe = mode >= HOLD
    # 1. the measurement
    for i in range(n):
        if not np.isfinite(q[i]) or not np.isfinite(qd[i]):
            mon[s3 + MON_JOINT] = i
            mon[s3 + MON_VALUE] = q[i] if not np.isfinite(q[i]) else qd[i]
            row[7] = NAN
            return NAN
    status = OK
    have_prev = mon[s3 + MON_HAVE_PREV] > 0.0
    ss = lim[0]
    if fresh != 0:
        for i in range(n):
            moving = abs(qd[i]) > ss or abs(ref_row[1, i]) > ss
            if have_prev and q[i] == mon[i] and moving:
                mon[n + i] += 1.0
            else:
                mon[n + i] = 0.0
            if mon[n + i] >= lim[1] and not safe and status == OK:
                status = STUCK
                mon[s3 + MON_JOINT] = i
                mon[s3 + MON_VALUE] = q[i]
    # 2. position and velocity limits, workspace
    if not safe and status == OK:
        oq = LIMIT_HEAD
        for i in range(n):
            if q[i] < lim[oq + i] or q[i] > lim[oq + n + i]:
                status = POSITION
                mon[s3 + MON_JOINT] = i
                mon[s3 + MON_VALUE] = q[i]
                break
            if abs(qd[i]) > lim[oq + 2 * n + i]:
                status = VELOCITY
                mon[s3 + MON_JOINT] = i
                mon[s3 + MON_VALUE] = qd[i]
                break
    if lim[2] > 0.0 or lim[3] > 0.0:
        p = row[o_tool : o_tool + 3]
        tool_position(chain, q, p)
        w = workspace_violation(lim, n, p)
        if w >= 0 and not safe and status == OK:
            status = WORKSPACE
            mon[s3 + MON_JOINT] = w
            ow = LIMIT_HEAD + 4 * n
            if w == 0:
                d = 0.0
                for a in range(3):
                    d = min(d, p[a] - lim[ow + a], lim[ow + 3 + a] - p[a])
            else:
                j = w - 1
                d = lim[ow + 6 + 4 * j + 3]
                for a in range(3):
                    d += lim[ow + 6 + 4 * j + a] * p[a]
            mon[s3 + MON_VALUE] = d
    # 3. the law(s)
    qdd = np.empty(n)
    for i in range(n):
        qdd[i] = (qd[i] - mon[2 * n + i]) / T if have_prev else 0.0
    meas = Measured(q, qd, nan_fill, force, current, extra)
    st, tau_a = _run_law(a_c, a_j, a_buf, a_lay, t, T, meas, ref_row, qdd, nan_fill)
    if st != OK:
        row[7] = st
        return st
    for i in range(n):
        tau_out[i] = tau_a[i]
    s_new = 0.0
    if blend >= 0.0:
        st, tau_b = _run_law(b_c, b_j, b_buf, b_lay, t, T, meas, ref_row, qdd, nan_fill)
        if st != OK:
            row[7] = st
            return st
        diff = 0.0
        for i in range(n):
            diff = max(diff, abs(tau_b[i] - tau_out[i]))
        step = blend_rate
        if diff * step > max_step:
            step = max_step / diff
        s_new = min(1.0, blend + step)
        for i in range(n):
            tau_out[i] = (1.0 - s_new) * tau_out[i] + s_new * tau_b[i]
        mon[s3 + MON_DIFF] = diff
    mon[s3 + MON_BLEND] = s_new
    row[6] = s_new
    # 4. the torque
    ot = LIMIT_HEAD + 3 * n
    for i in range(n):
        u = tau_out[i]
        if not np.isfinite(u):
            if status == OK:
                status = TORQUE_NOT_FINITE
                mon[s3 + MON_JOINT] = i
                mon[s3 + MON_VALUE] = u
            tau_out[i] = 0.0
            continue
        limit = lim[ot + i]
        if abs(u) > limit:
            if safe or lim[4] > 0.0:
                tau_out[i] = limit if u > 0 else -limit
            elif status == OK:
                status = TORQUE_LIMIT
                mon[s3 + MON_JOINT] = i
                mon[s3 + MON_VALUE] = u
    for i in range(n):
        row[o_tau + i] = tau_out[i]
    # 5. the log's controller state (z_k, before its update) and the monitor
    pa = a_lay[_LOG]
    oz = a_lay[_P] + a_lay[_W] + (a_lay[_S] if a_lay[_UPD] == IN_PLACE else 0)
    for i in range(min(pa, width - o_z)):
        row[o_z + i] = a_buf[oz + i]
    if fresh != 0:
        for i in range(n):
            mon[i] = q[i]
            mon[2 * n + i] = qd[i]
        mon[s3 + MON_HAVE_PREV] = 1.0
    row[7] = status
    if status != OK:
        return status
    _commit(a_buf, a_lay)
    if blend >= 0.0:
        _commit(b_buf, b_lay)
    return OK


_compiled: list = []


def cycle():
    """The compiled cycle (compiled on first use, then loaded from the disk cache)."""
    if not _compiled:
        _compiled.append(kernel(_cycle, signature=CYCLE_SIGNATURE))
    return _compiled[0]


# --- rings ---------------------------------------------------------------------------------
class RefRing:
    """Reference samples on the servo grid: row k (time k·T) at ``data[k % capacity]``, rows
    q_d, q̇_d, q̈_d and three higher derivatives. ``filled`` = rows written so far (absolute);
    the trajectory generator writes, the servo loop reads."""

    def __init__(self, capacity: int, n: int, counter: np.ndarray | None = None):
        self.capacity = int(capacity)
        self.n = n
        self.data = np.zeros((self.capacity, REF_ROWS, n))
        # ``filled`` lives in an int64 array the compiled loop reads (stepped_run.py)
        self._filled = np.zeros(1, dtype=np.int64) if counter is None else counter
        self._filled[0] = 0

    @property
    def filled(self) -> int:
        return int(self._filled[0])

    @filled.setter
    def filled(self, value: int) -> None:
        self._filled[0] = value

    def write(self, k0: int, block: np.ndarray) -> None:
        """Rows k0 … k0 + len(block) − 1 (block (m, REF_ROWS, n)); ``filled`` advances."""
        m = block.shape[0]
        idx = (np.arange(k0, k0 + m)) % self.capacity
        self.data[idx] = block
        self.filled = max(self.filled, k0 + m)

    def row(self, k: int) -> np.ndarray:
        return self.data[k % self.capacity]


class LogRing:
    """Log rows: row k of the run at ``data[k % capacity]``; ``count`` = rows written (absolute).
    Readers copy rows [since, count) and check they were not overwritten meanwhile
    (:meth:`read`)."""

    def __init__(self, capacity: int, n: int, p_cap: int, counter: np.ndarray | None = None):
        self.capacity = int(capacity)
        self.n = n
        self.p_cap = int(p_cap)
        self.fields = log_fields(n, self.p_cap)
        self.data = np.full((self.capacity, row_width(n, self.p_cap)), np.nan)
        # ``count`` lives in an int64 array the compiled loop writes (stepped_run.py)
        self._count = np.zeros(1, dtype=np.int64) if counter is None else counter
        self._count[0] = 0

    @property
    def count(self) -> int:
        return int(self._count[0])

    @count.setter
    def count(self, value: int) -> None:
        self._count[0] = value

    def read(self, since: int, limit: int | None = None) -> tuple[int, np.ndarray]:
        """(first row index, rows) of the rows from ``since`` on (at most ``limit``); rows
        already overwritten are skipped (the first index says where the copy starts)."""
        end = self.count
        first = max(since, end - self.capacity + 1)
        if limit is not None:
            end = min(end, first + limit)
        if end <= first:
            return first, self.data[:0].copy()
        idx = np.arange(first, end) % self.capacity
        rows = self.data[idx]
        # rows the loop overwrote during the copy are dropped
        lost = self.count - self.capacity + 1 - first
        if lost > 0:
            rows = rows[lost:]
            first += lost
        return first, rows

    def field(self, rows: np.ndarray, name: str) -> np.ndarray:
        for f, o, w in self.fields:
            if f == name:
                return rows[:, o] if (w == 1 and f in HEAD_FIELDS) else rows[:, o : o + w]
        raise KeyError(name)


# --- the deadline monitor ------------------------------------------------------------------
#: Histogram bin edges of the lateness [s].
LATENESS_BINS = np.array(
    [0, 1e-6, 2e-6, 5e-6, 1e-5, 2e-5, 5e-5, 1e-4, 2e-4, 5e-4, 1e-3, 2e-3, 5e-3, 1e-2, 1e-1, np.inf]
)
_BIN_EDGES = LATENESS_BINS  # a global array: a constant of the compiled code


#: ``DeadlineMonitor.stat`` entries: cycles, late, missed, max lateness, max busy time, then
#: the histogram's counts (one per bin of :data:`LATENESS_BINS`).
STAT_CYCLES, STAT_LATE, STAT_MISSED, STAT_MAX, STAT_BUSY_MAX, STAT_HIST = 0, 1, 2, 3, 4, 5
STAT_SIZE = STAT_HIST + LATENESS_BINS.size - 1


@kernel
def record_lateness(stat, values, busy, lateness, busy_time, period, late_threshold):
    """One cycle into the deadline monitor's arrays: ``stat`` (``STAT_*``: cycles, late,
    missed, max, busy max, histogram); late: lateness > ``late_threshold``; missed:
    ⌊lateness / T⌋ deadlines when lateness > T; the histogram bin of ``lateness`` counted (bins
    [e_j, e_j+1) of :data:`LATENESS_BINS`; a negative lateness counts in the first)."""
    cap = values.shape[0]
    k = int(stat[0]) % cap
    values[k] = lateness
    busy[k] = busy_time
    stat[0] += 1.0
    if lateness > late_threshold:
        stat[1] += 1.0
        if lateness > period:
            stat[2] += math.floor(lateness / period)
    if lateness > stat[3]:
        stat[3] = lateness
    if busy_time > stat[4]:
        stat[4] = busy_time
    nb = stat.shape[0] - 5
    j = 0
    while j < nb - 1 and lateness >= _BIN_EDGES[j + 1]:
        j += 1
    stat[5 + j] += 1.0


def _quantiles(v: np.ndarray, qs) -> list[float]:
    """``np.percentile(v, 100·qs)`` (linear interpolation) by one partial sort."""
    m = v.size
    pos = [(m - 1) * q for q in qs]
    kth = sorted({int(math.floor(h)) for h in pos} | {int(math.ceil(h)) for h in pos})
    part = np.partition(v, kth)
    out = []
    for h in pos:
        lo, hi = int(math.floor(h)), int(math.ceil(h))
        a, b = float(part[lo]), float(part[hi])
        out.append(a + (b - a) * (h - lo))
    return out


class DeadlineMonitor:
    """Every cycle's lateness (start − deadline), late cycles (lateness > ``late`` · T),
    missed deadlines (cycles skipped, or started after the next deadline) and a histogram.
    The counts, the maxima and the histogram live in ``stat``, updated per cycle by
    :func:`record_lateness` (the compiled loop's too), so :meth:`summary` recomputes nothing
    over the run; the last ``capacity`` values are kept for the percentiles."""

    def __init__(self, period: float, capacity: int = 1 << 20, late: float = 0.1):
        self.period = period
        self.late_threshold = late * period
        self.values = np.zeros(capacity)
        self.busy = np.zeros(capacity)
        self.capacity = capacity
        self.stat = np.zeros(STAT_SIZE)

    cycles = property(lambda self: int(self.stat[STAT_CYCLES]))
    late = property(lambda self: int(self.stat[STAT_LATE]))
    missed = property(lambda self: int(self.stat[STAT_MISSED]))
    max = property(lambda self: float(self.stat[STAT_MAX]))

    def record(self, lateness: float, busy: float) -> None:
        record_lateness(
            self.stat, self.values, self.busy, lateness, busy, self.period, self.late_threshold
        )

    def recent(self) -> np.ndarray:
        m = min(self.cycles, self.capacity)
        if self.cycles <= self.capacity:
            return self.values[:m]
        k = self.cycles % self.capacity
        return np.concatenate([self.values[k:], self.values[:k]])

    def _window(self, a: np.ndarray, window: int | None) -> np.ndarray:
        """The last ``window`` (None: all kept) entries of ring ``a``, oldest first."""
        c = self.cycles
        m = min(c, self.capacity) if window is None else min(c, self.capacity, int(window))
        k = c % self.capacity
        if m <= k:
            return a[k - m : k]
        return np.concatenate([a[self.capacity - (m - k) :], a[:k]])

    def summary(self, window: int | None = 10000) -> dict:
        """Counts, maxima and the histogram over the whole run (kept per cycle); median,
        p99, p99.9 of the lateness and the median busy time over the last ``window`` cycles
        (None: every cycle kept, up to ``capacity``)."""
        v = self._window(self.values, window)
        b = self._window(self.busy, window)
        if v.size == 0:
            q = dict.fromkeys(("median", "p99", "p999"), math.nan)
        else:
            p = _quantiles(v, (0.5, 0.99, 0.999))
            q = dict(median=p[0], p99=p[1], p999=p[2])
        stat = self.stat
        return dict(
            cycles=self.cycles,
            late=self.late,
            missed=self.missed,
            max=float(self.max),
            period=self.period,
            late_threshold=self.late_threshold,
            **q,
            busy_median=_quantiles(b, (0.5,))[0] if b.size else math.nan,
            busy_max=float(stat[STAT_BUSY_MAX]) if self.cycles else math.nan,
            histogram={
                "edges": [float(e) for e in LATENESS_BINS[1:-1]],
                "counts": [int(c) for c in stat[STAT_HIST:]],
            },
        )


# --- one law in the loop -----------------------------------------------------------------------
class Slot:
    """A controller as the compiled cycle sees it: its law's two addresses, one flat buffer
    (params | work | z | z_next | its reference rows) and the layout of that buffer. A
    plain-Python controller gets :func:`given_torque_law` and keeps its own state ``z``."""

    # a plain-Python controller's last measurement and reference (set by the loop's torque call)
    _meas: Measurement
    _ref: Reference

    def __init__(self, controller, n: int, name: str = ""):
        self.controller = controller
        self.name = name or type(controller).__name__
        law = controller.compiled() if hasattr(controller, "compiled") else None
        self.python = law is None
        if law is None:
            order = int(getattr(controller, "reference_order", 0))
            law = Law(given_torque_law, np.zeros(n), name=self.name)
            rows, p, upd, acc = 3 + order, 0, 0, 0
        else:
            rows = 3 + law.reference_order
            p, upd, acc = law.state_size, UPDATE_CODES[law.update], int(law.needs_acceleration)
            upd = IN_PLACE if law.in_place else upd
        if rows > REF_ROWS:
            raise ValueError(
                f"{self.name} needs {rows - 3} reference derivatives beyond q̈_d; the platform's "
                f"trajectory generator supplies {REF_ROWS - 3}"
            )
        self.law = law
        self.order = rows - 3
        self.c_addr, self.j_addr = law_address(law)
        P, W = law.params.size, law.work_size
        self.buf = np.zeros(P + W + 2 * p + rows * n)
        self.buf[:P] = law.params
        logged = law.logged_state if not self.python else 0
        self.layout = np.array([P, W, p, rows, upd, acc, logged], dtype=np.int64)
        self.z = self.buf[P + W : P + W + p]
        self.py_state = np.zeros(0)
        self.n = n

    @property
    def state_size(self) -> int:
        return self.py_state.size if self.python else int(self.layout[_S])

    @property
    def logged_size(self) -> int:
        """The state entries a log row holds (the law's ``logged_state``)."""
        return self.py_state.size if self.python else int(self.layout[_LOG])

    def set_state(self, z) -> None:
        z = np.asarray(z, dtype=float).reshape(-1)
        if self.python:
            self.py_state = z.copy()
            return
        if z.shape != self.z.shape:
            raise ValueError(
                f"{self.name}'s initial state has {z.size} entries, its law has {self.z.size}"
            )
        self.z[:] = z

    def state(self) -> np.ndarray:
        return self.py_state.copy() if self.python else self.z.copy()


@dataclass
class Sample:
    """What a cycle measured (kept for status and the Python controllers)."""

    t: float
    q: np.ndarray
    qd: np.ndarray


_EMPTY = np.zeros(0)


def boost_thread(priority: int) -> str:
    """Ask SCHED_FIFO ``priority`` for the calling thread (Linux, where permitted); returns
    what was granted. The platform's other threads (trajectory generator, log writer, the
    program) ask for a priority below the servo loop's: they share the interpreter's lock with
    it, and a lock holder that the operating system deschedules for an ordinary process would
    hold the servo loop up for a whole time slice."""
    if priority <= 0 or not hasattr(os, "sched_setscheduler"):
        return "SCHED_OTHER"
    try:
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(int(priority)))
        return f"SCHED_FIFO {int(priority)}"
    except (OSError, PermissionError) as exc:
        return f"SCHED_OTHER (SCHED_FIFO refused: {exc.strerror or exc})"


class boosted:
    """``with boosted(priority):`` the calling thread at SCHED_FIFO ``priority`` (where
    permitted), its previous policy restored at the end."""

    def __init__(self, priority: int):
        self.priority = int(priority)
        self._old: tuple[int, os.sched_param] | None = None

    def __enter__(self):
        if self.priority > 0 and hasattr(os, "sched_getscheduler"):
            try:
                self._old = (os.sched_getscheduler(0), os.sched_getparam(0))
            except OSError:
                self._old = None
            boost_thread(self.priority)
        return self

    def __exit__(self, *exc):
        if self._old is not None:
            try:
                os.sched_setscheduler(0, self._old[0], self._old[1])
            except OSError:
                pass
        return False


def _is_stepped(hw) -> bool:
    """Whether the robot's time is its write count (backends a and b): then the loop never
    skips a deadline."""
    return bool(getattr(hw, "stepped", False))  # SteppedRobot (hardware/interface.py)


class ServoLoop:
    """The servo loop of one manipulator (a thread).

    Parameters
    ----------
    hw : HardwareInterface
        The robot (connected by :meth:`start`).
    controller : Controller
        Any armcontrol controller (compiled law or plain Python).
    model : Robot
        The arm's model (the safe laws' gravity, the workspace checks' kinematics).
    safety : SafetyConfig
    rate : float
        Servo rate [Hz].
    spin, priority, cpu, switch_interval : real-time settings (module docstring).
    swap_max_step, swap_blend_time : the swap bound (module docstring).
    on_event : callable(kind, message, t), optional
        Receives every event (faults, swaps, underruns).
    on_end : callable(fault or None), optional
        Called from the loop thread when it has stopped (brakes on, power off).
    """

    def __init__(
        self,
        hw,
        controller,
        model,
        safety: SafetyConfig,
        rate: float = 1000.0,
        *,
        spin: float | None = None,
        priority: int = 10,
        cpu: int | None = None,
        switch_interval: float = 1e-4,
        swap_max_step: float = 0.5,
        swap_blend_time: float = 0.05,
        log_capacity: int = 1 << 15,
        ref_capacity: int = 1 << 13,
        state_capacity: int | None = None,
        read_timeout: float | None = None,
        batch: bool = True,
        nogil_wait: bool = False,
        on_event=None,
        on_end=None,
        name: str = "servo",
    ):
        if not (math.isfinite(rate) and rate > 0):
            raise ValueError(f"rate must be a positive number of Hz, got {rate!r}")
        self.name = name
        self.hw = hw
        self.model = model
        self.n = model.n
        self.safety = safety
        self.rate = float(rate)
        self.T = 1.0 / self.rate
        # a sleeping thread wakes up to ~0.4 ms late on a loaded machine (the kernel preempts a
        # busy task only at its preemption points, even for SCHED_FIFO): measured at 4 kHz,
        # load 9, 2 x 4 s each, late cycles per 10 000 with a spin of 62 / 125 / 200 µs:
        # 80, 194 / 62, 55 / 25, 35, at a CPU per cycle of 85 / 150 / 229 µs
        self.spin = min(2e-4, 0.5 * self.T) if spin is None else float(spin)
        self.priority = int(priority)
        self.cpu = cpu
        self.switch_interval = float(switch_interval)
        self.swap_max_step = float(swap_max_step)
        self.swap_blend_time = float(swap_blend_time)
        self.on_event = on_event
        self.on_end = on_end
        self.stepped = _is_stepped(hw)
        self.read_timeout = (
            (0.0 if self.stepped else 0.5 * self.T) if read_timeout is None else float(read_timeout)
        )
        n = self.n
        with compile_notice("the servo loop's compiled cycle"):
            self._cycle = cycle()
        # next cycle, wake-up mailbox, reference rows written, log rows written: what the
        # compiled run of stepped_run.py shares with the Python side
        self.shared = np.zeros(4, dtype=np.int64)
        self._run_batch_k: Any = None  # the compiled batch runner (a numba dispatcher)
        if batch and self.stepped and hasattr(hw, "compiled_stepper"):
            from . import rtclock

            if rtclock.AVAILABLE:
                from .stepped_run import run_stepped

                with compile_notice("the servo loop's compiled run"):
                    self._run_batch_k = run_stepped()
        self._run_remote_k: Any = None
        if batch and not self.stepped and hasattr(hw, "compiled_link"):
            from . import rtclock

            if rtclock.AVAILABLE:
                from .remote_run import run_remote

                with compile_notice("the servo loop's compiled run against the robot"):
                    self._run_remote_k = run_remote()
        self.batch_cycles = max(1, int(round(0.25 * self.rate)))  # a return to Python ≥ 4 Hz
        self._batching = False
        self.batched_cycles = 0  # cycles the compiled run served
        self._cwait = None
        self._guard = 2.0 * self.switch_interval + 2e-5
        if nogil_wait:
            from . import rtclock

            if rtclock.AVAILABLE:
                self._cwait = rtclock.wait
                self._cwait(0.0, 0.0)  # compiled (or loaded) now
        self.rephases = 0  # times the loop locked its phase to the robot's samples again
        self.slot = Slot(controller, n)
        self.slot_b: Slot | None = None
        p = self.slot.logged_size
        self.p_cap = int(state_capacity if state_capacity is not None else max(p, 8))
        self.refs = RefRing(ref_capacity, n, self.shared[2:3])
        self.log = LogRing(log_capacity, n, self.p_cap, self.shared[3:4])
        self.monitor = DeadlineMonitor(self.T)
        self.lim = safety.limits_array()
        self.lim_safe = self.lim.copy()
        self.mon = np.zeros(3 * n + MON_SCALARS)
        self.chain = np.ascontiguousarray(model.kin.chain)
        self.nan_fill = np.full(n, np.nan)
        self.tau = np.zeros(n)
        self.safe_ref = np.zeros((1, REF_ROWS, n))
        ones = np.ones(n)
        self._hold = Slot(_LawHolder(hold_law(model, ones, ones)), n, "hold")
        self._damp = Slot(_LawHolder(damped_stop_law(model, ones)), n, "damped stop")
        self.mode = RUN
        self.blend = 0.0
        self._blend_rate = 1.0
        self._blend_step = 1.0
        self.cycle_index = 0  # the deadline index of the next cycle
        self.fault: Fault | None = None
        self.stop_reason = ""
        self._last: Sample | None = None
        self.last_seq: int | None = None
        self.dropped = 0
        self.underruns = 0
        self.realtime: dict = {}
        self.safe_gains: dict = {}
        self._mark = 0
        self._pending: tuple[Slot, float, float, threading.Event] | None = None
        self._calls: list = []
        self._stop_request: str | None = None
        self._estop: str | None = None
        self._thread: threading.Thread | None = None
        self.started = threading.Event()
        self.done = threading.Event()
        self.t0_wall = math.nan
        self.robot_t0 = math.nan

    @property
    def cycle_index(self) -> int:
        """The deadline index of the next cycle."""
        return int(self.shared[0])

    @cycle_index.setter
    def cycle_index(self, value: int) -> None:
        self.shared[0] = value

    @property
    def last(self) -> Sample | None:
        """The latest sample (during a compiled run: the newest log row's)."""
        if self._batching:
            log = self.log
            k = log.count - 1
            if k >= 0:
                row = log.data[k % log.capacity]
                n = self.n
                return Sample(float(row[0]), row[HEAD : HEAD + n].copy(),
                              row[HEAD + n : HEAD + 2 * n].copy())  # fmt: skip
        return self._last

    @last.setter
    def last(self, value: Sample | None) -> None:
        self._last = value

    def _wake(self) -> None:
        """Tell a compiled run a request waits (it returns to Python before its next cycle)."""
        self.shared[1] = 1

    # --- control from other threads -----------------------------------------------------------
    def start(self) -> None:
        """Start the loop thread (the robot must be connected; the loop enables it)."""
        self._thread = threading.Thread(target=self._main, name=f"{self.name}-servo", daemon=True)
        self._thread.start()

    def stop(self, reason: str = "stop requested") -> None:
        """An ordered stop: damped stop to rest, then brakes and power off."""
        if self._stop_request is None:
            self._stop_request = reason
        self._wake()

    def estop(self, reason: str = "e-stop") -> None:
        """The e-stop: the configured ``estop_action`` at the next sample."""
        if self._estop is None:
            self._estop = reason
        self._wake()

    def join(self, timeout: float | None = None) -> bool:
        return self.done.wait(timeout)

    @property
    def running(self) -> bool:
        return self._thread is not None and self._thread.is_alive()

    def prepare(self, controller) -> Slot:
        """A slot for ``controller`` with its initial state at the latest sample (compiles its
        law here, in the caller's thread)."""
        slot = Slot(controller, self.n)
        if slot.state_size or slot.python:
            last = self.last
            k = max(self.cycle_index - 1, 0)
            ref = self._reference(self.refs.row(k), slot.order)
            if last is not None:
                meas = Measurement(q=last.q.copy(), qd=last.qd.copy())
                z0 = controller.initial_state(last.t, meas, ref)
                slot.set_state(z0)
        return slot

    def swap(
        self,
        controller,
        *,
        max_step: float | None = None,
        blend_time: float | None = None,
        timeout: float = 10.0,
    ) -> Slot:
        """Replace the controller while the arm moves (the torque bound of the module docstring).

        Blocks until the blend has started (or ``timeout``); returns the new slot.
        """
        if self.mode not in (RUN,) or self.slot_b is not None or not self.running:
            raise RuntimeError(
                f"the servo loop is {MODE_NAMES.get(self.mode, '?')}: a swap needs it running "
                "with no swap in progress"
            )
        slot = self.prepare(controller)
        step = self.swap_max_step if max_step is None else float(max_step)
        tb = self.swap_blend_time if blend_time is None else float(blend_time)
        if not (step > 0 and tb >= 0):
            raise ValueError(f"max_step must be > 0 and blend_time >= 0, got {step}, {tb}")
        ev = threading.Event()
        self._pending = (slot, step, tb, ev)
        self._wake()
        if not ev.wait(timeout):
            self._pending = None
            raise RuntimeError("the servo loop did not take the new controller in time")
        return slot

    def state(self) -> np.ndarray:
        return self.slot.state()

    def run_in_loop(self, fn, timeout: float = 5.0):
        """Run ``fn()`` on the loop's thread at the next sample boundary (the hardware
        interface is not thread-safe: e.g. a fault injection of the robot); its result, or its
        exception raised here."""
        if not self.running:
            raise RuntimeError("the servo loop is not running")
        box: dict = {}
        ev = threading.Event()
        self._calls.append((fn, box, ev))
        self._wake()
        if not ev.wait(timeout):
            raise RuntimeError("the servo loop did not run the call in time")
        if "error" in box:
            raise box["error"]
        return box.get("result")

    # --- status ---------------------------------------------------------------------------------
    def status(self) -> dict:
        last = self.last
        out = dict(
            mode=MODE_NAMES.get(self.mode, str(self.mode)),
            rate=self.rate,
            cycle=self.cycle_index,
            controller=self.slot.name,
            loop="python" if self.slot.python else "compiled",
            compiled_run=self.batched_cycles,
            rephases=self.rephases,
            swapping=self.slot_b is not None,
            blend=self.blend,
            dropped=self.dropped,
            underruns=self.underruns,
            stepped=self.stepped,
            realtime=self.realtime,
            deadline=self.monitor.summary() if self.monitor.cycles else None,
            fault=None
            if self.fault is None
            else dict(
                kind=self.fault.kind,
                message=self.fault.message,
                t=self.fault.t,
                cycle=self.fault.cycle,
                joint=self.fault.joint,
            ),
        )
        if last is not None:
            out.update(t=last.t, q=last.q.tolist(), qd=last.qd.tolist())
        return out

    # --- the thread ---------------------------------------------------------------------------
    def _event(self, kind: str, message: str, t: float | None = None) -> None:
        if self.on_event is not None:
            try:
                self.on_event(kind, message, self.last.t if t is None and self.last else t)
            except Exception:  # an event sink must never stop the loop
                pass

    def _setup_realtime(self) -> None:
        info: dict[str, object] = {}
        if self.cpu is not None and hasattr(os, "sched_setaffinity"):
            try:
                os.sched_setaffinity(0, {int(self.cpu)})
                info["cpu"] = int(self.cpu)
            except (OSError, ValueError) as exc:
                info["cpu"] = f"refused: {exc}"
        if self.priority > 0:
            info["scheduler"] = boost_thread(self.priority)
        if sys.platform.startswith("linux"):
            try:
                import ctypes

                libc = ctypes.CDLL(None, use_errno=True)
                if libc.prctl(29, 1000, 0, 0, 0) == 0:  # PR_SET_TIMERSLACK, 1 µs
                    info["timer_slack"] = "1 us"
            except (OSError, AttributeError):
                pass
        self.realtime = info

    def _wait_until(self, deadline: float) -> float:
        """The Python path's wait: a sleep, then a spin on ``time.perf_counter``. With
        ``nogil_wait`` the wait runs without the GIL (rtclock.wait) to ``guard`` (two switch
        intervals and 20 µs, the time to get the GIL back) before the deadline, then spins in
        Python; measured against the robot process (load 8, 2 × 10 s each) it was worse —
        missed deadlines 54 and 84 per 10 000 against 22 and 15, CPU per cycle 650 µs against
        420 µs: the other threads take the GIL whenever the loop waits — so it is off."""
        now = time.perf_counter()
        guard = self._guard
        if self._cwait is not None and deadline - guard > now:
            self._cwait(deadline - guard, self.spin)
        elif deadline - now - self.spin > 0:
            time.sleep(deadline - now - self.spin)
        now = time.perf_counter()
        while now < deadline:
            now = time.perf_counter()
        return now

    def _reference(self, row: np.ndarray, order: int) -> Reference:
        return Reference(
            row[0].copy(),
            row[1].copy(),
            row[2].copy(),
            tuple(row[3 + j].copy() for j in range(order)),
        )

    def _main(self) -> None:
        old_switch = sys.getswitchinterval()
        fault = None
        try:
            self._setup_realtime()
            sys.setswitchinterval(min(old_switch, self.switch_interval))
            fault = self._run()
        except Exception as exc:  # a bug of the loop itself: still leave the robot safe
            fault = Fault(
                HARDWARE,
                f"the servo loop failed: {type(exc).__name__}: {exc}",
                self.cycle_index * self.T,
                self.cycle_index,
            )
            self.fault = self.fault or fault
            self._brake()
        finally:
            sys.setswitchinterval(old_switch)
            self.mode = BRAKED
            self.done.set()
            for _, box, ev in self._calls:
                box["error"] = RuntimeError("the servo loop stopped")
                ev.set()
            if self.on_end is not None:
                try:
                    self.on_end(self.fault)
                except Exception:
                    pass

    def _brake(self) -> None:
        """Zero torque, brakes on, power off; errors of a dead link ignored."""
        hw = self.hw
        for action in (
            lambda: hw.write(np.zeros(self.n)),
            lambda: hw.set_brakes(True),
            hw.disable_power,
        ):
            try:
                action()
            except Exception:
                pass

    def _raise_fault(self, code: int, message: str, t: float, i: int, joint=-1, value=math.nan):
        f = Fault(code, message, t, i, joint, value)
        if self.fault is None:
            self.fault = f
            self._mark = code  # the log row of this cycle carries the code
            self._event(f"fault.{f.kind}", message, t)
        return f

    def _run(self):
        hw = self.hw
        T = self.T
        n = self.n
        safety = self.safety
        try:
            first = hw.read(timeout=1.0)
        except HardwareFault as exc:
            return self._raise_fault(LINK, f"no first sample from the robot: {exc}", 0.0, 0)
        self.robot_t0 = float(first.t)
        self.last_seq = None  # cycle 0's sample is new to the loop
        q0 = np.array(first.q, dtype=float)
        self.last = Sample(0.0, q0, np.array(first.qd, dtype=float))
        if np.all(np.isfinite(q0)):
            self._set_safe_gains(q0)
        if self.refs.filled == 0:  # nobody filled references: hold where the arm is
            block = np.zeros((1, REF_ROWS, n))
            block[0, 0] = q0
            self.refs.write(0, block)
        ref0 = self._reference(self.refs.row(0), self.slot.order)
        try:
            z0 = self.slot.controller.initial_state(0.0, Measurement(q=q0, qd=self.last.qd), ref0)
            self.slot.set_state(z0)
            hw.enable_power()
        except HardwareFault as exc:
            return self._raise_fault(HARDWARE, f"the robot refused power: {exc}", 0.0, 0)
        except Exception as exc:
            return self._raise_fault(
                CONTROLLER,
                f"{self.slot.name}.initial_state raised {type(exc).__name__}: {exc}",
                0.0,
                0,
            )
        if not self.stepped:  # phase-lock on a state that arrives now (power-on took a while)
            try:
                self._fresh_state(hw, first.seq)
            except HardwareFault as exc:
                return self._raise_fault(LINK, f"no sample after power on: {exc}", 0.0, 0)
        self.started.set()
        self.t0_wall = time.time()
        t0 = time.perf_counter() + (0.1 * T if not self.stepped else 0.0)
        blocked = 0  # cycles in a row whose new sample came well after the cycle started
        cyc = self._cycle
        log = self.log
        refs = self.refs
        mon = self.mon
        lim = self.lim
        monitor = self.monitor
        s3 = 3 * n
        i = 0  # this cycle's sample index: its time t = i·T, its reference row i
        j = 0  # the wall-clock deadline index (a robot with its own clock: ≠ i)
        seq0 = None  # the robot's sample number at cycle 0 (a robot with its own clock)
        last_fresh = time.perf_counter()
        stale = 0
        age_min = math.inf
        brakes_released = False
        safe_until = math.inf
        stop_deadline = math.inf
        o_z = self.log.fields[-1][1]
        stepper = None
        if self._run_batch_k is not None:
            from .stepped_run import END as _END
            from .stepped_run import SWAPPED as _SWAPPED

            stepper = hw.compiled_stepper()
        if self._run_remote_k is not None:
            from . import remote_run as rr

            self._tx = np.zeros(64 + 8 * n, dtype=np.uint8)
            self._rx = np.zeros(65536, dtype=np.uint8)
        while True:
            if (
                self._run_remote_k is not None
                and brakes_released
                and seq0 is not None
                and self.last_seq is not None
                and self._batchable()
            ):
                link = hw.compiled_link()
                if link is not None:
                    # the loop's state, both indices (i the sample's, j the wall clock's) and
                    # seq0 (the time base) in; back out as the cycles it ran or left unanswered
                    # left them
                    ls = np.array([t0, blocked, stale, last_fresh, age_min, self.rephases,
                                   self.dropped, self.last_seq, j, seq0])  # fmt: skip
                    reason = self._run_remote_batch(link, ls, i)
                    hw.compiled_done()
                    t0, blocked, stale = (
                        float(ls[rr.S_T0]),
                        int(ls[rr.S_BLOCKED]),
                        int(ls[rr.S_STALE]),
                    )
                    last_fresh, age_min = float(ls[rr.S_LAST_FRESH]), float(ls[rr.S_AGE_MIN])
                    self.rephases, self.dropped = int(ls[rr.S_REPHASES]), int(ls[rr.S_DROPPED])
                    j = int(ls[rr.S_J])
                    if self.cycle_index > i:
                        i = self.cycle_index
                        self.last_seq = int(ls[rr.S_LAST_SEQ])
                    if reason == rr.SWAPPED:
                        self._swap_done((i - 1) * T)
                    if reason in (rr.END, rr.SWAPPED):
                        continue
                    # any other reason: cycle i on the Python path below
            if stepper is not None and brakes_released and self._batchable():
                reason = self._run_batch(stepper, t0, i)
                if self.cycle_index > i:  # cycles ran: the link is as fresh as its last one
                    i = j = self.cycle_index
                    self.last_seq = hw.seq - 1
                    last_fresh = time.perf_counter()
                    stale = 0
                if reason == _SWAPPED:
                    self._swap_done((i - 1) * T)
                if reason in (_END, _SWAPPED):
                    continue
                # any other reason: cycle i on the Python path below
            deadline = t0 + j * T
            now = self._wait_until(deadline)
            lateness = now - deadline
            self.shared[1] = 0  # the requests below are served now
            if not self.stepped and lateness > T:
                j += int(lateness // T)  # missed deadlines are skipped on the wall clock
            t = i * T
            mode = self.mode
            safe = mode >= HOLD
            # requests from other threads, at this sample boundary
            if self._estop is not None and self.fault is None:
                f = self._raise_fault(ESTOP, f"e-stop: {self._estop}", t, i)
                mode = self._enter_safe(f, safety.estop_action, t)
                safe = True
            elif self._stop_request is not None and not safe:
                self.stop_reason = self._stop_request
                self._event("stop", f"ordered stop: {self._stop_request}", t)
                self._damp_start(t)
                mode = self.mode = STOPPING
                safe = True
                stop_deadline = now + safety.stop_timeout
            while self._calls:
                fn, box, ev = self._calls.pop(0)
                try:
                    box["result"] = fn()
                except Exception as exc:
                    box["error"] = exc
                ev.set()
            if self._pending is not None and mode == RUN:
                slot, step, tb, ev = self._pending
                self._pending = None
                self.slot_b = slot
                self._blend_rate = (T / tb) if tb > 0 else 1.0
                self._blend_step = step
                self.blend = 0.0
                self.mode = mode = BLEND
                self._event(
                    "swap.start",
                    f"controller {self.slot.name} → {slot.name} "
                    f"(≤ {step:g} N m per sample, ≥ {tb:g} s)",
                    t,
                )
                ev.set()
            if lateness > safety.deadline_tolerance and not safe:
                f = self._raise_fault(
                    DEADLINE,
                    f"deadline overrun: cycle {i} started {lateness * 1e3:.3f} ms late "
                    f"(tolerance {safety.deadline_tolerance * 1e3:.3f} ms)",
                    t,
                    i,
                )
                mode = self._enter_safe(f, safety.action, t)
                safe = mode >= HOLD
                if mode == BRAKED:
                    break
            # the measurement
            try:
                s = hw.read(timeout=self.read_timeout)
            except LinkLost as exc:
                self._raise_fault(LINK, f"link lost: {exc}", t, i)
                self._brake()
                break
            except HardwareFault as exc:
                self._raise_fault(HARDWARE, f"the robot failed: {exc}", t, i)
                self._brake()
                break
            fresh = s.seq != self.last_seq
            if not self.stepped:
                # the robot's samples come later in our cycle than the 0.1 T we locked to (its
                # schedule restarted, or the clocks drift), or after the read gave up (0.5 T:
                # the next cycle finds them at once, so each second sample would go
                # unanswered): after 5 such cycles, lock again (a late one: at 0.1 T after it;
                # none: half a period later, the next late one then refines it)
                if fresh:
                    waited = time.perf_counter() - now
                    blocked = blocked + 1 if waited > 0.3 * T else 0
                    shift = waited - 0.1 * T
                else:
                    blocked += 1
                    shift = 0.5 * T
                if blocked >= 5:
                    t0 += shift
                    blocked = 0
                    self.rephases += 1
            if fresh:
                self.last_seq = s.seq
                last_fresh = now
                stale = 0
            else:
                stale += 1
                self.dropped += 1
            if not self.stepped:
                # the robot's own clock is the time base: the cycle of sample k runs the law at
                # t = (k − k₀)·T with reference row k − k₀, however the loop's wake-ups fell
                # (a skipped deadline, a rephase or a robot that caught up moves i with the
                # robot, never the reference against the robot's time)
                if seq0 is None:
                    seq0 = int(s.seq) - i
                    self.robot_t0 = float(s.t) - i * T
                if fresh:
                    i = max(i, int(s.seq) - seq0)
                    self.cycle_index = i
                    t = i * T
            if not safe or mode == STOPPING:
                code = OK
                msg = ""
                if stale >= safety.max_dropped:
                    code, msg = (
                        DROPPED,
                        (f"{stale} cycles in a row without a new sample (packets dropped or late)"),
                    )
                elif now - last_fresh > safety.watchdog:
                    code, msg = (
                        LINK,
                        (f"watchdog: no new sample for {(now - last_fresh) * 1e3:.1f} ms"),
                    )
                elif getattr(hw, "robot_fault", False):
                    code, msg = ROBOT, "the robot reports a fault (its watchdog fired)"
                elif fresh and not self.stepped:
                    age = now - float(s.t)
                    age_min = min(age_min, age)
                    if age - age_min > safety.late_tolerance:
                        code, msg = (
                            LATE,
                            (
                                f"a late sample: {(age - age_min) * 1e3:.1f} ms older "
                                "than the link's usual age"
                            ),
                        )
                if code != OK:
                    f = self._raise_fault(code, msg, t, i)
                    self._brake()
                    break
            if not fresh and not self.stepped and mode < HOLD:
                j += 1  # no new sample: nothing to answer (the robot holds its last command)
                continue
            q = s.q
            qd = s.qd
            force = _EMPTY if s.force is None else s.force
            current = _EMPTY if s.current is None else s.current
            extra = _EMPTY if s.extra is None else s.extra
            # the reference
            if mode >= HOLD:
                ring, ri = self.safe_ref, 0
            else:
                ring, ri = refs.data, i % refs.capacity
                if i >= refs.filled:
                    self._underrun(i)
            # the laws
            if mode >= HOLD:
                a = self._hold if mode == HOLD else self._damp
                b = None
            else:
                a, b = self.slot, self.slot_b
            try:
                if a.python:
                    self._python_torque(a, t, s, ring[ri])
                if b is not None and b.python:
                    self._python_torque(b, t, s, ring[ri])
            except Exception as exc:
                f = self._raise_fault(
                    CONTROLLER,
                    f"the controller {a.name if a.python or b is None else b.name} raised "
                    f"{type(exc).__name__}: {exc}",
                    t,
                    i,
                )
                mode = self._enter_safe(f, safety.action, t)
                if mode == BRAKED:
                    break
                a, b, ring, ri = (
                    (self._hold if mode == HOLD else self._damp),
                    None,
                    self.safe_ref,
                    0,
                )
            k = log.count
            li = k % log.capacity
            bb = b if b is not None else a
            status = cyc(
                a.c_addr,
                a.j_addr,
                a.buf,
                a.layout,
                bb.c_addr,
                bb.j_addr,
                bb.buf,
                bb.layout,
                self.blend if b is not None else -1.0,
                self._blend_rate,
                self._blend_step,
                t,
                T,
                float(s.t) - self.robot_t0,
                q,
                qd,
                force,
                current,
                extra,
                int(fresh),
                mode,
                ring,
                ri,
                self.lim_safe if mode >= HOLD else lim,
                mon,
                self.chain,
                log.data,
                li,
                float(s.seq),
                lateness,
                float(self.dropped),
                self.nan_fill,
                self.tau,
            )
            if status != OK:
                joint = int(mon[s3 + MON_JOINT])
                value = float(mon[s3 + MON_VALUE])
                msg = fault_message(status, joint, value, safety)
                f = self._raise_fault(status, msg, t, i, joint, value)
                if status in (NAN,) or mode >= HOLD:
                    log.count = k + 1
                    self._brake()
                    break
                mode = self._enter_safe(f, safety.action, t)
                log.count = k + 1
                if mode == BRAKED:
                    break
                # this sample's torque from the safe law
                a = self._hold if mode == HOLD else self._damp
                k = log.count
                li = k % log.capacity
                status = cyc(
                    a.c_addr,
                    a.j_addr,
                    a.buf,
                    a.layout,
                    a.c_addr,
                    a.j_addr,
                    a.buf,
                    a.layout,
                    -1.0,
                    1.0,
                    1.0,
                    t,
                    T,
                    float(s.t) - self.robot_t0,
                    q,
                    qd,
                    force,
                    current,
                    extra,
                    0,
                    mode,
                    self.safe_ref,
                    0,
                    self.lim_safe,
                    mon,
                    self.chain,
                    log.data,
                    li,
                    float(s.seq),
                    lateness,
                    float(self.dropped),
                    self.nan_fill,
                    self.tau,
                )
                if status != OK:
                    log.count = k + 1
                    self._brake()
                    break
            # the command
            try:
                if not brakes_released:
                    hw.set_brakes(False)
                    brakes_released = True
                hw.write(self.tau)
            except HardwareFault as exc:
                log.count = k + 1
                self._raise_fault(
                    LINK if isinstance(exc, LinkLost) else HARDWARE,
                    f"the robot refused the command: {exc}",
                    t,
                    i,
                )
                self._brake()
                break
            # after the sample: Python states, the swap, the safe phases
            if a.python and mode < HOLD:
                m = min(a.py_state.size, self.p_cap)
                if m:
                    log.data[li, o_z : o_z + m] = a.py_state[:m]
                self._python_update(a, t, s, ring[ri])
            if b is not None:
                if b.python:
                    self._python_update(b, t, s, ring[ri])
                self.blend = float(mon[s3 + MON_BLEND])
                if self.blend >= 1.0:
                    self._swap_done(t)
            self.last = Sample(t, q, qd)
            end = time.perf_counter()
            log.data[li, 4] = end - now
            if self._mark:
                log.data[li, 7] = self._mark
                self._mark = 0
            log.count = k + 1
            monitor.record(lateness, end - now)
            i += 1
            j = i if self.stepped else j + 1
            self.cycle_index = i
            if mode == HOLD and now >= safe_until:
                self._event("safe.done", "hold finished: brakes on, power off", t)
                self._brake()
                break
            if mode in (DAMP, STOPPING):
                if now >= stop_deadline or float(np.max(np.abs(qd))) < safety.stop_speed:
                    why = "at rest" if now < stop_deadline else "stop timeout"
                    self._event(
                        "safe.done", f"damped stop finished ({why}): brakes on, power off", t
                    )
                    self._brake()
                    break
            if mode == HOLD and safe_until == math.inf:
                safe_until = now + safety.hold_time
            if mode == DAMP and stop_deadline == math.inf:
                stop_deadline = now + safety.stop_timeout
        return self.fault

    def _fresh_state(self, hw, seq: int) -> None:
        """Read until a sample newer than ``seq`` arrives (at most 1 s)."""
        end = time.perf_counter() + 1.0
        while time.perf_counter() < end:
            s = hw.read(timeout=min(0.1, max(self.T, 1e-3)))
            if s.seq != seq:
                self.last_seq = None
                return
        raise HardwareFault("the robot sent no new sample within 1 s")

    def _swap_done(self, t: float) -> None:
        b = self.slot_b
        assert b is not None  # (a swap is blending)
        self._event("swap.done", f"controller is now {b.name}", t)
        self.slot, self.slot_b, self.blend = b, None, 0.0
        self.mode = RUN

    def _batchable(self) -> bool:
        """Whether the next cycles can run compiled (:mod:`~armcontrol.platform.stepped_run`):
        running or swapping between compiled laws, no fault, no request waiting, the robot
        powered with its brakes released."""
        b = self.slot_b
        hw = self.hw
        return (
            self.mode in (RUN, BLEND)
            and self.fault is None
            and self.shared[1] == 0
            and not self._calls
            and self._pending is None
            and self._stop_request is None
            and self._estop is None
            and not self.slot.python
            and (b is None or not b.python)
            and hw.powered
            and not hw.braked
        )

    def _batch_laws(self):
        """The slots of a compiled batch (the running one, the one blended in or the running
        one again) and their laws' addresses, as the compiled runs take them."""
        a, b = self.slot, self.slot_b
        bb = b if b is not None else a
        laws = np.array([a.c_addr, a.j_addr, bb.c_addr, bb.j_addr], dtype=np.int64)
        return a, b, bb, laws

    def _batch_ran(self, i: int, last, blending: bool) -> None:
        """After a compiled batch from cycle i: count its cycles, keep its last sample and the
        blend it reached."""
        if self.cycle_index > i:
            self.batched_cycles += self.cycle_index - i
            self._last = last
            if blending:
                self.blend = float(self.mon[3 * self.n + MON_BLEND])

    def _run_batch(self, st: dict, t0: float, i: int) -> int:
        """Cycles i, i + 1, … in one compiled call without the GIL; returns its reason
        (:data:`~armcontrol.platform.stepped_run.REASONS`)."""
        a, b, bb, laws = self._batch_laws()
        m = self.monitor
        self._batching = True
        try:
            reason = self._run_batch_k(
                laws,
                a.buf,
                a.layout,
                bb.buf,
                bb.layout,
                self.blend if b is not None else -1.0,
                self._blend_rate,
                self._blend_step,
                st["plant"],
                st["params"],
                st["work"],
                st["x"],
                st["trace"],
                st["dist"],
                st["clock"],
                st["h"],
                st["substeps"],
                st["period"],
                t0,
                self.T,
                i + self.batch_cycles,
                self.spin,
                self.safety.deadline_tolerance,
                self.mode,
                self.refs.data,
                self.shared,
                self.lim,
                self.mon,
                self.chain,
                self.log.data,
                self.robot_t0,
                float(self.dropped),
                self.nan_fill,
                self.tau,
                m.values,
                m.busy,
                m.stat,
                m.late_threshold,
            )
        finally:
            last = self.last
            self._batching = False
        self._batch_ran(i, last, b is not None)
        return int(reason)

    def _run_remote_batch(self, link: dict, ls: np.ndarray, i: int) -> int:
        """Cycles i, i + 1, … against the robot in one compiled call without the GIL
        (:mod:`~armcontrol.platform.remote_run`); returns its reason."""
        a, b, bb, laws = self._batch_laws()
        m = self.monitor
        s = self.safety
        self._batching = True
        try:
            reason = self._run_remote_k(
                laws, a.buf, a.layout, bb.buf, bb.layout,
                self.blend if b is not None else -1.0, self._blend_rate, self._blend_step,
                link["fd"], self._rx, self._tx, link["lk"], link["stash"], link["vals"],
                link["counts"], link["response"], link["wire"], ls,
                self.T, i + self.batch_cycles, self.spin, s.deadline_tolerance,
                self.read_timeout, self.hw.link_timeout, s.late_tolerance, float(s.max_dropped),
                s.watchdog, self.mode, self.refs.data, self.shared, self.lim, self.mon,
                self.chain, self.log.data, self.robot_t0, self.nan_fill, self.tau,
                m.values, m.busy, m.stat, m.late_threshold,
            )  # fmt: skip
        finally:
            last = self.last
            self._batching = False
        self._batch_ran(i, last, b is not None)
        return int(reason)

    def _set_safe_gains(self, q) -> None:
        """The safe laws' gains for the arm's inertia at q (:meth:`SafetyConfig.safe_gains`)."""
        from ..model import inertia

        try:
            m = np.diag(inertia(self.model, np.asarray(q, dtype=float)))
        except Exception:
            m = np.ones(self.n)
        kp, kv, kd = self.safety.safe_gains(m)
        for slot, params in (
            (self._hold, hold_params(self.model, kp, kv)),
            (self._damp, damped_stop_params(self.model, kd)),
        ):
            slot.buf[: params.size] = params
        self.safe_gains = dict(hold_kp=kp.tolist(), hold_kv=kv.tolist(), damping=kd.tolist())

    def _damp_start(self, t: float) -> None:
        self.safe_ref[0] = 0.0
        if self.last is not None:
            self.safe_ref[0, 0] = self.last.q
        self.lim_safe = self.lim.copy()

    def _enter_safe(self, fault: Fault, action: str, t: float) -> int:
        """Switch to the safe action for ``fault``; returns the new mode."""
        if not fault.servoable or action == "zero_torque" or self.last is None:
            why = (
                ""
                if fault.servoable or action == "zero_torque"
                else " (no trustworthy measurement: zero torque instead)"
            )
            self._event("safe", f"zero torque, brakes on, power off{why}", t)
            self._brake()
            self.mode = BRAKED
            return BRAKED
        self.safe_ref[0] = 0.0
        self.safe_ref[0, 0] = self.last.q
        self.lim_safe = self.lim.copy()
        self.slot_b = None
        self.blend = 0.0
        if action == "hold":
            self.safe_ref[0, 0] = self.last.q
            self.mode = HOLD
            self._event(
                "safe",
                f"hold at q = {np.round(self.last.q, 4).tolist()} for "
                f"{self.safety.hold_time:g} s, then brakes",
                t,
            )
            return HOLD
        self.mode = DAMP
        self._event("safe", "damped stop, then brakes", t)
        return DAMP

    def _underrun(self, i: int) -> None:
        """No reference for sample i yet: hold the last one's position at rest."""
        refs = self.refs
        last = refs.row(refs.filled - 1) if refs.filled else np.zeros((REF_ROWS, self.n))
        block = np.zeros((1, REF_ROWS, self.n))
        block[0, 0] = last[0]
        refs.write(i, block)
        self.underruns += 1
        if self.underruns == 1 or self.underruns % 1000 == 0:
            self._event(
                "reference.underrun",
                f"no reference for sample {i}: holding (underruns so far: {self.underruns})",
                i * self.T,
            )

    def _python_torque(self, slot: Slot, t: float, s, ref_row: np.ndarray) -> None:
        c = slot.controller
        meas = Measurement(
            q=np.array(s.q), qd=np.array(s.qd), force=s.force, current=s.current, extra=s.extra
        )
        ref = self._reference(ref_row, slot.order)
        tau = np.asarray(c.torque(t, meas, ref, slot.py_state), dtype=float).reshape(-1)
        if tau.shape != (self.n,):
            raise ValueError(f"torque() returned {tau.size} values for a {self.n}-joint arm")
        slot.buf[: self.n] = tau
        slot._meas, slot._ref = meas, ref

    def _python_update(self, slot: Slot, t: float, s, ref_row: np.ndarray) -> None:
        if slot.py_state.size == 0:
            return
        try:
            slot.py_state = np.asarray(
                slot.controller.discrete_update(t, slot._meas, slot._ref, slot.py_state, self.T),
                dtype=float,
            )
        except Exception as exc:
            self._raise_fault(
                CONTROLLER,
                f"{slot.name}.discrete_update raised {type(exc).__name__}: {exc}",
                t,
                self.cycle_index,
            )
            self.estop(f"controller {slot.name} failed")


class _LawHolder:
    """A controller that is just a law (the safe laws)."""

    reference_order = 0

    def __init__(self, law: Law):
        self._law = law

    def compiled(self) -> Law:
        return self._law

    def initial_state(self, *args) -> np.ndarray:
        return np.zeros(0)


__all__ = [
    "CYCLE_SIGNATURE",
    "DeadlineMonitor",
    "LogRing",
    "RefRing",
    "ServoLoop",
    "Slot",
    "cycle",
    "boost_thread",
    "boosted",
    "law_address",
    "log_fields",
]
