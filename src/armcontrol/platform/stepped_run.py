"""Many servo cycles in one compiled call, the GIL released: the loop of backend (a).

Measured on the PUMA 560 (2 shared cores, ``benchmarks/bench_platform.py``): a cycle driven
from Python costs ~100 µs read → write, of which the plant's RK4 (5 substeps) is ~12 µs and the
law and checks a few µs; the rest is Python — numba's dispatch of ``advance`` with a function
argument (~40 µs), the plant's ``outputs`` boxed into a tuple (~9 µs), the cycle's 33
arguments — and the interpreter lock, which the trajectory generator, the log sender and the
control socket take in turn. :func:`run_stepped` runs the whole cycle — wait for the deadline
(:mod:`~armcontrol.platform.rtclock`), read the plant's outputs, :func:`~armcontrol.platform.
loop.cycle` (checks, law(s), blend, log row), one period of the plant under the torque, the
deadline monitor — for cycle after cycle in machine code, without the GIL, and returns to the
servo loop's Python only when Python is needed (:data:`REASONS`): a request from another thread
(the ``wake`` mailbox: stop, e-stop, swap, calls), a fault or a deadline overrun (Python then
redoes that very cycle on its ordinary path, so every fault is handled exactly as before), a
reference underrun, the end of a swap's blend, or every ``batch`` cycles.

It serves a :class:`~armcontrol.platform.hardware.simulated.SimulatedRobot` whose plant is
compiled and undisturbed (:meth:`~armcontrol.platform.hardware.simulated.SimulatedRobot.
compiled_stepper`) under a compiled law; anything else (a Python controller, MuJoCo, the robot
process, a disturbance written in Python) runs on the Python path.
"""

from __future__ import annotations

from numba import types

from ..jit import kernel
from .hardware.plant_step import advance_at, derivative_at, outputs_at
from .loop import MON_BLEND, _cycle, record_lateness
from .rtclock import monotonic, wait_until
from .safety import OK

#: Why :func:`run_stepped` returned: the batch is done; a request is waiting (``wake``); cycle
#: i started later than the deadline tolerance; no reference for cycle i yet; cycle i's checks
#: found a fault (neither the plant nor the log count advanced); a swap's blend reached 1 in
#: cycle i − 1.
END, WAKE, OVERRUN, UNDERRUN, FAULT, SWAPPED = 0, 1, 2, 3, 4, 5
REASONS = ("end", "wake", "overrun", "underrun", "fault", "swapped")


_cycle_k = kernel(_cycle)


def _run_stepped(
    laws,
    a_buf,
    a_lay,
    b_buf,
    b_lay,
    blend0,
    blend_rate,
    max_step,
    plant,
    pparams,
    pwork,
    x,
    trace,
    dist,
    clock,
    h,
    substeps,
    period,
    t0,
    T,
    i_end,
    spin,
    tolerance,
    mode,
    refdata,
    shared,
    lim,
    mon,
    chain,
    logring,
    robot_t0,
    dropped,
    nan_fill,
    tau,
    mvalues,
    mbusy,
    mstat,
    late_threshold,
):
    """Cycles ``shared[I]`` … ``i_end − 1`` of the servo schedule t₀ + i·T; returns a reason
    of :data:`REASONS` with ``shared[I]`` the next cycle to run.

    ``laws`` = (a_c, a_j, b_c, b_j) law addresses; ``blend0`` ≥ 0 blends law b in (the swap of
    :mod:`~armcontrol.platform.loop`). ``plant`` = (outputs c, j, advance c, j, derivative c,
    j) addresses; ``x`` the plant's state (advanced in place by h · substeps = T per cycle),
    ``clock`` the robot's (seq, t). ``shared`` (int64): [I] next cycle, [WAKE] mailbox,
    [FILLED] reference rows written, [COUNT] log rows written. ``mstat``: the deadline
    monitor's (cycles, late, missed, max).
    """
    I, WAKE_, FILLED, COUNT = 0, 1, 2, 3
    n = tau.shape[0]
    s3 = 3 * n
    out_fn = outputs_at(plant[0], plant[1])
    adv_fn = advance_at(plant[2], plant[3])
    der_fn = derivative_at(plant[4], plant[5])
    blend = blend0
    cap_ref = refdata.shape[0]
    cap_log = logring.shape[0]
    while True:
        i = shared[I]
        if i >= i_end:
            return END
        if shared[WAKE_] != 0:
            return WAKE
        deadline = t0 + i * T
        now = wait_until(deadline, spin)
        lateness = now - deadline
        if lateness > tolerance:
            return OVERRUN
        if i >= shared[FILLED]:
            return UNDERRUN
        m = out_fn(clock[1], x, pparams, pwork)
        q = m.q.copy()
        qd = m.qd.copy()
        k = shared[COUNT]
        status = _cycle_k(
            laws[0],
            laws[1],
            a_buf,
            a_lay,
            laws[2],
            laws[3],
            b_buf,
            b_lay,
            blend,
            blend_rate,
            max_step,
            i * T,
            T,
            clock[1] - robot_t0,
            q,
            qd,
            m.force,
            m.current,
            m.extra,
            1,
            mode,
            refdata,
            i % cap_ref,
            lim,
            mon,
            chain,
            logring,
            k % cap_log,
            clock[0],
            lateness,
            dropped,
            nan_fill,
            tau,
        )
        if status != OK:
            return FAULT
        adv_fn(der_fn, clock[1], x, tau, dist, h, substeps, pparams, pwork, trace)
        clock[0] += 1.0
        clock[1] = clock[0] * period
        end = monotonic()  # type: ignore[call-arg, var-annotated]  # a numba intrinsic
        logring[k % cap_log, 4] = end - now
        shared[COUNT] = k + 1
        record_lateness(mstat, mvalues, mbusy, lateness, end - now, period, late_threshold)
        shared[I] = i + 1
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
RUN_SIGNATURE = _I(
    _IA, _A1, _IA, _A1, _IA, _F, _F, _F,  # laws, a, b, blend
    _IA, _A1, _A1, _A1, _A2, _A2, _A1, _F, _I, _F,  # plant
    _F, _F, _I, _F, _F, _I,  # schedule, mode
    types.float64[:, :, ::1], _IA, _A1, _A1, _A2, _A2, _F, _F, _A1, _A1,  # refs … tau
    _A1, _A1, _A1, _F,  # monitor
)  # fmt: skip
_compiled: list = []


def run_stepped():
    """The compiled multi-cycle run (compiled on first use, then loaded from the disk cache)."""
    if not _compiled:
        _compiled.append(kernel(_run_stepped, signature=RUN_SIGNATURE))
    return _compiled[0]


__all__ = ["REASONS", "RUN_SIGNATURE", "run_stepped"]
