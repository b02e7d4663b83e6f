"""Craig's adaptive computed-torque controller (book §6.2, 表 6.1, (6.19)–(6.38)).

    τ = M̂(θ̂)(q̈_d + K_v ė + K_p e) + V̂_m(q, q̇)q̇ + Ĝ + F̂                     (6.19), 表 6.1
    θ̂̇ = Γ W_θ(q, q̇, q̈)ᵀ M̂(θ̂)⁻¹ Bᵀ P x,  x = [e; ė]                           (6.34)
    A = [[0, I], [−K_p, −K_v]],  B = [0; I],  AᵀP + PA = −Q                    (6.25), (6.31)

with W_θ θ + τ₀ = M(q)q̈ + V_m(q, q̇)q̇ + G + F from the parametrisation (φ = φ₀ + Bθ; for the
two-link arm and θ = (m1, m2), W_θ is the W of (6.8)–(6.10), corrected, notes-ch5-6 §5 #26).
The plant M q̈ + N = τ gives M̂(ë + K_v ė + K_p e) = W_θ θ̃, so ẋ = Ax + BM̂⁻¹W_θ θ̃ (6.24; the
printed (6.7) drops BM̂⁻¹, §5 #25) and V = ½xᵀPx + ½θ̃ᵀΓ⁻¹θ̃ (6.26) has V̇ = −½xᵀQx (6.33).
Corrections: (6.32) prints φ̃̇ = +ΓWᵀM̂⁻¹BᵀPx; it is −, so θ̂̇ = + as in 表 6.1 (§5 #28). The
printed Q of ex. 6.2-2 (6.42) is wrong: for P = [[(k_p + k_v/2)I, ½I], [½I, I]] (6.40),
Q = diag(k_p I, (2k_v − 1)I) (§5 #29), which is this class's default Q (for diagonal gains),
and then BᵀPx = ė + ½e (§5 #30). 表 6.1 omits F̂; it is included here (it is zero for a
friction-free model).

**The acceleration q̈.** The update needs the joint acceleration, which the book assumes is
measured. Two honest sources are offered:

* ``acceleration="measured"`` (default): the measurement must carry ``qdd`` (an
  accelerometer; :func:`armcontrol.sim.simulate` supplies the plant's q̈ to the state update
  of a controller with ``needs_acceleration``); without it the update refuses to run. This is
  the book's law, and the Lyapunov identity above holds exactly.
* ``acceleration="filtered"``: q̈ is estimated by a first-order dirty derivative of q̇,
  ż = ω(q̇ − z), q̈̂ = ω(q̇ − z) (z(0) = q̇(0)), an extra controller state of n entries. This
  runs in any loop but is an approximation: V̇ = −½xᵀQx no longer holds exactly, and the
  estimate is biased by the filter lag (O(q⃛/ω)).

Not offered: computing q̈ from the model, q̈̂ = M̂⁻¹(τ − N̂), which would make W_θθ̃ vanish
identically and the law would never adapt.

**Invertibility of M̂.** Craig resets θ̂ into a known region (prose after (6.38)); the region is
not given. Give ``projection`` (a :class:`~.projection.BoxProjection`, e.g. ex. 6.2-1's a priori
ranges 0.8 ± 0.05, 2.3 ± 0.1 kg): the rate is projected, the torque and update use θ̂ clipped
into the box, a digital update resets into it. Without it the transient of ex. 6.2-2 drives
det M̂ through 0 (notes §2, ex. 6.2-2), and the law raises when M̂ is singular.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import solve_continuous_lyapunov

from ...model import Robot
from ..base import Controller, Measurement, Reference, as_gain, tracking_error
from .parametrisation import LinearParametrisation
from .projection import BoxProjection, require_diagonal
from .slotine_li import check_positive_definite, check_theta

ACCELERATION_SOURCES = ("measured", "filtered")


#: Former name of a measurement with ``qdd``; :class:`~armcontrol.control.base.Measurement`
#: carries ``qdd`` itself now.
MeasurementWithAcceleration = Measurement


def error_system(kp: np.ndarray, kv: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A = [[0, I], [−K_p, −K_v]], B = [0; I] of (6.25)."""
    n = kp.shape[0]
    eye, zero = np.eye(n), np.zeros((n, n))
    return np.block([[zero, eye], [-kp, -kv]]), np.vstack([zero, eye])


