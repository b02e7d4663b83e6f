"""What the loops share: the run's settings, its log, and the inputs sampled ahead in Python.

The reference (q_d and its derivatives), the sensor noise and the disturbance are Python
callables or a seeded random stream; every loop samples them here, a chunk of samples at a
time, so the compiled loop and the Python loop see the same numbers. The log is a set of
preallocated arrays that the loops fill row by row; a run that stops early keeps every row it
filled. Its ``controller_state`` is as wide as the law's logged entries (``logged_state`` of
:class:`~armcontrol.control.law.Law`, all of z unless the law declares fewer): a law whose
state is a long delay line logs what it applies, not the line (:func:`state_logging`).
"""

from __future__ import annotations

from collections import namedtuple
from typing import Any

import numpy as np
from numba import types

from ..trajectory.sinusoid import Sinusoid
from .plants.base import stage_disturbance
from .result import Result

_F, _I = types.float64, types.int64
_A1, _A2, _A3 = types.float64[::1], types.float64[:, ::1], types.float64[:, :, ::1]

#: A law's state output: "none" (static), "rate" (ż), "next" (z at the next sample); code
#: IN_PLACE: a "next" law that advances z itself (``Law.in_place``, :func:`update_code`).
UPDATE_CODES = {"none": 0, "rate": 1, "next": 2}
IN_PLACE = 3


def update_code(law) -> int:
    """The loops' code of ``law``'s state update (:data:`UPDATE_CODES`, or :data:`IN_PLACE`)."""
    return IN_PLACE if law.in_place else UPDATE_CODES[law.update]


def state_logging(controller) -> tuple[int, bool]:
    """(L, in place) of a controller: its law's ``logged_state`` and ``in_place``, or (its
    whole state, False) for a controller written in Python."""
    get = getattr(controller, "built_law", None)
    law = get() if callable(get) else None
    if law is None:
        return int(controller.state_size()), False
    return int(law.logged_state), bool(law.in_place)


#: Settings of one digital run (``last`` = N, the index of the final sample).
LoopSettings = namedtuple(
    "LoopSettings",
    ("period", "h", "substeps", "last", "bound", "update", "needs_acceleration", "acc_offset"),
)
LOOP_SETTINGS_TYPE = types.NamedTuple((_F, _F, _I, _I, _F, _I, _I, _I), LoopSettings)

#: The arrays of a run, one row per sample (``trace``: one row per integration step).
Log = namedtuple(
    "Log",
    (
        "t", "state", "q", "qd", "q_measured", "qd_measured", "q_ref", "qd_ref", "qdd_ref",
        "torque", "torque_commanded", "controller_state", "trace",
    ),
)  # fmt: skip
LOG_TYPE = types.NamedTuple((_A1,) + (_A2,) * 12, Log)

#: Inputs sampled ahead for a chunk of samples: reference rows (samples, 3 + order, n),
#: noise draws (samples or 1, n), τ_d at the stage times (samples or 1, stages or 1, n).
Inputs = namedtuple("Inputs", ("reference", "position_noise", "velocity_noise", "disturbance"))
INPUTS_TYPE = types.NamedTuple((_A3, _A2, _A2, _A3), Inputs)

#: A law's or a plant's arrays: parameters and scratch.
Data = namedtuple("Data", ("params", "work"))
DATA_TYPE = types.NamedUniTuple(_A1, 2, Data)


def new_log(rows: int, n: int, m: int, p: int, trace_rows: int = 0) -> Log:
    """A log of ``rows`` samples (NaN until written), n joints, plant state m, p logged law
    state entries."""

    def z(*shape):
        return np.full(shape, np.nan)

    return Log(
        z(rows), z(rows, m), z(rows, n), z(rows, n), z(rows, n), z(rows, n), z(rows, n),
        z(rows, n), z(rows, n), z(rows, n), z(rows, n), z(rows, p), z(trace_rows, m),
    )  # fmt: skip


def log_result(log: Log, count: int, state_names, info: dict, plant=None) -> Result:
    """The first ``count`` rows of a log as a :class:`Result`."""
    arrays: dict[str, Any] = {n: getattr(log, n)[:count] for n in Log._fields if n != "trace"}
    extra: dict[str, Any] = {}
    if log.trace.shape[0]:
        substeps = int(info["substeps"])
        rows = max(0, (count - 1) * substeps)
        T = float(info["period"])
        steps = np.arange(1, rows + 1)
        t_steps = T * (steps // substeps) + (steps % substeps) * (T / substeps)
        extra = dict(
            t_substeps=np.concatenate([[0.0], t_steps]),
            state_substeps=np.vstack([arrays["state"][:1], log.trace[:rows]]),
        )
    names: dict[str, Any] = {}
    if plant is not None:
        names = dict(plant_state_names=list(plant.state_names()))
    return Result(**arrays, **extra, **names, state_names=list(state_names), info=info)


def sample_reference(reference, times: np.ndarray, n: int, order: int) -> np.ndarray:
    """(len(times), 3 + order, n): q_d, q̇_d, q̈_d (and higher) at ``times``; vectorised for a
    :class:`~armcontrol.trajectory.Sinusoid`, one call per time otherwise."""
    rows = 3 + order
    if type(reference) is Sinusoid:
        tt = np.asarray(times, dtype=float)[:, None]
        out = np.stack([reference.derivative(tt, j) for j in range(rows)], axis=1)
    else:
        out = np.empty((times.size, rows, n))
        for r, t in enumerate(times):
            ref = reference(float(t), order) if order else reference(float(t))
            parts = (ref.q, ref.qd, ref.qdd, *tuple(ref.higher)[:order])
            if len(parts) != rows:
                raise ValueError(
                    f"the reference gives {len(parts) - 3} derivatives beyond q̈_d, the "
                    f"controller needs {order}"
                )
            for j, a in enumerate(parts):
                a = np.asarray(a, dtype=float)
                if a.shape != (n,):
                    name = ("q", "qd", "qdd")[j] if j < 3 else f"derivative {j}"
                    raise ValueError(f"the reference's {name} must have {n} entries, got {a.shape}")
                out[r, j] = a
    if out.shape != (times.size, rows, n):
        raise ValueError(f"the reference must have {n} joints, got shape {out.shape[1:]}")
    return np.ascontiguousarray(out, dtype=float)


def sample_disturbance(plant, times: np.ndarray, h: float, substeps: int) -> np.ndarray:
    """τ_d at every sample's stage times t_k + j·h/2 (as the plant's ``advance`` reads it),
    shape (len(times), 2·substeps + 1, n); (1, 1, n) zeros without a disturbance."""
    n = plant.n
    if getattr(plant, "disturbance", None) is None or times.size == 0:
        return np.zeros((1, 1, n))
    out = np.empty((times.size, 2 * substeps + 1, n))
    for r, t in enumerate(times):
        out[r] = stage_disturbance(plant.disturbance, float(t), h, substeps, n)
    return out


def diverged(x: np.ndarray, bound: float) -> str | None:
    """Why a state counts as diverged (NaN/Inf, or beyond the bound), else None."""
    if x.size == 0:
        return None
    if not np.all(np.isfinite(x)):
        return "the state became NaN or infinite"
    big = float(np.max(np.abs(x)))
    if big > bound:
        return f"|state| reached {big:.3g}, beyond state_bound = {bound:g}"
    return None


class SimulationError(RuntimeError):
    """A run that could not go on; ``result`` holds every sample computed before it stopped."""

    def __init__(self, message: str, result: Result):
        super().__init__(message)
        self.result = result
