"""Convert a sampled Cartesian path and its derivatives to joint space (book §4.2, ex. 4.2-1).

At each sample k, with J the selected rows of the geometric Jacobian (A.3.34)–(A.3.36) and J̇
those of its time derivative (A.3.7):

    q_k  = IK(p_k)                         (4.2)–(4.6) for the two-link arm; any ``ik``
    q̇_k  = J⁻¹ ṗ_k                         from ẏ = J q̇ (A.3.3)
    q̈_k  = J⁻¹ (p̈_k − J̇ q̇_k)               from ÿ = J q̈ + J̇ q̇ (A.3.7)

The book computes only q(t) by IK and leaves q̇, q̈ unstated ("[inferred]" in ``notes-ch4.md``
P1); these are the forms its Jacobian relations give. For a redundant task (m = len(rows) < n)
J⁻¹ becomes J⁺ = Jᵀ(JJᵀ)⁻¹, q̇ is the minimum-norm rate, and q̈ is its exact time derivative,

    q̈ = J⁺(p̈ − J̇q̇) + (I − J⁺J) J̇ᵀ (JJᵀ)⁻¹ ṗ,

the second term (zero when J is square) coming from d(J⁺)/dt. Tasks with m > n are refused.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ..kinematics import jacobian, jacobian_dot, manipulability
from ..robot import Robot
from .damped_least_squares import damped_least_squares_ik, pose_error, task_rows


@dataclass(frozen=True)
class JointPath:
    """Joint-space samples of a converted Cartesian path.

    Attributes
    ----------
    q, qd, qdd : numpy.ndarray
        (N, n) positions, velocities, accelerations.
    manipulability : numpy.ndarray
        (N,) √det(J Jᵀ) of the selected rows at each sample.
    """

    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    manipulability: np.ndarray


def _as_samples(name: str, value, shape_tail: tuple[int, ...], count: int | None) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    if arr.ndim == len(shape_tail):
        arr = arr[None]
    if (
        arr.shape[1:] != shape_tail
        or (count is not None and arr.shape[0] != count)
        or arr.shape[0] == 0
    ):
        want = ("N" if count is None else str(count),) + tuple(str(s) for s in shape_tail)
        raise ValueError(
            f"{name} must have shape ({', '.join(want)}), got {np.asarray(value).shape}"
        )
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite")
    return arr


def cartesian_to_joint(
    robot: Robot,
    p,
    pd,
    pdd,
    q0: ArrayLike,
    *,
    ik: Callable | None = None,
    rows=None,
    min_manipulability: float = 1e-6,
    tolerance: float = 1e-9,
) -> JointPath:
    """Joint positions, velocities and accelerations along a sampled Cartesian path.

    Parameters
    ----------
    robot : Robot
    p : (N, m) positions or (N, 4, 4) poses
        Position path: the world position components ``rows`` (default (0, 1, 2) for m = 3;
        e.g. rows=(0, 1) and m = 2 for a planar arm). Pose path: tool poses, rows ⊂ 0–5 of
        [v; ω] (default all six).
    pd, pdd : (N, m) for a position path, (N, 6) twists [v; ω] and [v̇; ω̇] for a pose path
        World-frame first and second time derivatives of the path (for a pose path only the
        ``rows`` entries are used).
    q0 : (n,)
        Initial guess for the first sample's IK; each later sample starts from the previous q.
    ik : callable, optional
        ``ik(target, q_guess)`` returning q (n,) or an :class:`IKResult`; ``target`` is ``p[k]``.
        Default: :func:`damped_least_squares_ik` with the same rows. The result is checked:
        ‖pose_error‖ must not exceed ``tolerance``.
    rows : sequence of int, optional
        Jacobian rows of the task (see above).
    min_manipulability : float
        Samples with √det(J Jᵀ) below this raise (q̇ = J⁻¹ṗ is unbounded at a singularity).
    tolerance : float
        Largest accepted IK residual.

    Returns
    -------
    JointPath

    Raises
    ------
    ValueError
        Bad shapes; more task rows than joints; an IK failure (names the sample and residual);
        a sample near a singularity (names the sample index and the manipulability).
    """
    parr = np.asarray(p, dtype=float)
    pose_path = parr.shape[-2:] == (4, 4) and parr.ndim in (2, 3)
    if pose_path:
        parr = _as_samples("p", parr, (4, 4), None)
        N = parr.shape[0]
        _, rows = task_rows(parr[0], rows)
        pd_arr = _as_samples("pd", pd, (6,), N)[:, list(rows)]
        pdd_arr = _as_samples("pdd", pdd, (6,), N)[:, list(rows)]
    else:
        if parr.ndim not in (1, 2):
            raise ValueError(
                f"p must be (N, m) positions or (N, 4, 4) poses, got shape {parr.shape}"
            )
        parr = _as_samples("p", parr, (parr.shape[-1],), None)
        N, m = parr.shape
        _, rows = task_rows(parr[0], rows)
        pd_arr = _as_samples("pd", pd, (m,), N)
        pdd_arr = _as_samples("pdd", pdd, (m,), N)
    m, n = len(rows), robot.n
    if m > n:
        raise ValueError(
            f"rows {rows} select m = {m} task coordinates but {robot.name} has n = {n} joints; "
            f"choose at most {n} rows (e.g. rows=(0, 1) for a planar arm)"
        )
    if not (np.isfinite(min_manipulability) and min_manipulability >= 0):
        raise ValueError(
            f"min_manipulability must be a finite non-negative number, got {min_manipulability!r}"
        )
    if ik is None:

        def ik(target, guess):
            return damped_least_squares_ik(
                robot, target, guess, rows=rows, tolerance=0.1 * tolerance
            )

    sel = list(rows)
    guess = np.asarray(robot.check_q(q0, "q0"), dtype=float)
    q = np.empty((N, n))
    qd = np.empty((N, n))
    qdd = np.empty((N, n))
    w = np.empty(N)
    for k in range(N):
        sol = ik(parr[k], guess)
        if hasattr(sol, "converged") and not sol.converged:
            raise ValueError(
                f"sample {k}: IK did not converge (residual {sol.residual:.3g} after "
                f"{sol.iterations} iterations); target {parr[k].tolist()}"
            )
        qk = np.asarray(getattr(sol, "q", sol), dtype=float)
        if qk.shape != (n,):
            raise ValueError(f"sample {k}: ik returned shape {qk.shape}, expected ({n},)")
        err = float(np.linalg.norm(pose_error(robot, qk, parr[k], rows)))
        if not err <= tolerance:
            raise ValueError(
                f"sample {k}: IK solution misses the target by {err:.3g} "
                f"> tolerance {tolerance:.3g}"
            )
        w[k] = manipulability(robot, qk, rows)
        if w[k] < min_manipulability:
            raise ValueError(
                f"sample {k}: manipulability sqrt(det(J J^T)) = {w[k]:.3g} < "
                f"min_manipulability = {min_manipulability:.3g} at q = {qk.tolist()}; the path "
                "passes (near) a singularity where J^-1 is unbounded"
            )
        J = jacobian(robot, qk)[sel]
        if m == n:
            qd[k] = np.linalg.solve(J, pd_arr[k])
            Jd = jacobian_dot(robot, qk, qd[k])[sel]
            qdd[k] = np.linalg.solve(J, pdd_arr[k] - Jd @ qd[k])
        else:
            JJt = J @ J.T
            y = np.linalg.solve(JJt, pd_arr[k])
            qd[k] = J.T @ y
            Jd = jacobian_dot(robot, qk, qd[k])[sel]
            base = J.T @ np.linalg.solve(JJt, pdd_arr[k] - Jd @ qd[k])
            null = Jd.T @ y
            qdd[k] = base + null - J.T @ np.linalg.solve(JJt, J @ null)
        q[k] = qk
        guess = qk
    return JointPath(q=q, qd=qd, qdd=qdd, manipulability=w)
