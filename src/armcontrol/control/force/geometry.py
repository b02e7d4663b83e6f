"""Surfaces in the world frame: where an environment begins (ch. 9, fig. 9.2.5 and 9.2.6).

A surface is the zero set of a quadric function of the tool point p (world frame, m),

    φ(p) = pᵀ Q p + bᵀ p + c,    ∇φ = 2 Q p + b,    ∇²φ = 2 Q,

with the convention that the environment (the solid the arm touches) is where φ > 0. A plane
with unit normal n̂ (pointing from free space into the environment) through p₀ is Q = 0, b = n̂,
c = −n̂ᵀp₀, so φ is then the signed distance into the environment; the book's incline of
ex. 9.2-1 (u = (q₁ − q₂)/√2 = 1/√2 for the Cartesian arm, whose tool is at (q₂, q₁, 0)) and its
ellipse ¼q₁² + q₂² = 1 of ex. 9.2-2 (9.27) are both of this form. The same surfaces serve the
plant's environments (:mod:`armcontrol.sim.environments`) and the controller's model of a
holonomic constraint ψ(q) = φ(p(q)) (§9.5, :mod:`.reduced_state`): the controller's model of the
surface and the plant's true surface are separate values, as the controller's Robot and the
plant's are.

Near the surface the penetration depth is approximated to first order by δ = φ/|∇φ| along the
unit normal ∇φ/|∇φ| (exact for a plane). Each surface packs to one row of
:data:`SURFACE_WIDTH` numbers, [Q (9, row-major), b (3), c], read by :func:`surface_eval`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ...jit import kernel

#: Numbers per packed surface: Q (9), b (3), c (1).
SURFACE_WIDTH = 13


def _vector3(value, name: str, owner: str) -> np.ndarray:
    a = np.array(value, dtype=float).reshape(-1)
    if a.shape == (2,):  # a planar point or direction: z = 0
        a = np.array([a[0], a[1], 0.0])
    if a.shape != (3,) or not np.all(np.isfinite(a)):
        raise ValueError(f"{owner}.{name} must be 2 or 3 finite numbers, got {value!r}")
    return a


@dataclass(frozen=True, eq=False)
class Surface:
    """φ(p) = pᵀQp + bᵀp + c, the environment where φ > 0 (see the module docstring)."""

    Q: np.ndarray
    b: np.ndarray
    c: float

    def __post_init__(self):
        Q = np.array(self.Q, dtype=float)
        if Q.shape != (3, 3) or not np.all(np.isfinite(Q)):
            raise ValueError(f"{type(self).__name__}.Q must be a finite 3×3 matrix, got {self.Q!r}")
        Q = 0.5 * (Q + Q.T)
        b = _vector3(self.b, "b", type(self).__name__)
        if not math.isfinite(float(self.c)):
            raise ValueError(f"{type(self).__name__}.c must be finite, got {self.c!r}")
        if not (np.any(Q) or np.any(b)):
            raise ValueError(f"{type(self).__name__}: Q and b are both zero (no surface)")
        for name, value in (("Q", Q), ("b", b)):
            value.setflags(write=False)
            object.__setattr__(self, name, value)
        object.__setattr__(self, "c", float(self.c))

    @property
    def is_plane(self) -> bool:
        return not np.any(self.Q)

    def row(self) -> np.ndarray:
        """The packed row [Q (9), b (3), c] read by :func:`surface_eval`."""
        return np.concatenate([self.Q.ravel(), self.b, [self.c]])

    def value(self, p) -> float:
        p = np.asarray(p, dtype=float)
        return float(p @ self.Q @ p + self.b @ p + self.c)

    def gradient(self, p) -> np.ndarray:
        return 2.0 * self.Q @ np.asarray(p, dtype=float) + self.b

    def hessian(self) -> np.ndarray:
        return 2.0 * self.Q

    def normal(self, p) -> np.ndarray:
        """Unit normal ∇φ/|∇φ| at p, pointing into the environment."""
        g = self.gradient(p)
        return g / np.linalg.norm(g)

    def penetration(self, p) -> float:
        """First-order depth δ = φ/|∇φ| (> 0 inside the environment; exact for a plane)."""
        return self.value(p) / float(np.linalg.norm(self.gradient(p)))


def plane(point, normal) -> Surface:
    """The plane through ``point`` with ``normal`` pointing from free space into the environment.

    φ(p) = n̂ᵀ(p − p₀) is then the signed distance into the environment. A normal of zero (or
    non-finite) length is refused, naming the field.
    """
    p0 = _vector3(point, "point", "plane")
    n = _vector3(normal, "normal", "plane")
    length = float(np.linalg.norm(n))
    if not length > 1e-12:
        raise ValueError(f"plane.normal must have a non-zero length, got {normal!r}")
    n = n / length
    return Surface(np.zeros((3, 3)), n, -float(n @ p0))


def ellipse(center: ArrayLike, semi_axes, *, environment: str = "outside") -> Surface:
    """The ellipse ((x − x_c)/a)² + ((y − y_c)/b)² = 1 in the x–y plane (an elliptic cylinder
    along z), the environment ``"outside"`` it (the arm works inside) or ``"inside"``.

    Ex. 9.2-2's surface ¼q₁² + q₂² = 1 (9.27) for the Cartesian arm (tool at (q₂, q₁, 0)) is
    ``ellipse((0, 0), (1, 2))``: x = q₂ with a = 1, y = q₁ with b = 2.
    """
    c = _vector3(center, "center", "ellipse")
    ab = np.array(semi_axes, dtype=float).reshape(-1)
    if ab.shape != (2,) or not np.all(np.isfinite(ab)) or not np.all(ab > 0):
        raise ValueError(f"ellipse.semi_axes must be two finite numbers > 0, got {semi_axes!r}")
    if environment not in ("outside", "inside"):
        raise ValueError(f"ellipse.environment must be 'outside' or 'inside', got {environment!r}")
    Q = np.diag([1.0 / ab[0] ** 2, 1.0 / ab[1] ** 2, 0.0])
    b = -2.0 * Q @ c
    const = float(c @ Q @ c) - 1.0
    sign = 1.0 if environment == "outside" else -1.0
    return Surface(sign * Q, sign * b, sign * const)


def sphere(center: ArrayLike, radius: float, *, environment: str = "inside") -> Surface:
    """|p − p_c|² = r², the environment ``"inside"`` (a solid ball) or ``"outside"``."""
    c = _vector3(center, "center", "sphere")
    if not (math.isfinite(radius) and radius > 0):
        raise ValueError(f"sphere.radius must be > 0, got {radius!r}")
    if environment not in ("outside", "inside"):
        raise ValueError(f"sphere.environment must be 'outside' or 'inside', got {environment!r}")
    Q, b, const = np.eye(3), -2.0 * c, float(c @ c) - radius**2
    sign = -1.0 if environment == "inside" else 1.0
    return Surface(sign * Q, sign * b, sign * const)


def pack_surfaces(surfaces) -> np.ndarray:
    """The rows of ``surfaces`` stacked, shape (len, SURFACE_WIDTH)."""
    rows = [s.row() for s in surfaces]
    return np.array(rows, dtype=float).reshape(len(rows), SURFACE_WIDTH)


@kernel
def surface_eval(row, p, grad):
    """φ(p) of the packed surface ``row``; ``grad`` ← ∇φ(p) = 2Qp + b."""
    phi = row[12]
    for a in range(3):
        qa = 0.0
        for k in range(3):
            qa += row[3 * a + k] * p[k]
        grad[a] = 2.0 * qa + row[9 + a]
        phi += p[a] * qa + row[9 + a] * p[a]
    return phi


@kernel
def surface_curvature(row, v):
    """vᵀ ∇²φ v = 2 vᵀ Q v (the term of ψ̈ from the tool's velocity v = ṗ)."""
    s = 0.0
    for a in range(3):
        for k in range(3):
            s += v[a] * row[3 * a + k] * v[k]
    return 2.0 * s


__all__ = [
    "SURFACE_WIDTH",
    "Surface",
    "ellipse",
    "pack_surfaces",
    "plane",
    "sphere",
    "surface_curvature",
    "surface_eval",
]
