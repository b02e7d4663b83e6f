"""Cubic segments through via points (book §4.2.2, (4.9)–(4.14)).

On each [t_k, t_{k+1}] the cubic (4.11) matches the tabulated position and velocity at both ends
(4.10). Solving (4.14) in local time s = t − t_k, h = t_{k+1} − t_k (``notes-ch4.md`` P2):

    a0 = q_k,   a1 = q̇_k,   a2 = 3Δq/h² − (2q̇_k + q̇_{k+1})/h,   a3 = −2Δq/h³ + (q̇_k + q̇_{k+1})/h².

The trajectory is C¹ through the via points and C^∞ inside each segment (q̈ linear, (4.13)); q̈
generally jumps at a via point. The book assumes uniform spacing T (4.9); any strictly increasing
times work here.

Via-point velocities: the book's rule is that they are *tabulated* with the positions ("this
technique needs the desired position and velocity stored at every sample", §4.2.2), so an
array of velocities is the book's form. The text gives no rule for choosing them; two standard
choices [external, not in the book] are offered by name:

* ``"heuristic"``: q̇_k = ½(m_{k−1} + m_k) for the slopes m = Δq/h of the adjacent segments when
  they have the same sign, 0 when they differ or one is 0; rest at both ends.
* ``"continuous"``: the velocities that also make q̈ continuous at the interior via points
  (the clamped cubic spline, computed by ``scipy.interpolate.CubicSpline``), rest at both ends.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike
from scipy.interpolate import CubicSpline

from .piecewise import PiecewisePolynomial
from .validation import increasing_times, via_points

VELOCITY_RULES = ("heuristic", "continuous")


def via_velocities(times, positions, rule: str) -> np.ndarray:
    """Velocities at the via points by a named rule (see the module docstring), shape (N, n)."""
    t = increasing_times("times", times)
    q = via_points("positions", positions, t.shape[0])
    if rule == "heuristic":
        slope = np.diff(q, axis=0) / np.diff(t)[:, None]
        v = np.zeros_like(q)
        left, right = slope[:-1], slope[1:]
        same = np.sign(left) * np.sign(right) > 0
        v[1:-1] = np.where(same, 0.5 * (left + right), 0.0)
        return v
    if rule == "continuous":
        return CubicSpline(t, q, axis=0, bc_type="clamped")(t, 1)
    raise ValueError(
        f"velocities must be an (N, n) array (the book's tabulated velocities) or one of "
        f"{VELOCITY_RULES}, got {rule!r}"
    )


def cubic_segment(h: float, q0: ArrayLike, q1, v0, v1) -> np.ndarray:
    """Local coefficients (4, n) of the cubic matching (q0, v0) at s = 0 and (q1, v1) at s = h."""
    dq = np.asarray(q1) - np.asarray(q0)
    v0, v1 = np.asarray(v0), np.asarray(v1)
    return np.stack(
        [
            np.asarray(q0, dtype=float),
            v0,
            3.0 * dq / h**2 - (2.0 * v0 + v1) / h,
            -2.0 * dq / h**3 + (v0 + v1) / h**2,
        ]
    )


@dataclass(frozen=True, eq=False)
class CubicViaPoints(PiecewisePolynomial):
    """Cubic interpolation through via points, (4.10)–(4.14). Build with :meth:`create`.

    Attributes
    ----------
    times, positions, velocities : numpy.ndarray
        The via table: (N,), (N, n), (N, n).
    """

    times: np.ndarray = None  # type: ignore[assignment]
    positions: np.ndarray = None  # type: ignore[assignment]
    velocities: np.ndarray = None  # type: ignore[assignment]

    @classmethod
    def create(
        cls, times: ArrayLike, positions: ArrayLike, velocities: ArrayLike | str = "heuristic"
    ) -> CubicViaPoints:
        """Cubic segments through ``positions`` at ``times``.

        Parameters
        ----------
        times : (N,) strictly increasing, N ≥ 2
        positions : (N, n) or (N,) for one joint
        velocities : (N, n) array or {"heuristic", "continuous"}
            The tabulated via velocities (the book's form) or a rule naming how to choose them.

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
        coeffs = np.stack(
            [
                cubic_segment(t[k + 1] - t[k], q[k], q[k + 1], v[k], v[k + 1])
                for k in range(len(t) - 1)
            ]
        )
        return cls(breaks=t, coefficients=coeffs, times=t, positions=q, velocities=v)
