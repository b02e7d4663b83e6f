"""Rigid-arm dynamics  M(q)q̈ + V_m(q, q̇)q̇ + F(q̇) + G(q) = τ   (book (3.92), (3.186)).

Thin wrappers over :mod:`armcontrol.model.kernels`; every function takes a :class:`Robot` and
arrays of shape (n,). V_m is the Christoffel-form matrix (3.144), so Ṁ − 2V_m is skew-symmetric
(book table 3.1); the book's other printed factorisations (3.113)–(3.115) are wrong (see
``notes-ch2-3.md`` T3.5) and are not offered.
"""

from __future__ import annotations

import numpy as np
from numba.core.errors import NumbaError
from numpy.typing import ArrayLike, NDArray

from . import kernels as _k
from .articulated_body import aba as _aba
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


_REFUSED = (TypeError, ValueError, NumbaError)


def inertia(robot: Robot, q: ArrayLike) -> NDArray[np.float64]:
    """M(q), n×n, symmetric positive definite (3.78), by the composite-rigid-body algorithm."""
    out = np.empty((robot.n, robot.n))
    if type(q) is np.ndarray:
        try:
            _k.crba(robot.kin.chain, q, out)
            return out
        except _REFUSED:
            pass
    _k.crba(robot.kin.chain, _vec(robot, q, "q"), out)
    return out


def coriolis(robot: Robot, q: ArrayLike, qd: ArrayLike) -> NDArray[np.float64]:
    """V_m(q, q̇), the Christoffel-form Coriolis/centripetal matrix (3.142)–(3.144)."""
    out = np.empty((robot.n, robot.n))
    if type(q) is np.ndarray and type(qd) is np.ndarray:
        try:
            _k.coriolis_matrix(robot.kin.chain, q, qd, out)
            return out
        except _REFUSED:
            pass
    _k.coriolis_matrix(robot.kin.chain, _vec(robot, q, "q"), _vec(robot, qd, "qd"), out)
    return out


def coriolis_vector(robot: Robot, q: ArrayLike, qd: ArrayLike) -> NDArray[np.float64]:
    """V(q, q̇) = V_m(q, q̇) q̇ (3.89)."""
    out = np.empty(robot.n)
    if type(q) is np.ndarray and type(qd) is np.ndarray:
        try:
            _k.coriolis_torque(robot.kin.chain, q, qd, out)
            return out
        except _REFUSED:
            pass
    _k.coriolis_torque(robot.kin.chain, _vec(robot, q, "q"), _vec(robot, qd, "qd"), out)
    return out


def gravity(robot: Robot, q: ArrayLike) -> NDArray[np.float64]:
    """G(q) = ∂P/∂q (3.90)."""
    out = np.empty(robot.n)
    if type(q) is np.ndarray:
        try:
            _k.gravity_torque(robot.kin.chain, q, out)
            return out
        except _REFUSED:
            pass
    _k.gravity_torque(robot.kin.chain, _vec(robot, q, "q"), out)
    return out


def friction(robot: Robot, qd: ArrayLike) -> NDArray[np.float64]:
    """F(q̇) = F_v q̇ + F_d sgn(q̇) (3.148)–(3.153)."""
    out = np.zeros(robot.n)
    _k.friction(robot.kin.chain, _vec(robot, qd, "qd"), out)
    return out


def two_velocity(
    robot: Robot,
    q: ArrayLike,
    qd: ArrayLike,
    v: ArrayLike,
    a: ArrayLike,
    *,
    with_friction: bool = True,
) -> NDArray[np.float64]:
    """M(q)a + V_m(q, q̇)v + G(q) + F(q̇).

    The form the passivity-based adaptive controllers use (Slotine–Li, ch. 6, table 6.2) with
    v = q̇_r, a = q̈_r. Friction is evaluated at the *measured* velocity q̇ (it is a physical
    force of the actual motion). With v = q̇, a = q̈ it is the inverse dynamics.
    """
    out = np.empty(robot.n)
    wf = bool(with_friction)
    if (
        type(q) is np.ndarray
        and type(qd) is np.ndarray
        and type(v) is np.ndarray
        and type(a) is np.ndarray
    ):
        try:
            _k.two_velocity(robot.kin.chain, q, qd, v, a, wf, out)
            return out
        except _REFUSED:
            pass
    _k.two_velocity(
        robot.kin.chain,
        _vec(robot, q, "q"),
        _vec(robot, qd, "qd"),
        _vec(robot, v, "v"),
        _vec(robot, a, "a"),
        wf,
        out,
    )
    return out


