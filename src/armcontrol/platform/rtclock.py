"""The servo clock inside compiled code: CLOCK_MONOTONIC read and slept on without the GIL.

``time.perf_counter`` is CLOCK_MONOTONIC on Linux, so a deadline computed in Python is a
deadline here. :func:`monotonic` calls ``clock_gettime(CLOCK_MONOTONIC)`` (the vDSO: ~30 ns)
and :func:`sleep_until` ``clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME)`` straight from
machine code: the C symbols are bound by name when the kernel is loaded, so the kernels stay in
numba's disk cache (a ctypes function pointer would not). :func:`wait_until` is the servo
loop's wait: sleep to ``spin`` seconds before the deadline, then spin on the clock to it (a
sleep alone wakes 50–100 µs late: timer slack, scheduling). Linux only (``AVAILABLE``).
"""

from __future__ import annotations

import sys

from llvmlite import ir
from numba import types
from numba.core import cgutils
from numba.core.extending import intrinsic

from ..jit import kernel

#: Whether the clock calls exist here (Linux x86-64/aarch64: 64-bit time_t and long).
AVAILABLE = sys.platform.startswith("linux") and sys.maxsize > 2**32

_CLOCK_MONOTONIC = 1
_TIMER_ABSTIME = 1
_I32 = ir.IntType(32)
_I64 = ir.IntType(64)
_D = ir.DoubleType()
_TIMESPEC = ir.LiteralStructType([_I64, _I64])  # struct timespec {time_t tv_sec; long tv_nsec}


@intrinsic
def monotonic(typingctx):
    """CLOCK_MONOTONIC [s], as ``time.perf_counter()``."""

    def codegen(context, builder, signature, args):
        ts = cgutils.alloca_once(builder, _TIMESPEC)
        fnty = ir.FunctionType(_I32, [_I32, _TIMESPEC.as_pointer()])
        fn = cgutils.get_or_insert_function(builder.module, fnty, "clock_gettime")
        builder.call(fn, [_I32(_CLOCK_MONOTONIC), ts])
        sec = builder.load(cgutils.gep_inbounds(builder, ts, 0, 0))
        nsec = builder.load(cgutils.gep_inbounds(builder, ts, 0, 1))
        return builder.fadd(
            builder.sitofp(sec, _D), builder.fmul(builder.sitofp(nsec, _D), _D(1e-9))
        )

    return types.float64(), codegen


@intrinsic
def sleep_until(typingctx, t):
    """Sleep until CLOCK_MONOTONIC reaches ``t`` [s]; returns clock_nanosleep's code (0, or
    EINTR when a signal woke the thread early)."""

    def codegen(context, builder, signature, args):
        ts = cgutils.alloca_once(builder, _TIMESPEC)
        sec = builder.fptosi(args[0], _I64)
        frac = builder.fsub(args[0], builder.sitofp(sec, _D))
        nsec = builder.fptosi(builder.fmul(frac, _D(1e9)), _I64)
        builder.store(sec, cgutils.gep_inbounds(builder, ts, 0, 0))
        builder.store(nsec, cgutils.gep_inbounds(builder, ts, 0, 1))
        ptr = _TIMESPEC.as_pointer()
        fnty = ir.FunctionType(_I32, [_I32, _I32, ptr, ptr])
        fn = cgutils.get_or_insert_function(builder.module, fnty, "clock_nanosleep")
        return builder.call(fn, [_I32(_CLOCK_MONOTONIC), _I32(_TIMER_ABSTIME), ts, ptr(None)])

    return types.int32(types.float64), codegen


@kernel(inline="always")
def wait_until(deadline, spin):
    """Sleep to ``deadline − spin``, spin to ``deadline``; returns the clock at the return."""
    now = monotonic()  # type: ignore[call-arg, var-annotated]  # a numba intrinsic
    if deadline - spin > now:
        sleep_until(deadline - spin)
        now = monotonic()
    while now < deadline:
        now = monotonic()
    return now


@kernel
def now():
    """:func:`monotonic` from Python (tests: the same clock as ``time.perf_counter``)."""
    return monotonic()  # type: ignore[call-arg]  # a numba intrinsic


@kernel
def wait(deadline, spin):
    """:func:`wait_until` from Python (tests)."""
    return wait_until(deadline, spin)


__all__ = ["AVAILABLE", "monotonic", "now", "sleep_until", "wait", "wait_until"]
