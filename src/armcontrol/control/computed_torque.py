"""Computed-torque control with a PD outer loop (book §4.4.1, (4.32)–(4.37)).

τ = M̂(q)(q̈_d + K_v ė + K_p e) + N̂(q, q̇),  N̂ = V̂_m(q, q̇)q̇ + Ĝ(q) + F̂(q̇),  e = q_d − q.

With an exact model (M̂ = M, N̂ = N, no disturbance) the error obeys ë + K_v ė + K_p e = 0
(4.37). The controller's model is its own Robot; the plant may differ (payload, parameter
errors), which makes this the approximate computed-torque controller of §4.4.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..model import Robot, two_velocity
from .base import Controller, Measurement, Reference, as_gain, tracking_error


@dataclass(frozen=True, eq=False)
class ComputedTorquePD(Controller):
    """Computed torque, PD outer loop. ``model`` is the controller's (nominal) arm."""

    model: Robot
    kp: np.ndarray
    kv: np.ndarray

    @classmethod
    def create(cls, model: Robot, kp, kv) -> ComputedTorquePD:
        return cls(model=model, kp=as_gain(kp, model.n, "kp"), kv=as_gain(kv, model.n, "kv"))

    @property
    def n(self) -> int:
        return self.model.n

    def torque(
        self, t: float, measurement: Measurement, reference: Reference, state: np.ndarray
    ) -> np.ndarray:
        e, ed = tracking_error(measurement, reference)
        u = reference.qdd + self.kv @ ed + self.kp @ e
        # M̂ u + V̂_m(q, q̇) q̇ + Ĝ + F̂ in one Newton–Euler pass
        return two_velocity(self.model, measurement.q, measurement.qd, measurement.qd, u)

    def compiled_law(self) -> tuple[str, np.ndarray, np.ndarray, np.ndarray | None] | None:
        """("computed_torque", K_p, K_v, model chain): what a compiled loop needs to evaluate
        this law itself (the model as the kernels' ``chain`` array, see model/kernels.py).

        None for a subclass that overrides :meth:`torque` (its law is no longer this one).
        """
        if type(self).torque is not ComputedTorquePD.torque:
            return None
        return ("computed_torque", self.kp, self.kv, self.model.kin.chain)
