"""Closed-form inverse kinematics of the triple-step paper's 3-DOF arm (Yu et al. 2020, §2).

The arm (``arms.triple_step``) has tip position, eq. (3) with its bracket corrected,
x = cos θ1 (l2 c2 + l3 c23), y = sin θ1 (l2 c2 + l3 c23), z = l2 s2 + l3 s23.
The paper's algebraic solution gives four inverse solutions

    θ'_1 = (θ'11, θ'21, θ'31),  θ'_2 = (θ'11, θ'23, θ'32),
    θ'_3 = (θ'12, θ'22, θ'31),  θ'_4 = (θ'12, θ'24, θ'32),

with ρ = √(x² + y²), c3 = (x² + y² + z² − l2² − l3²)/(2 l2 l3), s31 = +√(1 − c3²), s32 = −s31,
arctan(a, b) = atan2(a, b) (these symbols are used but not defined in the paper, notes row 8), and

    θ'11 = atan2(y, x),   θ'12 = atan2(−y, −x),   θ'3k = atan2(s3k, c3),
    θ'21 = atan2(z(l2 + l3c3) − l3 s31 ρ,  (l2 + l3c3) ρ + z l3 s31),
    θ'22 = atan2(z(l2 + l3c3) + l3 s31 ρ, −(l2 + l3c3) ρ + z l3 s31),
    θ'23 = atan2(z(l2 + l3c3) − l3 s32 ρ,  (l2 + l3c3) ρ + z l3 s32),
    θ'24 = atan2(z(l2 + l3c3) + l3 s32 ρ, −(l2 + l3c3) ρ + z l3 s32).

Correction: the paper prints θ'23 with ``z l3 s31`` in its second argument; θ'23 belongs to the
elbow-flipped (s32) branch, and with s31 the solution θ'_2 does not reach p (notes row 7; proven in
``tests/model/inverse_kinematics/test_triple_step_ik.py``).

Branch choice (§2, after the formulas): "the solution whose sum of absolute joint-angle
differences to the previous instant is smallest". :func:`triple_step_ik` applies it after
shifting each candidate by the multiple of 2π nearest the previous angles, so a reference that
winds past the atan2 cut at ±π stays continuous (the paper does not say; without this a full
turn about the base would jump by 2π).
"""

from __future__ import annotations

import math

import numpy as np

TWO_PI = 2.0 * math.pi


class UnreachableError(ValueError):
    """The requested tip position lies outside the arm's workspace |l2 − l3| ≤ ‖p‖ ≤ l2 + l3."""


def check_link_lengths(l2: float, l3: float) -> tuple[float, float]:
    """(l2, l3) as floats, refused unless finite and > 0 (naming the length)."""
    out = []
    for name, value in (("l2", l2), ("l3", l3)):
        value = float(value)
        if not math.isfinite(value) or value <= 0.0:
            raise ValueError(f"{name} must be a finite length > 0, got {value!r}")
        out.append(value)
    return out[0], out[1]


