"""Hybrid position/force control (book §9.3, rebuilt table 9.3.1; Raibert & Craig 1981).

The task-space dynamics ẍ = J M⁻¹(τ − V_m q̇ − G − F) + J̇q̇ − J M⁻¹Jᵀf (9.70) are linearised by

    τ = M(q)J⁻¹(q)(a − J̇(q)q̇) + V_m(q, q̇)q̇ + G(q) + F(q̇) + J_pᵀ(q) f       (9.71)

(the printed (9.71) has ẍ where it means a), so that ẍ = a (9.72), and a is split by a selection
matrix S (diagonal 0/1 in the task frame: S_ii = 1 position, 0 force; the book's index sets
x_Ti, x_Nj): a = S a_T + (I − S) a_N with

    a_T = ẍ_Td + K_Tv ė_T + K_Tp e_T,  e_T = x_Td − x_T                   (9.74)–(9.75)
    a_N = K_e⁻¹(f̈_Nd + K_Nv ė_f + K_Np e_f),  e_f = f_Nd − f_N            (9.81)–(9.82)

so ë_T + K_Tv ė_T + K_Tp e_T = 0 (9.76) and, for an environment f_N = K_e(x_N − x_e) (9.78),
ë_f + K_Nv ė_f + K_Np e_f = 0 (9.83). The force derivative is not measured: ḟ_N = K_e ẋ_N
(9.66) models it, so ė_f = ḟ_Nd − K_e ẋ_N; K_e is the controller's model of the environment's
stiffness. The contact torque is fed forward as J_pᵀ f with the measured world force f (= Jᵀ f
of (9.71) in task components), which also cancels surface friction in the position directions
(the §9.3.1 law needs the measured friction force f_2 (9.56)). Problem 9.3-3's point holds:
a_N only commands an acceleration, so out of contact (f = 0) the force loop drives the arm
towards the surface at a rate set by K_Np f_Nd / (K_Nv K_e), and on a surface that is not where
the model expects it the force loop is a position loop in disguise.

The Cartesian arm of §9.3.1 (x = q, J = I, (9.51)–(9.66)) is this law with the identity task
frame: τ₁ = m₁g + (m₁/k_e)(f̈_d1 + k_Nv ė_f + k_Np e_f) + f₁ (9.63), τ₂ = m₂(q̈_d2 + k_Tv ė + k_Tp e)
+ f₂ (9.56).

Reference rows, one entry per task row: ``reference[0..2]`` = (x_Td, ẋ_Td, ẍ_Td) on position
rows, (f_Nd, ḟ_Nd, f̈_Nd) on force rows (orientation rows: the task frame's fixed R_d, with
ω_d = reference[1], ω̇_d = reference[2] on them, normally zero).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...jit import kernel
from ...model import Robot
from ...model import kernels as mk
from ..base import Controller
from ..computed_torque import model_torque
from ..law import Law, pack, take_matrix, take_vector
from ._checks import block_diagonal, per_direction, positive_gain, selection_matrix
from .task import TASK_HEAD, TaskFrame, task_state


@kernel
def linearising_torque(chain, q, qd, J, jdqd, a, Jp, force, tau):
    """tau ← M J⁻¹(a − J̇q̇) + V_m q̇ + G + F + J_pᵀ f (9.71) / (9.95)."""
    n = q.shape[0]
    rhs = np.empty(n)
    for k in range(n):
        rhs[k] = a[k] - jdqd[k]
    acc = np.linalg.solve(J, rhs)
    model_torque(chain, q, qd, acc, tau)
    if force.shape[0] >= 3:
        for i in range(n):
            s = 0.0
            for c in range(3):
                s += Jp[c, i] * force[c]
            tau[i] += s


@kernel
def hybrid_position_force_law(t, period, measured, reference, state, params, work):
    """τ of (9.71) with a = S a_T + (I − S) a_N (9.75), (9.82); params (S, K_Tp, K_Tv, K_Np,
    K_Nv (n×n), k_e (n), task, chain)."""
    n = measured.q.shape[0]
    q, qd = measured.q, measured.qd
    S, o = take_matrix(params, 0, n, n)
    ktp, o = take_matrix(params, o, n, n)
    ktv, o = take_matrix(params, o, n, n)
    knp, o = take_matrix(params, o, n, n)
    knv, o = take_matrix(params, o, n, n)
    ke, o = take_vector(params, o, n)
    task, o = take_vector(params, o, TASK_HEAD + n)
    chain, o = take_matrix(params, o, n + 1, mk.CHAIN_WIDTH)
    x = np.empty(n)
    eo = np.empty(n)
    xdot = np.empty(n)
    jdqd = np.empty(n)
    ft = np.empty(n)
    J = np.empty((n, n))
    Jp = task_state(chain, task, q, qd, measured.force, x, eo, xdot, J, jdqd, ft)
    e = np.empty(n)
    ed = np.empty(n)
    ef = np.empty(n)
    efd = np.empty(n)
    for k in range(n):
        pos = S[k, k]
        ek = reference[0, k] - x[k] if task[TASK_HEAD + k] < 3.0 else eo[k]
        e[k] = pos * ek
        ed[k] = pos * (reference[1, k] - xdot[k])
        ef[k] = (1.0 - pos) * (reference[0, k] - ft[k])
        efd[k] = (1.0 - pos) * (reference[1, k] - ke[k] * xdot[k])
    a = np.empty(n)
    for k in range(n):
        pos = S[k, k]
        sp = reference[2, k]
        sf = reference[2, k]
        for j in range(n):
            sp += ktv[k, j] * ed[j] + ktp[k, j] * e[j]
            sf += knv[k, j] * efd[j] + knp[k, j] * ef[j]
        a[k] = sp if pos == 1.0 else sf / ke[k]
    tau = work[:n]
    linearising_torque(chain, q, qd, J, jdqd, a, Jp, measured.force, tau)
    return tau, state


@dataclass(frozen=True, eq=False)
class HybridPositionForce(Controller):
    """Hybrid position/force control (9.71), (9.75), (9.82) (module docstring).

    ``selection``: S as n numbers (1 position, 0 force per task row) or a diagonal n×n
    projection; ``environment_stiffness``: the model k_e of each force direction (> 0 there;
    ignored on position rows). Orientation rows must be position-controlled.
    """

    model: Robot
    task: TaskFrame
    selection: np.ndarray
    kp_position: np.ndarray
    kv_position: np.ndarray
    kp_force: np.ndarray
    kv_force: np.ndarray
    environment_stiffness: np.ndarray

    @classmethod
    def create(
        cls, model: Robot, task: TaskFrame, selection, kp_position, kv_position, kp_force,
        kv_force, environment_stiffness,
    ) -> HybridPositionForce:  # fmt: skip
        if not isinstance(task, TaskFrame):
            raise ValueError(f"task must be a TaskFrame, got {type(task).__name__}")
        task.check(model, "HybridPositionForce")
        n = model.n
        S = selection_matrix(selection, n)
        force_rows = np.diag(S) == 0.0
        if np.any(force_rows & ~task.position_rows):
            raise ValueError(
                "selection: orientation rows (3..5) must be position-controlled (S_ii = 1)"
            )
        gains = {
            name: positive_gain(value, n, name)
            for name, value in (
                ("kp_position", kp_position), ("kv_position", kv_position),
                ("kp_force", kp_force), ("kv_force", kv_force),
            )
        }  # fmt: skip
        for name, K in gains.items():
            block_diagonal(K, S, name)
        ke = per_direction(environment_stiffness, n, "environment_stiffness")
        if np.any(ke[force_rows] <= 0.0):
            raise ValueError(
                "environment_stiffness must be > 0 in every force-controlled direction, got "
                f"{ke.tolist()}"
            )
        ke = np.where(force_rows, ke, 1.0)  # unused on position rows
        ke.setflags(write=False)
        return cls(model, task, S, gains["kp_position"], gains["kv_position"],
                   gains["kp_force"], gains["kv_force"], ke)  # fmt: skip

    def compiled_law(self) -> Law:
        params = pack(
            self.selection, self.kp_position, self.kv_position, self.kp_force, self.kv_force,
            self.environment_stiffness, self.task.packed(), self.model.kin.chain,
        )  # fmt: skip
        return Law(hybrid_position_force_law, params, work_size=self.model.n,
                   name="HybridPositionForce")  # fmt: skip


__all__ = ["HybridPositionForce", "hybrid_position_force_law", "linearising_torque"]
