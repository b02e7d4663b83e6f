"""Quintic segments through via points: position, velocity and acceleration continuous.

The book names this variant only ("a variant uses higher-order polynomials so that position,
velocity and acceleration are continuous at each t_k", §4.2.2, problem 4.2-4); the form is the
standard one (``notes-ch4.md`` P2 [inferred]). On [t_k, t_{k+1}], local time s, h = t_{k+1} − t_k,
q(s) = Σ_{j=0}^5 a_j s^j matches (q, q̇, q̈) at both ends:

    a0 = q_k,  a1 = q̇_k,  a2 = q̈_k / 2,
    a3 = [20Δq − (8q̇_{k+1} + 12q̇_k)h − (3q̈_k − q̈_{k+1})h²] / (2h³),
    a4 = [−30Δq + (14q̇_{k+1} + 16q̇_k)h + (3q̈_k − 2q̈_{k+1})h²] / (2h⁴),
    a5 = [12Δq − 6(q̇_{k+1} + q̇_k)h + (q̈_{k+1} − q̈_k)h²] / (2h⁵).

The trajectory is C² through the via points. Via velocities are tabulated or chosen by the rules
of :mod:`armcontrol.trajectory.cubic`; via accelerations are tabulated (default zero).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from .cubic import via_velocities
from .piecewise import PiecewisePolynomial
from .validation import increasing_times, via_points


def quintic_segment(h: float, q0: ArrayLike, q1, v0, v1, a0, a1) -> np.ndarray:
    """Local coefficients (6, n) matching (q0, v0, a0) at s = 0 and (q1, v1, a1) at s = h."""
    q0, q1, v0, v1, a0, a1 = (np.asarray(x, dtype=float) for x in (q0, q1, v0, v1, a0, a1))
    dq = q1 - q0
    return np.stack(
        [
            q0,
            v0,
            0.5 * a0,
            (20 * dq - (8 * v1 + 12 * v0) * h - (3 * a0 - a1) * h**2) / (2 * h**3),
            (-30 * dq + (14 * v1 + 16 * v0) * h + (3 * a0 - 2 * a1) * h**2) / (2 * h**4),
            (12 * dq - 6 * (v1 + v0) * h + (a1 - a0) * h**2) / (2 * h**5),
        ]
    )


@dataclass(frozen=True, eq=False)
class QuinticViaPoints(PiecewisePolynomial):
    """Quintic interpolation through via points (C²). Build with :meth:`create`.

    Attributes
    ----------
    times, positions, velocities, accelerations : numpy.ndarray
        The via table: (N,), (N, n), (N, n), (N, n).
    """

    times: np.ndarray = None  # type: ignore[assignment]
    positions: np.ndarray = None  # type: ignore[assignment]
    velocities: np.ndarray = None  # type: ignore[assignment]
    accelerations: np.ndarray = None  # type: ignore[assignment]

    @classmethod
    def create(
        cls,
        times: ArrayLike,
        positions: ArrayLike,
        velocities: ArrayLike | str = "heuristic",
        accelerations: ArrayLike | None = None,
    ) -> QuinticViaPoints:
        """Quintic segments through ``positions`` at ``times``.

        Parameters
        ----------
        times : (N,) strictly increasing, N ≥ 2
        positions : (N, n) or (N,)
        velocities : (N, n) array or {"heuristic", "continuous"}
        accelerations : (N, n) array, optional
            Default zero at every via point.

        Raises
        ------
        ValueError
            Non-increasing times, mismatched lengths, non-finite values, an unknown rule.
        """
        t = increasing_times("times", times)
        q = via_points("positions", positions, t.shape[0])
        if isinstance(velocities, str):
            v = via_velocities(t, q, velocities)
        else:
            v = via_points("velocities", velocities, t.shape[0], q.shape[1])
        if accelerations is None:
            a = np.zeros_like(q)
        else:
            a = via_points("accelerations", accelerations, t.shape[0], q.shape[1])
        coeffs = np.stack(
            [
                quintic_segment(t[k + 1] - t[k], q[k], q[k + 1], v[k], v[k + 1], a[k], a[k + 1])
                for k in range(len(t) - 1)
            ]
        )
        return cls(
            breaks=t, coefficients=coeffs, times=t, positions=q, velocities=v, accelerations=a
        )
