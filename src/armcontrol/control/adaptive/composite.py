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
states (:class:`TorqueFilter`). The law is one kernel, :func:`composite_law`. The filter input
is the torque the law commands, computed in the same kernel call from the same state (τ depends
on θ̂, not on τ_f, so there is no algebraic loop); a digital implementation advances the state
by forward Euler with the torque held over the sample, and applies the covariance reset after
the step: with ``reset_below`` > 0 the kernel writes that whole digital update (a
``"next"`` law with a continuous form: the next state for a sample period T > 0, the rate in
continuous time, where the reset, an event, is not applied). With actuator saturation the
commanded torque is not the applied one, and the filter should be fed the measured torque
instead (not modelled here).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ...jit import kernel
from ..base import Controller, Measurement, as_gain, tracking_error
from ..law import Law, pack, take_matrix, take_vector
from .least_squares import LeastSquares, covariance_reset, least_squares_rates, spd_matrix
from .parametrisation import LinearParametrisation
from .slotine_li import (
    filtered_signals,
    parametrised_regressor,
    regressor_torque,
    unpack_parametrisation,
)
from .torque_filtering import (
    TorqueFilter,
    filter_inputs_kernel,
    filter_inputs_work,
    filter_rate_and_outputs,
)

FORMS = ("consistent", "printed")


