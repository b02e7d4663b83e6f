"""The controller interface (DESIGN.md): gains are configuration, internal state is explicit.

A controller is a value. The caller owns time and state:

* ``initial_state(t0, measurement, reference)`` → the internal state at t0 (a 1-D array,
  empty for a static law such as PD);
* ``torque(t, measurement, reference, state)`` → the joint torque (or motor voltage) now;
* ``state_rate(t, measurement, reference, state)`` → dz/dt of a continuous-time internal law
  (an integral of the error, an adaptation law θ̂̇ = Γ Yᵀ r), integrated with the plant in a
  continuous simulation;
* ``discrete_update(t, measurement, reference, state, period)`` → the state at the next sample,
  for laws that are discrete by nature (delay lines, anti-windup, digital filters). Its default
  integrates ``state_rate`` by one forward-Euler step, which is how a digital implementation
  of a continuous law advances its state.

A built-in law is one compiled kernel (:mod:`armcontrol.control.law`): the controller's
:meth:`Controller.compiled_law` returns it with its parameters, and the base class's ``torque``,
``state_rate`` and ``discrete_update`` evaluate that kernel, so the Python methods, the
simulator's compiled loop and a real-time loop all run the same code. A controller written in
plain Python overrides ``torque`` (and ``state_rate`` / ``discrete_update``) instead; a
subclass of a built-in law that overrides any of the three is run through its Python methods.

Nothing here knows the simulator: the same object runs in ``armcontrol.sim`` and in a
real-time loop against hardware.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ..ranges import entries_problem, is_number, number_problem
from ..trajectory.reference import Reference
from .law import Law, measured, reference_rows

EMPTY = np.zeros(0)
EMPTY.setflags(write=False)


def python_fallback(method):
    """Mark a ``torque`` / ``state_rate`` / ``discrete_update`` that evaluates the law kernel
    when the controller has one and a Python form otherwise (a law whose compiled form exists
    only for some configurations, e.g. the triple-step controller on a Python affine form):
    such an override keeps the compiled law."""
    method.python_fallback = True
    return method


@dataclass(frozen=True, eq=False)
class Measurement:
    """What the controller sees at one instant.

    ``qd`` is the measured or the estimated joint velocity (e.g. a filtered backward difference
    of encoder counts); ``force`` (a wrist force/torque), ``current`` (motor currents) and
    ``qdd`` (joint accelerations) are present when the plant has those sensors; ``extra``
    holds the plant's further measured states (e.g. motor angles and velocities of a
    flexible-joint arm, named by the plant's ``output_names``). A simulator supplies ``qdd``
    (the plant's q̈ under the torque just applied) to the state update of a controller that
    sets :attr:`Controller.needs_acceleration`; the torque law never sees it, since q̈ depends
    on that torque.
    """

    q: np.ndarray
    qd: np.ndarray
    force: np.ndarray | None = None
    current: np.ndarray | None = None
    qdd: np.ndarray | None = None
    extra: np.ndarray | None = None

    def for_law(self):
        """The :data:`~armcontrol.control.law.Measured` a law kernel reads."""
        return measured(self.q, self.qd, self.qdd, self.force, self.current, self.extra)


class Controller:
    """Base class of every controller.

    A built-in law overrides :meth:`compiled_law` (and :meth:`state_size`, :meth:`initial_state`,
    :meth:`state_names` if stateful); a plain-Python controller overrides :meth:`torque` and,
    if stateful, :meth:`state_size`, :meth:`initial_state`, :meth:`state_rate` or
    :meth:`discrete_update`.
    """

    #: Number of reference derivatives beyond q̈_d the controller needs (0: q_d, q̇_d, q̈_d).
    reference_order: int = 0
    #: Whether the internal state has a continuous-time law (``state_rate``). A controller
    #: whose state is discrete only sets this to False and cannot run in continuous mode.
    continuous: bool = True
    #: Whether the state update (``state_rate`` / ``discrete_update``) reads the measured joint
    #: acceleration ``measurement.qdd`` (Craig's adaptive computed torque, table 6.1).
    needs_acceleration: bool = False

    def compiled_law(self) -> Law | None:
        """The controller's compiled law (kernel and parameters), or None for a Python law."""
        return None

    def built_law(self) -> Law | None:
        """:meth:`compiled_law`, built once (what the base class's Python methods evaluate)."""
        cache = self.__dict__.get("_law_cache")
        if cache is None:
            law = self.compiled_law()
            if law is not None and law.state_size != self.state_size():
                raise ValueError(
                    f"{type(self).__name__}: its law has a state of {law.state_size} entries, "
                    f"state_size() says {self.state_size()}"
                )
            cache = (law,)
            object.__setattr__(self, "_law_cache", cache)
        return cache[0]

    def compiled(self) -> Law | None:
        """The law a compiled loop may run in place of the Python methods: :meth:`built_law`,
        unless a subclass overrides ``torque``, ``state_rate`` or ``discrete_update`` (it is then
        run through those methods)."""
        cls = type(self)
        own = all(
            getattr(cls, name) is getattr(Controller, name)
            or getattr(getattr(cls, name), "python_fallback", False)
            for name in ("torque", "state_rate", "discrete_update")
        )
        return self.built_law() if own else None

    def _law_or_raise(self) -> Law:
        law = self.built_law()
        if law is None:
            raise NotImplementedError(
                f"{type(self).__name__} must define torque() (a Python law) or compiled_law() "
                "(a kernel)"
            )
        return law

    def _evaluate(self, t, period, measurement, reference, state):
        law = self._law_or_raise()
        ref = reference_rows(reference, law.reference_order)
        return law.evaluate(t, period, measurement.for_law(), ref, state)

    def state_size(self) -> int:
        """Length of the internal state vector."""
        return 0

    def initial_state(
        self, t0: float, measurement: Measurement, reference: Reference
    ) -> np.ndarray:
        return np.zeros(self.state_size())

    def torque(
        self, t: float, measurement: Measurement, reference: Reference, state: np.ndarray
    ) -> np.ndarray:
        """The torque now: the law kernel's first output."""
        return self._evaluate(t, 0.0, measurement, reference, state)[0]

    def state_rate(
        self, t: float, measurement: Measurement, reference: Reference, state: np.ndarray
    ) -> np.ndarray:
        """dz/dt of the internal state (a static law has none: an empty array).

        A controller that is discrete by nature (``continuous = False``) has no such law.
        """
        law = self.built_law()
        if not self.continuous or (law is not None and not law.continuous):
            raise TypeError(
                f"{type(self).__name__} is a discrete law: run it with a sample period T"
            )
        if law is None:
            return np.zeros(self.state_size())
        if law.update == "none":
            return np.zeros(0)
        return self._evaluate(t, 0.0, measurement, reference, state)[1]

    def discrete_update(
        self,
        t: float,
        measurement: Measurement,
        reference: Reference,
        state: np.ndarray,
        period: float,
    ) -> np.ndarray:
        """The state at t + period: a discrete law's own update, else forward Euler on
        :meth:`state_rate` (how a digital implementation advances a continuous law)."""
        if self.state_size() == 0:
            return state
        law = self.built_law()
        if law is not None and law.update == "next":
            return self._evaluate(t, period, measurement, reference, state)[1]
        return state + period * self.state_rate(t, measurement, reference, state)

    def state_names(self) -> list[str]:
        """Labels of the logged internal state entries, for results and figures: all of them,
        unless the law declares fewer (``Law.logged_state``, :mod:`armcontrol.control.law`)."""
        law = self.built_law()
        logged = self.state_size() if law is None else int(law.logged_state or 0)
        return [f"z{i}" for i in range(logged)]


def tracking_error(measurement: Measurement, reference: Reference) -> tuple[np.ndarray, np.ndarray]:
    """e = q_d − q, ė = q̇_d − q̇ (book (4.29): the error is desired minus actual)."""
    return reference.q - measurement.q, reference.qd - measurement.qd


#: The rule a feedback gain obeys unless the caller accepts an unstable loop: the same words
#: from the Python API (``PD.create(n, kp, kv)``) and a job file (``controller.kp``).
POSITIVE_GAIN = (
    "must be > 0 (a positive definite gain), unless allow_unstable is set (an unstable loop "
    "on purpose)"
)


class GainError(ValueError):
    """A gain refused by its controller: ``name`` (e.g. "kp"), the ``value`` given and the
    rule it breaks (``allowed``, e.g. :data:`POSITIVE_GAIN`)."""

    def __init__(self, name: str, value, allowed: str):
        self.name = name
        self.value = value
        self.allowed = allowed
        shown = np.asarray(value).tolist() if isinstance(value, np.ndarray) else value
        super().__init__(f"gain {name} = {shown!r}: {allowed}")


def is_positive_gain(k: np.ndarray) -> bool:
    """Positive diagonal entries (a diagonal gain), or a positive definite symmetric part.

    The matrix is scaled by its largest entry first, so huge finite gains (1e308) are judged
    without overflow.
    """
    k = np.asarray(k, dtype=float)
    if k.ndim < 2:
        return bool(np.all(k > 0))
    if np.count_nonzero(k - np.diag(np.diag(k))) == 0:
        return bool(np.all(np.diag(k) > 0))
    scale = float(np.max(np.abs(k)))
    if not np.isfinite(scale) or scale == 0.0:
        return False
    s = k / scale
    return float(np.linalg.eigvalsh(0.5 * (s + s.T)).min()) > 0.0


def check_gain(value: ArrayLike, n: int, name: str, *, allow_unstable: bool = False) -> np.ndarray:
    """:func:`as_gain`, then :data:`POSITIVE_GAIN` (unless ``allow_unstable``): a
    :class:`GainError` naming the gain otherwise."""
    k = as_gain(value, n, name)
    if not allow_unstable and not is_positive_gain(k):
        raise GainError(name, value, POSITIVE_GAIN)
    return k


#: A gain that must be diagonal (the proof takes it diagonal): the API's and the TOML's words.
DIAGONAL_GAIN = "must be diagonal: a number or one number per joint"
#: A gain that must be symmetric as well as positive definite (an adaptation gain Γ, or a
#: gain whose proof needs a symmetric positive definite matrix).
SYMMETRIC_GAIN = "must be a symmetric positive definite matrix (or a number, or n numbers > 0)"


def check_diagonal_gain(value, n: int, name: str, *, allow_unstable: bool = False) -> np.ndarray:
    """A diagonal gain given as a number, n numbers or a diagonal n×n matrix → its (n,)
    diagonal; :data:`DIAGONAL_GAIN` or :data:`POSITIVE_GAIN` (a :class:`GainError` naming the
    gain) otherwise."""
    k = as_gain(value, n, name)
    if np.any(k != np.diag(np.diag(k))):
        raise GainError(name, value, DIAGONAL_GAIN)
    if not allow_unstable and not is_positive_gain(k):
        raise GainError(name, value, POSITIVE_GAIN)
    d = np.diag(k).copy()
    d.setflags(write=False)
    return d


def check_symmetric_gain(value, n: int, name: str, *, allow_unstable: bool = False) -> np.ndarray:
    """:func:`check_gain` (:data:`POSITIVE_GAIN`), then symmetric (:data:`SYMMETRIC_GAIN`)."""
    k = check_gain(value, n, name, allow_unstable=allow_unstable)
    if not np.allclose(k, k.T):
        raise GainError(name, value, SYMMETRIC_GAIN)
    return k


def check_number(value, name: str, *, gt=None, ge=None, lt=None, le=None) -> float:
    """One finite number within the bounds, or a :class:`GainError` naming it with the words a
    job file prints for the same value (:func:`armcontrol.ranges.number_problem`)."""
    if isinstance(value, np.ndarray) and value.ndim == 0:
        value = value.item()
    why = number_problem(value, gt=gt, ge=ge, lt=lt, le=le)
    if why:
        raise GainError(name, value, why)
    return float(value)


def check_entries(value, n: int, name: str, *, gt=None, ge=None) -> np.ndarray:
    """A number (broadcast) or n numbers, each finite and within the bounds → (n,); a number
    is judged as :func:`check_number` does, a list as a job file judges a list."""
    if is_number(value) or (isinstance(value, np.ndarray) and value.ndim == 0):
        a = np.full(n, check_number(value, name, gt=gt, ge=ge))
    else:
        a = np.array(value, dtype=float)
        if a.shape != (n,):
            raise ValueError(f"gain {name} must be a number or {n} numbers, got shape {a.shape}")
        why = entries_problem(a, gt=gt, ge=ge)
        if why:
            raise GainError(name, value, why)
    a.setflags(write=False)
    return a


def as_gain(value: ArrayLike, n: int, name: str) -> np.ndarray:
    """A gain given as a scalar, a length-n vector (diagonal) or an n×n matrix → n×n matrix.

    Refuses other shapes and non-finite entries, naming the gain.
    """
    a = np.asarray(value, dtype=float)
    if a.ndim == 0:
        a = np.full(n, float(a))
    if a.ndim == 1:
        if a.shape != (n,):
            raise ValueError(
                f"gain {name} must be a scalar, {n} numbers or an {n}×{n} matrix; "
                f"got {a.shape[0]} numbers"
            )
        a = np.diag(a)
    if a.shape != (n, n):
        raise ValueError(
            f"gain {name} must be a scalar, {n} numbers or an {n}×{n} matrix; got shape {a.shape}"
        )
    if not np.all(np.isfinite(a)):
        raise ValueError(f"gain {name} must be finite, got {a.tolist()}")
    a.setflags(write=False)
    return a
