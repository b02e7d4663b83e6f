"""Rigid-arm dynamics  M(q)q̈ + V_m(q, q̇)q̇ + F(q̇) + G(q) = τ   (book (3.92), (3.186)).

Thin wrappers over :mod:`armcontrol.model.kernels`; every function takes a :class:`Robot` and
arrays of shape (n,). V_m is the Christoffel-form matrix (3.144), so Ṁ − 2V_m is skew-symmetric
(book table 3.1); the book's other printed factorisations (3.113)–(3.115) are wrong (see
``notes-ch2-3.md`` T3.5) and are not offered.
"""

from __future__ import annotations

import numpy as np

from . import kernels as _k
from .robot import Robot

_ZERO_CACHE: dict[int, np.ndarray] = {}


def _zeros(n: int) -> np.ndarray:
    z = _ZERO_CACHE.get(n)
    if z is None:
        z = _ZERO_CACHE[n] = np.zeros(n)
        z.setflags(write=False)
    return z


def _vec(robot: Robot, x, name: str) -> np.ndarray:
    a = np.asarray(x, dtype=np.float64)
    if a.shape != (robot.n,):
        raise ValueError(f"{name} must have shape ({robot.n},) for {robot.name}, got {a.shape}")
    return a


def inertia(robot: Robot, q) -> np.ndarray:
    """M(q), n×n, symmetric positive definite (3.78), by the composite-rigid-body algorithm."""
    k = robot.kin
    M = np.empty((robot.n, robot.n))
    _k.crba(k.jtype, k.xrot, k.xpos, k.phi, k.armature, _vec(robot, q, "q"), M)
    return M


def coriolis(robot: Robot, q, qd) -> np.ndarray:
    """V_m(q, q̇), the Christoffel-form Coriolis/centripetal matrix (3.142)–(3.144)."""
    k = robot.kin
    C = np.empty((robot.n, robot.n))
    _k.coriolis_matrix(
        k.jtype,
        k.xrot,
        k.xpos,
        k.phi,
        k.armature,
        k.gravity,
        _vec(robot, q, "q"),
        _vec(robot, qd, "qd"),
        C,
    )
    return C


def coriolis_vector(robot: Robot, q, qd) -> np.ndarray:
    """V(q, q̇) = V_m(q, q̇) q̇ (3.89)."""
    k = robot.kin
    q, qd = _vec(robot, q, "q"), _vec(robot, qd, "qd")
    out = np.empty(robot.n)
    _k.rnea_two_velocity(
        k.jtype, k.xrot, k.xpos, k.phi, k.armature, k.gravity, q, qd, qd, _zeros(robot.n), 0.0, out
    )
    return out


def gravity(robot: Robot, q) -> np.ndarray:
    """G(q) = ∂P/∂q (3.90)."""
    k = robot.kin
    z = _zeros(robot.n)
    out = np.empty(robot.n)
    _k.rnea_two_velocity(
        k.jtype,
        k.xrot,
        k.xpos,
        k.phi,
        k.armature,
        k.gravity,
        _vec(robot, q, "q"),
        z,
        z,
        z,
        1.0,
        out,
    )
    return out


def friction(robot: Robot, qd) -> np.ndarray:
    """F(q̇) = F_v q̇ + F_d sgn(q̇) (3.148)–(3.153)."""
    k = robot.kin
    out = np.zeros(robot.n)
    _k.friction(k.viscous, k.coulomb, _vec(robot, qd, "qd"), out)
    return out


def two_velocity(robot: Robot, q, qd, v, a, *, with_friction: bool = True) -> np.ndarray:
    """M(q)a + V_m(q, q̇)v + G(q) + F(q̇).

    The form the passivity-based adaptive controllers use (Slotine–Li, ch. 6, table 6.2) with
    v = q̇_r, a = q̈_r. Friction is evaluated at the *measured* velocity q̇ (it is a physical
    force of the actual motion). With v = q̇, a = q̈ it is the inverse dynamics.
    """
    k = robot.kin
    q, qd = _vec(robot, q, "q"), _vec(robot, qd, "qd")
    out = np.empty(robot.n)
    _k.rnea_two_velocity(
        k.jtype,
        k.xrot,
        k.xpos,
        k.phi,
        k.armature,
        k.gravity,
        q,
        qd,
        _vec(robot, v, "v"),
        _vec(robot, a, "a"),
        1.0,
        out,
    )
    if with_friction:
        _k.friction(k.viscous, k.coulomb, qd, out)
    return out


def inverse_dynamics(robot: Robot, q, qd, qdd, *, with_friction: bool = True) -> np.ndarray:
    """τ = M(q)q̈ + V_m(q, q̇)q̇ + G(q) + F(q̇)  (3.92 without τ_d), recursive Newton–Euler."""
    k = robot.kin
    q, qd = _vec(robot, q, "q"), _vec(robot, qd, "qd")
    out = np.empty(robot.n)
    _k.rnea_two_velocity(
        k.jtype,
        k.xrot,
        k.xpos,
        k.phi,
        k.armature,
        k.gravity,
        q,
        qd,
        qd,
        _vec(robot, qdd, "qdd"),
        1.0,
        out,
    )
    if with_friction:
        _k.friction(k.viscous, k.coulomb, qd, out)
    return out


def forward_dynamics(robot: Robot, q, qd, tau) -> np.ndarray:
    """q̈ = M(q)⁻¹(τ − V_m q̇ − G − F)  (3.211)."""
    k = robot.kin
    out = np.empty(robot.n)
    _k.forward_dynamics(
        k.jtype,
        k.xrot,
        k.xpos,
        k.phi,
        k.armature,
        k.gravity,
        k.viscous,
        k.coulomb,
        _vec(robot, q, "q"),
        _vec(robot, qd, "qd"),
        _vec(robot, tau, "tau"),
        out,
    )
    return out


def kinetic_energy(robot: Robot, q, qd) -> float:
    """K = ½ q̇ᵀ M(q) q̇  (3.75)."""
    qd = _vec(robot, qd, "qd")
    return 0.5 * float(qd @ inertia(robot, q) @ qd)


def potential_energy(robot: Robot, q) -> float:
    """P = −Σ m_i gᵀ r_ci (3.82), r_ci the world centre of mass of link i (zero at the base)."""
    k = robot.kin
    Rw = np.empty((robot.n, 3, 3))
    pw = np.empty((robot.n, 3))
    _k.frames_world(k.jtype, k.xrot, k.xpos, _vec(robot, q, "q"), Rw, pw)
    first_moment = k.phi[:, :1] * pw + np.einsum("iab,ib->ia", Rw, k.phi[:, 1:4])
    return -float(k.gravity @ first_moment.sum(axis=0))


def total_energy(robot: Robot, q, qd) -> float:
    """H = K + P (3.201)."""
    return kinetic_energy(robot, q, qd) + potential_energy(robot, q)
