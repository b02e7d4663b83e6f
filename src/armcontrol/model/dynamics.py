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


def _vec(robot: Robot, x, name: str) -> np.ndarray:
    """x as a C-contiguous float64 array of shape (n,), or a clear error."""
    if type(x) is np.ndarray and x.dtype == np.float64 and x.flags.c_contiguous:
        a = x
    else:
        a = np.ascontiguousarray(x, dtype=np.float64)
    if a.shape != (robot.n,):
        raise ValueError(f"{name} must have shape ({robot.n},) for {robot.name}, got {a.shape}")
    return a


def _call(kernel, robot: Robot, out: np.ndarray, *vectors, names, flags=(), model=()):
    """Run ``kernel(chain, *model, *vectors, *flags, out)``; vectors are checked if it refuses.

    The kernels check lengths themselves; numba's dispatcher checks dtype and layout. Anything
    else (lists, ints, wrong shapes) is converted or refused here with the argument's name.
    """
    for v in vectors:
        if type(v) is not np.ndarray:
            break
    else:
        try:
            kernel(robot.kin.chain, *model, *vectors, *flags, out)
            return out
        except (TypeError, ValueError):
            pass
    fixed = [_vec(robot, v, n) for v, n in zip(vectors, names, strict=True)]
    kernel(robot.kin.chain, *model, *fixed, *flags, out)
    return out


def inertia(robot: Robot, q) -> np.ndarray:
    """M(q), n×n, symmetric positive definite (3.78), by the composite-rigid-body algorithm."""
    return _call(_k.crba, robot, np.empty((robot.n, robot.n)), q, names=("q",))


def coriolis(robot: Robot, q, qd) -> np.ndarray:
    """V_m(q, q̇), the Christoffel-form Coriolis/centripetal matrix (3.142)–(3.144)."""
    return _call(_k.coriolis_matrix, robot, np.empty((robot.n, robot.n)), q, qd, names=("q", "qd"))


def coriolis_vector(robot: Robot, q, qd) -> np.ndarray:
    """V(q, q̇) = V_m(q, q̇) q̇ (3.89)."""
    return _call(_k.coriolis_torque, robot, np.empty(robot.n), q, qd, names=("q", "qd"))


def gravity(robot: Robot, q) -> np.ndarray:
    """G(q) = ∂P/∂q (3.90)."""
    return _call(_k.gravity_torque, robot, np.empty(robot.n), q, names=("q",))


def friction(robot: Robot, qd) -> np.ndarray:
    """F(q̇) = F_v q̇ + F_d sgn(q̇) (3.148)–(3.153)."""
    return _call(_k.friction, robot, np.zeros(robot.n), qd, names=("qd",))


def two_velocity(robot: Robot, q, qd, v, a, *, with_friction: bool = True) -> np.ndarray:
    """M(q)a + V_m(q, q̇)v + G(q) + F(q̇).

    The form the passivity-based adaptive controllers use (Slotine–Li, ch. 6, table 6.2) with
    v = q̇_r, a = q̈_r. Friction is evaluated at the *measured* velocity q̇ (it is a physical
    force of the actual motion). With v = q̇, a = q̈ it is the inverse dynamics.
    """
    return _call(
        _k.two_velocity,
        robot,
        np.empty(robot.n),
        q,
        qd,
        v,
        a,
        names=("q", "qd", "v", "a"),
        flags=(bool(with_friction),),
    )


def inverse_dynamics(robot: Robot, q, qd, qdd, *, with_friction: bool = True) -> np.ndarray:
    """τ = M(q)q̈ + V_m(q, q̇)q̇ + G(q) + F(q̇)  (3.92 without τ_d), recursive Newton–Euler."""
    return _call(
        _k.inverse_dynamics,
        robot,
        np.empty(robot.n),
        q,
        qd,
        qdd,
        names=("q", "qd", "qdd"),
        flags=(bool(with_friction),),
    )


def forward_dynamics(robot: Robot, q, qd, tau) -> np.ndarray:
    """q̈ = M(q)⁻¹(τ − V_m q̇ − G − F)  (3.211), CRBA and Cholesky."""
    return _call(
        _k.forward_dynamics, robot, np.empty(robot.n), q, qd, tau, names=("q", "qd", "tau")
    )


def kinetic_energy(robot: Robot, q, qd) -> float:
    """K = ½ q̇ᵀ M(q) q̇  (3.75)."""
    qd = _vec(robot, qd, "qd")
    return 0.5 * float(qd @ inertia(robot, q) @ qd)


def potential_energy(robot: Robot, q) -> float:
    """P = −Σ m_i gᵀ r_ci (3.82), r_ci the world centre of mass of link i (zero at the base)."""
    k = robot.kin
    Rw = np.empty((robot.n, 3, 3))
    pw = np.empty((robot.n, 3))
    _k.frames_world(k.chain, _vec(robot, q, "q"), Rw, pw)
    first_moment = k.phi[:, :1] * pw + np.einsum("iab,ib->ia", Rw, k.phi[:, 1:4])
    return -float(k.gravity @ first_moment.sum(axis=0))


def total_energy(robot: Robot, q, qd) -> float:
    """H = K + P (3.201)."""
    return kinetic_energy(robot, q, qd) + potential_energy(robot, q)
