"""Composite adaptive control (Slotine & Li 1985b; book §6.6, table 6.4, (6.158)–(6.169)).

Torque as Slotine–Li (table 6.2), with e = q_d − q, r = ė + Λe, q̇_r = q̇_d + Λe,
q̈_r = q̈_d + Λė and (Y_θ, τ₀) = parametrisation.regressor(q, q̇, q̇_r, q̈_r):

    τ = Y_θ θ̂ + τ₀ + K_v r.

Update: the tracking error r *and* the prediction error of the filtered torque drive θ̂,

    θ̂̇ = P [Y_θᵀ r + W_fᵀ (τ_f − w_f0 − W_f θ̂)],      Ṗ = −P W_fᵀ W_f P,

with W_f, w_f0, τ_f from :class:`~.torque_filtering.TorqueFilter` (f = a/(s + a)). This is the
*consistent* form (notes-ch5-6 §5 items 45–46): table 6.4/(6.158) prints
θ̂̇ = Γ Y ᵀr − P W_fᵀ τ_f, where τ_f must be the prediction error W_f θ̂ − τ_f (item 45) and the
constant Γ on the tracking term does not give (6.163) with V of (6.159). With the gain P on both
terms, along the closed loop M ṙ + V_m r = Y_θ θ̃ − K_v r (6.161) and d/dt P⁻¹ = W_fᵀW_f,

    V = ½ rᵀ M r + ½ θ̃ᵀ P⁻¹ θ̃,     V̇ = −rᵀ K_v r − ½ θ̃ᵀ W_fᵀ W_f θ̃ ≤ 0      (6.163)

(θ̃ = θ − θ̂; W_f θ̃ = τ_f − w_f0 − W_f θ̂ exactly). So r, θ̃ are bounded, r ∈ L2, e → 0 (6.167),
and θ̃ᵀP⁻¹θ̃ ≤ 2V(0) with λ_min(P⁻¹) = λ_min(P₀⁻¹ + ∫W_fᵀW_f) → ∞ gives θ̃ → 0 (6.168)–(6.169);
on q_d = 1 − e^{−2t} the integral stays bounded and θ̂ stops short of θ.

``form="printed"`` runs the book's literal structure θ̂̇ = ΓY_θᵀr + P W_fᵀ(τ_f − w_f0 − W_fθ̂)
(with the item-45 sign correction, else it is no estimator at all); (6.163) does not hold for it:
V̇ contains θ̃ᵀ(P⁻¹Γ − I)Y_θᵀr of either sign, so no Lyapunov function is known.

Internal state: θ̂ (p), P stored *full* row-major (p², symmetrised when read), then the filter
states (:class:`TorqueFilter`). The filter input is the torque the law commands: in continuous
mode τ(t) is recomputed inside :meth:`state_rate` from the same state (τ depends on θ̂, not on
τ_f, so there is no algebraic loop); a digital implementation advances the state by forward
Euler (``discrete_update``) with the torque held over the sample, and applies the covariance
reset there. With actuator saturation the commanded torque is not the applied one, and the
filter should be fed the measured torque instead (not modelled here).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..base import Controller, Measurement, as_gain, tracking_error
from .least_squares import LeastSquares, spd_matrix
from .parametrisation import LinearParametrisation
from .torque_filtering import TorqueFilter

FORMS = ("consistent", "printed")


@dataclass(frozen=True, eq=False)
class CompositeAdaptive(Controller):
    """Composite adaptive controller (table 6.4), corrected; see the module docstring."""

    parametrisation: LinearParametrisation
    lam: np.ndarray
    kv: np.ndarray
    filter: TorqueFilter
    estimator: LeastSquares
    theta0: np.ndarray
    form: str = "consistent"
    gamma: np.ndarray | None = None

    @classmethod
    def create(
        cls,
        parametrisation: LinearParametrisation,
        lam,
        kv,
        *,
        bandwidth: float = 1.0,
        P0=1.0,
        theta0=None,
        form: str = "consistent",
        gamma=None,
        forgetting: float = 0.0,
        reset_below: float = 0.0,
    ) -> CompositeAdaptive:
        """Λ, K_v: n × n (scalar or diagonal accepted); ``bandwidth`` a of f = a/(s + a);
        P0 = P(0) ≻ 0 (p × p); ``gamma`` Γ (needed for ``form="printed"`` only)."""
        if not isinstance(parametrisation, LinearParametrisation):
            raise TypeError("parametrisation must be a LinearParametrisation")
        if form not in FORMS:
            raise ValueError(f"form must be one of {FORMS}, got {form!r}")
        n, p = parametrisation.model.n, parametrisation.size
        lam = as_gain(lam, n, "lam")
        kv = as_gain(kv, n, "kv")
        for name, g in (("lam", lam), ("kv", kv)):
            if np.linalg.eigvalsh(0.5 * (g + g.T))[0] <= 0:
                raise ValueError(f"gain {name} must be positive definite, got {g.tolist()}")
        if form == "printed":
            if gamma is None:
                raise ValueError("form='printed' needs the constant gain gamma (Γ)")
            gamma = spd_matrix(gamma, p, "gamma")
        elif gamma is not None:
            raise ValueError("gamma is used by form='printed' only (the consistent law uses P)")
        theta0 = np.zeros(p) if theta0 is None else np.array(theta0, dtype=float)
        if theta0.shape != (p,) or not np.all(np.isfinite(theta0)):
            raise ValueError(f"theta0 must be {p} finite numbers, got {theta0!r}")
        theta0.setflags(write=False)
        return cls(
            parametrisation,
            lam,
            kv,
            TorqueFilter.create(parametrisation, bandwidth),
            LeastSquares.create(p, P0, forgetting, reset_below),
            theta0,
            form,
            gamma,
        )

    # -- state layout ---------------------------------------------------------------------
    @property
    def p(self) -> int:
        return self.parametrisation.size

    def state_size(self) -> int:
        return self.p + self.p**2 + self.filter.size

    def state_names(self) -> list[str]:
        names = list(self.parametrisation.names)
        cov = [f"P[{names[i]},{names[j]}]" for i in range(self.p) for j in range(self.p)]
        return [*(f"{x}_hat" for x in names), *cov, *self.filter.state_names()]

    def split(self, state) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(θ̂, P (symmetrised), filter state) of an internal-state vector."""
        state = np.asarray(state, dtype=float)
        if state.shape != (self.state_size(),):
            raise ValueError(
                f"state must have {self.state_size()} entries, got shape {state.shape}"
            )
        p = self.p
        P = state[p : p + p * p].reshape(p, p)
        return state[:p], 0.5 * (P + P.T), state[p + p * p :]

    def initial_state(self, t0, measurement: Measurement, reference) -> np.ndarray:
        return np.concatenate(
            [
                self.theta0,
                np.asarray(self.estimator.P0).ravel(),
                self.filter.initial_state(measurement.q, measurement.qd),
            ]
        )

    # -- law ------------------------------------------------------------------------------
    def _signals(self, measurement, reference):
        e, ed = tracking_error(measurement, reference)
        r = ed + self.lam @ e
        Y, tau0 = self.parametrisation.regressor(
            measurement.q,
            measurement.qd,
            reference.qd + self.lam @ e,
            reference.qdd + self.lam @ ed,
        )
        return r, Y, tau0

    def torque(self, t, measurement: Measurement, reference, state) -> np.ndarray:
        theta, _, _ = self.split(state)
        r, Y, tau0 = self._signals(measurement, reference)
        return Y @ theta + tau0 + self.kv @ r

    def prediction_error(self, measurement: Measurement, state) -> np.ndarray:
        """τ_f − w_f0 − W_f θ̂ (= W_f θ̃ for the true θ)."""
        theta, _, filt = self.split(state)
        W, w0, tf = self.filter.outputs(filt, measurement.q, measurement.qd)
        return tf - w0 - W @ theta

    def state_rate(self, t, measurement: Measurement, reference, state) -> np.ndarray:
        theta, P, filt = self.split(state)
        r, Y, tau0 = self._signals(measurement, reference)
        tau = Y @ theta + tau0 + self.kv @ r
        inputs = self.filter.filter_inputs(measurement.q, measurement.qd)
        W, w0, tf = self.filter.outputs(filt, measurement.q, measurement.qd, inputs)
        residual = W @ theta + w0 - tf
        dtheta_ls, dP = self.estimator.rates(theta, P, W, residual)
        tracking = (P if self.form == "consistent" else self.gamma) @ (Y.T @ r)
        return np.concatenate(
            [
                tracking + dtheta_ls,
                dP.ravel(),
                self.filter.rate(filt, measurement.q, measurement.qd, tau, inputs),
            ]
        )

    def discrete_update(self, t, measurement, reference, state, period) -> np.ndarray:
        """Forward Euler of :meth:`state_rate`, then the covariance reset (if configured)."""
        new = state + period * self.state_rate(t, measurement, reference, state)
        if self.estimator.reset_below:
            p = self.p
            P = new[p : p + p * p].reshape(p, p)
            new[p : p + p * p] = self.estimator.reset(0.5 * (P + P.T)).ravel()
        return new

    # -- analysis -------------------------------------------------------------------------
    def lyapunov(self, measurement: Measurement, reference, state, theta_true) -> float:
        """V = ½ rᵀ M r + ½ θ̃ᵀ P⁻¹ θ̃ (6.159), with M of the model at the true θ."""
        theta, P, _ = self.split(state)
        e, ed = tracking_error(measurement, reference)
        r = ed + self.lam @ e
        Yp = self.filter.momentum_regressor(measurement.q, r)
        Mr = Yp[:, :-1] @ np.asarray(theta_true, dtype=float) + Yp[:, -1]
        err = np.asarray(theta_true, dtype=float) - theta
        return float(0.5 * r @ Mr + 0.5 * err @ np.linalg.solve(P, err))


__all__ = ["FORMS", "CompositeAdaptive"]
