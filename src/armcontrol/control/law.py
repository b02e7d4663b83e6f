"""The law contract: every control law is one compiled kernel (DESIGN.md, "One law, one place").

A law kernel is a numba function with this signature, over plain arrays::

    law(t, period, measured, reference, state, params, work) -> (torque, state_out)

============  ==========================  =====================================================
argument      type                        holds
============  ==========================  =====================================================
t             float                       time [s]
period        float                       the sample period T of a digital run; 0 in
                                          continuous time
measured      :data:`Measured`            the sensors: q, q̇, q̈ (NaN where not measured),
                                          force, current, extra (empty where absent)
reference     2-D array (3 + order, n)    rows q_d, q̇_d, q̈_d, then q⃛_d, … (``order`` extra)
state         1-D array (p,)              the controller's internal state z
params        1-D array                   the law's parameters, flattened by :func:`pack`
work          1-D array (``work_size``)   scratch the kernel may use (outputs included)
============  ==========================  =====================================================

It returns ``torque`` (n,), the joint torque (or motor voltage) now, and ``state_out`` (p,):
ż for a law with ``update="rate"`` (a digital run advances z ← z + T ż, a continuous run
integrates it), z at the next sample for ``update="next"`` (delay lines, anti-windup, digital
filters), and the (empty) state itself for a static law. A ``"next"`` law declared
``continuous=True`` has a continuous-time form too: called with ``period = 0`` it returns ż
(e.g. an adaptation law whose digital update is a forward-Euler step followed by a reset into a
box, or a covariance reset: the reset has no continuous counterpart). Both outputs may be views
into ``work``: the caller copies them before the next call.

**A large state: logged entries and the update in place.** A law declares how many leading
entries of z the loops log, ``logged_state`` = L (all p by default): ``result.controller_state``
is (samples × L) and the controller's ``state_names()`` name those L entries. A ``"next"`` law
whose state is large but changes in few entries a sample (a delay line held as a ring buffer
with its write position, :mod:`~armcontrol.control.reduced_computation.repetitive`) declares
``in_place=True``: its kernel advances ``state`` itself to z_{k+1} and returns that very array
as ``state_out``, so a sample costs the law's own O(changed) work instead of an O(p) copy, check
and log row. The loops then log z_k's L entries before the call, check against the state bound
only the L logged entries of z_{k+1} (an in-place law keeps in them every value it stores that
sample, so nothing unchecked enters the state), and copy nothing. Python callers
(:meth:`Law.evaluate`, hence ``Controller.torque`` and ``discrete_update``) hand the kernel a
copy, so for them the law stays a function of its arguments. An in-place law is digital only
(``continuous=False``) and does not read q̈ (``needs_acceleration=False``: the loops' second
call would see z_{k+1}). On the servo platform, a sample that faults has already advanced an
in-place law's state; the faulted law is not run again (the loop holds or stops the arm).

Why this form (measured with numba 0.68, see ``benchmarks/README.md``): the simulator's
compiled loop and the platform's servo loop take a law as a numba *first-class function*
(``numba.types.FunctionType`` of :data:`LAW_SIGNATURE`). The loop is then compiled once, cached
on disk and shared by every law, a new law (the library's or a user's) costs only its own
compilation, and an indirect call costs ~0.1 µs a sample. Passing the kernel as a plain
dispatcher instead specialises the loop per law and defeats numba's cache (a Dispatcher type is
keyed on object identity: a fresh multi-second compilation in every process). The fixed
signature is why parameters travel as one flat array: :func:`pack` builds it, and the kernel
reads it back with :func:`take_vector`, :func:`take_matrix`, :func:`take_array3`.

A law's Python methods (``Controller.torque``, ``state_rate``, ``discrete_update``) call the
same kernel through :meth:`Law.evaluate`, so every law exists once.
"""

from __future__ import annotations

from collections import namedtuple
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numba import types
from numba.core.errors import NumbaError
from numpy.typing import ArrayLike

from ..jit import kernel

#: What a law kernel sees of the sensors (each a 1-D float array; empty where absent).
Measured = namedtuple("Measured", ("q", "qd", "qdd", "force", "current", "extra"))

