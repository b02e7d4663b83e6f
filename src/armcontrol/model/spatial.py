"""Rigid-body geometry: homogeneous transforms and the 10 inertial parameters of a body.

Plain numpy; used when a model is built, never in an inner loop.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike


def rotx(angle: float) -> np.ndarray:
    """Rotation about x by ``angle`` (rad), 3×3."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def roty(angle: float) -> np.ndarray:
    """Rotation about y by ``angle`` (rad), 3×3."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rotz(angle: float) -> np.ndarray:
    """Rotation about z by ``angle`` (rad), 3×3."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rpy_to_rotation(rpy) -> np.ndarray:
    """URDF fixed-axis roll-pitch-yaw: R = Rz(yaw) Ry(pitch) Rx(roll)."""
    r, p, y = rpy
    return rotz(y) @ roty(p) @ rotx(r)


def homogeneous(rotation: np.ndarray, translation) -> np.ndarray:
    """4×4 homogeneous transform [[R, p], [0, 1]]."""
    T = np.eye(4)
    T[:3, :3] = rotation
    T[:3, 3] = translation
    return T


def inverse_transform(T: np.ndarray) -> np.ndarray:
    """Inverse of a homogeneous transform, [[Rᵀ, −Rᵀp], [0, 1]]."""
    R = T[:3, :3]
    return homogeneous(R.T, -R.T @ T[:3, 3])


def skew(v) -> np.ndarray:
    """Cross-product matrix: skew(a) @ b == a × b."""
    x, y, z = v
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def dh_standard(a: float, alpha: float, d: float, theta: float) -> np.ndarray:
    """Standard DH link transform, app. A eq. (A.2.1): Rz(θ) Tz(d) Tx(a) Rx(α)."""
    ct, st = np.cos(theta), np.sin(theta)
    ca, sa = np.cos(alpha), np.sin(alpha)
    return np.array(
        [
            [ct, -st * ca, st * sa, a * ct],
            [st, ct * ca, -ct * sa, a * st],
            [0.0, sa, ca, d],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )


def dh_modified(a: float, alpha: float, d: float, theta: float) -> np.ndarray:
    """Modified (Craig) DH link transform: Rx(α_{i−1}) Tx(a_{i−1}) Rz(θ_i) Tz(d_i)."""
    ct, st = np.cos(theta), np.sin(theta)
    ca, sa = np.cos(alpha), np.sin(alpha)
    return np.array(
        [
            [ct, -st, 0.0, a],
            [st * ca, ct * ca, -sa, -d * sa],
            [st * sa, ct * sa, ca, d * ca],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )


# --- the 10 inertial parameters -------------------------------------------------------------
#
# φ = [m, m·cx, m·cy, m·cz, Ixx, Ixy, Ixz, Iyy, Iyz, Izz], the inertia tensor taken about the
# frame's origin (not the centre of mass), in the frame's axes, with the tensor convention
# (off-diagonals are −∫xy dm). This is the parameter set in which the dynamics are linear
# (book §3.3.4, (3.158)); the book's pseudo-inertia (3.73) holds the same numbers rearranged.

PARAMETER_NAMES = ("m", "mcx", "mcy", "mcz", "Ixx", "Ixy", "Ixz", "Iyy", "Iyz", "Izz")


def inertia_about_origin(mass: float, com: ArrayLike, inertia_com) -> np.ndarray:
    """Parallel-axis theorem: Ī_O = I_c + m([c]×)ᵀ[c]×."""
    c = np.asarray(com, dtype=float)
    S = skew(c)
    return np.asarray(inertia_com, dtype=float) + mass * S.T @ S


def parameters_from_body(mass: float, com: ArrayLike, inertia_com) -> np.ndarray:
    """The 10-vector φ of a body from mass, centre of mass and inertia about the centre of mass."""
    I = inertia_about_origin(mass, com, inertia_com)
    h = mass * np.asarray(com, dtype=float)
    return np.array([mass, h[0], h[1], h[2], I[0, 0], I[0, 1], I[0, 2], I[1, 1], I[1, 2], I[2, 2]])


def body_from_parameters(phi) -> tuple[float, np.ndarray, np.ndarray]:
    """Inverse of :func:`parameters_from_body`: (mass, com, inertia about com).

    A massless body must carry no first moment; its inertia is then returned about the origin.
    """
    phi = np.asarray(phi, dtype=float)
    m = float(phi[0])
    h = phi[1:4]
    I = np.array([[phi[4], phi[5], phi[6]], [phi[5], phi[7], phi[8]], [phi[6], phi[8], phi[9]]])
    if m == 0.0:
        return 0.0, np.zeros(3), I
    c = h / m
    S = skew(c)
    return m, c, I - m * S.T @ S


def transform_parameters(phi, rotation, translation) -> np.ndarray:
    """Express a body's 10 parameters in another frame.

    The body's parameters ``phi`` are given in frame A; frame A's axes are ``rotation`` and its
    origin ``translation`` as seen in frame B (x_B = R x_A + p). Returns φ in frame B. The map
    is linear in φ:  m' = m,  h' = R h + m p,
    Ī'_O = R Ī R^T + 2(p·Rh)1 − (Rh)pᵀ − p(Rh)ᵀ + m(|p|²1 − ppᵀ).
    """
    phi = np.asarray(phi, dtype=float)
    R = np.asarray(rotation, dtype=float)
    p = np.asarray(translation, dtype=float)
    m = phi[0]
    h = R @ phi[1:4]
    I = np.array([[phi[4], phi[5], phi[6]], [phi[5], phi[7], phi[8]], [phi[6], phi[8], phi[9]]])
    Ib = (
        R @ I @ R.T
        + 2.0 * (p @ h) * np.eye(3)
        - np.outer(h, p)
        - np.outer(p, h)
        + m * ((p @ p) * np.eye(3) - np.outer(p, p))
    )
    hb = h + m * p
    return np.array(
        [m, hb[0], hb[1], hb[2], Ib[0, 0], Ib[0, 1], Ib[0, 2], Ib[1, 1], Ib[1, 2], Ib[2, 2]]
    )


def parameter_transform_matrix(rotation, translation) -> np.ndarray:
    """The 10×10 matrix L with transform_parameters(φ, R, p) == L @ φ."""
    return np.column_stack([transform_parameters(e, rotation, translation) for e in np.eye(10)])
