"""Virtual-robot (task-space) robust controller (book §5.4, thm 5.4-1, Gu & Loh 1988; table 5.4.1).

Task coordinates (5.156) y = h(q), (5.157) ẏ = J q̇, (5.158) ÿ = J q̈ + J̇q̇. The law
(5.160)–(5.161) with ν in task space mapped to a joint acceleration (the printed (5.161) uses
ν directly in the joint-space (5.160); J⁻¹(ν − J̇q̇) is needed, notes-ch5-6 §5 #23):

    τ = M̂(q) J⁻¹(q)(ν − J̇q̇) + N(q, q̇),   ν = ÿ_d + K_v ė_y + K_p e_y,   e_y = y_d − y.

With M̂ = M the task error obeys ë_y + K_v ė_y + K_p e_y = 0 exactly. With M = M̂ + M̃ (5.159),
thm 5.4-1 gives L∞ stability if ‖M⁻¹M̃‖ ≤ a < 1 (5.162), ÿ_d = 0 (5.163) and
‖K_p‖ ≥ α0/(1 − a) (5.164) (:func:`virtual_robot_condition`; α0 is undefined in §5.4 — the
bound of the perturbation as in (5.17)).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ...model import Robot, fkine, jacobian, jacobian_dot_qd, two_velocity
from ..base import Controller, Measurement, Reference, as_gain
from .feedback_linearisation import as_nominal
from .nominal_model import NominalModel


@dataclass(frozen=True, eq=False)
class TaskMap:
    """y = h(q), J(q) = ∂h/∂q (square), J̇(q, q̇)q̇."""

    position: Callable
    jacobian: Callable
    jacobian_dot_qd: Callable

    @classmethod
    def tool_position(cls, robot: Robot, rows) -> TaskMap:
        """Rows (of x, y, z = 0, 1, 2) of the tool position; len(rows) must equal robot.n."""
        rows = tuple(int(r) for r in rows)
        if len(rows) != robot.n or any(r not in (0, 1, 2) for r in rows):
            raise ValueError(f"rows must be {robot.n} distinct position rows in 0..2, got {rows}")
        idx = list(rows)
        return cls(
            position=lambda q: fkine(robot, q)[:3, 3][idx],
            jacobian=lambda q: jacobian(robot, q)[idx],
            jacobian_dot_qd=lambda q, qd: jacobian_dot_qd(robot, q, qd)[idx],
        )


@dataclass(frozen=True, eq=False)
class VirtualRobot(Controller):
    """τ = M̂ J⁻¹(ÿ_d + K_v ė_y + K_p e_y − J̇q̇) + N (table 5.4.1, corrected per §5 #23).

    ``nominal`` gives M̂ (Robot or constant matrix); ``model`` the exact N = V_m q̇ + G + F;
    ``task_reference(t)`` → (y_d, ẏ_d, ÿ_d). The joint reference passed to :meth:`torque` is
    not used.
    """

    nominal: NominalModel
    model: Robot
    task: TaskMap
    kp: np.ndarray
    kv: np.ndarray
    task_reference: Callable

    @classmethod
    def create(cls, nominal, model: Robot, task: TaskMap, kp, kv, task_reference) -> VirtualRobot:
        if not callable(task_reference):
            raise ValueError(
                f"task_reference must be a callable t -> (y_d, ẏ_d, ÿ_d), got {task_reference!r}"
            )
        nom = as_nominal(nominal, model.n)
        return cls(
            nom, model, task, as_gain(kp, model.n, "kp"), as_gain(kv, model.n, "kv"), task_reference
        )

    def task_error(self, t: float, q, qd) -> tuple[np.ndarray, np.ndarray]:
        """e_y = y_d − h(q), ė_y = ẏ_d − J q̇."""
        yd, yd_dot, _ = self.task_reference(t)
        return np.asarray(yd) - self.task.position(q), np.asarray(yd_dot) - self.task.jacobian(
            q
        ) @ qd

    def torque(
        self, t: float, measurement: Measurement, reference: Reference, state: np.ndarray
    ) -> np.ndarray:
        q, qd = measurement.q, measurement.qd
        yd, yd_dot, yd_ddot = (np.asarray(v, dtype=float) for v in self.task_reference(t))
        jac = self.task.jacobian(q)
        ey, eyd = yd - self.task.position(q), yd_dot - jac @ qd
        nu = yd_ddot + self.kv @ eyd + self.kp @ ey
        qdd = np.linalg.solve(jac, nu - self.task.jacobian_dot_qd(q, qd))
        n_term = two_velocity(self.model, q, qd, qd, np.zeros(self.model.n))  # N(q, q̇)
        return self.nominal.inertia(q) @ qdd + n_term


def virtual_robot_condition(a: float, alpha0: float, kp) -> bool:
    """Thm 5.4-1: a < 1 (5.162) and ‖K_p‖₂ ≥ α0/(1 − a) (5.164)."""
    k = np.atleast_2d(np.asarray(kp, dtype=float))
    return bool(a < 1.0 and np.linalg.norm(k, 2) >= alpha0 / (1.0 - a))