_F = types.float64
_A1 = types.float64[::1]
_A2 = types.float64[:, ::1]
MEASURED_TYPE = types.NamedUniTuple(_A1, 6, Measured)
#: numba signature of every law kernel.
LAW_SIGNATURE = types.UniTuple(_A1, 2)(_F, _F, MEASURED_TYPE, _A2, _A1, _A1, _A1)
#: The numba type of a law kernel as a first-class function (what the loops take).
LAW_TYPE = types.FunctionType(LAW_SIGNATURE)
UPDATES = ("none", "rate", "next")
_EMPTY = np.zeros(0)


class LawError(ValueError):
    """A law kernel that does not fit the contract (signature, returned shapes)."""


def pack(*arrays) -> np.ndarray:
    """The flat parameter array of a law: each argument (scalar or array) raveled, in order."""
    parts = [np.ascontiguousarray(a, dtype=float).ravel() for a in arrays]
    out = np.concatenate(parts) if parts else np.zeros(0)
    return np.ascontiguousarray(out, dtype=float)


@kernel(inline="always")
def take_vector(a, offset, size):
    """(a[offset : offset + size], offset + size): a vector read from a flat array."""
    return a[offset : offset + size], offset + size


@kernel(inline="always")
def take_matrix(a, offset, rows, cols):
    """(rows × cols view of a[offset:], next offset): a matrix stored row-major by :func:`pack`."""
    end = offset + rows * cols
    return a[offset:end].reshape((rows, cols)), end


@kernel(inline="always")
def take_array3(a, offset, d0, d1, d2):
    """(d0 × d1 × d2 view of a[offset:], next offset)."""
    end = offset + d0 * d1 * d2
    return a[offset:end].reshape((d0, d1, d2)), end


def measured(q, qd, qdd=None, force=None, current=None, extra=None) -> Measured:
    """A :data:`Measured` of contiguous float arrays (q̈ NaN, others empty when not given)."""
    n = np.shape(q)[0]

    def arr(v, fill=None):
        if v is None:
            return np.full(n, np.nan) if fill is not None else _EMPTY.copy()
        return np.array(v, dtype=float).reshape(-1)

    return Measured(arr(q), arr(qd), arr(qdd, np.nan), arr(force), arr(current), arr(extra))


def reference_rows(reference, order: int = 0) -> np.ndarray:
    """The (3 + order, n) reference array of a :class:`~armcontrol.trajectory.Reference`."""
    rows = [reference.q, reference.qd, reference.qdd, *tuple(reference.higher)[:order]]
    if len(rows) != 3 + order:
        raise ValueError(
            f"the law needs {order} reference derivatives beyond q̈_d, the reference has "
            f"{len(rows) - 3}"
        )
    return np.ascontiguousarray(np.vstack(rows), dtype=float)