@dataclass(frozen=True, eq=False)
class AdaptiveComputedTorque(Controller):
    """Craig's adaptive computed torque (表 6.1). State: θ̂ (p), then z (n) if filtered.

    ``kp``, ``kv`` (n×n), ``gamma`` Γ (p×p), ``q`` the Lyapunov Q (2n×2n), ``p`` its P.
    """

    parametrisation: LinearParametrisation
    kp: np.ndarray
    kv: np.ndarray
    gamma: np.ndarray
    theta0: np.ndarray
    q: np.ndarray
    p: np.ndarray
    projection: BoxProjection | None = None
    acceleration: str = "measured"
    bandwidth: float = 200.0

    @classmethod
    def create(
        cls,
        parametrisation: LinearParametrisation,
        kp,
        kv,
        gamma,
        theta0=None,
        *,
        q=None,
        projection: BoxProjection | None = None,
        acceleration: str = "measured",
        bandwidth: float = 200.0,
    ) -> AdaptiveComputedTorque:
        """Validate; P solves AᵀP + PA = −Q (scipy). Default Q = diag(K_p, 2K_v − I), whose P
        is (6.40) for diagonal gains; it needs K_v > ½I, else give ``q``."""
        n, npar = parametrisation.model.n, parametrisation.size
        kp, kv = as_gain(kp, n, "kp"), as_gain(kv, n, "kv")
        gamma = as_gain(gamma, npar, "gamma")
        for m, name in ((kp, "kp"), (kv, "kv"), (gamma, "gamma")):
            check_positive_definite(m, name)
        if q is None:
            q = np.block([[kp, np.zeros((n, n))], [np.zeros((n, n)), 2.0 * kv - np.eye(n)]])
            if np.linalg.eigvalsh(q).min() <= 0:
                raise ValueError(
                    "the default Q = diag(K_p, 2K_v − I) needs K_v > ½I; give q explicitly"
                )
        q = as_gain(q, 2 * n, "q")
        check_positive_definite(q, "q")
        A, _ = error_system(kp, kv)
        P = solve_continuous_lyapunov(A.T, -q)
        P = 0.5 * (P + P.T)
        P.setflags(write=False)
        if theta0 is None:
            theta0 = parametrisation.theta_of(parametrisation.model)
        theta0 = check_theta(theta0, npar, "theta0")
        if projection is not None:
            projection.check(npar)
            require_diagonal(gamma)
        if acceleration not in ACCELERATION_SOURCES:
            raise ValueError(
                f"acceleration must be one of {ACCELERATION_SOURCES}, got {acceleration!r}"
            )
        if not (np.isfinite(bandwidth) and bandwidth > 0):
            raise ValueError(f"bandwidth (rad/s) must be > 0, got {bandwidth!r}")
        return cls(
            parametrisation, kp, kv, gamma, theta0, q, P, projection, acceleration,
            float(bandwidth),
        )  # fmt: skip

    @property
    def n(self) -> int:
        return self.parametrisation.model.n

    @property
    def needs_acceleration(self) -> bool:
        """The book's law reads the measured q̈ (``acceleration="measured"``)."""
        return self.acceleration == "measured"

    def state_size(self) -> int:
        extra = self.n if self.acceleration == "filtered" else 0
        return self.parametrisation.size + extra

    def state_names(self) -> list[str]:
        names = [f"{name}_hat" for name in self.parametrisation.names]
        if self.acceleration == "filtered":
            names += [f"qd_filtered{i + 1}" for i in range(self.n)]
        return names

    def initial_state(
        self, t0: float, measurement: Measurement, reference: Reference
    ) -> np.ndarray:
        z0 = [measurement.qd] if self.acceleration == "filtered" else []
        return np.concatenate([self.theta0, *z0]).astype(float)

    def estimate(self, state: np.ndarray) -> np.ndarray:
        """θ̂ as the law uses it (clipped into the projection box, if any)."""
        theta = state[: self.parametrisation.size]
        return theta if self.projection is None else self.projection.clip(theta)

    def inertia_estimate(self, q, theta) -> np.ndarray:
        """M̂(q; θ̂) from the regressor: column j = Y(q, 0, 0, e_j)φ(θ̂) − Y(q, 0, 0, 0)φ(θ̂)."""
        n, zero = self.n, np.zeros(self.n)
        Y0, t0 = self.parametrisation.regressor(q, zero, zero, zero)
        base = Y0 @ theta + t0
        cols = []
        for j in range(n):
            Y, tau0 = self.parametrisation.regressor(q, zero, zero, np.eye(n)[j])
            cols.append(Y @ theta + tau0 - base)
        return np.column_stack(cols)

    def torque(
        self, t: float, measurement: Measurement, reference: Reference, state: np.ndarray
    ) -> np.ndarray:
        """τ = M̂(q̈_d + K_v ė + K_p e) + V̂_m q̇ + Ĝ + F̂ = W_θ(q, q̇, u)θ̂ + τ₀ (6.19)."""
        e, ed = tracking_error(measurement, reference)
        u = reference.qdd + self.kv @ ed + self.kp @ e
        Y, tau0 = self.parametrisation.regressor(measurement.q, measurement.qd, measurement.qd, u)
        return Y @ self.estimate(state) + tau0

    def joint_acceleration(self, measurement: Measurement, state: np.ndarray) -> np.ndarray:
        """q̈ for the update: measured, or ω(q̇ − z) from the dirty-derivative filter."""
        if self.acceleration == "filtered":
            return self.bandwidth * (measurement.qd - state[self.parametrisation.size :])
        qdd = getattr(measurement, "qdd", None)
        if qdd is None:
            raise ValueError(
                "AdaptiveComputedTorque(acceleration='measured') needs the joint acceleration: "
                "pass a Measurement with qdd (simulate supplies the plant's), or use "
                "acceleration='filtered'"
            )
        return np.asarray(qdd, dtype=float)

    def state_rate(
        self, t: float, measurement: Measurement, reference: Reference, state: np.ndarray
    ) -> np.ndarray:
        """θ̂̇ = Proj(Γ W_θᵀ M̂⁻¹ BᵀPx) (6.34); ż = ω(q̇ − z) if filtered."""
        theta = self.estimate(state)
        qdd = self.joint_acceleration(measurement, state)
        e, ed = tracking_error(measurement, reference)
        W, _ = self.parametrisation.regressor(measurement.q, measurement.qd, measurement.qd, qdd)
        bpx = self.p[self.n :, : self.n] @ e + self.p[self.n :, self.n :] @ ed  # BᵀPx
        M_hat = self.inertia_estimate(measurement.q, theta)
        try:
            z = np.linalg.solve(M_hat, bpx)
        except np.linalg.LinAlgError:
            raise ValueError(
                f"M̂(θ̂) is singular at θ̂ = {theta.tolist()}: give a projection box"
            ) from None
        rate = self.gamma @ (W.T @ z)
        if self.projection is not None:
            rate = self.projection.project_rate(state[: self.parametrisation.size], rate)
        if self.acceleration == "filtered":
            rate = np.concatenate([rate, qdd])  # ż = ω(q̇ − z) = q̈̂
        return rate

    def discrete_update(self, t, measurement, reference, state, period):
        nxt = super().discrete_update(t, measurement, reference, state, period)
        if self.projection is not None:
            npar = self.parametrisation.size
            nxt = np.concatenate([self.projection.clip(nxt[:npar]), nxt[npar:]])
        return nxt

    def lyapunov(
        self, true_robot: Robot, measurement: Measurement, reference: Reference, state,
        theta_true=None,
    ) -> float:  # fmt: skip
        """V = ½xᵀPx + ½θ̃ᵀΓ⁻¹θ̃ (6.26), θ* = theta_of(true_robot) unless ``theta_true``."""
        e, ed = tracking_error(measurement, reference)
        x = np.concatenate([e, ed])
        if theta_true is None:
            theta_true = self.parametrisation.theta_of(true_robot)
        tt = np.asarray(theta_true, dtype=float) - state[: self.parametrisation.size]
        return float(0.5 * x @ self.p @ x + 0.5 * tt @ np.linalg.solve(self.gamma, tt))


__all__ = ["AdaptiveComputedTorque", "MeasurementWithAcceleration", "error_system"]
