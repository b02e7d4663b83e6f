"""Cartesian computed-torque control (book §4.7, (4.137)–(4.150); task-space dynamics §3.5).

Task coordinates y are the rows ``rows`` of [p; orientation] (0–2 position of the tool point,
3–5 orientation), with ẏ = J q̇ (J the selected rows of the geometric Jacobian; square and
invertible). Errors (4.137)–(4.138), (4.146)–(4.150):

    e_p = p_d − p,   e_o = ½(n × n_d + o × o_d + a × a_d) = k sin φ,   ė_y = ẏ_d − J q̇

The PD law (4.142) is written with the task-space dynamics M'(q) ÿ + N'(q, q̇) = F, τ = Jᵀ F
of (3.239)–(3.252):

    a = ÿ_d + K_v ė_y + K_p e_y,   τ = Jᵀ (M' a + N') = M J⁻¹ (a − J̇ q̇) + N      (4.142)

(the two forms are identical, tested). With an exact model ÿ = a, hence for the position
rows ë_y + K_v ė_y + K_p e_y = 0 exactly (w = J M⁻¹ τ_d: the text's (4.141) adds a spurious
−J̇q̇, notes-ch4 §5 #27). For orientation rows ė_o = ω_d − ω is the derivative of e_o only
to first order (C11), so the orientation error obeys that equation only near e_o = 0.

The Cartesian reference is a callable t ↦ (y_d, ẏ_d, ÿ_d): y_d is either a vector of
len(rows) (position rows only) or a 4×4 desired pose T_d = [n o a p; 0 0 0 1] (4.145), from
which the selected entries of [e_p; e_o] are taken; ẏ_d, ÿ_d have len(rows) entries (linear
and angular velocity/acceleration). The joint reference given to the controller is ignored.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..model import Robot, fkine
from ..model.cartesian import task_space_dynamics
from ..model.kinematics import orientation_error
from .base import Controller, Measurement, Reference, as_gain


@dataclass(frozen=True, eq=False)
class CartesianComputedTorque(Controller):
    """τ = Jᵀ(M'(ÿ_d + K_v ė_y + K_p e_y) + N') (4.142), ``model`` the controller's arm."""

    model: Robot
    rows: tuple[int, ...]
    kp: np.ndarray
    kv: np.ndarray
    cartesian_reference: Callable

    @classmethod
    def create(
        cls, model: Robot, kp, kv, cartesian_reference: Callable, rows=None
    ) -> CartesianComputedTorque:
        rows_ = tuple(range(6)) if rows is None else tuple(int(r) for r in rows)
        if len(set(rows_)) != len(rows_) or any(not 0 <= r < 6 for r in rows_):
            raise ValueError(f"rows must be distinct indices in 0..5, got {rows!r}")
        if len(rows_) != model.n:
            raise ValueError(
                f"Cartesian computed torque needs a square task Jacobian: {model.name} has "
                f"n = {model.n} joints but rows={rows_} selects {len(rows_)} task coordinates"
            )
        if not callable(cartesian_reference):
            raise ValueError("cartesian_reference must be a callable t -> (y_d, yd_d, ydd_d)")
        m = len(rows_)
        return cls(model=model, rows=rows_, kp=as_gain(kp, m, "kp"), kv=as_gain(kv, m, "kv"),
                   cartesian_reference=cartesian_reference)  # fmt: skip

    def task_error(self, q: np.ndarray, desired) -> np.ndarray:
        """e_y: the selected rows of [p_d − p; ½(n × n_d + o × o_d + a × a_d)] (4.148), (4.150)."""
        T = fkine(self.model, q)
        yd = np.asarray(desired, dtype=float)
        if yd.shape == (4, 4):
            full = np.concatenate([yd[:3, 3] - T[:3, 3], orientation_error(T[:3, :3], yd[:3, :3])])
            return full[list(self.rows)]
        if yd.shape != (len(self.rows),):
            raise ValueError(
                f"y_d must be a 4x4 pose or {len(self.rows)} numbers, got shape {yd.shape}"
            )
        if any(r > 2 for r in self.rows):
            raise ValueError("orientation rows need y_d as a 4x4 desired pose")
        return yd - T[:3, 3][list(self.rows)]

    def desired(self, t: float):
        y_d, yd_d, ydd_d = self.cartesian_reference(t)
        m = len(self.rows)
        yd_d, ydd_d = np.asarray(yd_d, dtype=float), np.asarray(ydd_d, dtype=float)
        if yd_d.shape != (m,) or ydd_d.shape != (m,):
            raise ValueError(
                f"the Cartesian reference must give ẏ_d and ÿ_d with {m} entries, got "
                f"{yd_d.shape} and {ydd_d.shape}"
            )
        return y_d, yd_d, ydd_d

    def torque(
        self, t: float, measurement: Measurement, reference: Reference, state: np.ndarray
    ) -> np.ndarray:
        q, qd = np.asarray(measurement.q, float), np.asarray(measurement.qd, float)
        y_d, yd_d, ydd_d = self.desired(t)
        dyn = task_space_dynamics(self.model, q, qd, self.rows)
        e = self.task_error(q, y_d)
        ed = yd_d - dyn.jacobian @ qd
        a = ydd_d + self.kv @ ed + self.kp @ e
        return dyn.jacobian.T @ (dyn.inertia @ a + dyn.nonlinear)
