"""Minimum-time (bang-bang) rest-to-rest motion under an acceleration limit (book §4.2.4).

Joint i accelerates at +a_M until the switching time t_s and decelerates at −a_M until t_f
((4.17)–(4.20)):

    t_s = (t_0 + t_f)/2                       (4.19)
    t_f = t_0 + 2 √(|q_f − q_0| / a_M)         (4.21)
    peak velocity  a_M (t_s − t_0) = √(a_M |q_f − q_0|)   [derived]

i.e. an LSPB with t_b = (t_f − t_0)/2 and no linear part (``notes-ch4.md`` P4). For q_f < q_0 the
acceleration signs flip (the book writes (4.21) for q_f > q_0 only). Each joint uses its own
minimum time and then holds; for a common arrival time use
:class:`~armcontrol.trajectory.synchronised.SynchronisedLSPB`. The book warns that a constant a_M
is not a real robot's limit (torque limits and nonlinear dynamics).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from .lspb import LSPB
from .validation import finite_scalar, joint_vector, positive_vector


@dataclass(frozen=True, eq=False)
class MinimumTime(LSPB):
    """Bang-bang rest-to-rest motion per joint, (4.17)–(4.21). Build with :meth:`create`.

    Attributes
    ----------
    max_acceleration : numpy.ndarray
        (n,) acceleration limits a_M,i.
    """

    max_acceleration: np.ndarray = None  # type: ignore[assignment]

    @property
    def switch_time(self) -> np.ndarray:
        """(n,) switching times t_s,i = (t_0 + t_f,i)/2 (4.19)."""
        return 0.5 * (self.t0 + self.final_time)

    @property
    def peak_velocity(self) -> np.ndarray:
        """(n,) peak speeds √(a_M,i |Δq_i|)."""
        return np.abs(self.velocity)

    @classmethod
    def create(  # type: ignore[override]  # another constructor of the LSPB profile
        cls, q_start: ArrayLike, q_end: ArrayLike, max_acceleration: ArrayLike, t0: float = 0.0
    ) -> MinimumTime:
        """The fastest rest-to-rest motion with |q̈_i| ≤ a_M,i.

        Raises
        ------
        ValueError
            A non-positive or non-finite acceleration limit, bad shapes.
        """
        qk = joint_vector("q_start", q_start)
        n = qk.shape[0]
        qk1 = joint_vector("q_end", q_end, n)
        a = positive_vector("max_acceleration", max_acceleration, n)
        t0 = finite_scalar("t0", t0)
        dq = qk1 - qk
        half = np.sqrt(np.abs(dq) / a)  # t_s − t_0
        tb = np.where(dq != 0.0, half, 1.0)  # any t_b > 0 for a joint at rest
        return cls._build(qk, qk1, np.sign(dq) * a * half, tb, t0, max_acceleration=a)