def triple_step_ik_solutions(
    p, l2: float = 0.5, l3: float = 0.5, *, tol: float = 1e-9
) -> np.ndarray:
    """The four inverse solutions θ'_1 … θ'_4 of the paper (§2), corrected θ'23.

    Parameters
    ----------
    p : array (..., 3)
        Tip position(s) (x, y, z) in the base frame, m.
    l2, l3 : float
        Link lengths (m); table 1: 0.5, 0.5.
    tol : float
        Points with |c3| ≤ 1 + tol are accepted (and c3 clipped to ±1: the arm fully
        stretched or folded, where pairs of solutions coincide).

    Returns
    -------
    array (..., 4, 3)
        Row k is θ'_{k+1} = (θ1, θ2, θ3), each angle in (−π, π].

    Raises
    ------
    UnreachableError
        If a point is outside the workspace |l2 − l3| ≤ ‖p‖ ≤ l2 + l3 (beyond ``tol``).
    """
    l2, l3 = check_link_lengths(l2, l3)
    p = np.asarray(p, dtype=float)
    if p.shape[-1:] != (3,):
        raise ValueError(f"p must have length 3 (x, y, z) on its last axis, got shape {p.shape}")
    if not np.all(np.isfinite(p)):
        raise ValueError(f"p must be finite, got {p.tolist()}")
    x, y, z = p[..., 0], p[..., 1], p[..., 2]
    rho2 = x * x + y * y
    c3 = (rho2 + z * z - l2 * l2 - l3 * l3) / (2.0 * l2 * l3)
    bad = np.abs(c3) > 1.0 + tol
    if np.any(bad):
        first = int(np.argmax(np.ravel(bad)))
        point = p.reshape(-1, 3)[first]
        dist = float(np.linalg.norm(point))
        where = (
            f" (index {tuple(int(i) for i in np.unravel_index(first, bad.shape))})"
            if p.ndim > 1
            else ""
        )
        raise UnreachableError(
            f"p = {point.tolist()}{where} is unreachable: its distance from the shoulder "
            f"{dist:.6g} m is outside [|l2 − l3|, l2 + l3] = [{abs(l2 - l3):.6g}, {l2 + l3:.6g}] m"
        )
    c3 = np.clip(c3, -1.0, 1.0)
    rho = np.sqrt(rho2)
    s31 = np.sqrt(np.maximum(0.0, 1.0 - c3 * c3))
    s32 = -s31
    k1 = l2 + l3 * c3
    t11 = np.arctan2(y, x)
    t12 = np.arctan2(-y, -x)
    t31 = np.arctan2(s31, c3)
    t32 = np.arctan2(s32, c3)
    t21 = np.arctan2(z * k1 - l3 * s31 * rho, k1 * rho + z * l3 * s31)
    t22 = np.arctan2(z * k1 + l3 * s31 * rho, -k1 * rho + z * l3 * s31)
    t23 = np.arctan2(z * k1 - l3 * s32 * rho, k1 * rho + z * l3 * s32)  # printed: z l3 s31
    t24 = np.arctan2(z * k1 + l3 * s32 * rho, -k1 * rho + z * l3 * s32)
    rows = [(t11, t21, t31), (t11, t23, t32), (t12, t22, t31), (t12, t24, t32)]
    return np.stack([np.stack(r, axis=-1) for r in rows], axis=-2)


def triple_step_ik(
    p, q_previous, l2: float = 0.5, l3: float = 0.5, *, tol: float = 1e-9, unwrap: bool = True
) -> np.ndarray:
    """The inverse solution nearest the previous joint angles (the paper's rule, §2).

    Among the four solutions of :func:`triple_step_ik_solutions` pick the one minimising
    Σ_i |θ_i − θ_prev,i|. With ``unwrap`` (default) each candidate is first shifted, joint by
    joint, by the multiple of 2π nearest ``q_previous``, and that shifted solution is returned,
    so q stays continuous along a path. Ties go to the lower index (θ'_1 first).

    On the base axis (x = y = 0) θ1 is free; it is then taken as q_previous[0] (θ'_1, θ'_2) and
    q_previous[0] + π (θ'_3, θ'_4), so crossing the axis does not spin joint 1.

    Parameters
    ----------
    p : array (3,)
        Tip position (m).
    q_previous : array (3,)
        Joint angles at the previous instant (at t = 0: the initial joint angles).
    l2, l3 : float
        Link lengths (m).

    Raises
    ------
    UnreachableError
        If p is outside the workspace.
    """
    q_previous = np.asarray(q_previous, dtype=float)
    if q_previous.shape != (3,) or not np.all(np.isfinite(q_previous)):
        raise ValueError(
            f"q_previous must be 3 finite joint angles, got {np.asarray(q_previous).tolist()}"
        )
    p = np.asarray(p, dtype=float)
    if p.shape != (3,):
        raise ValueError(f"p must have shape (3,), got {p.shape}")
    candidates = triple_step_ik_solutions(p, l2, l3, tol=tol)
    if math.hypot(p[0], p[1]) <= 1e-12 * (float(l2) + float(l3)):
        candidates[:2, 0] = q_previous[0]
        candidates[2:, 0] = q_previous[0] + math.pi
    if unwrap:
        candidates = candidates + TWO_PI * np.round((q_previous - candidates) / TWO_PI)
    cost = np.abs(candidates - q_previous).sum(axis=1)
    return candidates[int(np.argmin(cost))]
