"""Datagram I/O inside compiled code: libc's socket calls and byte fields, without the GIL.

The robot link's exchange (:mod:`~armcontrol.platform.hardware.socket_server_run`, the robot
side; :mod:`~armcontrol.platform.remote_run`, the servo loop's) runs in numba machine code, so
neither side waits for the interpreter lock to send or receive. As in
:mod:`~armcontrol.platform.rtclock`, the C symbols (``recv``, ``send``, ``recvfrom``,
``sendto``, ``ppoll``, ``__errno_location``) are bound by name when the kernel is loaded, so
the kernels stay in numba's disk cache; the socket is the Python socket's file descriptor
(``sock.fileno()``), the buffers are uint8 arrays. :func:`get_f64` / :func:`put_f64` and their
integer kin read and write the little-endian fields of
:mod:`~armcontrol.platform.hardware.protocol` at a byte offset (unaligned). Linux only, like
the clock (``rtclock.AVAILABLE``).
"""

from __future__ import annotations

import socket
import struct
import sys

import numpy as np
from llvmlite import ir
from numba import types
from numba.core import cgutils
from numba.core.extending import intrinsic

#: Whether these calls exist here (Linux, 64-bit: ssize_t and size_t are int64).
AVAILABLE = sys.platform.startswith("linux") and sys.maxsize > 2**32

_I16 = ir.IntType(16)
_I32 = ir.IntType(32)
_I64 = ir.IntType(64)
_I8P = ir.IntType(8).as_pointer()
_TIMESPEC = ir.LiteralStructType([_I64, _I64])
_POLLFD = ir.LiteralStructType([_I32, _I16, _I16])  # struct pollfd {int fd; short ev, rev}

#: recv/send flags and errno values (Linux).
MSG_PEEK = 2
MSG_DONTWAIT = 0x40
EINTR = 4
EAGAIN = 11
#: ``ppoll`` events.
POLLIN = 1


class ArrayCell:
    """An attribute kept in entry ``index`` of the owner's array ``array`` (an attribute
    name): the state a Python object shares with a compiled run, read back as ``kind``."""

    def __init__(self, array: str, index: int, kind=float):
        self.array, self.index, self.kind = array, index, kind

    def __get__(self, obj, owner=None):
        return self if obj is None else self.kind(getattr(obj, self.array)[self.index])

    def __set__(self, obj, value) -> None:
        getattr(obj, self.array)[self.index] = value


def sockaddr_of(address) -> np.ndarray:
    """The ``struct sockaddr_in`` (16 bytes, uint8) of an IPv4 (host, port), as ``recvfrom``
    fills it: family AF_INET (host order), port and address (network order), 8 zero bytes."""
    host, port = address
    raw = struct.pack("=H", socket.AF_INET) + struct.pack("!H", int(port))
    raw += socket.inet_aton(socket.gethostbyname(host)) + bytes(8)
    return np.frombuffer(raw, dtype=np.uint8).copy()


def _data(context, builder, arrty, value):
    return context.make_array(arrty)(context, builder, value).data


@intrinsic
def errno(typingctx):
    """The calling thread's ``errno``."""

    def codegen(context, builder, signature, args):
        fnty = ir.FunctionType(_I32.as_pointer(), [])
        fn = cgutils.get_or_insert_function(builder.module, fnty, "__errno_location")
        return builder.sext(builder.load(builder.call(fn, [])), _I64)

    return types.int64(), codegen


@intrinsic
def recv(typingctx, fd, buf, flags):
    """``recv(fd, buf, len(buf), flags)``: bytes received, or −1 (see :func:`errno`)."""
    sig = types.int64(types.int64, buf, types.int64)

    def codegen(context, builder, signature, args):
        ptr = builder.bitcast(_data(context, builder, signature.args[1], args[1]), _I8P)
        size = context.make_array(signature.args[1])(context, builder, args[1]).nitems
        fnty = ir.FunctionType(_I64, [_I32, _I8P, _I64, _I32])
        fn = cgutils.get_or_insert_function(builder.module, fnty, "recv")
        fd32, fl32 = builder.trunc(args[0], _I32), builder.trunc(args[2], _I32)
        return builder.call(fn, [fd32, ptr, size, fl32])

    return sig, codegen


@intrinsic
def send(typingctx, fd, buf, nbytes):
    """``send(fd, buf, nbytes, MSG_DONTWAIT)``: bytes sent, or −1."""
    sig = types.int64(types.int64, buf, types.int64)

    def codegen(context, builder, signature, args):
        ptr = builder.bitcast(_data(context, builder, signature.args[1], args[1]), _I8P)
        fnty = ir.FunctionType(_I64, [_I32, _I8P, _I64, _I32])
        fn = cgutils.get_or_insert_function(builder.module, fnty, "send")
        fd32 = builder.trunc(args[0], _I32)
        return builder.call(fn, [fd32, ptr, args[2], _I32(MSG_DONTWAIT)])

    return sig, codegen


