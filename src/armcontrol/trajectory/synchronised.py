"""Several joints moved together: one LSPB timing for all, so every joint arrives at once.

All joints share the blend time t_b and the arrival time t_f (and so move along the straight
joint-space line from q_start to q_end); joint i cruises at v_i = Δq_i/(t_f − t_b) and blends at
|Δq_i| / (t_b (t_f − t_b)). With limits |q̇_i| ≤ V_i and |q̈_i| ≤ A_i, write c = t_f − t_b:

    c ≥ c_v = max_i |Δq_i|/V_i,    t_b c ≥ α = max_i |Δq_i|/A_i,    t_b ≤ c.

t_f = t_b + c is smallest for c* = max(c_v, √α), t_b = α/c*:

    t_f,min = c* + α/c*,

bang-bang (t_b = c* = √α, (4.21)) when the velocity limits do not bind, otherwise a cruise at
the slowest joint's limit. A longer ``duration`` T keeps the accelerations at their smallest:
t_b = (T − √(T² − 4α))/2. The book states §4.2.3–4.2.4 per joint; sharing t_b across joints is
the standard synchronisation [external, not in the book].
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from .lspb import LSPB
from .validation import finite_scalar, joint_vector, positive_vector


@dataclass(frozen=True, eq=False)
class SynchronisedLSPB(LSPB):
    """LSPB with one blend time and one arrival time for every joint. Build with :meth:`create`.

    Attributes
    ----------
    max_velocity, max_acceleration : numpy.ndarray
        (n,) the limits V_i, A_i the timing respects.
    """

    max_velocity: np.ndarray = None  # type: ignore[assignment]
    max_acceleration: np.ndarray = None  # type: ignore[assignment]

    @staticmethod
    def minimum_duration(
        q_start: ArrayLike, q_end: ArrayLike, max_velocity, max_acceleration
    ) -> float:
        """t_f,min = c* + α/c* (module docstring); 0 when no joint moves."""
        qk = joint_vector("q_start", q_start)
        n = qk.shape[0]
        dq = np.abs(joint_vector("q_end", q_end, n) - qk)
        V = positive_vector("max_velocity", max_velocity, n)
        A = positive_vector("max_acceleration", max_acceleration, n)
        alpha = float(np.max(dq / A))
        if alpha == 0.0:
            return 0.0
        c = max(float(np.max(dq / V)), math.sqrt(alpha))
        return c + alpha / c

    @classmethod
    def create(  # type: ignore[override]  # another constructor of the LSPB profile
        cls,
        q_start: ArrayLike,
        q_end: ArrayLike,
        max_velocity: ArrayLike,
        max_acceleration: ArrayLike,
        duration: float | None = None,
        t0: float = 0.0,
    ) -> SynchronisedLSPB:
        """The synchronised LSPB, fastest within the limits or of the given ``duration``.

        Raises
        ------
        ValueError
            Non-positive limits, bad shapes, or a ``duration`` shorter than the minimum
            (the message gives the minimum).
        """
        qk = joint_vector("q_start", q_start)
        n = qk.shape[0]
        qk1 = joint_vector("q_end", q_end, n)
        V = positive_vector("max_velocity", max_velocity, n)
        A = positive_vector("max_acceleration", max_acceleration, n)
        t0 = finite_scalar("t0", t0)
        t_min = cls.minimum_duration(qk, qk1, V, A)
        alpha = float(np.max(np.abs(qk1 - qk) / A))
        if duration is None:
            T = t_min
        else:
            T = finite_scalar("duration", duration, positive=True)
            if T < t_min * (1 - 1e-12):
                raise ValueError(
                    f"duration = {duration!r} s is shorter than the fastest synchronised motion "
                    f"within max_velocity and max_acceleration; allowed duration >= {t_min:.6g} s"
                )
            T = max(T, t_min)
        if T == 0.0:
            return cls._build(
                qk, qk1, np.zeros(n), np.ones(n), t0, max_velocity=V, max_acceleration=A
            )
        tb = 0.5 * (T - math.sqrt(max(T * T - 4.0 * alpha, 0.0)))
        tb = min(tb, 0.5 * T) if tb > 0 else 0.5 * T
        v = (qk1 - qk) / (T - tb)
        return cls._build(qk, qk1, v, np.full(n, tb), t0, max_velocity=V, max_acceleration=A)
