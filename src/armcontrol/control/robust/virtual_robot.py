"""Virtual-robot (task-space) robust controller (book §5.4, thm 5.4-1, Gu & Loh 1988; table 5.4.1).

Task coordinates (5.156) y = h(q), (5.157) ẏ = J q̇, (5.158) ÿ = J q̈ + J̇q̇. The law
(5.160)–(5.161) with ν in task space mapped to a joint acceleration (the printed (5.161) uses
ν directly in the joint-space (5.160); J⁻¹(ν − J̇q̇) is needed, notes-ch5-6 §5 #23):

    τ = M̂(q) J⁻¹(q)(ν − J̇q̇) + N(q, q̇),   ν = ÿ_d + K_v ė_y + K_p e_y,   e_y = y_d − y.

With M̂ = M the task error obeys ë_y + K_v ė_y + K_p e_y = 0 exactly. With M = M̂ + M̃ (5.159),
thm 5.4-1 gives L∞ stability if ‖M⁻¹M̃‖ ≤ a < 1 (5.162), ÿ_d = 0 (5.163) and
‖K_p‖ ≥ α0/(1 − a) (5.164) (:func:`virtual_robot_condition`; α0 is undefined in §5.4 — the
bound of the perturbation as in (5.17)).

The law is the kernel :func:`virtual_robot_law`. A kernel cannot call a Python function of
time, so it runs when the task reference is the image of the joint reference the loop supplies
(``task_reference=None``: y_d = h(q_d), ẏ_d = J(q_d)q̇_d, ÿ_d = J(q_d)q̈_d + J̇(q_d, q̇_d)q̇_d)
and the task map is a Robot's tool position (:meth:`TaskMap.tool_position`). A task reference
t ↦ (y_d, ẏ_d, ÿ_d), a task map written in Python or a nominal model written in Python runs
the same law in Python.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ...jit import kernel
from ...model import Robot, fkine, jacobian, jacobian_dot_qd, two_velocity
from ...model import kernels as mk
from ...model.kernels import TOOL
from ..base import Controller, Measurement, Reference, as_gain, python_fallback
from ..law import Law, pack, take_matrix, take_vector
from .feedback_linearisation import as_nominal
from .nominal_model import NominalModel, nominal_inertia, packed_nominal, take_nominal


@dataclass(frozen=True, eq=False)
class TaskMap:
    """y = h(q), J(q) = ∂h/∂q (square), J̇(q, q̇)q̇.

    ``robot`` and ``rows`` are set by :meth:`tool_position` (h = those rows of the robot's tool
    position), which a kernel can evaluate; a map given only by its three functions has none.
    """

    position: Callable
    jacobian: Callable
    jacobian_dot_qd: Callable
    robot: Robot | None = None
    rows: tuple = ()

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
            robot=robot,
            rows=rows,
        )


@kernel
def task_kinematics(chain, rows, q, qd, y, jac, jd_qd):
    """y ← rows of the tool position p(q), jac ← rows of J_p(q), jd_qd ← rows of J̇_p(q, q̇)q̇
    (:meth:`TaskMap.tool_position`, app. A (A.3.34)–(A.3.36))."""
    n = q.shape[0]
    rw = np.empty((n, 3, 3))
    pw = np.empty((n, 3))
    mk.frames_world(chain, q, rw, pw)
    full = np.empty((6, n))
    mk.jacobian_world(chain, q, full)
    dot = np.empty((6, n))
    mk.jacobian_dot_world(chain, q, qd, dot)
    for r in range(rows.shape[0]):
        a = int(rows[r])
        p = pw[n - 1, a]
        for k in range(3):
            p += rw[n - 1, a, k] * chain[n, TOOL + 4 * k + 3]
        y[r] = p
        s = 0.0
        for j in range(n):
            jac[r, j] = full[a, j]
            s += dot[a, j] * qd[j]
        jd_qd[r] = s


@kernel
def virtual_robot_law(t, period, measured, reference, state, params, work):
    """τ = M̂(q)J⁻¹(q)(ν − J̇q̇) + N(q, q̇), ν = ÿ_d + K_v ė_y + K_p e_y, e_y = y_d − h(q)
    (table 5.4.1, (5.160)–(5.161) with the J⁻¹(ν − J̇q̇) mapping), N = V_m q̇ + G + F of the
    exact model; the task reference is the image of the joint reference: y_d = h(q_d),
    ẏ_d = J(q_d)q̇_d, ÿ_d = J(q_d)q̈_d + J̇(q_d, q̇_d)q̇_d. params (K_p, K_v, task rows, the task
    map's chain, the model's chain, nominal model)."""
    n = measured.q.shape[0]
    kp, o = take_matrix(params, 0, n, n)
    kv, o = take_matrix(params, o, n, n)
    rows, o = take_vector(params, o, n)
    task_chain, o = take_matrix(params, o, n + 1, mk.CHAIN_WIDTH)
    chain, o = take_matrix(params, o, n + 1, mk.CHAIN_WIDTH)
    nominal, o = take_nominal(params, o, n)
    yd = np.empty(n)
    jac_d = np.empty((n, n))
    jdq_d = np.empty(n)
    task_kinematics(task_chain, rows, reference[0], reference[1], yd, jac_d, jdq_d)
    y = np.empty(n)
    jac = np.empty((n, n))
    jdq = np.empty(n)
    task_kinematics(task_chain, rows, measured.q, measured.qd, y, jac, jdq)
    ey = yd - y
    ey_dot = np.empty(n)
    ydd_d = np.empty(n)
    for i in range(n):
        s, v, a = 0.0, 0.0, jdq_d[i]
        for j in range(n):
            s += jac_d[i, j] * reference[1, j]
            v += jac[i, j] * measured.qd[j]
            a += jac_d[i, j] * reference[2, j]
        ey_dot[i] = s - v
        ydd_d[i] = a
    rhs = np.empty(n)
    for i in range(n):
        s = ydd_d[i]
        for j in range(n):
            s += kv[i, j] * ey_dot[j] + kp[i, j] * ey[j]
        rhs[i] = s - jdq[i]  # ν − J̇q̇
    qdd = np.linalg.solve(jac, rhs)
    mhat = np.empty((n, n))
    nominal_inertia(nominal, measured.q, mhat)
    tau = work[:n]
    mk.rnea_two_velocity(chain, measured.q, measured.qd, measured.qd, np.zeros(n), 1.0, tau)
    mk.friction(chain, measured.qd, tau)  # N(q, q̇)
    for i in range(n):
        s = 0.0
        for j in range(n):
            s += mhat[i, j] * qdd[j]
        tau[i] += s
    return tau, state


@dataclass(frozen=True, eq=False)
class VirtualRobot(Controller):
    """τ = M̂ J⁻¹(ÿ_d + K_v ė_y + K_p e_y − J̇q̇) + N (table 5.4.1, corrected per §5 #23).

    ``nominal`` gives M̂ (Robot or constant matrix); ``model`` the exact N = V_m q̇ + G + F;
    ``task_reference(t)`` → (y_d, ẏ_d, ÿ_d), and the joint reference passed to :meth:`torque`
    is then not used. With ``task_reference`` None the task reference is the image of the
    joint reference under the task map (y_d = h(q_d), ẏ_d = J(q_d)q̇_d,
    ÿ_d = J(q_d)q̈_d + J̇(q_d, q̇_d)q̇_d): the compiled law (:func:`virtual_robot_law`), for a
    :meth:`TaskMap.tool_position` map.
    """

    nominal: NominalModel
    model: Robot
    task: TaskMap
    kp: np.ndarray
    kv: np.ndarray
    task_reference: Callable | None

    @classmethod
    def create(
        cls, nominal, model: Robot, task: TaskMap, kp: ArrayLike, kv: ArrayLike, task_reference=None
    ) -> VirtualRobot:
        if task_reference is not None and not callable(task_reference):
            raise ValueError(
                f"task_reference must be a callable t -> (y_d, ẏ_d, ÿ_d), got {task_reference!r}"
            )
        nom = as_nominal(nominal, model.n)
        return cls(
            nom, model, task, as_gain(kp, model.n, "kp"), as_gain(kv, model.n, "kv"), task_reference
        )

    def desired_task_motion(self, t: float, reference: Reference | None = None):
        """(y_d, ẏ_d, ÿ_d) at t: ``task_reference(t)``, or with none the image of the joint
        ``reference`` (a :class:`~armcontrol.trajectory.Reference` at t)."""
        if self.task_reference is not None:
            return tuple(np.asarray(v, dtype=float) for v in self.task_reference(t))
        if reference is None:
            raise ValueError(
                "this VirtualRobot takes its task reference from the joint reference: pass it"
            )
        jac = self.task.jacobian(reference.q)
        return (
            np.asarray(self.task.position(reference.q), dtype=float),
            jac @ reference.qd,
            jac @ reference.qdd + self.task.jacobian_dot_qd(reference.q, reference.qd),
        )

    def task_error(
        self, t: float, q: ArrayLike, qd: ArrayLike, reference=None
    ) -> tuple[np.ndarray, np.ndarray]:
        """e_y = y_d − h(q), ė_y = ẏ_d − J q̇ (``reference``: the joint reference at t, needed
        when the task reference is its image)."""
        yd, yd_dot, _ = self.desired_task_motion(t, reference)
        return np.asarray(yd) - self.task.position(q), np.asarray(yd_dot) - self.task.jacobian(
            q
        ) @ qd

    def compiled_law(self) -> Law | None:
        """:func:`virtual_robot_law`; None for a task reference of time, a task map or a
        nominal model written in Python."""
        n = self.model.n
        task = self.task
        nominal = packed_nominal(self.nominal)
        if self.task_reference is not None or task.robot is None or nominal is None:
            return None
        if task.robot.n != n or len(task.rows) != n:
            return None
        params = pack(
            self.kp, self.kv, np.asarray(task.rows, dtype=float), task.robot.kin.chain,
            self.model.kin.chain, nominal,
        )  # fmt: skip
        return Law(virtual_robot_law, params, work_size=n, name="VirtualRobot")

    @python_fallback
    def torque(
        self, t: float, measurement: Measurement, reference: Reference, state: np.ndarray
    ) -> np.ndarray:
        """The kernel's torque; for a task reference of time (or a task map or nominal model
        written in Python), the same law here."""
        if self.built_law() is not None:
            return super().torque(t, measurement, reference, state)
        q, qd = measurement.q, measurement.qd
        yd, yd_dot, yd_ddot = self.desired_task_motion(t, reference)
        jac = self.task.jacobian(q)
        ey, eyd = yd - self.task.position(q), yd_dot - jac @ qd
        nu = yd_ddot + self.kv @ eyd + self.kp @ ey
        qdd = np.linalg.solve(jac, nu - self.task.jacobian_dot_qd(q, qd))
        n_term = two_velocity(self.model, q, qd, qd, np.zeros(self.model.n))  # N(q, q̇)
        return self.nominal.inertia(q) @ qdd + n_term


def virtual_robot_condition(a: float, alpha0: float, kp: ArrayLike) -> bool:
    """Thm 5.4-1: a < 1 (5.162) and ‖K_p‖₂ ≥ α0/(1 − a) (5.164)."""
    k = np.atleast_2d(np.asarray(kp, dtype=float))
    return bool(a < 1.0 and np.linalg.norm(k, 2) >= alpha0 / (1.0 - a))