@intrinsic
def recvfrom(typingctx, fd, buf, flags, addr):
    """``recvfrom(fd, buf, len(buf), flags, addr, &len(addr))``: bytes received or −1; the
    sender's ``struct sockaddr`` in ``addr`` (uint8, 16 bytes for IPv4)."""
    sig = types.int64(types.int64, buf, types.int64, addr)

    def codegen(context, builder, signature, args):
        ptr = builder.bitcast(_data(context, builder, signature.args[1], args[1]), _I8P)
        size = context.make_array(signature.args[1])(context, builder, args[1]).nitems
        aptr = builder.bitcast(_data(context, builder, signature.args[3], args[3]), _I8P)
        asize = context.make_array(signature.args[3])(context, builder, args[3]).nitems
        alen = cgutils.alloca_once(builder, _I32)
        builder.store(builder.trunc(asize, _I32), alen)
        fnty = ir.FunctionType(_I64, [_I32, _I8P, _I64, _I32, _I8P, _I32.as_pointer()])
        fn = cgutils.get_or_insert_function(builder.module, fnty, "recvfrom")
        fd32, fl32 = builder.trunc(args[0], _I32), builder.trunc(args[2], _I32)
        return builder.call(fn, [fd32, ptr, size, fl32, aptr, alen])

    return sig, codegen


@intrinsic
def sendto(typingctx, fd, buf, nbytes, addr):
    """``sendto(fd, buf, nbytes, MSG_DONTWAIT, addr, len(addr))``: bytes sent, or −1."""
    sig = types.int64(types.int64, buf, types.int64, addr)

    def codegen(context, builder, signature, args):
        ptr = builder.bitcast(_data(context, builder, signature.args[1], args[1]), _I8P)
        aptr = builder.bitcast(_data(context, builder, signature.args[3], args[3]), _I8P)
        asize = context.make_array(signature.args[3])(context, builder, args[3]).nitems
        fnty = ir.FunctionType(_I64, [_I32, _I8P, _I64, _I32, _I8P, _I32])
        fn = cgutils.get_or_insert_function(builder.module, fnty, "sendto")
        fd32 = builder.trunc(args[0], _I32)
        alen = builder.trunc(asize, _I32)
        return builder.call(fn, [fd32, ptr, args[2], _I32(MSG_DONTWAIT), aptr, alen])

    return sig, codegen


@intrinsic
def poll_in(typingctx, fd, timeout):
    """``ppoll`` for a datagram on ``fd`` for at most ``timeout`` s (≤ 0: do not wait): 1 if
    one is there, 0 if none came, −1 on an error (EINTR: a signal)."""
    sig = types.int64(types.int64, types.float64)

    def codegen(context, builder, signature, args):
        d = ir.DoubleType()
        t = builder.select(builder.fcmp_ordered(">", args[1], d(0.0)), args[1], d(0.0))
        ts = cgutils.alloca_once(builder, _TIMESPEC)
        sec = builder.fptosi(t, _I64)
        nsec = builder.fptosi(builder.fmul(builder.fsub(t, builder.sitofp(sec, d)), d(1e9)), _I64)
        builder.store(sec, cgutils.gep_inbounds(builder, ts, 0, 0))
        builder.store(nsec, cgutils.gep_inbounds(builder, ts, 0, 1))
        pfd = cgutils.alloca_once(builder, _POLLFD)
        builder.store(builder.trunc(args[0], _I32), cgutils.gep_inbounds(builder, pfd, 0, 0))
        builder.store(_I16(POLLIN), cgutils.gep_inbounds(builder, pfd, 0, 1))
        builder.store(_I16(0), cgutils.gep_inbounds(builder, pfd, 0, 2))
        fnty = ir.FunctionType(_I32, [_POLLFD.as_pointer(), _I64, _TIMESPEC.as_pointer(), _I8P])
        fn = cgutils.get_or_insert_function(builder.module, fnty, "ppoll")
        r = builder.call(fn, [pfd, _I64(1), ts, _I8P(None)])
        return builder.sext(r, _I64)

    return sig, codegen


def _field(llty, nbty):
    @intrinsic
    def get(typingctx, buf, offset):
        sig = nbty(buf, types.int64)

        def codegen(context, builder, signature, args):
            base = builder.bitcast(_data(context, builder, signature.args[0], args[0]), _I8P)
            ptr = builder.bitcast(builder.gep(base, [args[1]]), llty.as_pointer())
            return builder.load(ptr, align=1)

        return sig, codegen

    @intrinsic
    def put(typingctx, buf, offset, value):
        sig = types.void(buf, types.int64, nbty)

        def codegen(context, builder, signature, args):
            base = builder.bitcast(_data(context, builder, signature.args[0], args[0]), _I8P)
            ptr = builder.bitcast(builder.gep(base, [args[1]]), llty.as_pointer())
            builder.store(args[2], ptr, align=1)
            return context.get_dummy_value()

        return sig, codegen

    return get, put


get_u16, put_u16 = _field(_I16, types.uint16)
get_u32, put_u32 = _field(_I32, types.uint32)
get_u64, put_u64 = _field(_I64, types.uint64)
get_f64, put_f64 = _field(ir.DoubleType(), types.float64)

__all__ = [
    "AVAILABLE",
    "ArrayCell",
    "EAGAIN",
    "EINTR",
    "MSG_DONTWAIT",
    "MSG_PEEK",
    "errno",
    "get_f64",
    "get_u16",
    "get_u32",
    "get_u64",
    "poll_in",
    "put_f64",
    "put_u16",
    "put_u32",
    "put_u64",
    "recv",
    "recvfrom",
    "send",
    "sendto",
    "sockaddr_of",
]
