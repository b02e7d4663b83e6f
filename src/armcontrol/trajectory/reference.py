"""Reference samples: the desired motion at one instant (layer 2; knows nothing of control)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np


@dataclass(frozen=True, eq=False)
class Reference:
    """q_d, q̇_d, q̈_d and, where a controller asks for them, ``higher = (q⃛_d, q_d⁽⁴⁾, …)``."""

    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    higher: tuple[np.ndarray, ...] = field(default_factory=tuple)


class Trajectory:
    """A joint-space reference: ``traj(t)`` gives the :class:`Reference` at time t.

    Subclasses implement :meth:`derivative` and give ``n``, the number of joints (a property or
    a field); ``order`` asks for derivatives beyond q̈_d.
    """

    if TYPE_CHECKING:  # declared for the type checker only: subclasses define it either way

        @property
        def n(self) -> int: ...

    def derivative(self, t: float, k: int) -> np.ndarray:
        """d^k q_d / dt^k at t."""
        raise NotImplementedError

    def __call__(self, t: float, order: int = 0) -> Reference:
        return Reference(
            q=self.derivative(t, 0),
            qd=self.derivative(t, 1),
            qdd=self.derivative(t, 2),
            higher=tuple(self.derivative(t, 3 + k) for k in range(order)),
        )
