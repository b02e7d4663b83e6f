"""Shared checks for the §4.2 generators: one-sided limits at breakpoints, finite differences."""

from __future__ import annotations

import math

import numpy as np
from numpy.polynomial import polynomial as P


def segment_value(coefficients: np.ndarray, s: float, k: int) -> np.ndarray:
    """d^k/ds^k of local coefficients (d + 1, n) at s."""
    return np.array(
        [P.polyval(s, P.polyder(coefficients[:, i], k)) for i in range(coefficients.shape[1])]
    )


def jumps(traj, k: int) -> np.ndarray:
    """|left − right| of the k-th derivative at each interior breakpoint, shape (S − 1, n)."""
    b, c = traj.breaks, traj.coefficients
    out = []
    for j in range(1, len(c)):
        left = segment_value(c[j - 1], b[j] - b[j - 1], k)
        right = segment_value(c[j], 0.0, k)
        out.append(np.abs(left - right))
    return np.array(out).reshape(-1, traj.n)


def central_difference(traj, t: float, k: int, h: float = 1e-6) -> np.ndarray:
    """(d^k q(t + h) − d^k q(t − h)) / 2h."""
    return (traj.derivative(t + h, k) - traj.derivative(t - h, k)) / (2 * h)


def far_from_breaks(traj, t: float, margin: float = 1e-4) -> bool:
    return bool(np.min(np.abs(np.asarray(traj.breaks) - t)) > margin) and math.isfinite(t)
