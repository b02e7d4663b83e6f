"""Linear segments with parabolic blends, LFPB/LSPB (book §4.2.3, (4.15)–(4.16), corrected).

Per joint i, in local time t ∈ [0, t_f] from the segment start, blend time t_b, cruise velocity v_i
(signed: the sign of q_{i,k+1} − q_{ik}), (4.15) is

    q_di(t) = a_i0 + a_i1 t + a_i2 t²      0 ≤ t < t_b
            = b_i0 + b_i1 t                 t_b ≤ t < t_f − t_b
            = c_i0 + c_i1 t + c_i2 t²       t_f − t_b ≤ t ≤ t_f

with the coefficients (``notes-ch4.md`` P3 and §5 #2)

    a_i0 = q_ik,                a_i1 = 0,           a_i2 = v_i/(2t_b),
    b_i0 = q_ik − v_i t_b/2,    b_i1 = v_i,
    c_i0 = q_{i,k+1} − v_i t_f²/(2t_b),  c_i1 = v_i t_f/t_b,  c_i2 = −v_i/(2t_b).

**Correction.** The translation prints a_i1 = v_i/t_b, a_i2 = −v_i/(2t_b) and
b_i0 = q_ik + v_i t_b/2: those start with velocity v_i/t_b instead of rest, and their linear part
misses the final blend by a position jump of v_i t_b at t_f − t_b (``tests/trajectory/test_lspb.py``
shows both). The c's are printed right.
The profile is rest-to-rest, the blends accelerate at ±v_i/t_b, and continuity at t_f − t_b needs

    t_f = (q_{i,k+1} − q_ik)/v_i + t_b,    with   t_b ≤ t_f/2   (i.e. |v_i| t_b ≤ |Δq_i|).

A joint that does not move (Δq_i = 0) stays put. Joints with different t_f hold their end values
after their own t_f; :class:`~armcontrol.trajectory.synchronised.SynchronisedLSPB` makes them end
together.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from .piecewise import PiecewisePolynomial, merge_joints, taylor_shift
from .validation import finite_scalar, joint_vector, positive_vector


def book_coefficients(
    q_start: ArrayLike,
    q_end: ArrayLike,
    velocity: ArrayLike,
    blend_time: ArrayLike,
    final_time: ArrayLike,
) -> tuple[tuple[np.ndarray, ...], tuple[np.ndarray, ...], tuple[np.ndarray, ...]]:
    """The corrected (4.16) coefficients, each (n,) array, local time t ∈ [0, t_f].

    Returns
    -------
    (a0, a1, a2), (b0, b1), (c0, c1, c2)
    """
    qk, qk1, v, tb, tf = (
        np.asarray(x, dtype=float) for x in (q_start, q_end, velocity, blend_time, final_time)
    )
    a = (qk, np.zeros_like(v), v / (2 * tb))
    b = (qk - v * tb / 2, v)
    c = (qk1 - v * tf**2 / (2 * tb), v * tf / tb, -v / (2 * tb))
    return a, b, c


def _joint_pieces(qk, qk1, v, tb, tf, t0, end):
    """Joint breaks (absolute) and local coefficients (S, 3) of one LSPB joint, held to ``end``."""
    if v == 0.0 or tf == 0.0:
        return np.array([t0, end]), np.array([[qk, 0.0, 0.0]])
    (a0, a1, a2), (b0, b1), (c0, c1, c2) = book_coefficients(qk, qk1, v, tb, tf)
    glob = [np.array([a0, a1, a2]), np.array([b0, b1, 0.0]), np.array([c0, c1, c2])]
    local_breaks = np.array([0.0, tb, tf - tb, tf])
    coeffs = np.stack([taylor_shift(g, local_breaks[j]) for j, g in enumerate(glob)])
    return t0 + local_breaks, coeffs


@dataclass(frozen=True, eq=False)
class LSPB(PiecewisePolynomial):
    """Rest-to-rest linear segment with parabolic blends per joint, (4.15)–(4.16) corrected.

    Build with :meth:`create` (the book's design parameters v_i and t_b) or
    :meth:`with_duration` (t_f and t_b given, v_i = Δq_i/(t_f − t_b)).

    Attributes
    ----------
    q_start, q_end : numpy.ndarray
        (n,) end points q_ik, q_{i,k+1}.
    velocity : numpy.ndarray
        (n,) signed cruise velocities v_i (0 for a joint that does not move).
    blend_time : numpy.ndarray
        (n,) blend times t_b,i.
    final_time : numpy.ndarray
        (n,) absolute times t_0 + t_f,i at which each joint arrives.
    """

    q_start: np.ndarray = None  # type: ignore[assignment]
    q_end: np.ndarray = None  # type: ignore[assignment]
    velocity: np.ndarray = None  # type: ignore[assignment]
    blend_time: np.ndarray = None  # type: ignore[assignment]
    final_time: np.ndarray = None  # type: ignore[assignment]

    @property
    def acceleration(self) -> np.ndarray:
        """(n,) blend accelerations |q̈| = |v_i|/t_b,i."""
        return np.abs(self.velocity) / self.blend_time

    @classmethod
    def _build(cls, qk, qk1, v, tb, t0, **extra):
        dq = qk1 - qk
        moving = dq != 0.0
        tf = np.where(moving, np.divide(dq, v, out=np.zeros_like(dq), where=moving) + tb, 0.0)
        end = t0 + float(np.max(tf))
        if end == t0:
            breaks, coeffs = np.array([t0, t0]), np.stack([qk, 0 * qk, 0 * qk])[None]
        else:
            breaks, coeffs = merge_joints(
                [_joint_pieces(qk[i], qk1[i], v[i], tb[i], tf[i], t0, end) for i in range(len(qk))]
            )
        return cls(
            breaks=breaks,
            coefficients=coeffs,
            q_start=qk,
            q_end=qk1,
            velocity=v,
            blend_time=tb,
            final_time=t0 + tf,
            **extra,
        )

    @classmethod
    def create(
        cls,
        q_start: ArrayLike,
        q_end: ArrayLike,
        velocity: ArrayLike,
        blend_time: ArrayLike,
        t0: float = 0.0,
    ) -> LSPB:
        """LSPB from the book's design parameters: cruise speed |v_i| and blend time t_b.

        Each joint arrives at t_0 + |Δq_i|/|v_i| + t_b.

        Parameters
        ----------
        q_start, q_end : (n,) or scalar
        velocity : (n,) or scalar, > 0
            Cruise speed |v_i|; the sign follows q_end − q_start.
        blend_time : (n,) or scalar, > 0
            Must satisfy |v_i| t_b ≤ |Δq_i| (t_b ≤ t_f/2) for every moving joint.
        t0 : float
            Start time.

        Raises
        ------
        ValueError
            A non-positive speed or blend time, a blend time too long for a joint, bad shapes.
        """
        qk = joint_vector("q_start", q_start)
        n = qk.shape[0]
        qk1 = joint_vector("q_end", q_end, n)
        speed = positive_vector("velocity", velocity, n)
        tb = positive_vector("blend_time", blend_time, n)
        t0 = finite_scalar("t0", t0)
        dq = qk1 - qk
        for i in range(n):
            if dq[i] != 0.0 and speed[i] * tb[i] > abs(dq[i]) * (1 + 1e-12):
                raise ValueError(
                    f"blend_time[{i}] = {float(tb[i])!r} s is too long for joint {i}: "
                    "the two blends "
                    f"would cover |v| t_b = {speed[i] * tb[i]:.6g} > |q_end - q_start| = "
                    f"{abs(dq[i]):.6g}; allowed 0 < blend_time <= |q_end - q_start| / velocity "
                    f"= {abs(dq[i]) / speed[i]:.6g} s (t_b <= t_f/2)"
                )
        return cls._build(qk, qk1, np.sign(dq) * speed, tb, t0)

    @classmethod
    def with_duration(
        cls, q_start: ArrayLike, q_end: ArrayLike, duration: float, blend_time, t0: float = 0.0
    ) -> LSPB:
        """LSPB arriving at t_0 + t_f for every joint: v_i = Δq_i/(t_f − t_b).

        Raises
        ------
        ValueError
            duration ≤ 0, blend_time ≤ 0 or > duration/2, bad shapes.
        """
        qk = joint_vector("q_start", q_start)
        n = qk.shape[0]
        qk1 = joint_vector("q_end", q_end, n)
        tf = finite_scalar("duration", duration, positive=True)
        tb = positive_vector("blend_time", blend_time, n)
        t0 = finite_scalar("t0", t0)
        bad = np.flatnonzero(tb > 0.5 * tf * (1 + 1e-12))
        if bad.size:
            i = int(bad[0])
            raise ValueError(
                f"blend_time[{i}] = {float(tb[i])!r} s is too long for a segment of "
                f"duration {tf!r} s; "
                f"allowed 0 < blend_time <= duration/2 = {0.5 * tf!r} s"
            )
        tb = np.minimum(tb, 0.5 * tf)
        return cls._build(qk, qk1, (qk1 - qk) / (tf - tb), tb, t0)
