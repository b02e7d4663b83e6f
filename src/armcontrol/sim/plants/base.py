"""The Plant protocol: what the simulator (and the platform's in-process robot) integrates.

A plant is ẋ = f(t, x, u, τ_d) with a state of its own layout and size, driven by u (joint
torques, or motor voltages for the electrically driven arms), and measured through its
outputs: joint positions q and velocities q̇, and where the plant has them a wrist force, motor
currents and further states (``extra``: motor angles and velocities of a flexible joint). Every
plant is three compiled kernels over plain arrays, with fixed numba signatures so the loops take
them as first-class functions (compiled once, cached; see :mod:`armcontrol.control.law` for why)::

    derivative(t, x, u, tau_d, params, work) -> dx
    advance(derivative, t, x, u, dist, h, substeps, params, work, trace)   # x in place
    outputs(t, x, params, work) -> Measured(q, qd, qdd=empty, force, current, extra)

``advance`` integrates ``substeps`` steps of length h with u held (zero-order hold); ``dist``
holds τ_d at the stage times t + j·h/2, j = 0 … 2·substeps (one row of zeros: none); ``trace``
(substeps × state size, or 0 rows) receives the state after every step (``log_substeps``).
:func:`rk4_advance` is the classical RK4 on any ``derivative``; a plant may bring a faster one
of the same arithmetic (the rigid arm's fuses its stages). The Python methods of
:class:`Plant` call the same kernels, so each plant's physics exists once.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numba import types

from ...control.base import Measurement
from ...control.law import MEASURED_TYPE
from ...jit import in_disk_cache, kernel

_F = types.float64
_I = types.int64
_A1 = types.float64[::1]
_A2 = types.float64[:, ::1]
DERIVATIVE_SIGNATURE = _A1(_F, _A1, _A1, _A1, _A1, _A1)
DERIVATIVE_TYPE = types.FunctionType(DERIVATIVE_SIGNATURE)
ADVANCE_SIGNATURE = types.void(DERIVATIVE_TYPE, _F, _A1, _A1, _A2, _F, _I, _A1, _A1, _A2)
ADVANCE_TYPE = types.FunctionType(ADVANCE_SIGNATURE)
OUTPUTS_SIGNATURE = MEASURED_TYPE(_F, _A1, _A1, _A1)
OUTPUTS_TYPE = types.FunctionType(OUTPUTS_SIGNATURE)


@dataclass(frozen=True, eq=False)
class PlantKernels:
    """A plant's compiled form: its three kernels and the arrays they read.

    ``acceleration_offset`` is where q̈ sits in ẋ (the q̇ block of x), for laws that read the
    measured acceleration; ``input_size`` the length of u.
    """

    derivative: Any  # numba dispatchers (numba ships no type stubs)
    advance: Any
    outputs: Any
    params: np.ndarray
    work_size: int
    acceleration_offset: int
    input_size: int

    def work(self) -> np.ndarray:
        return np.zeros(self.work_size)

    def compiled_here(self) -> bool:
        """Whether this process has the three kernels compiled or loaded already."""
        return all(k.overloads for k in (self.derivative, self.advance, self.outputs))

    def in_disk_cache(self) -> bool:
        """Whether the disk cache holds the three kernels (compiling them only loads them)."""
        return all(
            in_disk_cache(k, sig)
            for k, sig in (
                (self.derivative, DERIVATIVE_SIGNATURE),
                (self.advance, ADVANCE_SIGNATURE),
                (self.outputs, OUTPUTS_SIGNATURE),
            )
        )

    def compile(self) -> None:
        """Compile (or load from the cache) the three kernels for their signatures, and
        nothing else: further compilation is switched off.

        Called from Python with ``derivative`` as an argument, ``advance`` would otherwise
        compile a specialisation for that dispatcher's own type in every process (seconds),
        which numba's disk cache cannot keep (its index then holds a key whose dispatcher is
        gone; numba 0.68 fails saving it once such keys pile up).
        """
        for k, sig in (
            (self.derivative, DERIVATIVE_SIGNATURE),
            (self.advance, ADVANCE_SIGNATURE),
            (self.outputs, OUTPUTS_SIGNATURE),
        ):
            if tuple(sig.args) not in k.overloads:
                k.compile(sig)
            k.disable_compile()

    def derivative_function(self):
        """``derivative`` as a numba first-class function value (its compiled address), what
        Python passes to ``advance``: converting the dispatcher itself costs ~0.1 ms a call."""
        value = self.__dict__.get("_derivative_function")
        if value is None:
            self.compile()
            value = _FunctionAddress(self.derivative, DERIVATIVE_SIGNATURE)
            object.__setattr__(self, "_derivative_function", value)
        return value

    def step(self, t, x, u, dist, h, substeps, work, trace) -> None:
        """``advance`` called from Python (x in place), with the cheap derivative value."""
        self.advance(self.derivative_function(), t, x, u, dist, h, substeps, self.params,
                     work, trace)  # fmt: skip


class _FunctionAddress(types.WrapperAddressProtocol):
    """A compiled kernel's address and signature (numba's wrapper-address protocol)."""

    def __init__(self, dispatcher, signature):
        from numba.experimental.function_type import _get_wrapper_address

        self._address = _get_wrapper_address(dispatcher, signature)
        self._signature = signature
        self._keep = dispatcher  # the address lives as long as the dispatcher

    def __wrapper_address__(self) -> int:
        return self._address

    def signature(self):
        return self._signature


@kernel
def rk4_advance(derivative, t, x, u, dist, h, substeps, params, work, trace):
    """x ← x after ``substeps`` classical RK4 steps of ẋ = derivative(t, x, u, τ_d) (in place).

    k1 = f(t, x), k2 = f(t + h/2, x + h/2 k1), k3 = f(t + h/2, x + h/2 k2), k4 = f(t + h, x + h k3),
    x += h/6 (k1 + 2k2 + 2k3 + k4) (app. B, TRESP); τ_d from ``dist`` at the stage times.
    ``work`` holds 5 state vectors, then the derivative's own scratch.
    """
    m = x.shape[0]
    k1 = work[0:m]
    k2 = work[m : 2 * m]
    k3 = work[2 * m : 3 * m]
    xs = work[3 * m : 4 * m]
    rest = work[5 * m :]
    varying = dist.shape[0] > 1
    for s in range(substeps):
        ts = t + s * h
        d0 = dist[2 * s] if varying else dist[0]
        d1 = dist[2 * s + 1] if varying else dist[0]
        d2 = dist[2 * s + 2] if varying else dist[0]
        f = derivative(ts, x, u, d0, params, rest)
        for i in range(m):
            k1[i] = f[i]
            xs[i] = x[i] + 0.5 * h * f[i]
        f = derivative(ts + 0.5 * h, xs, u, d1, params, rest)
        for i in range(m):
            k2[i] = f[i]
            xs[i] = x[i] + 0.5 * h * f[i]
        f = derivative(ts + 0.5 * h, xs, u, d1, params, rest)
        for i in range(m):
            k3[i] = f[i]
            xs[i] = x[i] + h * f[i]
        f = derivative(ts + h, xs, u, d2, params, rest)
        for i in range(m):
            x[i] += (h / 6.0) * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + f[i])
        if trace.shape[0] > 0:
            for i in range(m):
                trace[s, i] = x[i]


def stage_disturbance(disturbance, t: float, h: float, substeps: int, n: int) -> np.ndarray:
    """τ_d at the stage times t + j·h/2, j = 0 … 2·substeps, shape (2·substeps + 1, n); one row
    of zeros without a disturbance. Both loops sample the disturbance through this function."""
    if disturbance is None:
        return np.zeros((1, n))
    times = t + 0.5 * h * np.arange(2 * substeps + 1)
    d = np.asarray(disturbance(times), dtype=float)
    if d.shape != (times.size, n):
        raise ValueError(f"disturbance(t) must return shape (len(t), {n}), got {d.shape}")
    return np.ascontiguousarray(d)


class Plant:
    """Base class of the plants: the Python side of the protocol, on the plant's kernels.

    Subclasses set ``n`` (joints), implement :meth:`state_size`, :meth:`state_names`,
    :meth:`initial_state` and :meth:`kernels`, and may carry ``disturbance`` (a callable t ↦ τ_d
    of shape (len(t), n), the book's sign M q̈ + N + τ_d = u).
    """

    n: int
    disturbance: Callable | None = None
    #: What u is: "torque" (N m or N) or "voltage" (V).
    input_name: str = "torque"

    def state_size(self) -> int:
        raise NotImplementedError

    def state_names(self) -> list[str]:
        raise NotImplementedError

    def output_names(self) -> list[str]:
        """Labels of the ``extra`` outputs (empty for a plant that measures only q, q̇)."""
        return []

    def initial_state(self, q0, qd0=None) -> np.ndarray:
        raise NotImplementedError

    def kernels(self) -> PlantKernels:
        """The compiled form of the plant's physics."""
        raise NotImplementedError

    def _kernels(self) -> PlantKernels:
        cache = self.__dict__.get("_kernel_cache")
        if cache is None:
            cache = (self.kernels(),)
            object.__setattr__(self, "_kernel_cache", cache)
        return cache[0]

    @property
    def compiled(self) -> bool:
        """Whether the whole plant is its kernels (False when a part is a Python function: the
        loops then integrate :meth:`derivative` in Python)."""
        return True

    def _check_state(self, x) -> np.ndarray:
        x = np.ascontiguousarray(x, dtype=float)
        if x.shape != (self.state_size(),):
            raise ValueError(
                f"x must have {self.state_size()} entries ({', '.join(self.state_names())}), "
                f"got shape {x.shape}"
            )
        return x

    def measure(self, x) -> Measurement:
        """The plant's outputs at state x (exact; sensor models act on them)."""
        k = self._kernels()
        m = k.outputs(0.0, self._check_state(x), k.params, k.work())
        opt = lambda a: np.array(a) if a.size else None
        return Measurement(
            q=np.array(m.q), qd=np.array(m.qd), force=opt(m.force), current=opt(m.current),
            extra=opt(m.extra),
        )  # fmt: skip

    def joint_state(self, x) -> tuple[np.ndarray, np.ndarray]:
        """(q, q̇) at state x."""
        m = self.measure(x)
        return m.q, m.qd

    def derivative(self, t: float, x, u) -> np.ndarray:
        """ẋ at (t, x) under the input u (the disturbance sampled at t)."""
        k = self._kernels()
        d = stage_disturbance(self.disturbance, float(t), 0.0, 0, self.n)[0]
        u = np.ascontiguousarray(u, dtype=float)
        return np.array(k.derivative(float(t), self._check_state(x), u, d, k.params, k.work()))

    def joint_acceleration(self, dx) -> np.ndarray:
        """q̈ within a state derivative ẋ."""
        o = self._kernels().acceleration_offset
        return np.asarray(dx)[o : o + self.n]

    def advance(self, t: float, x, u, dt: float, substeps: int, trace=None) -> np.ndarray:
        """x(t + dt) by ``substeps`` RK4 steps with u held (zero-order hold)."""
        if not self.compiled:
            if trace is not None:
                raise ValueError("log_substeps needs a compiled plant")
            return rk4_python(self.derivative, t, self._check_state(x), u, dt, substeps)
        k = self._kernels()
        h = dt / substeps
        out = np.array(self._check_state(x))
        dist = stage_disturbance(self.disturbance, float(t), h, substeps, self.n)
        tr = np.zeros((0, out.size)) if trace is None else trace
        u = np.ascontiguousarray(u, dtype=float)
        k.step(float(t), out, u, dist, h, int(substeps), k.work(), tr)
        return out


def rk4_python(f, t: float, x: np.ndarray, u, dt: float, substeps: int) -> np.ndarray:
    """Classical 4th-order Runge–Kutta (app. B, TRESP) with u held over the step, for a plant
    or a right-hand side written in Python."""
    h = dt / substeps
    for i in range(substeps):
        s = t + i * h
        k1 = f(s, x, u)
        k2 = f(s + 0.5 * h, x + 0.5 * h * k1, u)
        k3 = f(s + 0.5 * h, x + 0.5 * h * k2, u)
        k4 = f(s + h, x + h * k3, u)
        x = x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    return x


class PythonPlant(Plant):
    """A plant written in Python with the minimal protocol (``state_size``, ``initial_state``,
    ``joint_state`` → (q, q̇), ``derivative(t, x, u)``), adapted to :class:`Plant`; the loops
    integrate it in Python (q̈ is taken as ẋ[n : 2n])."""

    def __init__(self, inner):
        self.inner = inner
        self.disturbance = getattr(inner, "disturbance", None)
        self.input_name = getattr(inner, "input_name", "torque")
        q, _ = inner.joint_state(np.zeros(inner.state_size()))
        self.n = int(np.shape(q)[0])

    def state_size(self) -> int:
        return int(self.inner.state_size())

    def state_names(self) -> list[str]:
        names = getattr(self.inner, "state_names", None)
        return list(names()) if callable(names) else [f"x{i + 1}" for i in range(self.state_size())]

    def initial_state(self, q0, qd0=None) -> np.ndarray:
        return self.inner.initial_state(q0, qd0)

    @property
    def compiled(self) -> bool:
        return False

    def measure(self, x) -> Measurement:
        q, qd = self.inner.joint_state(np.asarray(x, dtype=float))
        return Measurement(q=np.array(q, dtype=float), qd=np.array(qd, dtype=float))

    def derivative(self, t: float, x, u) -> np.ndarray:
        return np.asarray(self.inner.derivative(t, x, u), dtype=float)

    def joint_acceleration(self, dx) -> np.ndarray:
        return np.asarray(dx)[self.n : 2 * self.n]


def as_plant(plant) -> Plant:
    """``plant`` itself if it is a :class:`Plant`, else its :class:`PythonPlant` adapter."""
    return plant if isinstance(plant, Plant) else PythonPlant(plant)
