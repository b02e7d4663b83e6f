"""Piecewise-polynomial joint references: the common form of the §4.2 generators.

On segment j, [t_j, t_{j+1}), joint i follows q_i(t) = Σ_m c[j, m, i] s^m in local time
s = t − t_j, so that

    d^k q_i / dt^k = Σ_{m ≥ k} c[j, m, i] · m!/(m − k)! · s^{m−k}.

Local coefficients are better conditioned than the absolute-time ones of (4.11)/(4.14), and a
polynomial written about another origin h is moved by the binomial (Taylor) shift
c'_m = Σ_{j ≥ m} C(j, m) h^{j−m} c_j. Outside [t_0, t_f] the reference holds its end values:
q = q(t_0) before, q = q(t_f) after, every derivative zero.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np

from .reference import Trajectory


def taylor_shift(coefficients: np.ndarray, h: float) -> np.ndarray:
    """Coefficients (ascending powers, axis 0) of p(s + h) given those of p(s)."""
    c = np.asarray(coefficients, dtype=float)
    d = c.shape[0]
    out = np.zeros_like(c)
    for m in range(d):
        for j in range(m, d):
            out[m] = out[m] + math.comb(j, m) * h ** (j - m) * c[j]
    return out


def merge_joints(pieces: list[tuple[np.ndarray, np.ndarray]]) -> tuple[np.ndarray, np.ndarray]:
    """One breakpoint vector for several joints with their own breakpoints.

    Parameters
    ----------
    pieces : list of (breaks (S_i + 1,), coefficients (S_i, d + 1))
        Joint i's local-time segments. A joint whose last break is earlier than the others' is
        held constant at its final value from then on.

    Returns
    -------
    breaks (S + 1,), coefficients (S, d + 1, n)
        The union of the breaks (duplicates within 1e-12 s merged), each joint re-expanded about
        the start of every union segment.
    """
    degree = max(c.shape[1] for _, c in pieces)
    allb = np.unique(np.concatenate([b for b, _ in pieces]))
    scale = max(1.0, float(np.max(np.abs(allb))))
    keep = np.concatenate([[True], np.diff(allb) > 1e-12 * scale])
    breaks = allb[keep]
    if breaks.shape[0] < 2:  # a move shorter than the merge tolerance: one segment
        breaks = np.array([allb[0], allb[-1]])
    breaks[-1] = allb[-1]
    S = breaks.shape[0] - 1
    out = np.zeros((S, degree, len(pieces)))
    for i, (b, c) in enumerate(pieces):
        c = np.pad(c, ((0, 0), (0, degree - c.shape[1])))
        end_value = np.polynomial.polynomial.polyval(b[-1] - b[-2], c[-1])
        for j in range(S):
            start = breaks[j]
            if start >= b[-1] - 1e-12 * scale:
                out[j, 0, i] = end_value
                continue
            seg = int(
                np.clip(np.searchsorted(b, start + 1e-12 * scale, "right") - 1, 0, len(c) - 1)
            )
            out[j, :, i] = taylor_shift(c[seg], start - b[seg])
    return breaks, out


@dataclass(frozen=True, eq=False)
class PiecewisePolynomial(Trajectory):
    """A joint reference made of polynomial segments (see the module docstring).

    Attributes
    ----------
    breaks : numpy.ndarray
        (S + 1,) segment boundaries t_0 < t_1 < … < t_S = t_f.
    coefficients : numpy.ndarray
        (S, d + 1, n) local coefficients, ascending powers of s = t − t_j.
    """

    breaks: np.ndarray
    coefficients: np.ndarray

    def __post_init__(self):
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, np.ndarray) or f.name in ("breaks", "coefficients"):
                arr = np.array(value, dtype=float)
                arr.setflags(write=False)
                object.__setattr__(self, f.name, arr)

    @property
    def n(self) -> int:
        return self.coefficients.shape[2]

    @property
    def t0(self) -> float:
        """Start time t_0."""
        return float(self.breaks[0])

    @property
    def tf(self) -> float:
        """End time t_f."""
        return float(self.breaks[-1])

    @property
    def duration(self) -> float:
        return self.tf - self.t0

    def _segment(self, t: float) -> tuple[int, float]:
        j = int(
            np.clip(np.searchsorted(self.breaks, t, "right") - 1, 0, len(self.coefficients) - 1)
        )
        return j, t - float(self.breaks[j])

    def derivative(self, t: float, k: int) -> np.ndarray:
        """d^k q_d/dt^k at t; end values held (derivatives zero) outside [t_0, t_f]."""
        k = int(k)
        if k < 0:
            raise ValueError(f"derivative order k must be >= 0, got {k}")
        t = float(t)
        if t < self.t0 or t > self.tf:
            if k > 0:
                return np.zeros(self.n)
            t = self.t0 if t < self.t0 else self.tf
        j, s = self._segment(t)
        c = self.coefficients[j]
        d = c.shape[0]
        if k >= d:
            return np.zeros(self.n)
        m = np.arange(k, d)
        factor = np.array([math.perm(int(mm), k) for mm in m], dtype=float)
        return (factor * s ** (m - k)) @ c[k:]
