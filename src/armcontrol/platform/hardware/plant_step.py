"""A plant's kernels called by address: one period of a SimulatedRobot without numba's
dispatch of a function argument.

Called from Python, ``advance(derivative, …)`` costs ~40 µs a call on the PUMA 560 before any
arithmetic (numba types the first-class function argument on every call), against ~2.5 µs per
RK4 substep of work. Here the three kernels travel as their machine-code addresses (int64:
cfunc wrapper and numba entry each, :func:`plant_addresses`) and :func:`advance_plant` — one
compiled function of plain arrays, compiled once and cached — rebuilds the function values
inside machine code. The compiled servo run (:mod:`~armcontrol.platform.stepped_run`) uses the
same intrinsics.
"""

from __future__ import annotations

import numpy as np
from numba import types
from numba.core import cgutils
from numba.core.extending import intrinsic

from ...jit import kernel
from ...sim.plants.base import (
    ADVANCE_SIGNATURE,
    ADVANCE_TYPE,
    DERIVATIVE_SIGNATURE,
    DERIVATIVE_TYPE,
    OUTPUTS_SIGNATURE,
    OUTPUTS_TYPE,
)


def _function_at(fn_type):
    """An intrinsic: the compiled function of type ``fn_type`` whose cfunc wrapper and numba
    entry point are at two addresses (numba's FunctionModel: c_addr, py_addr, jit_addr)."""

    @intrinsic
    def at(typingctx, c_addr, jit_addr):
        def codegen(context, builder, signature, args):
            fn = cgutils.create_struct_proxy(fn_type)(context, builder)
            voidptr = context.get_value_type(types.voidptr)
            fn.c_addr = builder.inttoptr(args[0], voidptr)
            fn.jit_addr = builder.inttoptr(args[1], voidptr)
            fn.py_addr = cgutils.get_null_value(voidptr)
            return fn._getvalue()

        return fn_type(types.int64, types.int64), codegen

    return at


outputs_at = _function_at(OUTPUTS_TYPE)
advance_at = _function_at(ADVANCE_TYPE)
derivative_at = _function_at(DERIVATIVE_TYPE)


def plant_addresses(kernels) -> np.ndarray | None:
    """(outputs, advance, derivative) × (cfunc wrapper, numba entry) addresses of a
    :class:`~armcontrol.sim.plants.base.PlantKernels` (compiled), as int64 (6,); None if one
    has no compiled code. The caller keeps ``kernels`` alive while they are used."""
    from numba.experimental.function_type import _get_jit_address, _get_wrapper_address

    addr = []
    for disp, sig in (
        (kernels.outputs, OUTPUTS_SIGNATURE),
        (kernels.advance, ADVANCE_SIGNATURE),
        (kernels.derivative, DERIVATIVE_SIGNATURE),
    ):
        c, j = _get_wrapper_address(disp, sig), _get_jit_address(disp, sig)
        if c <= 0 or j <= 0:
            return None
        addr += [int(c), int(j)]
    return np.array(addr, dtype=np.int64)


@kernel
def advance_plant(plant, t, x, u, dist, h, substeps, params, work, trace):
    """x ← x after ``substeps`` steps of h under u (the plant's own ``advance``), in place."""
    adv = advance_at(plant[2], plant[3])
    der = derivative_at(plant[4], plant[5])
    adv(der, t, x, u, dist, h, substeps, params, work, trace)
    return 0


@kernel
def read_joints(plant, t, x, params, work, qqd):
    """q, q̇ of the plant's outputs into ``qqd`` (2n): one call, nothing boxed."""
    m = outputs_at(plant[0], plant[1])(t, x, params, work)
    n = m.q.shape[0]
    for i in range(n):
        qqd[i] = m.q[i]
        qqd[n + i] = m.qd[i]
    return 0


__all__ = ["advance_plant", "plant_addresses", "read_joints"]
