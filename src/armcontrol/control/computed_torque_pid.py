"""Computed-torque control with a PID outer loop (book §4.4.3, (4.68)–(4.72)).

τ = M̂(q)(q̈_d + K_v ė + K_p e + K_i ε) + N̂(q, q̇),  ε̇ = e,  e = q_d − q   (4.69), (4.71)

with the plant M q̈ + N = τ − τ_d (4.28). With an exact model (M̂ = M, N̂ = N) the error obeys

    ë + K_v ė + K_p e + K_i ε = w,  w = M⁻¹ τ_d                             (4.70)

i.e. d/dt [ε; e; ė] = [[0, I, 0], [0, 0, I], [−K_i, −K_p, −K_v]] [ε; e; ė] + [0; 0; I] w (4.72),
so a constant disturbance at a set point is rejected with zero steady-state error (the PD loop
leaves e = K_p⁻¹ M⁻¹ τ_d). The printed (4.68)–(4.70) write "∫ e t" for ∫ e dt (notes-ch4 §5 #13).

The integral ε is the controller's explicit internal state: :meth:`state_rate` returns e, so the
law runs in a continuous simulation (ε integrated with the plant) and digitally (the base class
advances ε_{k+1} = ε_k + T e_k, forward Euler, book §4.5.1 (4.110)).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ..jit import kernel
from ..model import Robot
from ..model import kernels as mk
from .base import Controller, Measurement, Reference, check_gain
from .computed_torque import model_torque
from .law import Law, pack, take_matrix


@kernel
def computed_torque_pid_law(t, period, measured, reference, state, params, work):
    """τ = M̂(q)(q̈_d + K_v ė + K_p e + K_i ε) + N̂(q, q̇) + c arctan(k q̇) and ε̇ = e (4.69),
    (4.71); params (K_p, K_v, K_i, model, rows of a smooth friction (c_i, k) or none: the
    triple-step controller's reduced form (17) adds the paper's)."""
    n = measured.q.shape[0]
    kp, o = take_matrix(params, 0, n, n)
    kv, o = take_matrix(params, o, n, n)
    ki, o = take_matrix(params, o, n, n)
    chain, o = take_matrix(params, o, n + 1, mk.CHAIN_WIDTH)
    nf = int(params[o])
    fr, o = take_matrix(params, o + 1, nf, 2)
    acc = work[:n]
    tau = work[n : 2 * n]
    rate = work[2 * n : 3 * n]
    for i in range(n):
        s = reference[2, i]
        for j in range(n):
            s += kv[i, j] * (reference[1, j] - measured.qd[j])
            s += kp[i, j] * (reference[0, j] - measured.q[j])
            s += ki[i, j] * state[j]
        acc[i] = s
        rate[i] = reference[0, i] - measured.q[i]
    model_torque(chain, measured.q, measured.qd, acc, tau)
    for i in range(nf):
        tau[i] += fr[i, 0] * np.arctan(fr[i, 1] * measured.qd[i])
    return tau, rate


def pid_law(
    model: Robot, kp: ArrayLike, kv: ArrayLike, ki: ArrayLike, friction_table=None, name=""
) -> Law:
    """The computed-torque PID law on ``model`` (gains n × n; ``friction_table`` (n, 2))."""
    fr = np.zeros((0, 2)) if friction_table is None else np.asarray(friction_table, dtype=float)
    params = pack(kp, kv, ki, model.kin.chain, fr.shape[0], fr)
    n = model.n
    return Law(computed_torque_pid_law, params, n, "rate", 3 * n, name=name)


@dataclass(frozen=True, eq=False)
class ComputedTorquePID(Controller):
    """Computed torque, PID outer loop (4.69). ``model`` is the controller's (nominal) arm.

    State: ε = ∫ e dt (n entries, zero at t0 unless ``integral0`` is given).
    """

    model: Robot
    kp: np.ndarray
    kv: np.ndarray
    ki: np.ndarray
    integral0: np.ndarray

    @classmethod
    def create(
        cls,
        model: Robot,
        kp: ArrayLike,
        kv: ArrayLike,
        ki: ArrayLike,
        integral0=None,
        *,
        allow_unstable: bool = False,
    ) -> ComputedTorquePID:
        """Gains K_p, K_v, K_i > 0 (:data:`~.base.POSITIVE_GAIN`); ``allow_unstable=True``
        accepts any finite gains."""
        n = model.n
        z0 = np.zeros(n) if integral0 is None else np.asarray(integral0, dtype=float)
        if z0.shape != (n,) or not np.all(np.isfinite(z0)):
            raise ValueError(f"integral0 must be {n} finite numbers, got {integral0!r}")
        return cls(
            model=model,
            kp=check_gain(kp, n, "kp", allow_unstable=allow_unstable),
            kv=check_gain(kv, n, "kv", allow_unstable=allow_unstable),
            ki=check_gain(ki, n, "ki", allow_unstable=allow_unstable),
            integral0=z0,
        )

    @property
    def n(self) -> int:
        return self.model.n

    def state_size(self) -> int:
        return self.model.n

    def state_names(self) -> list[str]:
        return [f"integral_e{i + 1}" for i in range(self.model.n)]

    def initial_state(
        self, t0: float, measurement: Measurement, reference: Reference
    ) -> np.ndarray:
        return self.integral0.copy()

    def compiled_law(self) -> Law:
        """τ as above, ε̇ = e: the base class advances ε_{k+1} = ε_k + T e_k digitally."""
        return pid_law(self.model, self.kp, self.kv, self.ki, name="ComputedTorquePID")

    def error_system_matrix(self) -> np.ndarray:
        """The 3n × 3n matrix of (4.72) acting on [ε; e; ė] (exact model, w = 0)."""
        n = self.model.n
        eye, zero = np.eye(n), np.zeros((n, n))
        return np.block([[zero, eye, zero], [zero, zero, eye], [-self.ki, -self.kp, -self.kv]])
