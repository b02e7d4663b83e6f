"""Closed-form inverse kinematics of the two-link planar RR arm (book ex. 4.2-1, (4.2)–(4.6)).

With r² = x² + y² the squared distance of the tip from the shoulder,

    C = cos θ₂ = (r² − a₁² − a₂²) / (2 a₁ a₂)              (4.3)
    D = sin θ₂ = ±√(1 − C²)                                  (4.4)
    θ₂ = atan2(D, C)                                          (4.5)
    θ₁ = atan2(y, x) − atan2(a₂ sin θ₂, a₁ + a₂ cos θ₂)       (4.6)

The translation prints "θ₂ = (D, C)" and "θ₁ = (y, x) − (…)" with the ATAN2 dropped; the forms
above restore it (``notes-ch4.md`` P1). The book computes "elbow down" and says the other sign of
D gives "elbow up": here ``elbow="down"`` is D > 0 (θ₂ ∈ (0, π), the elbow below the
shoulder-to-tip line when y points up), ``elbow="up"`` is D < 0. At (x, y) = (2.5, 1) with
a₁ = a₂ = 2, elbow down is (θ₁, θ₂) = (−0.45184, 1.66468).

A point is reachable if and only if |a₁ − a₂| ≤ r ≤ a₁ + a₂ (|C| ≤ 1).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..link import ModelError
from ..robot import Robot
from ..spatial import inverse_transform

ELBOWS = ("down", "up")

# |C| may exceed 1 by rounding at the annulus' edges (fully stretched or folded arm).
_EDGE_TOLERANCE = 1e-12


def _elbow_sign(elbow: str) -> float:
    if elbow not in ELBOWS:
        raise ValueError(
            f"elbow must be 'down' (the book's sign of D, D > 0) or 'up', got {elbow!r}"
        )
    return 1.0 if elbow == "down" else -1.0


def two_link_ik(x, y, a1: float, a2: float, elbow: str = "down") -> np.ndarray:
    """Joint angles (θ₁, θ₂) placing the tip of a planar RR arm at (x, y), (4.2)–(4.6).

    Parameters
    ----------
    x, y : float or array_like
        Tip position(s) in the shoulder frame (broadcast against each other).
    a1, a2 : float
        Link lengths (> 0).
    elbow : {"down", "up"}
        "down" is the book's branch, D = sin θ₂ > 0; "up" is D < 0.

    Returns
    -------
    numpy.ndarray
        Shape ``broadcast(x, y).shape + (2,)``: the last axis holds (θ₁, θ₂).

    Raises
    ------
    ValueError
        If a point lies outside the reachable annulus |a₁ − a₂| ≤ r ≤ a₁ + a₂ (the message names
        the first such point and the annulus), or for a bad link length or elbow.
    """
    sign = _elbow_sign(elbow)
    for name, value in (("a1", a1), ("a2", a2)):
        if not (np.isfinite(value) and value > 0):
            raise ValueError(f"{name} must be a positive finite link length, got {value!r}")
    x, y = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
    r2 = x * x + y * y
    C = (r2 - a1 * a1 - a2 * a2) / (2.0 * a1 * a2)
    bad = ~(np.abs(C) <= 1.0 + _EDGE_TOLERANCE)  # also catches NaN
    if np.any(bad):
        idx = tuple(int(i) for i in np.argwhere(bad)[0])
        px, py = float(x[idx]), float(y[idx])
        where = f" (sample {idx if len(idx) > 1 else idx[0]})" if x.ndim else ""
        raise ValueError(
            f"point (x, y) = ({px:.6g}, {py:.6g}){where} is unreachable: its distance "
            f"r = {math.hypot(px, py):.6g} from the shoulder lies outside the reachable annulus "
            f"|a1 - a2| = {abs(a1 - a2):.6g} <= r <= a1 + a2 = {a1 + a2:.6g}"
        )
    C = np.clip(C, -1.0, 1.0)
    D = sign * np.sqrt(1.0 - C * C)
    theta2 = np.arctan2(D, C)
    theta1 = np.arctan2(y, x) - np.arctan2(a2 * D, a1 + a2 * C)
    return np.stack([theta1, theta2], axis=-1)


@dataclass(frozen=True)
class TwoLinkPlanarIK:
    """The closed form (4.2)–(4.6) bound to a planar RR arm, as an ``ik`` for path conversion.

    The arm is reduced to the textbook one: the shoulder at the origin of the plane, link lengths
    ``a1`` and ``a2`` (``a2`` the distance from the elbow axis to the tool point), angle offsets
    ``theta1_offset`` / ``theta2_offset`` between the book's θᵢ and the joint variables qᵢ
    (q₁ = θ₁ − offset₁, q₂ = θ₂ − offset₂), and ``base`` the pose of the plane in the world
    (its x–y plane is the arm's plane, its origin the shoulder). Build it from a
    :class:`~armcontrol.model.Robot` with :meth:`from_robot`.

    Calling it with a target returns q (2,). A target is a world point (3,) (its component
    normal to the arm's plane is ignored), a world (x, y) pair (2,) (only when the arm's plane is
    parallel to the world x–y plane), or a 4×4 pose (its position is used).
    """

    a1: float
    a2: float
    elbow: str = "down"
    theta1_offset: float = 0.0
    theta2_offset: float = 0.0
    base: np.ndarray = None  # type: ignore[assignment]

    def __post_init__(self):
        _elbow_sign(self.elbow)
        base = np.eye(4) if self.base is None else np.array(self.base, dtype=float)
        if base.shape != (4, 4):
            raise ValueError(f"base must be a 4x4 transform, got shape {base.shape}")
        base.setflags(write=False)
        object.__setattr__(self, "base", base)

    @classmethod
    def from_robot(cls, robot: Robot, elbow: str = "down") -> TwoLinkPlanarIK:
        """The closed form for a two-joint, revolute, standard-DH arm whose axes are parallel.

        Requires α₁ = 0 (the two joint axes parallel). d₁, d₂, α₂ and the tool only move the tool
        point within or normal to the plane: the tool point seen from the elbow,
        w = (a₂, 0, d₂) + Rx(α₂)·p_tool, gives the effective second link length √(w_x² + w_y²)
        and an angle offset atan2(w_y, w_x).

        Raises
        ------
        ModelError
            If the robot is not such an arm (names the offending field).
        """
        if robot.n != 2 or robot.joint_types != "RR":
            raise ModelError(
                f"{robot.name}: two-link planar IK needs joints 'RR', got {robot.joint_types!r}"
            )
        if robot.convention != "standard":
            raise ModelError(
                f"{robot.name}: two-link planar IK needs convention 'standard', "
                f"got {robot.convention!r}"
            )
        L1, L2 = robot.links
        if abs(math.remainder(L1.alpha, 2.0 * math.pi)) > 1e-12:
            raise ModelError(
                f"{robot.name}: link 1 alpha must be 0 for parallel joint axes, got {L1.alpha!r}"
            )
        ca, sa = math.cos(L2.alpha), math.sin(L2.alpha)
        t = robot.tool[:3, 3]
        wx, wy = L2.a + t[0], ca * t[1] - sa * t[2]
        a2 = math.hypot(wx, wy)
        if abs(L1.a) == 0.0 or a2 == 0.0:
            raise ModelError(
                f"{robot.name}: two-link planar IK needs nonzero link lengths, "
                f"got a1={L1.a!r}, a2={a2!r}"
            )
        # A negative a1 is a length |a1| with the shoulder angle turned by π.
        off1 = L1.theta + (0.0 if L1.a > 0 else math.pi)
        off2 = L2.theta + math.atan2(wy, wx) - (0.0 if L1.a > 0 else math.pi)
        return cls(
            a1=abs(L1.a),
            a2=a2,
            elbow=elbow,
            theta1_offset=off1,
            theta2_offset=off2,
            base=np.asarray(robot.base),
        )

    def __call__(self, target, q_guess=None) -> np.ndarray:
        """q (2,) placing the tool point at ``target``.

        The branch is fixed by ``elbow``; ``q_guess`` only picks, per joint, the representative
        of q + 2πk nearest to it (so a sampled path stays continuous). Without it q ∈ [−π, π).
        """
        target = np.asarray(target, dtype=float)
        inv = inverse_transform(self.base)
        if target.shape == (4, 4):
            target = target[:3, 3]
        if target.shape == (3,):
            local = inv[:3, :3] @ target + inv[:3, 3]
        elif target.shape == (2,):
            if not np.allclose(np.abs(self.base[2, 2]), 1.0, atol=1e-12):
                raise ValueError(
                    "a 2-vector target (x, y) needs the arm's plane parallel to the world x-y "
                    "plane; pass the world point (3,) instead"
                )
            local = inv[:3, :3] @ np.array([target[0], target[1], self.base[2, 3]]) + inv[:3, 3]
        else:
            raise ValueError(
                "target must be a point (3,), an (x, y) pair (2,) or a 4x4 pose, "
                f"got shape {target.shape}"
            )
        theta = two_link_ik(local[0], local[1], self.a1, self.a2, self.elbow)
        q = theta - np.array([self.theta1_offset, self.theta2_offset])
        centre = np.zeros(2) if q_guess is None else np.asarray(q_guess, dtype=float)
        if centre.shape != (2,):
            raise ValueError(f"q_guess must have shape (2,), got {centre.shape}")
        return centre + np.remainder(q - centre + np.pi, 2.0 * np.pi) - np.pi
