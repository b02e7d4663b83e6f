"""Persistency of excitation of a regressor: the window integrals ∫_t^{t+ρ} YᵀY dσ (book §6.5).

Definition (6.112), with the upper bound the translation drops (notes-ch5-6 §5 item 40): a
regressor Y(t) (n × p) is *persistently exciting* if there are α, β, ρ > 0 with

    α I_p  ≤  ∫_t^{t+ρ} Yᵀ(σ) Y(σ) dσ  ≤  β I_p     for all t ≥ 0.

Since e → 0 under an adaptive law, the book checks it on the desired trajectory (6.113), i.e. on
Y_d = Y(q_d, q̇_d, q̇_d, q̈_d) (:func:`armcontrol.model.regressor_desired`); with a
:class:`~.parametrisation.LinearParametrisation` that is Y_d B, the columns of the estimated
parameters θ. Then PE of Y_d makes the estimates of Slotine–Li's law converge to the true θ.

On sampled data the integrals are evaluated by the cumulative Simpson rule (or trapezoid) and
the windows are differences of the cumulative integral; a finite record can only support the
verdict for the windows it contains, so :class:`ExcitationReport` states α, β and ρ *measured on
that record*. Notes §4 item 8 gives the single-link numbers the tests reproduce.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.integrate import cumulative_simpson, cumulative_trapezoid

from ...model import regressor_desired
from .parametrisation import LinearParametrisation

_RULES = ("simpson", "trapezoid")


def desired_regressor(parametrisation: LinearParametrisation, reference, times) -> np.ndarray:
    """Y_d(t_k) B = Y(q_d, q̇_d, q̇_d, q̈_d) B at each time (N × n × p), (6.113).

    ``reference`` is any callable t ↦ Reference (``.q, .qd, .qdd``).
    """
    times = _times(times)
    model, basis = parametrisation.model, parametrisation.basis
    out = []
    for t in times:
        ref = reference(float(t))
        out.append(regressor_desired(model, ref.q, ref.qd, ref.qdd) @ basis)
    return np.asarray(out)


def logged_regressor(parametrisation: LinearParametrisation, times, q, qd, qdd=None) -> np.ndarray:
    """Craig's W(q, q̇, q̈) B = Y(q, q̇, q̇, q̈) B along a logged trajectory (N × n × p).

    ``qdd`` defaults to the numerical derivative of ``qd`` (second-order central differences,
    ``numpy.gradient``), since simulation results and hardware logs hold q and q̇ only.
    """
    times = _times(times)
    q = np.asarray(q, dtype=float)
    qd = np.asarray(qd, dtype=float)
    if qdd is None:
        qdd = np.gradient(qd, times, axis=0, edge_order=2)
    qdd = np.asarray(qdd, dtype=float)
    if not (q.shape == qd.shape == qdd.shape and q.shape[0] == times.size):
        raise ValueError(
            f"q, qd, qdd must be (N, n) with N = {times.size} samples; got shapes "
            f"{q.shape}, {qd.shape}, {qdd.shape}"
        )
    return np.asarray(
        [parametrisation.regressor(a, b, b, c)[0] for a, b, c in zip(q, qd, qdd, strict=True)]
    )


def cumulative_excitation(times, Y, rule: str = "simpson") -> np.ndarray:
    """C(t_k) = ∫_{t_0}^{t_k} YᵀY dσ for every sample (N × p × p), symmetric."""
    times = _times(times)
    Y = _regressor_samples(Y, times)
    if rule not in _RULES:
        raise ValueError(f"rule must be one of {_RULES}, got {rule!r}")
    gram = np.einsum("kij,kil->kjl", Y, Y)
    if rule == "simpson" and times.size >= 3:
        C = cumulative_simpson(gram, x=times, axis=0, initial=0.0)
    else:
        C = cumulative_trapezoid(gram, x=times, axis=0, initial=0.0)
    return 0.5 * (C + np.swapaxes(C, 1, 2))


def excitation_integral(times, Y, rule: str = "simpson") -> np.ndarray:
    """∫_{t_0}^{t_end} YᵀY dσ (p × p) over the whole record."""
    return cumulative_excitation(times, Y, rule)[-1]


@dataclass(frozen=True)
class ExcitationReport:
    """The window integrals of one record and the PE verdict they support.

    ``starts`` are the window starts t (every sample with t + ρ inside the record),
    ``lambda_min`` / ``lambda_max`` the extreme eigenvalues of ∫_t^{t+ρ} YᵀY for each start;
    ``alpha = min lambda_min``, ``beta = max lambda_max``. ``persistent`` is α > rtol·β: the
    smallest window excitation is a non-negligible fraction of the largest (a rank-deficient
    or decaying regressor gives α ≈ 0 relative to β).
    """

    rho: float
    starts: np.ndarray
    lambda_min: np.ndarray
    lambda_max: np.ndarray
    alpha: float
    beta: float
    rtol: float

    @property
    def persistent(self) -> bool:
        return bool(self.alpha > self.rtol * self.beta)

    def describe(self) -> str:
        verdict = "persistently exciting" if self.persistent else "NOT persistently exciting"
        return (
            f"{verdict} on this record: α = {self.alpha:.4g}, β = {self.beta:.4g}, "
            f"ρ = {self.rho:.4g} s ({self.starts.size} windows)"
        )


def window_excitation(
    times, Y, rho: float, rule: str = "simpson", rtol: float = 1e-6
) -> ExcitationReport:
    """The PE test (6.112) on a record: eigenvalues of ∫_t^{t+ρ} YᵀY for every window start.

    ``rho`` must be a whole number of sample intervals of a uniform grid (so each window ends
    on a sample) and shorter than the record.
    """
    times = _times(times)
    if not (np.isfinite(rho) and rho > 0):
        raise ValueError(f"rho must be > 0 s, got {rho!r}")
    h = np.diff(times)
    if not np.allclose(h, h[0], rtol=1e-9, atol=0.0):
        raise ValueError("window_excitation needs a uniform time grid")
    steps = int(round(rho / h[0]))
    if steps < 1 or abs(steps * h[0] - rho) > 1e-9 * rho:
        raise ValueError(f"rho = {rho!r} s is not a whole number of sample intervals {h[0]!r} s")
    if steps >= times.size:
        span = times[-1] - times[0]
        raise ValueError(f"rho = {rho!r} s is not shorter than the record ({span} s)")
    C = cumulative_excitation(times, Y, rule)
    windows = C[steps:] - C[:-steps]
    eig = np.linalg.eigvalsh(windows)
    return ExcitationReport(
        rho=float(rho),
        starts=times[: times.size - steps].copy(),
        lambda_min=eig[:, 0],
        lambda_max=eig[:, -1],
        alpha=float(eig[:, 0].min()),
        beta=float(eig[:, -1].max()),
        rtol=float(rtol),
    )


def reference_excitation(
    parametrisation: LinearParametrisation,
    reference,
    rho: float,
    duration: float,
    samples_per_window: int = 1000,
    rule: str = "simpson",
    rtol: float = 1e-6,
) -> ExcitationReport:
    """:func:`window_excitation` of Y_d B along ``reference`` (the PE condition (6.113) on the
    desired trajectory), sampled every ρ/``samples_per_window`` s on [0, duration] (the last
    partial step dropped), so every window start t with t + ρ ≤ duration is tested."""
    if not (np.isfinite(rho) and rho > 0):
        raise ValueError(f"rho must be > 0 s, got {rho!r}")
    if int(samples_per_window) != samples_per_window or samples_per_window < 2:
        raise ValueError(f"samples_per_window must be an integer >= 2, got {samples_per_window!r}")
    step = rho / samples_per_window
    count = int(np.floor(duration / step + 1e-9))
    if count <= samples_per_window:
        raise ValueError(f"duration {duration!r} s must exceed rho = {rho!r} s")
    times = step * np.arange(count + 1)
    Y = desired_regressor(parametrisation, reference, times)
    return window_excitation(times, Y, rho, rule, rtol)


def _times(times) -> np.ndarray:
    times = np.asarray(times, dtype=float)
    if times.ndim != 1 or times.size < 2 or not np.all(np.diff(times) > 0):
        raise ValueError("times must be a 1-D increasing array of at least 2 samples")
    return times


def _regressor_samples(Y, times) -> np.ndarray:
    Y = np.asarray(Y, dtype=float)
    if Y.ndim == 2:  # a scalar-output regressor given as (N, p)
        Y = Y[:, None, :]
    if Y.ndim != 3 or Y.shape[0] != times.size:
        raise ValueError(f"Y must be (N, n, p) with N = {times.size} samples, got {Y.shape}")
    return Y


__all__ = [
    "ExcitationReport",
    "cumulative_excitation",
    "desired_regressor",
    "excitation_integral",
    "logged_regressor",
    "reference_excitation",
    "window_excitation",
]