@kernel
def composite_law(t, period, measured, reference, state, params, work):
    """The composite adaptive law (table 6.4, corrected), state (θ̂, P, filter states):

        τ = Y_θ θ̂ + τ₀ + K_v r,  (Y_θ, τ₀) at (q, q̇, q̇_r, q̈_r)                   (6.60)
        θ̂̇ = G Y_θᵀ r − P_s W_fᵀ (W_f θ̂ + w_f0 − τ_f),  Ṗ = λP_s − P_s W_fᵀ W_f P_s  (6.158)
        ż_p = a(Y_p − z_p),  ż_g = a(Y_g − z_g),  τ̇_f = a(τ − τ_f)                 (6.136)

    with P_s = ½(P + Pᵀ), G = P_s (consistent form) or Γ (printed form), W_f = a(Y_p − z_p) + z_g
    and the filter fed the torque τ just computed. The state output is the rate, except with a
    covariance reset (reset_below > 0) and T > 0: then it is the digital update, forward Euler
    z + T ż followed by P ← ½(P + Pᵀ), and P ← P₀ if λ_min(P) < reset_below. params (p,
    printed?, a, λ, reset_below, P₀, Λ, K_v, Γ, the parametrisation)."""
    n = measured.q.shape[0]
    p = int(params[0])
    printed = params[1] != 0.0
    a = params[2]
    forgetting = params[3]
    reset_below = params[4]
    P0, o = take_matrix(params, 5, p, p)
    lam, o = take_matrix(params, o, n, n)
    kv, o = take_matrix(params, o, n, n)
    gamma, o = take_matrix(params, o, p, p)
    basis, offset, chain, param_map, o = unpack_parametrisation(params, o, n, p)
    k = n * (p + 1)
    size = state.shape[0]
    r, w = take_vector(work, 0, n)
    qdr, w = take_vector(work, w, n)
    qddr, w = take_vector(work, w, n)
    tau0, w = take_vector(work, w, n)
    tau, w = take_vector(work, w, n)
    Y, w = take_matrix(work, w, n, 13 * n)
    Yb, w = take_matrix(work, w, n, p)
    Ps, w = take_matrix(work, w, p, p)
    Yp, w = take_matrix(work, w, n, p + 1)
    Yg, w = take_matrix(work, w, n, p + 1)
    full, w = take_matrix(work, w, n, p + 1)
    residual, w = take_vector(work, w, n)
    PWt, w = take_matrix(work, w, p, n)
    yr, w = take_vector(work, w, p)
    dtheta, w = take_vector(work, w, p)
    rate, w = take_vector(work, w, size)
    out, w = take_vector(work, w, size)
    fwork = work[w:]
    theta = state[:p]
    P = state[p : p + p * p].reshape((p, p))
    filt = state[p + p * p :]
    filtered_signals(lam, measured, reference, r, qdr, qddr)
    parametrised_regressor(
        chain, param_map, basis, offset, measured.q, measured.qd, qdr, qddr, Y, Yb, tau0
    )
    regressor_torque(Yb, theta, tau0, kv, r, tau)
    for i in range(p):
        for j in range(p):
            Ps[i, j] = 0.5 * (P[i, j] + P[j, i])
    filter_inputs_kernel(chain, param_map, basis, offset, measured.q, measured.qd, fwork, Yp, Yg)
    filter_rate_and_outputs(a, filt, Yp, Yg, tau, full, rate[p + p * p :])
    for i in range(n):
        s = 0.0
        for b in range(p):
            s += full[i, b] * theta[b]
        residual[i] = s + full[i, p] - filt[2 * k + i]
    dP = rate[p : p + p * p].reshape((p, p))
    least_squares_rates(Ps, full[:, :p], residual, forgetting, PWt, dtheta, dP)
    for b in range(p):
        s = 0.0
        for i in range(n):
            s += Yb[i, b] * r[i]
        yr[b] = s
    for c in range(p):
        s = 0.0
        for b in range(p):
            s += (gamma[c, b] if printed else Ps[c, b]) * yr[b]
        rate[c] = s + dtheta[c]
    if reset_below > 0.0 and period > 0.0:
        for i in range(size):
            out[i] = state[i] + period * rate[i]
        Pn = out[p : p + p * p].reshape((p, p))
        for i in range(p):
            for j in range(p):
                Ps[i, j] = 0.5 * (Pn[i, j] + Pn[j, i])
        covariance_reset(Ps, P0, reset_below)
        Pn[:, :] = Ps
        return tau, out
    return tau, rate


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
    def compiled_law(self) -> Law:
        """:func:`composite_law`: with a covariance reset ``update="next"`` with a continuous
        form (the digital update applies the reset), else "rate"."""
        n, p = self.parametrisation.model.n, self.p
        gamma = np.zeros((p, p)) if self.gamma is None else self.gamma
        params = pack(
            p, float(self.form == "printed"), self.filter.bandwidth, self.estimator.packed(),
            self.lam, self.kv, gamma, self.parametrisation.packed(),
        )  # fmt: skip
        k = n * (p + 1)
        size = self.state_size()
        work = (
            5 * n + n * 13 * n + n * p + p * p + 3 * k + n + p * n + 2 * p + 2 * size
            + filter_inputs_work(n)
        )  # fmt: skip
        reset = self.estimator.reset_below > 0.0
        update = "next" if reset else "rate"
        return Law(
            composite_law, params, size, update, work, name="CompositeAdaptive", continuous=True
        )

    def prediction_error(self, measurement: Measurement, state) -> np.ndarray:
        """τ_f − w_f0 − W_f θ̂ (= W_f θ̃ for the true θ)."""
        theta, _, filt = self.split(state)
        W, w0, tf = self.filter.outputs(filt, measurement.q, measurement.qd)
        return tf - w0 - W @ theta

    # -- analysis -------------------------------------------------------------------------
    def lyapunov(self, measurement: Measurement, reference, state, theta_true: ArrayLike) -> float:
        """V = ½ rᵀ M r + ½ θ̃ᵀ P⁻¹ θ̃ (6.159), with M of the model at the true θ."""
        theta, P, _ = self.split(state)
        e, ed = tracking_error(measurement, reference)
        r = ed + self.lam @ e
        Yp = self.filter.momentum_regressor(measurement.q, r)
        Mr = Yp[:, :-1] @ np.asarray(theta_true, dtype=float) + Yp[:, -1]
        err = np.asarray(theta_true, dtype=float) - theta
        return float(0.5 * r @ Mr + 0.5 * err @ np.linalg.solve(P, err))


__all__ = ["FORMS", "CompositeAdaptive"]
