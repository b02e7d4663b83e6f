"""Independent-joint PD control  τ = K_p e + K_v ė   (book §4.4, e = q_d − q)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .base import Controller, Measurement, Reference, as_gain, tracking_error


@dataclass(frozen=True, eq=False)
class PD(Controller):
    """τ = K_p e + K_v ė with e = q_d − q (4.29). Gains: scalars, vectors or matrices.

    No model, no gravity compensation: against gravity it leaves a steady offset that shrinks
    as K_p grows (ch. 4's classical joint control).
    """

    kp: np.ndarray
    kv: np.ndarray
    n: int

    @classmethod
    def create(cls, n: int, kp, kv) -> PD:
        return cls(kp=as_gain(kp, n, "kp"), kv=as_gain(kv, n, "kv"), n=n)

    def torque(
        self, t: float, measurement: Measurement, reference: Reference, state: np.ndarray
    ) -> np.ndarray:
        e, ed = tracking_error(measurement, reference)
        return self.kp @ e + self.kv @ ed

    def compiled_law(self) -> tuple[str, np.ndarray, np.ndarray, np.ndarray | None] | None:
        """("pd", K_p, K_v, None): the data a compiled loop needs to evaluate this law itself.

        None for a subclass that overrides :meth:`torque` (its law is no longer this one).
        """
        if type(self).torque is not PD.torque:
            return None
        return ("pd", self.kp, self.kv, None)
