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

Nothing here knows the simulator: the same object runs in ``armcontrol.sim`` and in a
real-time loop against hardware.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..trajectory.reference import Reference

EMPTY = np.zeros(0)
EMPTY.setflags(write=False)


@dataclass(frozen=True, eq=False)
class Measurement:
    """What the controller sees at one instant.

    ``qd`` is the measured or the estimated joint velocity (e.g. a filtered backward difference
    of encoder counts); ``force`` (a wrist force/torque), ``current`` (motor currents) and
    ``qdd`` (joint accelerations) are present when the plant has those sensors. A simulator
    supplies ``qdd`` (the plant's q̈ under the torque just applied) to the state update of a
    controller that sets :attr:`Controller.needs_acceleration`; the torque law never sees it,
    since q̈ depends on that torque.
    """

    q: np.ndarray
    qd: np.ndarray
    force: np.ndarray | None = None
    current: np.ndarray | None = None
    qdd: np.ndarray | None = None


class Controller:
    """Base class of every controller; subclasses override :meth:`torque` and, if stateful,
    :attr:`state_size`, :meth:`initial_state`, :meth:`state_rate` or :meth:`discrete_update`.
    """

    #: Number of reference derivatives beyond q̈_d the controller needs (0: q_d, q̇_d, q̈_d).
    reference_order: int = 0
    #: Whether the internal state has a continuous-time law (``state_rate``). A controller
    #: whose state is discrete only sets this to False and cannot run in continuous mode.
    continuous: bool = True
    #: Whether the state update (``state_rate`` / ``discrete_update``) reads the measured joint
    #: acceleration ``measurement.qdd`` (Craig's adaptive computed torque, table 6.1).
    needs_acceleration: bool = False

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
        raise NotImplementedError

    def state_rate(
        self, t: float, measurement: Measurement, reference: Reference, state: np.ndarray
    ) -> np.ndarray:
        """dz/dt of the internal state (default: a static law, no state).

        A controller that is discrete by nature (``continuous = False``) has no such law.
        """
        if not self.continuous:
            raise TypeError(
                f"{type(self).__name__} is a discrete law: run it with a sample period T"
            )
        return np.zeros(self.state_size())

    def discrete_update(
        self,
        t: float,
        measurement: Measurement,
        reference: Reference,
        state: np.ndarray,
        period: float,
    ) -> np.ndarray:
        """The state at t + period (default: forward Euler on :meth:`state_rate`)."""
        if self.state_size() == 0:
            return state
        return state + period * self.state_rate(t, measurement, reference, state)

    def state_names(self) -> list[str]:
        """Labels of the internal state entries, for results and figures."""
        return [f"z{i}" for i in range(self.state_size())]


def tracking_error(measurement: Measurement, reference: Reference) -> tuple[np.ndarray, np.ndarray]:
    """e = q_d − q, ė = q̇_d − q̇ (book (4.29): the error is desired minus actual)."""
    return reference.q - measurement.q, reference.qd - measurement.qd


def as_gain(value, n: int, name: str) -> np.ndarray:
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