@dataclass(frozen=True, eq=False)
class Law:
    """One compiled control law: its kernel and the data it runs on.

    Parameters
    ----------
    kernel : numba dispatcher
        A function with the signature of the module docstring.
    params : array
        The flat parameter array (:func:`pack`).
    state_size : int
        p, the length of the internal state.
    update : {"none", "rate", "next"}
        What the kernel's second output is (see the module docstring).
    work_size : int
        Length of the scratch array the kernel is given.
    needs_acceleration : bool
        The state update reads ``measured.qdd`` (the plant's q̈ under the torque just applied);
        the loops call the kernel a second time, with q̈, for the state output only.
    continuous : bool, optional
        Whether the law runs in continuous time (default: unless ``update="next"``); a
        ``"next"`` law with ``continuous=True`` returns ż when called with ``period = 0``.
    reference_order : int
        Reference derivatives beyond q̈_d the kernel reads.
    name : str
        For messages.
    logged_state : int, optional
        L, the leading state entries the loops log (default: all ``state_size``).
    in_place : bool
        The kernel advances ``state`` in place and returns it (module docstring); needs
        ``update="next"``, no continuous form and no q̈.
    """

    kernel: Any  # a numba dispatcher (numba ships no type stubs)
    params: np.ndarray
    state_size: int = 0
    update: str = "none"
    work_size: int = 0
    needs_acceleration: bool = False
    reference_order: int = 0
    name: str = ""
    continuous: bool | None = None
    logged_state: int | None = None
    in_place: bool = False
    _checked: dict = field(default_factory=dict, repr=False, compare=False)

    def __post_init__(self):
        params = np.array(self.params, dtype=float).ravel()  # a private, writable copy
        object.__setattr__(self, "params", params)
        if self.update not in UPDATES:
            raise LawError(
                f"law {self.label}: update must be one of {UPDATES}, got {self.update!r}"
            )
        for name in ("state_size", "work_size", "reference_order"):
            v = getattr(self, name)
            if int(v) != v or v < 0:
                raise LawError(f"law {self.label}: {name} must be a whole number >= 0, got {v!r}")
        if self.update == "none" and self.state_size:
            raise LawError(
                f"law {self.label}: a law with a state of {self.state_size} entries needs "
                'update="rate" or "next"'
            )
        if self.continuous is None:
            object.__setattr__(self, "continuous", self.update != "next" and not self.in_place)
        logged = self.state_size if self.logged_state is None else self.logged_state
        if isinstance(logged, bool) or int(logged) != logged or not 0 <= logged <= self.state_size:
            raise LawError(
                f"law {self.label}: logged_state must be a whole number in [0, state_size = "
                f"{self.state_size}], got {self.logged_state!r}"
            )
        object.__setattr__(self, "logged_state", int(logged))
        if self.in_place and (self.update != "next" or self.continuous or self.needs_acceleration):
            raise LawError(
                f'law {self.label}: in_place=True needs update="next", continuous=False and '
                f"needs_acceleration=False, got update={self.update!r}, continuous="
                f"{self.continuous!r}, needs_acceleration={self.needs_acceleration!r}"
            )
        if not hasattr(self.kernel, "compile"):
            raise LawError(
                f"law {self.label}: kernel must be a numba function (decorate it with "
                f"@numba.njit), got {type(self.kernel).__name__}"
            )

    @property
    def label(self) -> str:
        return self.name or getattr(self.kernel, "__name__", "?")

    def compile(self):
        """Compile the kernel for :data:`LAW_SIGNATURE`, or raise :class:`LawError` saying why."""
        if "compiled" in self._checked:
            return
        try:
            self.kernel.compile(LAW_SIGNATURE)
        except (NumbaError, TypeError) as exc:
            first = str(exc).strip().splitlines()
            raise LawError(
                f"law {self.label} does not fit the law signature "
                "law(t, period, measured, reference, state, params, work) -> (torque, "
                f"state_out) (armcontrol.control.law): {first[0] if first else exc}"
            ) from None
        self._checked["compiled"] = True

    def work(self) -> np.ndarray:
        return np.zeros(self.work_size)

    def evaluate(
        self, t: float, period: float, meas: Measured, reference: np.ndarray, state, work=None
    ) -> tuple[np.ndarray, np.ndarray]:
        """(torque, state_out) from the kernel, copied and checked (Python callers; an
        in-place law advances a copy of ``state``)."""
        self.compile()
        z = np.array(state, dtype=float).reshape(-1)
        if z.shape != (self.state_size,):
            raise ValueError(
                f"law {self.label}: state must have {self.state_size} entries, got {z.shape}"
            )
        w = self.work() if work is None else work
        tau, out = self.kernel(float(t), float(period), meas, reference, z, self.params, w)
        n = meas.q.shape[0]
        check_outputs(self.label, tau, out, n, self.state_size)
        return np.array(tau), np.array(out)


def check_outputs(label: str, tau: ArrayLike, out, n: int, p: int) -> None:
    """Refuse returned arrays of the wrong length, naming the law and the output."""
    if np.shape(tau) != (n,):
        raise LawError(
            f"law {label} returned a torque of shape {np.shape(tau)}; the arm has {n} joints"
        )
    if np.shape(out) != (p,):
        raise LawError(
            f"law {label} returned a state output of shape {np.shape(out)}; its state has {p} "
            "entries"
        )


__all__ = [
    "LAW_SIGNATURE",
    "LAW_TYPE",
    "Law",
    "LawError",
    "MEASURED_TYPE",
    "Measured",
    "measured",
    "pack",
    "reference_rows",
    "take_array3",
    "take_matrix",
    "take_vector",
]
