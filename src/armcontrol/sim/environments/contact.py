"""Environments the arm's tool touches: what the plant adds to M q̈ + N + J_pᵀf = τ (9.14).

Every environment gives the force f (world frame, N) the arm exerts on it at the tool point p,
from p and ṗ = J_p q̇; the arm feels −f, i.e. τ_e = J_pᵀ f on the left of (9.14)–(9.15).

:class:`CompliantSurface` — a stiff surface that pushes back only in contact (the book's linear
spring (9.1), (9.35), (9.47), (9.59), (9.78)): with φ the surface's function (environment where
φ > 0, :mod:`armcontrol.control.force.geometry`), the penetration δ = φ/|∇φ| and the unit normal
n̂ = ∇φ/|∇φ| (exact for a plane, first order for a curved surface),

    λ = max(0, K_e δ + B_e δ̇)  if δ > 0, else 0        (δ̇ = n̂ᵀṗ)
    f = λ n̂ + μ λ tanh(|v_t|/v_s) v_t/|v_t|,          v_t = ṗ − (n̂ᵀṗ) n̂

a Kelvin–Voigt contact whose damping can only push (no adhesion: the clamp λ ≥ 0, so the arm
leaves a surface freely), with Coulomb friction μλ along the surface, regularised over a slip
speed v_s (a smooth sgn, so a fixed-step integrator does not chatter). A run that starts in
penetration is pushed out by K_e δ(0) as the spring says; a run that leaves the surface sees
f = 0 until it comes back, and the impact is the spring's.

:class:`ViscousMedium` — f = B ṗ everywhere (the resistive environment of (9.86), Z_e = b, the arm
moving through a fluid; B a 3×3 damping matrix, e.g. b·e eᵀ along one direction e).

:class:`ImplicitSurface` — a general surface given by Python functions φ(p) and ∇φ(p), with the
contact law of :class:`CompliantSurface`; a plant holding one is integrated in Python (like a
:class:`~armcontrol.sim.RigidArm` with ``extra_torque``).

The data environments pack to rows of :data:`ENV_WIDTH` numbers, read by
:func:`environment_force`, so the plant's kernels run them compiled.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from ...control.force.geometry import SURFACE_WIDTH, Surface, ellipse, plane
from ...jit import kernel

#: kind, surface row (13), stiffness, damping, friction, slip speed, damping matrix (9).
ENV_WIDTH = 1 + SURFACE_WIDTH + 4 + 9
SURFACE_KIND, MEDIUM_KIND = 0.0, 1.0


def _nonnegative(value, name: str) -> float:
    v = float(value)
    if not (math.isfinite(v) and v >= 0.0):
        raise ValueError(f"{name} must be a finite number >= 0, got {value!r}")
    return v


@dataclass(frozen=True, eq=False)
class CompliantSurface:
    """A stiff surface that pushes back only in contact (module docstring).

    Parameters
    ----------
    surface : Surface
        Where the environment begins (:func:`~armcontrol.control.force.geometry.plane`,
        :func:`~armcontrol.control.force.geometry.ellipse`, …).
    stiffness : float
        K_e [N/m] (> 0).
    damping : float
        B_e [N s/m] along the normal (≥ 0).
    friction : float
        Coulomb coefficient μ along the surface (≥ 0).
    slip_speed : float
        v_s [m/s] of the smooth sgn of the friction.
    """

    surface: Surface
    stiffness: float
    damping: float = 0.0
    friction: float = 0.0
    slip_speed: float = 1e-3
    name: str = "surface"

    def __post_init__(self):
        if not isinstance(self.surface, Surface):
            raise ValueError(
                f"CompliantSurface.surface must be a Surface, got {type(self.surface).__name__}"
            )
        k = _nonnegative(self.stiffness, "CompliantSurface.stiffness")
        if k == 0.0:
            raise ValueError("CompliantSurface.stiffness must be > 0 (a spring), got 0")
        object.__setattr__(self, "stiffness", k)
        for f in ("damping", "friction"):
            object.__setattr__(self, f, _nonnegative(getattr(self, f), f"CompliantSurface.{f}"))
        v = _nonnegative(self.slip_speed, "CompliantSurface.slip_speed")
        if v == 0.0:
            raise ValueError("CompliantSurface.slip_speed must be > 0")
        object.__setattr__(self, "slip_speed", v)

    def row(self) -> np.ndarray:
        return np.concatenate(
            [[SURFACE_KIND], self.surface.row(),
             [self.stiffness, self.damping, self.friction, self.slip_speed], np.zeros(9)]
        )  # fmt: skip

    def force(self, p, pd) -> np.ndarray:
        """f at one tool point and velocity (the kernel, from Python)."""
        f = np.zeros(3)
        environment_force(self.row()[None, :], p, pd, f)
        return f


@dataclass(frozen=True, eq=False)
class ViscousMedium:
    """f = B ṗ everywhere (a fluid, the resistive Z_e = b of (9.86)); ``damping`` a number
    (isotropic) or a 3×3 positive semidefinite matrix."""

    damping: np.ndarray  # 3×3 after __post_init__
    name: str = "medium"

    if TYPE_CHECKING:  # the signature for type checkers: damping takes a number or a 3×3

        def __init__(self, damping: ArrayLike, name: str = "medium") -> None: ...

    def __post_init__(self) -> None:
        B = np.asarray(self.damping, dtype=float)
        if B.ndim == 0:
            B = _nonnegative(float(B), "ViscousMedium.damping") * np.eye(3)
        if B.shape != (3, 3) or not np.all(np.isfinite(B)):
            raise ValueError(f"ViscousMedium.damping must be a number or 3×3, got {self.damping!r}")
        if not np.allclose(B, B.T) or np.linalg.eigvalsh(0.5 * (B + B.T)).min() < -1e-12:
            raise ValueError("ViscousMedium.damping must be symmetric positive semidefinite")
        B.setflags(write=False)
        object.__setattr__(self, "damping", B)

    @classmethod
    def along(cls, direction, damping: float, name: str = "medium") -> ViscousMedium:
        """b e eᵀ: resistive along the unit direction e only."""
        e = np.array(direction, dtype=float).reshape(-1)
        if e.shape == (2,):
            e = np.array([e[0], e[1], 0.0])
        length = float(np.linalg.norm(e)) if e.shape == (3,) else 0.0
        if not length > 1e-12:
            raise ValueError(f"ViscousMedium.along: direction of zero length, got {direction!r}")
        e = e / length
        return cls(_nonnegative(damping, "ViscousMedium.damping") * np.outer(e, e), name)

    def row(self) -> np.ndarray:
        out = np.zeros(ENV_WIDTH)
        out[0] = MEDIUM_KIND
        out[ENV_WIDTH - 9 :] = self.damping.ravel()
        return out

    def force(self, p, pd) -> np.ndarray:
        return self.damping @ np.asarray(pd, dtype=float)


@dataclass(frozen=True, eq=False)
class ImplicitSurface:
    """A general surface φ(p) = 0 given by Python functions ``function`` (p ↦ φ) and
    ``gradient`` (p ↦ ∇φ), the environment where φ > 0, with the contact law of
    :class:`CompliantSurface`. The plant is then integrated in Python."""

    function: Callable
    gradient: Callable
    stiffness: float
    damping: float = 0.0
    friction: float = 0.0
    slip_speed: float = 1e-3
    name: str = "implicit surface"

    def __post_init__(self):
        if not (callable(self.function) and callable(self.gradient)):
            raise ValueError("ImplicitSurface.function and .gradient must be callables of p")
        k = _nonnegative(self.stiffness, "ImplicitSurface.stiffness")
        if k == 0.0:
            raise ValueError("ImplicitSurface.stiffness must be > 0 (a spring), got 0")
        for f in ("damping", "friction"):
            _nonnegative(getattr(self, f), f"ImplicitSurface.{f}")
        if not _nonnegative(self.slip_speed, "ImplicitSurface.slip_speed") > 0:
            raise ValueError("ImplicitSurface.slip_speed must be > 0")

    def geometry(self, p) -> tuple[float, np.ndarray]:
        phi = float(self.function(np.asarray(p, dtype=float)))
        grad = np.asarray(self.gradient(np.asarray(p, dtype=float)), dtype=float).reshape(-1)
        if grad.shape == (2,):
            grad = np.array([grad[0], grad[1], 0.0])
        if grad.shape != (3,):
            raise ValueError(f"ImplicitSurface.gradient must return 2 or 3 numbers, got {grad}")
        return phi, grad

    def force(self, p, pd) -> np.ndarray:
        """The contact law of :class:`CompliantSurface` on φ, ∇φ from the Python functions."""
        phi, grad = self.geometry(p)
        return _surface_law(phi, grad, np.asarray(pd, dtype=float), self.stiffness,
                            self.damping, self.friction, self.slip_speed)  # fmt: skip


def _surface_law(phi, grad, pd, k, b, mu, vs) -> np.ndarray:
    """The contact law in numpy (the same arithmetic as :func:`environment_force`)."""
    f = np.zeros(3)
    g = math.sqrt(float(grad @ grad))
    if g < 1e-12:
        return f
    delta = phi / g
    if delta <= 0.0:
        return f
    n = grad / g
    dn = float(n @ pd)
    lam = k * delta + b * dn
    if lam <= 0.0:
        return f
    f += lam * n
    if mu > 0.0:
        vt = pd - dn * n
        s = math.sqrt(float(vt @ vt))
        if s > 0.0:
            f += mu * lam * math.tanh(s / vs) / s * vt
    return f


@kernel
def environment_force_at(envs, S, o):
    """S[o+6 : o+9] ← the force on every environment (rows of ``envs``) at the tool point
    S[o : o+3] moving at S[o+3 : o+6] (one scratch array, no views: the plant's inner loop)."""
    p0, p1, p2 = S[o], S[o + 1], S[o + 2]
    v0, v1, v2 = S[o + 3], S[o + 4], S[o + 5]
    f0 = f1 = f2 = 0.0
    for e in range(envs.shape[0]):
        if envs[e, 0] == MEDIUM_KIND:
            B = ENV_WIDTH - 9
            f0 += envs[e, B] * v0 + envs[e, B + 1] * v1 + envs[e, B + 2] * v2
            f1 += envs[e, B + 3] * v0 + envs[e, B + 4] * v1 + envs[e, B + 5] * v2
            f2 += envs[e, B + 6] * v0 + envs[e, B + 7] * v1 + envs[e, B + 8] * v2
            continue
        # φ = pᵀQp + bᵀp + c and ∇φ = 2Qp + b of the packed surface (geometry.surface_eval)
        q0 = envs[e, 1] * p0 + envs[e, 2] * p1 + envs[e, 3] * p2
        q1 = envs[e, 4] * p0 + envs[e, 5] * p1 + envs[e, 6] * p2
        q2 = envs[e, 7] * p0 + envs[e, 8] * p1 + envs[e, 9] * p2
        b0, b1, b2, c = envs[e, 10], envs[e, 11], envs[e, 12], envs[e, 13]
        phi = p0 * q0 + p1 * q1 + p2 * q2 + b0 * p0 + b1 * p1 + b2 * p2 + c
        g0, g1, g2 = 2.0 * q0 + b0, 2.0 * q1 + b1, 2.0 * q2 + b2
        g = np.sqrt(g0 * g0 + g1 * g1 + g2 * g2)
        if g < 1e-12:
            continue
        delta = phi / g
        if delta <= 0.0:
            continue
        n0, n1, n2 = g0 / g, g1 / g, g2 / g
        k = envs[e, 1 + SURFACE_WIDTH]
        b = envs[e, 2 + SURFACE_WIDTH]
        mu = envs[e, 3 + SURFACE_WIDTH]
        vs = envs[e, 4 + SURFACE_WIDTH]
        dn = n0 * v0 + n1 * v1 + n2 * v2
        lam = k * delta + b * dn
        if lam <= 0.0:
            continue
        f0 += lam * n0
        f1 += lam * n1
        f2 += lam * n2
        if mu > 0.0:
            t0, t1, t2 = v0 - dn * n0, v1 - dn * n1, v2 - dn * n2
            s = np.sqrt(t0 * t0 + t1 * t1 + t2 * t2)
            if s > 0.0:
                cf = mu * lam * np.tanh(s / vs) / s
                f0 += cf * t0
                f1 += cf * t1
                f2 += cf * t2
    S[o + 6], S[o + 7], S[o + 8] = f0, f1, f2


def environment_force(envs, p, pd, f) -> None:
    """f (3) ← the force on every environment (rows of ``envs``) at tool point p, velocity ṗ
    (:func:`environment_force_at` from Python)."""
    S = np.concatenate([np.asarray(p, float), np.asarray(pd, float), np.zeros(3)])
    environment_force_at(np.ascontiguousarray(envs, dtype=float), S, 0)
    f[:] = S[6:9]


def inclined_plane(
    stiffness: float = 1000.0, *, damping: float = 0.0, friction: float = 0.0
) -> CompliantSurface:
    """The incline of ex. 9.2-1 / 9.2-3 for the Cartesian arm (tool at (q₂, q₁, 0)): the plane
    u = (q₁ − q₂)/√2 = u_e = 1/√2, the environment where u > u_e (f₁ = k_e(u − u_e) (9.47)),
    default k_e = 1000 N/m (ex. 9.2-3)."""
    surface = plane(point=(0.0, 1.0, 0.0), normal=(-1.0, 1.0, 0.0))
    return CompliantSurface(surface, stiffness, damping, friction, name="incline")


def elliptical_surface(
    stiffness: float = 1000.0, *, damping: float = 0.0, friction: float = 0.0
) -> CompliantSurface:
    """The ellipse of ex. 9.2-2 for the Cartesian arm: ¼q₁² + q₂² = 1 (9.27), the arm inside,
    the environment outside."""
    return CompliantSurface(ellipse((0.0, 0.0), (1.0, 2.0)), stiffness, damping, friction,
                            name="ellipse")  # fmt: skip


def pack_environments(environments) -> np.ndarray:
    """The data environments' rows, shape (count, ENV_WIDTH)."""
    rows = [e.row() for e in environments if not isinstance(e, ImplicitSurface)]
    return np.array(rows, dtype=float).reshape(len(rows), ENV_WIDTH)


ENVIRONMENT_TYPES = (CompliantSurface, ViscousMedium, ImplicitSurface)

__all__ = [
    "ENVIRONMENT_TYPES",
    "ENV_WIDTH",
    "CompliantSurface",
    "ImplicitSurface",
    "ViscousMedium",
    "elliptical_surface",
    "environment_force",
    "environment_force_at",
    "inclined_plane",
    "pack_environments",
]
