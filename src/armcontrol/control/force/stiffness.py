"""Stiffness control (book §9.2, rebuilt table 9.2.1).

One degree of freedom (§9.2.1): a mass m against an environment spring f = k_e(x − x_e) for
x > x_e (9.1), m ẍ = τ − f (9.2), with the PD law

    τ = −k_v ẋ + k_p(x_d − x)                                              (9.3)

settles at x_ss = (k_p x_d + k_e x_e)/(k_p + k_e) (9.6) with the force
f_ss = k_p k_e/(k_p + k_e)·(x_d − x_e) (9.7) ≈ k_p(x_d − x_e) for k_e ≫ k_p (9.8): k_p is the
stiffness the arm shows the environment. (The printed (9.5) lacks the 1/s of the step inputs:
x(s) = (k_p x_d + k_e x_e)/(s(ms² + k_v s + k_p + k_e)).)

n links (§9.2.3), in the task coordinates x = h(q) of :mod:`.task` (ẋ = J q̇):

    τ = Jᵀ(q)(−K_v ẋ + K_p(x_d − x)) + G(q)                                (9.36)

With f = K_e(x − x_e) (9.35) and V = ½q̇ᵀMq̇ + ½x̃ᵀK_p x̃ + ½(x − x_e)ᵀK_e(x − x_e) (9.38) the
correct derivative is V̇ = q̇ᵀMq̈ + ½q̇ᵀṀq̇ − ẋᵀK_p(x_d − x) + ẋᵀK_e(x − x_e) (the printed
(9.39) has K_e(x_e − x), a sign error) and V̇ = −q̇ᵀF − q̇ᵀJᵀK_vJq̇ ≤ 0 (9.41), so the arm stops
where JᵀK_e(x − x_e) = JᵀK_p(x_d − x) (9.42): per task row,
x_i,ss = (K_pi x_di + K_ei x_ei)/(K_pi + K_ei) (9.43), f_i,ss = K_pi K_ei/(K_pi + K_ei)(x_di − x_ei)
(9.44), and x_i,ss = x_di in a free direction (K_ei = 0, (9.46)). The 1-DOF law is this law on a
one-joint arm (J = 1, G = 0).

The reference rows carry the task set point: ``reference[0]`` = x_d (n task coordinates, one per
task row; ignored on orientation rows, which hold the task frame's R_d). x_d is a constant of
the law's analysis (set-point control only); q̇_d, q̈_d are not read.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ...jit import kernel
from ...model import Robot
from ...model import kernels as mk
from ..base import Controller
from ..law import Law, pack, take_matrix, take_vector
from ._checks import positive_gain
from .task import TASK_HEAD, TaskFrame, task_state


@kernel
def stiffness_law(t, period, measured, reference, state, params, work):
    """τ = Jᵀ(−K_v ẋ + K_p(x_d − x)) + G(q) (9.36); params (K_p, K_v (n×n), task, chain)."""
    n = measured.q.shape[0]
    q, qd = measured.q, measured.qd
    kp, o = take_matrix(params, 0, n, n)
    kv, o = take_matrix(params, o, n, n)
    task, o = take_vector(params, o, TASK_HEAD + n)
    chain, o = take_matrix(params, o, n + 1, mk.CHAIN_WIDTH)
    x = np.empty(n)
    eo = np.empty(n)
    xdot = np.empty(n)
    jdqd = np.empty(n)
    ft = np.empty(n)
    J = np.empty((n, n))
    task_state(chain, task, q, qd, measured.force, x, eo, xdot, J, jdqd, ft)
    e = np.empty(n)
    for k in range(n):
        e[k] = reference[0, k] - x[k] if task[TASK_HEAD + k] < 3.0 else eo[k]
    F = np.empty(n)
    for k in range(n):
        s = 0.0
        for j in range(n):
            s += -kv[k, j] * xdot[j] + kp[k, j] * e[j]
        F[k] = s
    tau = work[:n]
    mk.gravity_torque(chain, q, tau)
    for i in range(n):
        s = 0.0
        for k in range(n):
            s += J[k, i] * F[k]
        tau[i] += s
    return tau, state


@dataclass(frozen=True, eq=False)
class StiffnessControl(Controller):
    """Stiffness control τ = Jᵀ(−K_v ẋ + K_p(x_d − x)) + G (9.36); 1-DOF (9.3) on a one-joint arm.

    ``model`` is the controller's arm (for J and G), ``task`` the task frame (x = h(q)); K_p is
    the stiffness the arm presents to the environment, K_v the damping (diagonal, positive
    definite per the book; any symmetric positive definite matrix is accepted).
    """

    model: Robot
    task: TaskFrame
    kp: np.ndarray
    kv: np.ndarray

    @classmethod
    def create(
        cls, model: Robot, task: TaskFrame, kp: ArrayLike, kv: ArrayLike
    ) -> StiffnessControl:
        if not isinstance(task, TaskFrame):
            raise ValueError(f"task must be a TaskFrame, got {type(task).__name__}")
        task.check(model, "StiffnessControl")
        n = model.n
        return cls(model, task, positive_gain(kp, n, "kp"), positive_gain(kv, n, "kv"))

    def steady_state(self, x_d, x_e, k_e) -> tuple[np.ndarray, np.ndarray]:
        """(x_ss, f_ss) per task row, (9.43)–(9.44) (and (9.46) where K_ei = 0), for diagonal
        K_p and an environment f = K_e(x − x_e) along the task rows."""
        kp = np.diag(self.kp)
        x_d, x_e, k_e = (np.broadcast_to(np.asarray(v, float), kp.shape) for v in (x_d, x_e, k_e))
        x_ss = (kp * x_d + k_e * x_e) / (kp + k_e)
        f_ss = kp * k_e / (kp + k_e) * (x_d - x_e)
        return x_ss, f_ss

    def compiled_law(self) -> Law:
        params = pack(self.kp, self.kv, self.task.packed(), self.model.kin.chain)
        return Law(stiffness_law, params, work_size=self.model.n, name="StiffnessControl")


__all__ = ["StiffnessControl", "stiffness_law"]
