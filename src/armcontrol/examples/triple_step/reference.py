"""The triple-step paper's joint reference: IK of the end-effector path with the paper's rule.

Yu et al. 2020, §2 and §3: the reference signals y*, ẏ*, ÿ* are "obtained online by solving the
inverse kinematics". For a tip path p*(t) (here a :class:`TrigonometricPath`):

* q*(t) is the one of the four algebraic solutions (``triple_step_ik``) nearest, in Σ|Δθ_i|
  after 2π unwrapping, to the joint angles of the previous instant; at t = 0 the "previous"
  angles are the arm's initial ones q(0) (notes-triple-step §3);
* q̇* = J⁻¹ṗ*, q̈* = J⁻¹(p̈* − J̇q̇*), with the closed-form position Jacobian of the arm.

The reference is tabulated once at the control instants t_k = kT (vectorised; the branch rule
walks the samples in order), and evaluated exactly elsewhere from the previous tabulated
instant. A path that passes a singular configuration (det J ≈ 0) is refused, naming the time.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...model.arms.triple_step import triple_step_jacobian, triple_step_jacobian_dot
from ...model.inverse_kinematics.triple_step import TWO_PI, triple_step_ik_solutions
from ...trajectory import Reference
from ...trajectory.cartesian import CartesianPath


def _choose(candidates: np.ndarray, previous: np.ndarray) -> np.ndarray:
    shifted = candidates + TWO_PI * np.round((previous - candidates) / TWO_PI)
    return shifted[int(np.argmin(np.abs(shifted - previous).sum(axis=1)))]


@dataclass(frozen=True, eq=False)
class PaperReference:
    """q*, q̇*, q̈* of a tip path for the paper's arm (module docstring)."""

    path: CartesianPath
    q0: np.ndarray
    period: float
    times: np.ndarray
    table: np.ndarray  # (N, 3, 3): q, q̇, q̈ at the tabulated instants
    l2: float = 0.5
    l3: float = 0.5
    min_det: float = 1e-6

    n = 3

    @classmethod
    def create(
        cls, path: CartesianPath, q0, duration: float, period: float = 1e-3, l2=0.5, l3=0.5
    ) -> PaperReference:
        """Tabulate the reference at t_k = k·period, 0 ≤ t_k ≤ duration, starting from q0."""
        q0 = np.asarray(q0, dtype=float)
        if q0.shape != (3,) or not np.all(np.isfinite(q0)):
            raise ValueError(f"q0 must be 3 finite joint angles, got {q0!r}")
        if not (math.isfinite(period) and period > 0 and duration >= period):
            raise ValueError(f"need 0 < period <= duration, got {period!r}, {duration!r}")
        times = np.arange(int(round(duration / period)) + 1) * period
        p = np.array([path.derivative(t, 0) for t in times])
        sols = triple_step_ik_solutions(p, l2, l3)
        q = np.empty((times.size, 3))
        previous = q0
        for k in range(times.size):
            previous = q[k] = _choose(sols[k], previous)
        self = cls(path, q0, float(period), times, np.empty((times.size, 3, 3)), l2, l3)
        self.table[:, 0] = q
        self.table[:, 1:] = self._rates(times, q)
        self.table.setflags(write=False)
        return self

    def _rates(self, times: np.ndarray, q: np.ndarray) -> np.ndarray:
        pd = np.array([self.path.derivative(t, 1) for t in times])
        pdd = np.array([self.path.derivative(t, 2) for t in times])
        J = triple_step_jacobian(q, self.l2, self.l3)
        det = np.abs(np.linalg.det(J))
        if np.any(det < self.min_det):
            k = int(np.argmin(det))
            raise ValueError(
                f"the path passes a singular configuration at t = {times[k]:.6g} s "
                f"(|det J| = {det[k]:.3g}): q̇* = J⁻¹ṗ* is unbounded there"
            )
        qd = np.linalg.solve(J, pd[..., None])[..., 0]
        Jd = triple_step_jacobian_dot(q, qd, self.l2, self.l3)
        qdd = np.linalg.solve(J, (pdd - np.einsum("kij,kj->ki", Jd, qd))[..., None])[..., 0]
        return np.stack([qd, qdd], axis=1)

    def __call__(self, t: float, order: int = 0) -> Reference:
        if order:
            raise ValueError(
                f"the paper's reference gives q, q̇, q̈ only; order must be 0, got {order}"
            )
        t = float(t)
        k = t / self.period
        j = int(round(k))
        if abs(k - j) < 1e-9 and 0 <= j < self.times.size:
            row = self.table[j]
            return Reference(q=row[0].copy(), qd=row[1].copy(), qdd=row[2].copy())
        j = min(max(int(math.floor(k)), 0), self.times.size - 1)
        p = self.path.derivative(t, 0)
        q = _choose(triple_step_ik_solutions(p, self.l2, self.l3), self.table[j, 0])
        rates = self._rates(np.array([t]), q[None])[0]
        return Reference(q=q, qd=rates[0], qdd=rates[1])

    def derivative(self, t: float, k: int) -> np.ndarray:
        if k not in (0, 1, 2):
            raise ValueError(f"derivative order must be 0, 1 or 2, got {k}")
        ref = self(t)
        return (ref.q, ref.qd, ref.qdd)[k]


__all__ = ["PaperReference"]
