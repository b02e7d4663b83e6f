"""Cartesian paths (line, circle) and their conversion to joint space (book §4.2.1, ex. 4.2-1).

A :class:`CartesianPath` gives p(t) and its time derivatives in closed form:

* :class:`LinePath`: p = p_0 + (p_1 − p_0) σ(τ), τ = (t − t_0)/T, with the rest-to-rest quintic
  timing σ = 10τ³ − 15τ⁴ + 6τ⁵ (σ, σ', σ'' continuous; ṗ = p̈ = 0 at both ends).
* :class:`CirclePath`: p = c + r (cos θ u + sin θ v), θ = ω (t − t_0) + φ, ω = 2π/period, so
  d^k p/dt^k = r ω^k (cos(θ + kπ/2) u + sin(θ + kπ/2) v). Ex. 4.2-1's circle (4.7)–(4.8) is
  c = (2, 1), r = ½, ω = 1.

:class:`JointSpacePath` turns a path into a joint reference with
:func:`armcontrol.model.inverse_kinematics.cartesian_to_joint`: q = IK(p) ((4.2)–(4.6) for the
two-link arm), q̇ = J⁻¹ṗ, q̈ = J⁻¹(p̈ − J̇q̇) (the book gives only q; ``notes-ch4.md`` P1). Outside
[t_0, t_f] every path and joint reference holds its end value, derivatives zero.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ..model.inverse_kinematics import TwoLinkPlanarIK, cartesian_to_joint
from ..model.robot import Robot
from .reference import Trajectory
from .validation import finite_scalar, joint_vector

# σ(τ) = 10τ³ − 15τ⁴ + 6τ⁵, ascending powers.
_QUINTIC_TIMING = np.polynomial.Polynomial([0.0, 0.0, 0.0, 10.0, -15.0, 6.0])


class CartesianPath:
    """A task-space path p(t) ∈ ℝ^m on [t0, tf]; subclasses implement :meth:`derivative`."""

    t0: float
    tf: float

    @property
    def dimension(self) -> int:
        raise NotImplementedError

    def derivative(self, t: float, k: int) -> np.ndarray:
        """d^k p/dt^k at t (held end value, zero derivatives outside [t0, tf])."""
        raise NotImplementedError

    def _clamp(self, t: float, k: int) -> float | None:
        if k < 0:
            raise ValueError(f"derivative order k must be >= 0, got {k}")
        t = float(t)
        if self.t0 <= t <= self.tf:
            return t
        if k > 0:
            return None
        return self.t0 if t < self.t0 else self.tf


@dataclass(frozen=True, eq=False)
class LinePath(CartesianPath):
    """Straight line from ``start`` to ``end`` in ``duration`` s, quintic rest-to-rest timing."""

    start: np.ndarray
    end: np.ndarray
    t0: float
    tf: float

    @classmethod
    def create(cls, start: ArrayLike, end: ArrayLike, duration: float, t0: float = 0.0) -> LinePath:
        """Raises ValueError for mismatched or non-finite points, or ``duration`` ≤ 0."""
        p0 = joint_vector("start", start)
        p1 = joint_vector("end", end, p0.shape[0])
        T = finite_scalar("duration", duration, positive=True)
        t0 = finite_scalar("t0", t0)
        p0.setflags(write=False)
        p1.setflags(write=False)
        return cls(start=p0, end=p1, t0=t0, tf=t0 + T)

    @property
    def dimension(self) -> int:
        return self.start.shape[0]

    def derivative(self, t: float, k: int) -> np.ndarray:
        clamped = self._clamp(t, k)
        if clamped is None:
            return np.zeros(self.dimension)
        t = clamped
        T = self.tf - self.t0
        sigma = (
            _QUINTIC_TIMING.deriv(k)((t - self.t0) / T) / T**k
            if k
            else _QUINTIC_TIMING((t - self.t0) / T)
        )
        return (self.start if k == 0 else 0.0) + (self.end - self.start) * sigma


@dataclass(frozen=True, eq=False)
class CirclePath(CartesianPath):
    """Circle of centre c and radius r in the plane spanned by orthonormal u, v."""

    center: np.ndarray
    radius: float
    period: float
    phase: float
    u: np.ndarray
    v: np.ndarray
    t0: float
    tf: float

    @classmethod
    def create(
        cls,
        center: ArrayLike,
        radius: float,
        period: float = 2.0 * math.pi,
        *,
        phase: float = 0.0,
        u: ArrayLike | None = None,
        v: ArrayLike | None = None,
        duration: float | None = None,
        t0: float = 0.0,
    ) -> CirclePath:
        """A circle traced counter-clockwise (from u towards v) once per ``period``.

        Parameters
        ----------
        center : (m,), m = 2 or 3
        radius, period : float, > 0
        phase : float
            θ at t0 (0 starts at c + r u).
        u, v : (m,), optional
            Orthonormal in-plane directions; default the first two axes.
        duration : float, optional
            How long the circle is traced (default one period; several periods repeat it).
        t0 : float

        Raises
        ------
        ValueError
            Non-positive radius, period or duration; u, v not orthonormal or of the wrong size.
        """
        c = joint_vector("center", center)
        m = c.shape[0]
        if m not in (2, 3):
            raise ValueError(f"center must have 2 or 3 components, got {m}")
        r = finite_scalar("radius", radius, positive=True)
        P = finite_scalar("period", period, positive=True)
        T = P if duration is None else finite_scalar("duration", duration, positive=True)
        e = np.eye(m)
        uu = e[0] if u is None else joint_vector("u", u, m)
        vv = e[1] if v is None else joint_vector("v", v, m)
        gram = np.array([[uu @ uu, uu @ vv], [vv @ uu, vv @ vv]])
        if not np.allclose(gram, np.eye(2), atol=1e-9):
            raise ValueError(
                f"u and v must be orthonormal (unit length, perpendicular), got u = {uu.tolist()}, "
                f"v = {vv.tolist()}"
            )
        for arr in (c, uu, vv):
            arr.setflags(write=False)
        t0 = finite_scalar("t0", t0)
        return cls(
            center=c,
            radius=r,
            period=P,
            phase=finite_scalar("phase", phase),
            u=uu,
            v=vv,
            t0=t0,
            tf=t0 + T,
        )

    @property
    def dimension(self) -> int:
        return self.center.shape[0]

    def derivative(self, t: float, k: int) -> np.ndarray:
        clamped = self._clamp(t, k)
        if clamped is None:
            return np.zeros(self.dimension)
        t = clamped
        w = 2.0 * math.pi / self.period
        th = w * (t - self.t0) + self.phase + 0.5 * k * math.pi
        value = self.radius * w**k * (math.cos(th) * self.u + math.sin(th) * self.v)
        return self.center + value if k == 0 else value


@dataclass(frozen=True, eq=False)
class JointSpacePath(Trajectory):
    """A Cartesian path converted to joint space: q, q̇ = J⁻¹ṗ, q̈ = J⁻¹(p̈ − J̇q̇) at any t.

    Build with :meth:`create` (any arm, any ``ik``) or :meth:`two_link` (closed form (4.2)–(4.6)).
    At construction the path is converted on a grid of ``samples`` times (this refuses an
    unreachable or singular path); each later evaluation solves the IK exactly at t, starting
    from the nearest grid sample, so the branch and the 2π representative follow the path.
    Derivatives of order > 2 are not available.

    Attributes
    ----------
    robot, path, ik, rows
        What was converted and how.
    grid_t, grid_q : numpy.ndarray
        (N,), (N, n) the construction samples.
    """

    robot: Robot
    path: CartesianPath
    ik: Callable | None
    rows: tuple[int, ...] | None
    grid_t: np.ndarray
    grid_q: np.ndarray
    tolerance: float = 1e-9

    @property
    def n(self) -> int:
        return self.robot.n

    @property
    def t0(self) -> float:
        return self.path.t0

    @property
    def tf(self) -> float:
        return self.path.tf

    @classmethod
    def create(
        cls,
        robot: Robot,
        path: CartesianPath,
        *,
        ik: Callable | None = None,
        rows=None,
        q0=None,
        samples: int = 201,
        tolerance: float = 1e-9,
    ) -> JointSpacePath:
        """Convert ``path`` for ``robot`` (arguments as in ``cartesian_to_joint``).

        Raises
        ------
        ValueError
            An unreachable sample (from the IK, naming the point), a singular sample, an
            infinite path duration, fewer than 2 samples.
        """
        if not isinstance(path, CartesianPath):
            raise ValueError(f"path must be a CartesianPath, got {type(path).__name__}")
        if not math.isfinite(path.tf):
            raise ValueError(f"path duration must be finite, got tf = {path.tf!r}")
        if int(samples) < 2:
            raise ValueError(f"samples must be >= 2, got {samples!r}")
        t = np.linspace(path.t0, path.tf, int(samples))
        p = np.array([path.derivative(ti, 0) for ti in t])
        pd = np.array([path.derivative(ti, 1) for ti in t])
        pdd = np.array([path.derivative(ti, 2) for ti in t])
        guess = np.zeros(robot.n) if q0 is None else q0
        joint = cartesian_to_joint(robot, p, pd, pdd, guess, ik=ik, rows=rows, tolerance=tolerance)
        t.setflags(write=False)
        q = joint.q.copy()
        q.setflags(write=False)
        return cls(
            robot=robot,
            path=path,
            ik=ik,
            rows=None if rows is None else tuple(rows),
            grid_t=t,
            grid_q=q,
            tolerance=tolerance,
        )

    @classmethod
    def two_link(
        cls, path: CartesianPath, a1: float, a2: float, elbow: str = "down", samples: int = 201
    ) -> JointSpacePath:
        """The planar two-link arm (ex. 4.2-1) with the closed-form IK of the given branch."""
        from ..model.arms import get

        a1 = finite_scalar("a1", a1, positive=True)
        a2 = finite_scalar("a2", a2, positive=True)
        if path.dimension != 2:
            raise ValueError(
                f"a two-link path must be planar (x, y), got dimension {path.dimension}"
            )
        robot = get("two_link", a1=a1, a2=a2)
        ik = TwoLinkPlanarIK.from_robot(robot, elbow=elbow)
        return cls.create(robot, path, ik=ik, rows=(0, 1), samples=samples)

    def _exact(self, t: float):
        j = int(np.argmin(np.abs(self.grid_t - t)))
        p, pd, pdd = (self.path.derivative(t, k) for k in range(3))
        return cartesian_to_joint(
            self.robot,
            p,
            pd,
            pdd,
            self.grid_q[j],
            ik=self.ik,
            rows=self.rows,
            tolerance=self.tolerance,
        )

    def derivative(self, t: float, k: int) -> np.ndarray:
        """d^k q_d/dt^k at t for k = 0, 1, 2 (end values held outside [t0, tf])."""
        if k not in (0, 1, 2):
            raise ValueError(
                f"JointSpacePath gives derivatives of order 0, 1, 2 only (q, qd, qdd), got k = {k}"
            )
        t = float(t)
        if not self.t0 <= t <= self.tf:
            if k > 0:
                return np.zeros(self.n)
            return self.grid_q[0 if t < self.t0 else -1].copy()
        joint = self._exact(t)
        return (joint.q, joint.qd, joint.qdd)[k][0]

    def __call__(self, t: float, order: int = 0):
        """The Reference at t from one IK solve (order > 0 is refused)."""
        from .reference import Reference

        if order:
            raise ValueError(f"JointSpacePath gives q, qd, qdd only; order must be 0, got {order}")
        t = float(t)
        if not self.t0 <= t <= self.tf:
            z = np.zeros(self.n)
            return Reference(q=self.derivative(t, 0), qd=z, qdd=z.copy())
        joint = self._exact(t)
        return Reference(q=joint.q[0], qd=joint.qd[0], qdd=joint.qdd[0])


def example_4_2_1(elbow: str = "down", periods: float = 1.0, samples: int = 201) -> JointSpacePath:
    """Ex. 4.2-1: a₁ = a₂ = 2, the circle x = 2 + ½cos t, y = 1 + ½sin t (4.7)–(4.8) in joint space.

    ``elbow="down"`` is the book's branch (D = sin θ₂ > 0); ``periods`` how many times (2π s each)
    the circle is traced.
    """
    circle = CirclePath.create((2.0, 1.0), 0.5, 2.0 * math.pi, duration=2.0 * math.pi * periods)
    return JointSpacePath.two_link(circle, 2.0, 2.0, elbow=elbow, samples=samples)
