"""The reference seen through the velocity filter: the second derivative filter of ex. 4.5-1(b).

Ex. 4.5-1(b) measures positions only and uses **two** derivative filters of the same form, one
on q_k (giving v_k, used in N(q, v_k)) and one on e_k (giving ė_k directly); the alternative
ė_k = q̇_dk − v_k (4.115) "does not work". The simulator's
:class:`~armcontrol.sim.sensors.Sensors` (velocity="difference") provides the first filter. The
filter D is linear, so D[e] = D[q_d] − D[q] = D[q_d] − v_k: handing the controller D[q_d] in
place of q̇_d makes its ė = q̇_d − q̇ the book's filtered ė_k, with no change to the law.

D is the filter of ``Sensors``: d_k = [(q_d,k − q_d,k−1)/T + α d_{k−1}] / (1 + α), d_0 = 0
(the estimates are zeroed at IK = 0), pole ν = α/(1 + α).
"""

from __future__ import annotations

import math

import numpy as np

from ..trajectory.reference import Reference


class FilteredReferenceVelocity:
    """``reference`` with q̇_d replaced by D[q_d] at the sample instants kT (q_d, q̈_d unchanged).

    Only defined at t = kT (a digital controller's sample instants); other t raise ValueError.
    """

    def __init__(self, reference, period: float, alpha: float):
        if not (math.isfinite(period) and period > 0):
            raise ValueError(f"period must be > 0 s, got {period!r}")
        if not (math.isfinite(alpha) and alpha >= 0):
            raise ValueError(f"alpha must be >= 0, got {alpha!r}")
        self.reference = reference
        self.period = float(period)
        self.alpha = float(alpha)
        first = reference(0.0)
        self._q = [np.asarray(first.q, dtype=float)]
        self._d = [np.zeros_like(self._q[0])]

    def _filtered(self, k: int) -> np.ndarray:
        T, a = self.period, self.alpha
        while len(self._d) <= k:
            j = len(self._d)
            qj = np.asarray(self.reference(j * T).q, dtype=float)
            self._d.append(((qj - self._q[-1]) / T + a * self._d[-1]) / (1.0 + a))
            self._q.append(qj)
        return self._d[k]

    def __call__(self, t: float, order: int = 0) -> Reference:
        k = int(round(t / self.period))
        if k < 0 or abs(k * self.period - t) > 1e-9 * max(1.0, abs(t)):
            raise ValueError(
                f"FilteredReferenceVelocity is defined at multiples of T = {self.period} s only, "
                f"got t = {t!r}"
            )
        ref = self.reference(t, order) if order else self.reference(t)
        return Reference(q=ref.q, qd=self._filtered(k).copy(), qdd=ref.qdd, higher=ref.higher)
