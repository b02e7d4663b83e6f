"""Torque filtering (book §6.6, (6.127)–(6.137)): a regressor of f*τ that needs no q̈.

With the first-order filter f(s) = a/(s + a) (6.132), impulse response f(t) = a e^{−at}, the
filtered torque τ_f = f*τ is linear in the parameters, τ_f = W_f φ (6.137), with W_f built from
q and q̇ only. Derivation for a general arm (the book's (6.133) is exact only when M is constant,
notes-ch5-6 §5 item 43). Write τ = M q̈ + V_m q̇ + G + F as

    τ = d/dt (M q̇) − Ṁ q̇ + V_m q̇ + G + F = ṗ + G + F − V_mᵀ q̇,     p = M(q) q̇,

using Ṁ = V_m + V_mᵀ (Christoffel form). Filtering, with f̃(s) = s f(s) = as/(s + a) (6.136),

    τ_f = f̃*p − f(t) p(0) + f*(G + F − V_mᵀ q̇)                                       (*)

(the term f(t)p(0) is the initial-condition term of f*ṗ; the printed (6.133) lacks −Ṁq̇, i.e.
has V_m q̇ in place of −V_mᵀq̇). Both p and G + F − V_mᵀq̇ are linear in φ:

* p = M q̇ = Y_p φ,   Y_p(q, q̇) = Y(q, 0, 0, q̇) − Y(q, 0, 0, 0);
* G + F − V_mᵀq̇ = Y_g φ,   Y_g = Y(q, q̇, 0, 0) − [q̇ᵀ (Y(q, q̇, e_i, 0) − Y(q, q̇, 0, 0))]_i,

since Y(q, q̇, v, 0) − Y(q, q̇, 0, 0) = V_m(q, q̇) v gives row i of V_mᵀq̇ as q̇ᵀ V_m e_i. With the
filter states z_p = e^{−at} Y_p(0) + f*Y_p (started at Y_p(q(0), q̇(0)), which absorbs the
initial-condition term) and z_g = f*Y_g (started at 0), f̃*Y_p = a(Y_p − f*Y_p), so (*) reads

    W_f = a (Y_p − z_p) + z_g,     ż_p = a (Y_p − z_p),   ż_g = a (Y_g − z_g),   τ̇_f = a (τ − τ_f),

and W_f φ = τ_f holds exactly for all t from any initial state (W_f(0) = 0 = τ_f(0)). For the
single link τ = m q̈ + b q̇ this is (6.140)–(6.143) with (6.143) corrected to W_f = [ḟ*q̇, f*q̇]
(notes item 44). Through a :class:`~.parametrisation.LinearParametrisation` φ = φ₀ + Bθ the
filter carries the p + 1 columns [Y B | Y φ₀], so W_f φ = W_{f,θ} θ + w_{f,0}.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike

from ...jit import kernel
from ...model import kernels as mk
from ...model import regressor
from .parametrisation import LinearParametrisation


@dataclass(frozen=True, eq=False)
class TorqueFilter:
    """The filter f(s) = a/(s + a) of the regressor and of the torque, as explicit states.

    State layout (length ``size``): z_p (n × (p+1), row-major), z_g (n × (p+1)), τ_f (n).
    Column p of z_p and z_g carries the known-parameter torque (φ₀).
    """

    parametrisation: LinearParametrisation
    bandwidth: float

    @classmethod
    def create(cls, parametrisation: LinearParametrisation, bandwidth: float = 1.0) -> TorqueFilter:
        """``bandwidth`` is a > 0 (rad/s) of f(s) = a/(s + a) (6.132)."""
        a = float(bandwidth)
        if not (np.isfinite(a) and a > 0):
            raise ValueError(f"filter bandwidth a must be > 0 rad/s, got {bandwidth!r}")
        return cls(parametrisation, a)

    @property
    def n(self) -> int:
        return self.parametrisation.model.n

    @property
    def size(self) -> int:
        n, p = self.n, self.parametrisation.size
        return 2 * n * (p + 1) + n

    def state_names(self) -> list[str]:
        n, cols = self.n, [*self.parametrisation.names, "known"]
        zp = [f"f~p[{i + 1},{c}]" for i in range(n) for c in cols]
        zg = [f"fg[{i + 1},{c}]" for i in range(n) for c in cols]
        return zp + zg + [f"tau_f{i + 1}" for i in range(n)]

    # -- regressors of the two filtered signals -----------------------------------------
    @cached_property
    def _columns(self) -> np.ndarray:
        """[B | φ₀] (13n × (p+1)): maps a raw regressor to [Y B | Y φ₀]."""
        return np.column_stack([self.parametrisation.basis, self.parametrisation.offset])

    def filter_inputs(self, q: ArrayLike, qd: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """([Y_p B | Y_p φ₀], [Y_g B | Y_g φ₀]), each n × (p+1): Y_p φ = M(q)q̇ (the generalised
        momentum) and Y_g φ = G(q) + F(q̇) − V_m(q, q̇)ᵀq̇, from n + 3 regressor evaluations."""
        model = self.parametrisation.model
        n = self.n
        q = np.asarray(q, dtype=float)
        qd = np.asarray(qd, dtype=float)
        z = np.zeros(n)
        Y0 = regressor(model, q, z, z, z)
        Yp = regressor(model, q, z, z, qd) - Y0
        Yb = regressor(model, q, qd, z, z)
        Yg = Yb.copy()
        e_i = np.zeros(n)
        for i in range(n):
            e_i[i] = 1.0
            Yg[i] -= qd @ (regressor(model, q, qd, e_i, z) - Yb)
            e_i[i] = 0.0
        cols = self._columns
        return Yp @ cols, Yg @ cols

    def momentum_regressor(self, q: ArrayLike, qd: ArrayLike) -> np.ndarray:
        """[Y_p B | Y_p φ₀] (n × (p+1)) with Y_p φ = M(q) q̇."""
        model = self.parametrisation.model
        z = np.zeros(self.n)
        q = np.asarray(q, dtype=float)
        Yp = regressor(model, q, z, z, np.asarray(qd, dtype=float)) - regressor(model, q, z, z, z)
        return Yp @ self._columns

    # -- state ---------------------------------------------------------------------------
    def initial_state(self, q0: ArrayLike, qd0: ArrayLike) -> np.ndarray:
        """z_p(0) = Y_p(q(0), q̇(0)) (absorbs f(t)M(q(0))q̇(0)), z_g(0) = 0, τ_f(0) = 0."""
        n, k = self.n, self.parametrisation.size + 1
        x = np.zeros(self.size)
        x[: n * k] = self.momentum_regressor(q0, qd0).ravel()
        return x

    def split(self, x) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(z_p, z_g, τ_f) views of a state vector."""
        n, k = self.n, self.parametrisation.size + 1
        x = np.asarray(x, dtype=float)
        if x.shape != (self.size,):
            raise ValueError(f"filter state must have {self.size} entries, got shape {x.shape}")
        return (
            x[: n * k].reshape(n, k),
            x[n * k : 2 * n * k].reshape(n, k),
            x[2 * n * k :],
        )

    def rate(self, x, q: ArrayLike, qd: ArrayLike, tau: ArrayLike, inputs=None) -> np.ndarray:
        """ż_p = a(Y_p − z_p), ż_g = a(Y_g − z_g), τ̇_f = a(τ − τ_f).

        ``inputs`` = :meth:`filter_inputs` (q, q̇) when the caller has them already.
        """
        zp, zg, tf = self.split(x)
        Yp, Yg = self.filter_inputs(q, qd) if inputs is None else inputs
        a = self.bandwidth
        return np.concatenate(
            [(a * (Yp - zp)).ravel(), (a * (Yg - zg)).ravel(), a * (np.asarray(tau) - tf)]
        )

    def outputs(
        self, x, q: ArrayLike, qd: ArrayLike, inputs=None
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(W_f, w_f0, τ_f) with W_f = a(Y_p − z_p) + z_g: W_f θ + w_f0 = f*τ for the true θ."""
        zp, zg, tf = self.split(x)
        Yp = self.momentum_regressor(q, qd) if inputs is None else inputs[0]
        full = self.bandwidth * (Yp - zp) + zg
        return full[:, :-1], full[:, -1], tf

    # -- offline -------------------------------------------------------------------------
    def filter_samples(self, times, q: ArrayLike, qd: ArrayLike, tau: ArrayLike):
        """Filter a logged record (N samples of q, q̇ and the applied τ).

        Each filter input is taken piecewise linear between samples (first-order hold), for
        which the first-order filter has the exact discrete solution; the result differs from
        the continuous filter by O(h²) in the sample interval h. Returns (W_f (N × n × p),
        w_f0 (N × n), τ_f (N × n)).
        """
        times = np.asarray(times, dtype=float)
        q, qd, tau = (np.asarray(v, dtype=float) for v in (q, qd, tau))
        N = times.size
        if not (q.shape == qd.shape == tau.shape == (N, self.n)):
            raise ValueError(
                f"q, qd, tau must each be ({N}, {self.n}); got {q.shape}, {qd.shape}, {tau.shape}"
            )
        inputs = [self.filter_inputs(a, b) for a, b in zip(q, qd, strict=True)]
        Yp = np.array([i[0] for i in inputs])
        Yg = np.array([i[1] for i in inputs])
        zp = first_order_hold_filter(times, Yp, self.bandwidth, Yp[0])
        zg = first_order_hold_filter(times, Yg, self.bandwidth, np.zeros_like(Yg[0]))
        tf = first_order_hold_filter(times, tau, self.bandwidth, np.zeros(self.n))
        full = self.bandwidth * (Yp - zp) + zg
        return full[..., :-1], full[..., -1], tf


# --- kernel forms (what a law kernel calls, e.g. the composite law) ----------------------------
def filter_inputs_work(n: int) -> int:
    """Scratch of :func:`filter_inputs_kernel`: four n × 13n regressors and two n-vectors."""
    return 4 * n * 13 * n + 2 * n


@kernel
def filter_inputs_kernel(chain, param_map, basis, offset, q, qd, work, Yp, Yg):
    """Yp ← [Y_p B | Y_p φ₀], Yg ← [Y_g B | Y_g φ₀] (n × (p+1) each) at (q, q̇), the kernel form
    of :meth:`TorqueFilter.filter_inputs`: Y_p = Y(q, 0, 0, q̇) − Y(q, 0, 0, 0) and
    Y_g = Y(q, q̇, 0, 0) − [q̇ᵀ(Y(q, q̇, e_i, 0) − Y(q, q̇, 0, 0))]_i; ``work`` of
    :func:`filter_inputs_work` entries."""
    n = q.shape[0]
    m = 13 * n
    p = basis.shape[1]
    Ys = work[: n * m].reshape((n, m))
    Rp = work[n * m : 2 * n * m].reshape((n, m))
    Rb = work[2 * n * m : 3 * n * m].reshape((n, m))
    Rg = work[3 * n * m : 4 * n * m].reshape((n, m))
    zero = work[4 * n * m : 4 * n * m + n]
    unit = work[4 * n * m + n : 4 * n * m + 2 * n]
    zero[:] = 0.0
    unit[:] = 0.0
    mk.regressor_link_frames(chain, param_map, q, zero, zero, zero, Ys)
    mk.regressor_link_frames(chain, param_map, q, zero, zero, qd, Rp)
    mk.regressor_link_frames(chain, param_map, q, qd, zero, zero, Rb)
    for i in range(n):
        for c in range(m):
            Rp[i, c] -= Ys[i, c]
            Rg[i, c] = Rb[i, c]
    for i in range(n):
        unit[i] = 1.0
        mk.regressor_link_frames(chain, param_map, q, qd, unit, zero, Ys)
        unit[i] = 0.0
        for c in range(m):
            s = 0.0
            for k in range(n):
                s += qd[k] * (Ys[k, c] - Rb[k, c])
            Rg[i, c] -= s
    for i in range(n):
        for b in range(p + 1):
            sp = 0.0
            sg = 0.0
            for c in range(m):
                col = offset[c] if b == p else basis[c, b]
                sp += Rp[i, c] * col
                sg += Rg[i, c] * col
            Yp[i, b] = sp
            Yg[i, b] = sg


@kernel(inline="always")
def filter_rate_and_outputs(a, x, Yp, Yg, tau, full, rate):
    """rate ← (ż_p, ż_g, τ̇_f) = (a(Y_p − z_p), a(Y_g − z_g), a(τ − τ_f)) and full ← [W_f | w_f0]
    = a(Y_p − z_p) + z_g, for the filter state x (layout of :class:`TorqueFilter`): the kernel
    form of :meth:`TorqueFilter.rate` and :meth:`TorqueFilter.outputs`."""
    n = Yp.shape[0]
    k = Yp.shape[1]
    nk = n * k
    for i in range(n):
        for c in range(k):
            j = i * k + c
            d = a * (Yp[i, c] - x[j])
            rate[j] = d
            rate[nk + j] = a * (Yg[i, c] - x[nk + j])
            full[i, c] = d + x[nk + j]
        rate[2 * nk + i] = a * (tau[i] - x[2 * nk + i])


def first_order_hold_filter(times, u, bandwidth: float, z0) -> np.ndarray:
    """z' = a(u − z), z(t_0) = z0, with u linear between samples: the exact sampled solution.

    On [t_k, t_k + h] with slope s = (u_{k+1} − u_k)/h the solution is
    z = u(t) − s/a + e^{−a(t−t_k)} (z_k − u_k + s/a). Works on any trailing shape of ``u``.
    """
    times = np.asarray(times, dtype=float)
    u = np.asarray(u, dtype=float)
    a = float(bandwidth)
    z = np.empty_like(u)
    z[0] = z0
    h = np.diff(times)
    decay = np.exp(-a * h)
    for k in range(times.size - 1):
        s_over_a = (u[k + 1] - u[k]) / (h[k] * a)
        z[k + 1] = u[k + 1] - s_over_a + decay[k] * (z[k] - u[k] + s_over_a)
    return z


__all__ = [
    "TorqueFilter",
    "filter_inputs_kernel",
    "filter_inputs_work",
    "filter_rate_and_outputs",
    "first_order_hold_filter",
]
