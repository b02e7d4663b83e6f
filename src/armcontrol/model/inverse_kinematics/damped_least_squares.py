"""Numerical inverse kinematics for any serial arm: damped least squares (Levenberg–Marquardt).

Each iteration solves the damped normal equations of the task error e(q) selected by ``rows``,

    Δq = Jᵀ (J Jᵀ + λ² I)⁻¹ e,        e = [p_d − p ; e_o],

with J the rows of the geometric Jacobian (A.3.34)–(A.3.36) and e_o the orientation error:
``orientation="log"`` (default) takes the rotation vector k φ of R_d Rᵀ (log map), and
``orientation="cross"`` the book's ½(n × n_d + o × o_d + a × a_d) = k sin φ (4.150). Convergence
and the reported residual always use the log map, so a 180° orientation error (where k sin φ
vanishes) is never mistaken for a solution.

The step is limited to ``max_step`` (rad or m, ∞-norm) and never increases the residual: λ
follows the Levenberg–Marquardt schedule (``adaptive=True``, λ falls after a success and rises
after a failure) or stays fixed while a rejected step is halved. Joint limits (``robot.qlim``)
are respected by clamping after each step; a joint resting on a limit whose step points outward
is frozen for that iteration (its column of J removed), so the others still make progress.

Hand-written because the solver must run on any :class:`~armcontrol.model.Robot` (DH or URDF,
any rows), with the library's own Jacobian; it is some twenty lines of linear algebra.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike
from scipy.spatial.transform import Rotation

from ..kinematics import fkine, jacobian, orientation_error
from ..robot import Robot

ORIENTATION_ERRORS = ("log", "cross")

# Floor of the adaptive damping: keeps JJᵀ + λ²I invertible at a singular J.
_MIN_DAMPING = 1e-9


@dataclass(frozen=True)
class IKResult:
    """Outcome of a numerical IK solve.

    Attributes
    ----------
    q : numpy.ndarray
        The joint vector found (n,), within the joint limits.
    converged : bool
        Whether ``residual <= tolerance``.
    iterations : int
        Iterations taken (Jacobian evaluations).
    residual : float
        ‖e(q)‖ of the selected rows, orientation by the log map.
    """

    q: np.ndarray
    converged: bool
    iterations: int
    residual: float


def task_rows(target, rows=None) -> tuple[np.ndarray, tuple[int, ...]]:
    """Validate an IK target and its Jacobian rows.

    A 4×4 pose is a full-pose target (default rows 0–5, any subset allowed); a vector of length m
    is a position target whose entries are the world-frame position components ``rows`` (default
    (0, 1, 2) for m = 3; otherwise ``rows`` is required, m = len(rows), rows ⊂ {0, 1, 2}).

    Returns
    -------
    (target array, rows tuple)
    """
    t = np.asarray(target, dtype=float)
    if t.shape == (4, 4):
        rows = tuple(range(6)) if rows is None else tuple(int(r) for r in rows)
        allowed = range(6)
    elif t.ndim == 1:
        if rows is None:
            if t.shape[0] != 3:
                raise ValueError(
                    f"a position target of length {t.shape[0]} needs rows (its world components), "
                    "e.g. rows=(0, 1) for a planar arm"
                )
            rows = (0, 1, 2)
        rows = tuple(int(r) for r in rows)
        if len(rows) != t.shape[0]:
            raise ValueError(
                f"rows {rows} must have one entry per target component, target has shape {t.shape}"
            )
        allowed = range(3)
    else:
        raise ValueError(f"target must be a 4x4 pose or a position vector, got shape {t.shape}")
    if not rows or len(set(rows)) != len(rows) or any(r not in allowed for r in rows):
        raise ValueError(
            f"rows must be distinct indices in {tuple(allowed)} for this target, got {rows}"
        )
    if not np.all(np.isfinite(t)):
        raise ValueError(f"target must be finite, got {t}")
    return t, rows


def pose_error(
    robot: Robot, q: ArrayLike, target, rows=None, orientation: str = "log"
) -> np.ndarray:
    """The task error e = [p_d − p; e_o][rows] at q (world frame).

    Parameters
    ----------
    target : (4,4) pose or (m,) position
        See :func:`task_rows`.
    orientation : {"log", "cross"}
        e_o = k φ (rotation vector of R_d Rᵀ) or ½Σ r_i × r_{d,i} = k sin φ (4.150).
    """
    if orientation not in ORIENTATION_ERRORS:
        raise ValueError(f"orientation must be one of {ORIENTATION_ERRORS}, got {orientation!r}")
    t, rows = task_rows(target, rows)
    T = fkine(robot, q)
    if t.shape == (4, 4):
        if orientation == "log":
            e_o = Rotation.from_matrix(t[:3, :3] @ T[:3, :3].T).as_rotvec()
        else:
            e_o = orientation_error(T[:3, :3], t[:3, :3])
        e = np.concatenate([t[:3, 3] - T[:3, 3], e_o])
        return e[list(rows)]
    return t - T[list(rows), 3]


def _damped_step(J, e, lam, q, lo, hi) -> np.ndarray:
    """Δq = Jᵀ(JJᵀ + λ²I)⁻¹e, re-solved without the joints a limit blocks."""
    n = J.shape[1]
    free = np.ones(n, dtype=bool)
    for _ in range(2):
        Jf = J[:, free]
        dq = np.zeros(n)
        A = Jf @ Jf.T + lam * lam * np.eye(J.shape[0])
        dq[free] = Jf.T @ np.linalg.lstsq(A, e, rcond=None)[0]
        blocked = free & (((q <= lo) & (dq < 0)) | ((q >= hi) & (dq > 0)))
        if not blocked.any():
            break
        free &= ~blocked
    return dq


def damped_least_squares_ik(
    robot: Robot,
    target,
    q0: ArrayLike,
    *,
    rows=None,
    damping: float = 1e-2,
    tolerance: float = 1e-10,
    max_iterations: int = 500,
    max_step: float = 0.5,
    orientation: str = "log",
    adaptive: bool = True,
) -> IKResult:
    """Solve fkine(q) = target by damped least squares, from the guess ``q0``.

    Parameters
    ----------
    robot : Robot
    target : (4,4) pose or (m,) position
        Full pose, or world position components ``rows`` (see :func:`task_rows`).
    q0 : (n,)
        Initial guess (clamped into the joint limits).
    rows : sequence of int, optional
        Task rows: of [v; ω] for a pose target, of the position for a position target.
    damping : float
        λ in Δq = Jᵀ(JJᵀ + λ²I)⁻¹e (≥ 0; 0 gives Gauss–Newton with a pseudo-inverse).
    tolerance : float
        Convergence threshold on the residual ‖e‖.
    max_iterations : int
    max_step : float
        Largest joint change per iteration (∞-norm).
    orientation : {"log", "cross"}
        The orientation error that drives the step (see module docstring).
    adaptive : bool
        Levenberg–Marquardt schedule: λ starts at ``damping``, shrinks ×⅓ after an accepted step
        and grows ×4 after a rejected one (so it becomes Gauss–Newton near a solution and
        converges quadratically even close to a singularity). ``False`` keeps λ = ``damping``
        and halves a rejected step instead.

    Returns
    -------
    IKResult
        Not converged is reported, not raised: check ``result.converged``.
    """
    t, rows = task_rows(target, rows)
    if orientation not in ORIENTATION_ERRORS:
        raise ValueError(f"orientation must be one of {ORIENTATION_ERRORS}, got {orientation!r}")
    for name, value in (("damping", damping), ("tolerance", tolerance), ("max_step", max_step)):
        if not (np.isfinite(value) and value >= 0) or (name != "damping" and value == 0):
            raise ValueError(
                f"{name} must be a finite {'non-negative' if name == 'damping' else 'positive'} "
                f"number, got {value!r}"
            )
    if int(max_iterations) != max_iterations or max_iterations < 0:
        raise ValueError(f"max_iterations must be a non-negative integer, got {max_iterations!r}")
    lo, hi = robot.qlim[:, 0], robot.qlim[:, 1]
    q = np.clip(np.array(robot.check_q(q0, "q0"), dtype=float), lo, hi)
    if q.ndim != 1:
        raise ValueError(f"q0 must have shape ({robot.n},), got {q.shape}")
    sel = list(rows)

    def residual(qq):
        return float(np.linalg.norm(pose_error(robot, qq, t, rows, "log")))

    res = residual(q)
    iterations = 0
    lam = float(damping)
    while res > tolerance and iterations < max_iterations:
        iterations += 1
        e = pose_error(robot, q, t, rows, orientation)
        J = jacobian(robot, q)[sel]
        for _ in range(40):  # never accept a step that increases the residual
            dq = _damped_step(J, e, lam, q, lo, hi)
            big = np.max(np.abs(dq))
            if big > max_step:
                dq *= max_step / big
            q_new = np.clip(q + dq, lo, hi)
            res_new = residual(q_new)
            if res_new < res:
                if adaptive:
                    lam = max(lam / 3.0, _MIN_DAMPING)
                break
            if adaptive:
                lam = max(4.0 * lam, _MIN_DAMPING)
            else:
                e = 0.5 * e
        else:
            break  # no descent: stuck (local minimum, limit or singularity)
        q, res = q_new, res_new
    return IKResult(q=q, converged=res <= tolerance, iterations=iterations, residual=res)
