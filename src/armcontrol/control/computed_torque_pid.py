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

from ..model import Robot, two_velocity
from .base import Controller, Measurement, Reference, as_gain, tracking_error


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
    def create(cls, model: Robot, kp, kv, ki, integral0=None) -> ComputedTorquePID:
        n = model.n
        z0 = np.zeros(n) if integral0 is None else np.asarray(integral0, dtype=float)
        if z0.shape != (n,) or not np.all(np.isfinite(z0)):
            raise ValueError(f"integral0 must be {n} finite numbers, got {integral0!r}")
        return cls(
            model=model,
            kp=as_gain(kp, n, "kp"),
            kv=as_gain(kv, n, "kv"),
            ki=as_gain(ki, n, "ki"),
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

    def torque(
        self, t: float, measurement: Measurement, reference: Reference, state: np.ndarray
    ) -> np.ndarray:
        e, ed = tracking_error(measurement, reference)
        a = reference.qdd + self.kv @ ed + self.kp @ e + self.ki @ state
        # M̂ a + V̂_m(q, q̇) q̇ + Ĝ + F̂ in one Newton–Euler pass
        return two_velocity(self.model, measurement.q, measurement.qd, measurement.qd, a)

    def state_rate(
        self, t: float, measurement: Measurement, reference: Reference, state: np.ndarray
    ) -> np.ndarray:
        """ε̇ = e (4.71)."""
        return reference.q - measurement.q

    def compiled_law(self):
        """("computed_torque_pid", {kp, kv, ki, chain, friction}) for a compiled loop (the law
        above with the forward-Euler ε update); None for a subclass that changes any part."""
        parts = ("torque", "state_rate", "initial_state", "discrete_update")
        if any(getattr(type(self), name) is not getattr(ComputedTorquePID, name) for name in parts):
            return None
        data = {"kp": self.kp, "kv": self.kv, "ki": self.ki, "chain": self.model.kin.chain}
        return ("computed_torque_pid", {**data, "friction": None})

    def error_system_matrix(self) -> np.ndarray:
        """The 3n × 3n matrix of (4.72) acting on [ε; e; ė] (exact model, w = 0)."""
        n = self.model.n
        eye, zero = np.eye(n), np.zeros((n, n))
        return np.block([[zero, eye, zero], [zero, zero, eye], [-self.ki, -self.kp, -self.kv]])
