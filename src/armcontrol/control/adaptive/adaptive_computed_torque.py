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
det M̂ through 0 (notes §2, ex. 6.2-2), and the law fails when M̂ is singular: the kernel returns
a NaN state output (a loop stops there, the controller state being NaN) and the controller's
Python ``state_rate`` / ``discrete_update`` raise, naming θ̂.

The law is one kernel, :func:`adaptive_computed_torque_law`. With a projection box it is a
``"next"`` law with a continuous form: its digital update (forward Euler, then θ̂ reset into the
box) is written in the kernel for a sample period T > 0, and in continuous time (T = 0) the
kernel returns the projected rate.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike
from scipy.linalg import solve_continuous_lyapunov

from ...jit import kernel
from ...model import Robot
from ..base import Controller, Measurement, Reference, as_gain, python_fallback, tracking_error
from ..law import Law, pack, take_matrix, take_vector
from .parametrisation import LinearParametrisation
from .projection import (
    BoxProjection,
    box_clip,
    box_params,
    box_project_rate,
    require_diagonal,
    unpack_box,
)
from .slotine_li import (
    check_positive_definite,
    check_theta,
    parametrised_regressor,
    unpack_parametrisation,
)

ACCELERATION_SOURCES = ("measured", "filtered")


#: Former name of a measurement with ``qdd``; :class:`~armcontrol.control.base.Measurement`
#: carries ``qdd`` itself now.
MeasurementWithAcceleration = Measurement