def inverse_dynamics(
    robot: Robot, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike, *, with_friction: bool = True
) -> NDArray[np.float64]:
    """τ = M(q)q̈ + V_m(q, q̇)q̇ + G(q) + F(q̇)  (3.92 without τ_d), recursive Newton–Euler.

    ``with_friction`` switches F(q̇) on (the default) or off, as in :func:`forward_dynamics`.
    """
    out = np.empty(robot.n)
    wf = bool(with_friction)
    if type(q) is np.ndarray and type(qd) is np.ndarray and type(qdd) is np.ndarray:
        try:
            _k.inverse_dynamics(robot.kin.chain, q, qd, qdd, wf, out)
            return out
        except _REFUSED:
            pass
    _k.inverse_dynamics(
        robot.kin.chain,
        _vec(robot, q, "q"),
        _vec(robot, qd, "qd"),
        _vec(robot, qdd, "qdd"),
        wf,
        out,
    )
    return out


def _chain(robot: Robot, with_friction: bool) -> np.ndarray:
    """The compiled chain, or a copy with F_v = F_d = 0 when friction is switched off."""
    chain = robot.kin.chain
    if with_friction or not (np.any(chain[:, _k.VISCOUS]) or np.any(chain[:, _k.COULOMB])):
        return chain
    chain = chain.copy()
    chain[:, _k.VISCOUS] = 0.0
    chain[:, _k.COULOMB] = 0.0
    return chain


def forward_dynamics(
    robot: Robot, q: ArrayLike, qd: ArrayLike, tau: ArrayLike, *, with_friction: bool = True
) -> NDArray[np.float64]:
    """q̈ = M(q)⁻¹(τ − V_m q̇ − G − F)  (3.211), in O(n) by the articulated-body algorithm.

    ``with_friction`` switches F(q̇) = F_v q̇ + F_d sgn(q̇) on (the default) or off, as in
    :func:`inverse_dynamics` and :func:`two_velocity`, so that
    ``forward_dynamics(r, q, qd, inverse_dynamics(r, q, qd, qdd, with_friction=w),
    with_friction=w)`` is q̈ for either w. (:func:`forward_dynamics_crba` computes the same by
    forming M and solving with Cholesky.)
    """
    out = np.empty(robot.n)
    chain = _chain(robot, with_friction)
    if type(q) is np.ndarray and type(qd) is np.ndarray and type(tau) is np.ndarray:
        try:
            _aba(chain, q, qd, tau, out)
            return out
        except _REFUSED:
            pass
    _aba(chain, _vec(robot, q, "q"), _vec(robot, qd, "qd"), _vec(robot, tau, "tau"), out)
    return out


def forward_dynamics_crba(
    robot: Robot, q: ArrayLike, qd: ArrayLike, tau: ArrayLike, *, with_friction: bool = True
) -> NDArray[np.float64]:
    """q̈ = M(q)⁻¹(τ − V_m q̇ − G − F) by the composite-rigid-body algorithm and Cholesky;
    ``with_friction`` as in :func:`forward_dynamics`."""
    out = np.empty(robot.n)
    _k.forward_dynamics(
        _chain(robot, with_friction),
        _vec(robot, q, "q"),
        _vec(robot, qd, "qd"),
        _vec(robot, tau, "tau"),
        out,
    )
    return out


def kinetic_energy(robot: Robot, q: ArrayLike, qd: ArrayLike) -> float:
    """K = ½ q̇ᵀ M(q) q̇  (3.75)."""
    qd = _vec(robot, qd, "qd")
    return 0.5 * float(qd @ inertia(robot, q) @ qd)


def potential_energy(robot: Robot, q: ArrayLike) -> float:
    """P = −Σ m_i gᵀ r_ci (3.82), r_ci the world centre of mass of link i (zero at the base)."""
    k = robot.kin
    Rw = np.empty((robot.n, 3, 3))
    pw = np.empty((robot.n, 3))
    _k.frames_world(k.chain, _vec(robot, q, "q"), Rw, pw)
    first_moment = k.phi[:, :1] * pw + np.einsum("iab,ib->ia", Rw, k.phi[:, 1:4])
    return -float(k.gravity @ first_moment.sum(axis=0))


def total_energy(robot: Robot, q: ArrayLike, qd: ArrayLike) -> float:
    """H = K + P (3.201)."""
    return kinetic_energy(robot, q, qd) + potential_energy(robot, q)
