"""Cartesian (task-space) dynamics  M'(q)ÿ + N'(q, q̇) = F   (book §3.5, (3.239)–(3.252)).

With y = h(q), ẏ = J q̇ (3.233), ÿ = J q̈ + J̇ q̇ (3.234), J square and nonsingular, and τ = Jᵀ F:

* M' = J⁻ᵀ M J⁻¹                               (3.240)
* N' = J⁻ᵀ [N − M J⁻¹ J̇ q̇],  N = V_m q̇ + F + G    (3.241)
* V'_m = J⁻ᵀ V_m J⁻¹ − J⁻ᵀ M J⁻¹ J̇ J⁻¹            (3.245), so V' = V'_m ẏ (3.244)
* G' = J⁻ᵀ G (3.250),  F' = J⁻ᵀ F(J⁻¹ẏ) (3.249),  W' = J⁻ᵀ W (3.252)

Ṁ' − 2V'_m is skew-symmetric (3.246), but it is *not* J⁻ᵀ(Ṁ − 2V_m)J⁻¹ as printed in (3.248):
the correct form is S' = J⁻ᵀ S J⁻¹ + X − Xᵀ with X = M' J̇ J⁻¹ (``notes-ch2-3.md`` T3.15;
proven in ``tests/model/test_cartesian.py``).

``rows`` picks the task coordinates out of the 6 geometric-Jacobian rows (e.g. ``(0, 1)`` for
the planar position of a two-link arm, ``(0, 1, 2)`` for a 3-DOF positioning arm); the chosen
J must be square.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .dynamics import coriolis, friction, gravity, inertia
from .kinematics import jacobian, jacobian_dot
from .robot import Robot


class TaskSpaceDynamics(NamedTuple):
    """The terms of M'ÿ + V'_m ẏ + F' + G' = F at one state."""

    inertia: np.ndarray  # M'
    coriolis: np.ndarray  # V'_m
    gravity: np.ndarray  # G'
    friction: np.ndarray  # F'
    nonlinear: np.ndarray  # N' = V'_m ẏ + F' + G'
    jacobian: np.ndarray  # J (selected rows)
    jacobian_dot: np.ndarray  # J̇ (selected rows)


def task_jacobian(robot: Robot, q: ArrayLike, rows=None) -> NDArray[np.float64]:
    """Rows ``rows`` of the geometric Jacobian (all 6 when None)."""
    J = jacobian(robot, q)
    return J if rows is None else J[list(rows)]


def task_space_dynamics(robot: Robot, q: ArrayLike, qd: ArrayLike, rows=None) -> TaskSpaceDynamics:
    """M', V'_m, G', F', N' of (3.239)–(3.250) at (q, q̇)."""
    q = np.asarray(q, dtype=float)
    qd = np.asarray(qd, dtype=float)
    J = task_jacobian(robot, q, rows)
    Jd = jacobian_dot(robot, q, qd)
    Jd = Jd if rows is None else Jd[list(rows)]
    if J.shape[0] != J.shape[1]:
        raise ValueError(
            f"task-space dynamics need a square Jacobian: {robot.name} has n = {robot.n} joints "
            f"but rows={rows!r} selects {J.shape[0]} task coordinates"
        )
    cond = np.linalg.cond(J)
    if not np.isfinite(cond) or cond > 1e12:
        raise ValueError(f"Jacobian is singular at q = {q.tolist()} (condition number {cond:.3g})")
    Jinv = np.linalg.inv(J)
    M = inertia(robot, q)
    Vm = coriolis(robot, q, qd)
    Mp = Jinv.T @ M @ Jinv
    Vmp = Jinv.T @ Vm @ Jinv - Mp @ Jd @ Jinv
    Gp = Jinv.T @ gravity(robot, q)
    Fp = Jinv.T @ friction(robot, qd)
    yd = J @ qd
    Np = Vmp @ yd + Fp + Gp
    return TaskSpaceDynamics(Mp, Vmp, Gp, Fp, Np, J, Jd)