def error_system(kp: np.ndarray, kv: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A = [[0, I], [−K_p, −K_v]], B = [0; I] of (6.25)."""
    n = kp.shape[0]
    eye, zero = np.eye(n), np.zeros((n, n))
    return np.block([[zero, eye], [-kp, -kv]]), np.vstack([zero, eye])


@kernel
def adaptive_computed_torque_law(t, period, measured, reference, state, params, work):
    """Craig's adaptive computed torque (表 6.1), θ̂_c = clip(θ̂) into the box (θ̂ without one):

        τ = W_θ(q, q̇, q̇, u) θ̂_c + τ₀,  u = q̈_d + K_v ė + K_p e                  (6.19)
        θ̂̇ = Proj(Γ W_θ(q, q̇, q̇, q̈)ᵀ M̂(q; θ̂_c)⁻¹ BᵀPx),  BᵀPx = P₂₁e + P₂₂ė      (6.34)

    M̂ column j = [W_θ θ̂_c + τ₀](q, 0, 0, e_j) − [W_θ θ̂_c + τ₀](q, 0, 0, 0). q̈ is
    ``measured.qdd`` (NaN in the torque call of a loop, so the state output is NaN there), or,
    filtered, ω(q̇ − z) with ż = ω(q̇ − z) (z the last n state entries). Proj acts at the stored
    θ̂. A singular M̂ gives a NaN state output. With a box and T > 0 the state output is the
    digital update θ̂⁺ = clip(θ̂ + T θ̂̇), z⁺ = z + T ż; otherwise it is the rate.
    params (filtered?, ω, K_p, K_v, Γ, P₂₁, P₂₂, the box, the parametrisation)."""
    n = measured.q.shape[0]
    filtered = params[0] != 0.0
    omega = params[1]
    p = state.shape[0] - (n if filtered else 0)
    kp, o = take_matrix(params, 2, n, n)
    kv, o = take_matrix(params, o, n, n)
    gamma, o = take_matrix(params, o, p, p)
    p21, o = take_matrix(params, o, n, n)
    p22, o = take_matrix(params, o, n, n)
    has_box, lower, upper, o = unpack_box(params, o, p)
    basis, offset, chain, param_map, o = unpack_parametrisation(params, o, n, p)
    u, w = take_vector(work, 0, n)
    tau0, w = take_vector(work, w, n)
    tau, w = take_vector(work, w, n)
    qdd, w = take_vector(work, w, n)
    bpx, w = take_vector(work, w, n)
    zero, w = take_vector(work, w, n)
    unit, w = take_vector(work, w, n)
    base, w = take_vector(work, w, n)
    wr, w = take_vector(work, w, p)
    sol, w = take_vector(work, w, n)
    used, w = take_vector(work, w, p)
    rate, w = take_vector(work, w, p + n)
    out, w = take_vector(work, w, p + n)
    Y, w = take_matrix(work, w, n, 13 * n)
    Yb, w = take_matrix(work, w, n, p)
    Mhat, w = take_matrix(work, w, n, n)
    if has_box:
        box_clip(lower, upper, state[:p], used)
    else:
        used[:] = state[:p]
    # the torque
    for i in range(n):
        s_kv = 0.0
        s_kp = 0.0
        for j in range(n):
            s_kv += kv[i, j] * (reference[1, j] - measured.qd[j])
            s_kp += kp[i, j] * (reference[0, j] - measured.q[j])
        u[i] = reference[2, i] + s_kv + s_kp
    parametrised_regressor(
        chain, param_map, basis, offset, measured.q, measured.qd, measured.qd, u, Y, Yb, tau0
    )
    for i in range(n):
        s = 0.0
        for b in range(p):
            s += Yb[i, b] * used[b]
        tau[i] = s + tau0[i]
    # M̂(q; θ̂_c), column by column
    zero[:] = 0.0
    unit[:] = 0.0
    parametrised_regressor(
        chain, param_map, basis, offset, measured.q, zero, zero, zero, Y, Yb, base
    )
    for i in range(n):
        s = 0.0
        for b in range(p):
            s += Yb[i, b] * used[b]
        base[i] = s + base[i]
    for j in range(n):
        unit[j] = 1.0
        parametrised_regressor(
            chain, param_map, basis, offset, measured.q, zero, zero, unit, Y, Yb, sol
        )
        unit[j] = 0.0
        for i in range(n):
            s = 0.0
            for b in range(p):
                s += Yb[i, b] * used[b]
            Mhat[i, j] = s + sol[i] - base[i]
    # BᵀPx and M̂⁻¹BᵀPx
    for i in range(n):
        s1 = 0.0
        s2 = 0.0
        for j in range(n):
            s1 += p21[i, j] * (reference[0, j] - measured.q[j])
            s2 += p22[i, j] * (reference[1, j] - measured.qd[j])
        bpx[i] = s1 + s2
    singular = False
    try:
        sol[:] = np.linalg.solve(Mhat, bpx)
    except Exception:  # noqa: BLE001 (numba: LinAlgError of a singular M̂)
        singular = True
    # q̈ and W_θ(q, q̇, q̇, q̈)
    for i in range(n):
        if filtered:
            qdd[i] = omega * (measured.qd[i] - state[p + i])
        else:
            qdd[i] = measured.qdd[i]
    parametrised_regressor(
        chain, param_map, basis, offset, measured.q, measured.qd, measured.qd, qdd, Y, Yb, base
    )
    for b in range(p):
        s = 0.0
        for i in range(n):
            s += Yb[i, b] * sol[i]
        wr[b] = s
    for a in range(p):
        s = 0.0
        for b in range(p):
            s += gamma[a, b] * wr[b]
        rate[a] = np.nan if singular else s
    if has_box:
        box_project_rate(lower, upper, state[:p], rate[:p])
    m = p
    if filtered:
        m = p + n
        for i in range(n):
            rate[p + i] = qdd[i]
    if has_box and period > 0.0:
        for a in range(m):
            out[a] = state[a] + period * rate[a]
        box_clip(lower, upper, out[:p], out[:p])
        return tau, out[:m]
    return tau, rate[:m]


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
    def needs_acceleration(self) -> bool:  # type: ignore[override]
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

    def inertia_estimate(self, q: ArrayLike, theta: ArrayLike) -> np.ndarray:
        """M̂(q; θ̂) from the regressor: column j = Y(q, 0, 0, e_j)φ(θ̂) − Y(q, 0, 0, 0)φ(θ̂)."""
        n, zero = self.n, np.zeros(self.n)
        Y0, t0 = self.parametrisation.regressor(q, zero, zero, zero)
        base = Y0 @ theta + t0
        cols = []
        for j in range(n):
            Y, tau0 = self.parametrisation.regressor(q, zero, zero, np.eye(n)[j])
            cols.append(Y @ theta + tau0 - base)
        return np.column_stack(cols)

    def compiled_law(self) -> Law:
        """:func:`adaptive_computed_torque_law`: with a projection box ``update="next"`` with
        a continuous form (the digital update resets θ̂ into the box), else "rate"; it reads the
        measured q̈ (``needs_acceleration``) unless q̈ is filtered."""
        n, npar = self.n, self.parametrisation.size
        params = pack(
            float(self.acceleration == "filtered"), self.bandwidth, self.kp, self.kv, self.gamma,
            self.p[n:, :n], self.p[n:, n:], box_params(self.projection, npar),
            self.parametrisation.packed(),
        )  # fmt: skip
        update = "rate" if self.projection is None else "next"
        work = 11 * n + 4 * npar + n * 13 * n + n * npar + n * n
        return Law(
            adaptive_computed_torque_law, params, self.state_size(), update, work,
            needs_acceleration=self.needs_acceleration, name="AdaptiveComputedTorque",
            continuous=True,
        )  # fmt: skip

    @python_fallback
    def state_rate(
        self, t: float, measurement: Measurement, reference: Reference, state: np.ndarray
    ) -> np.ndarray:
        """θ̂̇ = Proj(Γ W_θᵀ M̂⁻¹ BᵀPx) (6.34), ż = ω(q̇ − z) if filtered: the kernel's, after
        checking that a measured q̈ is there; a singular M̂ raises, naming θ̂."""
        self._check_acceleration(measurement)
        rate = super().state_rate(t, measurement, reference, state)
        return self._check_finite(measurement, state, rate)

    @python_fallback
    def discrete_update(self, t, measurement, reference, state, period):
        """The kernel's digital update (forward Euler, then the reset into the box, if any),
        with the checks of :meth:`state_rate`."""
        self._check_acceleration(measurement)
        nxt = super().discrete_update(t, measurement, reference, state, period)
        return self._check_finite(measurement, state, nxt)

    def _check_acceleration(self, measurement: Measurement) -> None:
        if self.acceleration == "measured" and getattr(measurement, "qdd", None) is None:
            raise ValueError(
                "AdaptiveComputedTorque(acceleration='measured') needs the joint acceleration: "
                "pass a Measurement with qdd (simulate supplies the plant's), or use "
                "acceleration='filtered'"
            )

    def _check_finite(self, measurement: Measurement, state, out: np.ndarray) -> np.ndarray:
        """``out``, or the ValueError of a singular M̂(θ̂) (the kernel returns NaN for it)."""
        if not np.all(np.isfinite(out)):
            theta = self.estimate(np.asarray(state, dtype=float))
            try:
                np.linalg.solve(self.inertia_estimate(measurement.q, theta), np.ones(self.n))
            except np.linalg.LinAlgError:
                raise ValueError(
                    f"M̂(θ̂) is singular at θ̂ = {theta.tolist()}: give a projection box"
                ) from None
        return out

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
