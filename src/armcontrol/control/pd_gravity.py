"""PD plus gravity compensation (book §4.4.5, (4.78)–(4.89), Theorem 4.1), sign corrected.

    τ = K_v ė + K_p e + Ĝ(q),  e = q_d − q.

The translation prints τ = −K_v ė − K_p e + G (4.78), (4.88): that is positive feedback and the
closed loop diverges (notes-ch4 §5 #16; tests/control/test_pd_gravity.py shows it). The sign used
here is the one Theorem 4.1's proof needs: with Ĝ = G, q̈_d = 0 and no disturbance the closed loop is

    M q̈ + V_m q̇ + K_v q̇ − K_p e = 0       ((4.80), corrected: the text prints + K_p e, §5 #17)

and V = ½ q̇ᵀ M q̇ + ½ eᵀ K_p e (4.81) has V̇ = ½ q̇ᵀ(Ṁ − 2V_m)q̇ − q̇ᵀ K_v q̇ = −q̇ᵀ K_v q̇ ≤ 0
(4.83)–(4.84), so a set point is reached (LaSalle). For a moving q_d the error only stays bounded,
shrinking as the gains grow (ex. 4.4-3). The law is the approximate computed torque (4.73) with
M̂ = I, N̂ = G − q̈_d.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..model import Robot, gravity, inertia
from .base import Controller, Measurement, Reference, as_gain, tracking_error


@dataclass(frozen=True, eq=False)
class PDGravity(Controller):
    """τ = K_v ė + K_p e + Ĝ(q) with Ĝ from ``model`` (the controller's arm).

    ``create`` refuses gains that are not symmetric positive definite (Theorem 4.1 needs
    K_p = K_pᵀ > 0 and K_v > 0).
    """

    model: Robot
    kp: np.ndarray
    kv: np.ndarray

    @classmethod
    def create(cls, model: Robot, kp, kv) -> PDGravity:
        kp_, kv_ = as_gain(kp, model.n, "kp"), as_gain(kv, model.n, "kv")
        for name, k in (("kp", kp_), ("kv", kv_)):
            _require_positive_definite(name, k)
        return cls(model=model, kp=kp_, kv=kv_)

    @property
    def n(self) -> int:
        return self.model.n

    def torque(
        self, t: float, measurement: Measurement, reference: Reference, state: np.ndarray
    ) -> np.ndarray:
        e, ed = tracking_error(measurement, reference)
        return self.kv @ ed + self.kp @ e + gravity(self.model, measurement.q)

    def lyapunov(self, q, qd, q_desired) -> float:
        """V = ½ q̇ᵀ M(q) q̇ + ½ eᵀ K_p e (4.81), M from the controller's model."""
        q, qd = np.asarray(q, dtype=float), np.asarray(qd, dtype=float)
        e = np.asarray(q_desired, dtype=float) - q
        return 0.5 * float(qd @ inertia(self.model, q) @ qd) + 0.5 * float(e @ self.kp @ e)


def _require_positive_definite(name: str, k: np.ndarray) -> None:
    if not np.allclose(k, k.T, rtol=1e-12, atol=0.0) or np.min(np.linalg.eigvalsh(k)) <= 0:
        raise ValueError(
            f"gain {name} must be symmetric positive definite (Theorem 4.1), got {k.tolist()}"
        )
