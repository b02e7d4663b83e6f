"""Forward kinematics, Jacobians and manipulability (book app. A).

Link frames follow the robot's convention (DH frames for DH arms, so T_i = A_1 ⋯ A_i, (A.2.7));
the tool pose is T = T_n · tool = [n o a p; 0 0 0 1] (A.2.11).
"""

from __future__ import annotations

from typing import cast

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..jit import kernel
from . import kernels as _k
from .dynamics import _vec
from .robot import Robot


def joint_frames(robot: Robot, q: ArrayLike) -> NDArray[np.float64]:
    """World poses (n,4,4) of the joint frames (z along each joint axis, after its motion)."""
    k = robot.kin
    Rw = np.empty((robot.n, 3, 3))
    pw = np.empty((robot.n, 3))
    _k.frames_world(k.chain, _vec(robot, q, "q"), Rw, pw)
    T = np.zeros((robot.n, 4, 4))
    T[:, :3, :3] = Rw
    T[:, :3, 3] = pw
    T[:, 3, 3] = 1.0
    return T


def link_frames(robot: Robot, q: ArrayLike) -> NDArray[np.float64]:
    """World poses T_1 … T_n (n,4,4) of the link frames, (A.2.7)–(A.2.8) (base included)."""
    return joint_frames(robot, q) @ robot.kin.post


def link_transforms(robot: Robot, q: ArrayLike) -> NDArray[np.float64]:
    """The A matrices (n,4,4): A_i = T_{i−1}⁻¹ T_i, (A.2.1) for DH arms (A_1 excludes the base)."""
    T = link_frames(robot, q)
    prev = np.concatenate([robot.base[None], T[:-1]])
    inv = np.zeros_like(prev)
    inv[:, :3, :3] = np.swapaxes(prev[:, :3, :3], 1, 2)
    inv[:, :3, 3] = -np.einsum("iba,ib->ia", prev[:, :3, :3], prev[:, :3, 3])
    inv[:, 3, 3] = 1.0
    return inv @ T


def fkine(robot: Robot, q: ArrayLike) -> NDArray[np.float64]:
    """Tool pose T(q) (4×4) in the world."""
    k = robot.kin
    Rw = np.empty((robot.n, 3, 3))
    pw = np.empty((robot.n, 3))
    _k.frames_world(k.chain, _vec(robot, q, "q"), Rw, pw)
    T = np.eye(4)
    T[:3, :3] = Rw[-1]
    T[:3, 3] = pw[-1]
    return T @ k.tool


@kernel
def _tool_poses(chain, tool, Q, out):
    """out[k] ← the tool pose at Q[k], for every row k (frames_world, then the tool)."""
    n = chain.shape[0] - 1
    Rw = np.empty((n, 3, 3))
    pw = np.empty((n, 3))
    for k in range(Q.shape[0]):
        _k.frames_world(chain, Q[k], Rw, pw)
        for a in range(3):
            for b in range(4):
                s = pw[n - 1, a] * tool[3, b]
                for c in range(3):
                    s += Rw[n - 1, a, c] * tool[c, b]
                out[k, a, b] = s
        for b in range(4):
            out[k, 3, b] = tool[3, b]


def fkine_path(robot: Robot, Q: ArrayLike) -> NDArray[np.float64]:
    """Tool poses T(q_k) (N, 4, 4) for the rows q_k of Q (N, n), in one compiled pass."""
    Q = np.ascontiguousarray(Q, dtype=float)
    if Q.ndim != 2 or Q.shape[1] != robot.n:
        raise ValueError(f"Q must have shape (N, {robot.n}), got {Q.shape}")
    out = np.empty((Q.shape[0], 4, 4))
    _tool_poses(robot.kin.chain, np.ascontiguousarray(robot.kin.tool), Q, out)
    return out


def position(robot: Robot, q: ArrayLike) -> NDArray[np.float64]:
    """Tool position p(q) (3,)."""
    return fkine(robot, q)[:3, 3]


def jacobian(robot: Robot, q: ArrayLike) -> NDArray[np.float64]:
    """Geometric Jacobian J = [J_p; J_o] (6×n) of the tool in the world (A.3.34)–(A.3.36).

    ẏ = [v; ω] = J q̇ (A.3.3)–(A.3.4): J_p = ∂p/∂q; J_o has columns σ_i z_{i−1}, σ_i = 1 for a
    revolute and 0 for a prismatic joint.
    """
    k = robot.kin
    J = np.empty((6, robot.n))
    _k.jacobian_world(k.chain, _vec(robot, q, "q"), J)
    return J


def jacobian_dot(robot: Robot, q: ArrayLike, qd: ArrayLike) -> NDArray[np.float64]:
    """J̇(q, q̇) (6×n), so that ÿ = J q̈ + J̇ q̇ (A.3.7)."""
    k = robot.kin
    Jd = np.empty((6, robot.n))
    _k.jacobian_dot_world(k.chain, _vec(robot, q, "q"), _vec(robot, qd, "qd"), Jd)
    return Jd


def jacobian_dot_qd(robot: Robot, q: ArrayLike, qd: ArrayLike) -> NDArray[np.float64]:
    """J̇ q̇ (6,): the tool's acceleration when q̈ = 0."""
    return jacobian_dot(robot, q, qd) @ _vec(robot, qd, "qd")


def manipulability(robot: Robot, q: ArrayLike, rows=None) -> float:
    """Yoshikawa's measure w = √det(J Jᵀ) of the rows ``rows`` of J (default: all 6).

    Computed as the product of J's singular values (exact at a singularity, where forming
    J Jᵀ would leave a round-off residue of ~1e-8); w = 0 at a singularity, |det J| for a
    square J, and 0 when fewer joints than rows.
    """
    J = jacobian(robot, q)
    if rows is not None:
        J = J[list(rows)]
    if J.shape[0] > J.shape[1]:
        return 0.0
    return float(np.prod(np.linalg.svd(J, compute_uv=False)))


def condition_number(robot: Robot, q: ArrayLike, rows=None) -> float:
    """σ_max/σ_min of the selected Jacobian rows (∞ at a singularity)."""
    J = jacobian(robot, q)
    if rows is not None:
        J = J[list(rows)]
    s = np.linalg.svd(J, compute_uv=False)
    return float(np.inf if s[-1] == 0 else s[0] / s[-1])


def orientation_error(R: ArrayLike, R_desired: ArrayLike) -> NDArray[np.float64]:
    """½(n × n_d + o × o_d + a × a_d): the orientation error of the book's Cartesian control.

    Equals k·sin φ for a rotation by φ about the unit axis k taking R to R_desired.
    """
    R, Rd = np.asarray(R), np.asarray(R_desired)
    return cast(np.ndarray, 0.5 * sum(np.cross(R[:, i], Rd[:, i]) for i in range(3)))
