"""Variable-structure (sliding-mode) controllers of book §5.3.2: Young, Slotine, Chen.

**One sign convention for the library** (notes-ch5-6.md §5 item 15). With the book's error
e = q_d − q (5.2):

    s = ė + Λe = q̇_r − q̇,   q̇_r = q̇_d + Λe,   q̈_r = q̈_d + Λė,   Λ = diag(λ_i) > 0,

and the switching term enters with a **plus** sign, τ = … + K sw(s). The translation prints
(5.104) q̇_r = q̇_d − Λe, r = q̇ − q̇_r = s and (5.106) "−K sgn(s)", which hold only in Slotine's
convention e = q − q_d, and (5.121) q̈_r = q̈_d − Λė, (5.143) q̇_r = q̇_d − Λe, wrong with
e = q_d − q. Derivation: with V = ½sᵀMs (5.110) and Ṁ − 2V_m skew,
M ṡ + V_m s = −(τ − Mq̈_r − V_m q̇_r − G − F − τ_d), so V̇ = −sᵀ(τ − Mq̈_r − V_m q̇_r − G − F − τ_d)
and the law τ = M̂q̈_r + V̂_m q̇_r + Ĝ + K sgn(s) gives V̇ = −Σ k_i|s_i| − sᵀd,
d = (M̂ − M)q̈_r + (V̂_m − V_m)q̇_r + Ĝ − G − F − τ_d (the book's (5.114)–(5.115) up to sign):
V̇ ≤ −Σ β_i|s_i| when k_i ≥ |d_i| + β_i (5.116)–(5.117).

Each law takes a switching function (:mod:`.switching`: "sign", "saturation" sat(s/φ), "tanh"
tanh(g s)). The sign variants are discontinuous: simulate them in digital mode with a small
period (e.g. T = 10⁻⁴ s), where the sliding mode becomes a chatter of width O(kT/μ_min) about
s = 0; adaptive continuous solvers stall at the switching surface.

The laws are kernels (:func:`sliding_mode_law` for Slotine's and Chen's, :func:`young_vss_law`),
with the switching function as a code and its width/gain (:func:`.switching.switching_params`),
the nominal model packed (:mod:`.nominal_model`) and Chen's element-wise bounds packed
(:mod:`.bounds`). A nominal model or a switching function written in Python runs the same law
in Python.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ...jit import kernel
from ..base import (
    Controller,
    Measurement,
    Reference,
    check_diagonal_gain,
    python_fallback,
    tracking_error,
)
from ..law import Law, pack, take_vector
from .bounds import (
    ElementwiseBounds,
    ReferenceBounds,
    elementwise_uncertainty,
    take_elementwise_bounds,
)
from .nominal_model import (
    NominalModel,
    nominal_model,
    nominal_two_velocity,
    packed_nominal,
    take_nominal,
)
from .switching import Switching, switch, switching, switching_params


def _positive_diagonal(value, n: int, name: str, *, allow_unstable: bool = False) -> np.ndarray:
    """A diagonal gain given as a number, n numbers or a diagonal matrix → its n > 0 entries
    (book (5.105), (5.107)): :func:`~armcontrol.control.base.check_diagonal_gain`, the words of
    every controller and of a job file."""
    return check_diagonal_gain(value, n, name, allow_unstable=allow_unstable)


@dataclass(frozen=True, eq=False)
class SlidingVariables:
    """e, ė, s = ė + Λe, q̇_r = q̇_d + Λe, q̈_r = q̈_d + Λė at one instant (e = q_d − q)."""

    e: np.ndarray
    ed: np.ndarray
    s: np.ndarray
    qr_dot: np.ndarray
    qr_ddot: np.ndarray


def sliding_variables(
    measurement: Measurement, reference: Reference, lam: ArrayLike
) -> SlidingVariables:
    """The sliding variables of the library convention; ``lam`` is the diagonal of Λ."""
    e, ed = tracking_error(measurement, reference)
    return SlidingVariables(
        e=e,
        ed=ed,
        s=ed + lam * e,
        qr_dot=reference.qd + lam * e,
        qr_ddot=reference.qdd + lam * ed,
    )


@kernel
def sliding_mode_law(t, period, measured, reference, state, params, work):
    """τ = M̂(q)q̈_r + V̂_m(q, q̇)q̇_r + Ĝ(q) + F̂(q̇) + K sw(s) (Slotine (5.106), Chen (5.119)),
    s = ė + Λe, q̇_r = q̇_d + Λe, q̈_r = q̈_d + Λė, e = q_d − q (library convention); K = k
    (Slotine, Chen without bounds) or k + the element-wise bound of the model error (5.118)
    (Chen with bounds). params (λ, k, switching code and widths, has-bounds flag, bounds if
    any, nominal model)."""
    n = measured.q.shape[0]
    lam, o = take_vector(params, 0, n)
    k, o = take_vector(params, o, n)
    code = params[o]
    width, o = take_vector(params, o + 1, n)
    has_bounds = params[o] != 0.0
    bounds, o = take_elementwise_bounds(params, o + 1, n if has_bounds else 0)
    nominal, o = take_nominal(params, o, n)
    s = work[:n]
    qr_dot = work[n : 2 * n]
    qr_ddot = work[2 * n : 3 * n]
    gain = work[3 * n : 4 * n]
    tau = work[4 * n : 5 * n]
    for i in range(n):
        e = reference[0, i] - measured.q[i]
        ed = reference[1, i] - measured.qd[i]
        s[i] = ed + lam[i] * e
        qr_dot[i] = reference[1, i] + lam[i] * e
        qr_ddot[i] = reference[2, i] + lam[i] * ed
    if has_bounds:
        elementwise_uncertainty(bounds, measured.qd, qr_dot, qr_ddot, gain)
        for i in range(n):
            gain[i] = k[i] + gain[i]
    else:
        for i in range(n):
            gain[i] = k[i]
    nominal_two_velocity(nominal, measured.q, measured.qd, qr_dot, qr_ddot, tau)
    for i in range(n):
        tau[i] += gain[i] * switch(code, width[i], s[i])
    return tau, state


@kernel
def young_vss_law(t, period, measured, reference, state, params, work):
    """τ = ½(τ⁺ + τ⁻) + ½(τ⁺ − τ⁻) sw(r), r = ė + Λe (Young, (5.102)–(5.103)); params
    (½(τ⁺ + τ⁻), ½(τ⁺ − τ⁻), λ, switching code and widths)."""
    n = measured.q.shape[0]
    mid, o = take_vector(params, 0, n)
    half, o = take_vector(params, o, n)
    lam, o = take_vector(params, o, n)
    code = params[o]
    width, o = take_vector(params, o + 1, n)
    tau = work[:n]
    for i in range(n):
        e = reference[0, i] - measured.q[i]
        ed = reference[1, i] - measured.qd[i]
        tau[i] = mid[i] + half[i] * switch(code, width[i], ed + lam[i] * e)
    return tau, state


@dataclass(frozen=True, eq=False)
class SlotineSlidingMode(Controller):
    """Slotine's sliding-mode controller, thm 5.3-2 (5.106) in the library convention:

        τ = M̂(q) q̈_r + V̂_m(q, q̇) q̇_r + Ĝ(q) + F̂(q̇) + K sw(s).

    ``model`` is the nominal model (a Robot, or e.g. :class:`ConstantInertiaNominal` M̂ = 6I),
    ``lam`` and ``k`` the diagonals of Λ and K. With k_i ≥ |d_i| + β_i (5.116) and sw = sgn,
    s = 0 is reached within :func:`reaching_time_bound` and then e_i decays as e^{−λ_i t};
    sat(s/φ) and tanh(g s) give a uniformly ultimately bounded error instead.
    """

    model: NominalModel
    lam: np.ndarray
    k: np.ndarray
    switching: Switching

    @classmethod
    def create(
        cls, model, lam, k, switching_function="sign", *, width=None, gain=None,
        allow_unstable=False,
    ):  # fmt: skip
        """``switching_function``: "sign", "saturation" (with ``width`` φ) or "tanh" (with
        ``gain`` g), or a :class:`Switching`; Λ (``lam``) and K (``k``) diagonal, > 0 unless
        ``allow_unstable``."""
        m = nominal_model(model)
        return cls(
            model=m,
            lam=_positive_diagonal(lam, m.n, "lam", allow_unstable=allow_unstable),
            k=_positive_diagonal(k, m.n, "k", allow_unstable=allow_unstable),
            switching=switching(switching_function, width=width, gain=gain),
        )

    @property
    def n(self) -> int:
        return self.model.n

    def switching_gain(self, measurement: Measurement, v: SlidingVariables) -> np.ndarray:
        """The k_i multiplying sw(s_i) now (constant for Slotine's law)."""
        return self.k

    def _bounds_params(self) -> np.ndarray:
        return pack(0.0)

    def compiled_law(self) -> Law | None:
        """:func:`sliding_mode_law`; None for a nominal model or a switching function written
        in Python (or a subclass with its own Python :meth:`switching_gain`)."""
        nominal = packed_nominal(self.model)
        sw = switching_params(self.switching, self.n)
        own_gain = type(self).switching_gain in (
            SlotineSlidingMode.switching_gain,
            ChenSlidingMode.switching_gain,
        )
        if nominal is None or sw is None or not own_gain:
            return None
        params = pack(self.lam, self.k, sw, self._bounds_params(), nominal)
        return Law(sliding_mode_law, params, work_size=5 * self.n, name=type(self).__name__)

    @python_fallback
    def torque(
        self, t: float, measurement: Measurement, reference: Reference, state: np.ndarray
    ) -> np.ndarray:
        """The kernel's torque; for a nominal model or a switching function written in Python,
        the same law here."""
        if self.built_law() is not None:
            return super().torque(t, measurement, reference, state)
        v = sliding_variables(measurement, reference, self.lam)
        nominal = self.model.two_velocity(measurement.q, measurement.qd, v.qr_dot, v.qr_ddot)
        return nominal + self.switching_gain(measurement, v) * self.switching(v.s)


@dataclass(frozen=True, eq=False)
class ChenSlidingMode(SlotineSlidingMode):
    """Chen, Mita & Wakui's controller, thm 5.3-3 (5.119) (table 5.3.3, rebuilt in notes §3.1).

    The law is (5.119) τ = M̂q̈_r + V̂_m q̇_r + Ĝ + K sw(s) (with (5.121) corrected to
    q̈_r = q̈_d + Λė, see the module docstring), identical in form to Slotine's once the sign
    convention is fixed; what Chen adds is the element-wise uncertainty bound (5.118)
    |M_ij − M̂_ij| ≤ M̄_ij, |V_ij − V̂_ij| ≤ V̄_ij, |G_i − Ĝ_i| ≤ Ḡ_i. The proof's gain choice is
    not printed ("using (4)–(??)"); the consistent one [inferred, notes §1.9], evaluated online:

        k_i = Σ_j M̄_ij |q̈_r,j| + Σ_j V̄_ij(q̇) |q̇_r,j| + Ḡ_i + F̄_i(q̇) + d̄_i + β_i,

    which makes V̇ ≤ −Σ β_i|s_i| (5.125) everywhere, not only in a designed box. With
    ``bounds`` None the gain is the constant ``k`` (ex. 5.3-3: K = 50I); with ``bounds`` the
    given ``k`` is the margin β.
    """

    bounds: ElementwiseBounds | None = None

    @classmethod
    def create(
        cls, model, lam, k, switching_function="sign", *, width=None, gain=None, bounds=None,
        allow_unstable=False,
    ):  # fmt: skip
        base = SlotineSlidingMode.create(
            model, lam, k, switching_function, width=width, gain=gain,
            allow_unstable=allow_unstable,
        )  # fmt: skip
        if bounds is not None:
            if not isinstance(bounds, ElementwiseBounds):
                raise TypeError(f"bounds must be ElementwiseBounds, got {type(bounds).__name__}")
            if bounds.n != base.n:
                raise ValueError(f"bounds are for {bounds.n} joints, the model has {base.n}")
        return cls(base.model, base.lam, base.k, base.switching, bounds)

    def switching_gain(self, measurement: Measurement, v: SlidingVariables) -> np.ndarray:
        if self.bounds is None:
            return self.k
        return self.k + self.bounds.uncertainty(measurement.qd, v.qr_dot, v.qr_ddot)

    def _bounds_params(self) -> np.ndarray:
        if self.bounds is None:
            return pack(0.0)
        return pack(1.0, self.bounds.packed())


@dataclass(frozen=True, eq=False)
class YoungSetPointVSS(Controller):
    """Young's (1978) variable-structure set-point regulator, book (5.102)–(5.103) (prose only):

        τ_i = τ_i⁺ if r_i > 0,  τ_i⁻ if r_i < 0,   r_i = ė_i + λ_i e_i,  q̇_d = 0.

    Written as τ = ½(τ⁺ + τ⁻) + ½(τ⁺ − τ⁻) sw(r) so that sat/tanh variants exist; τ⁺ > τ⁻
    (with e = q_d − q, r_i > 0 asks for a positive push). No robot model is used, as the book
    criticises; the levels must dominate gravity and the coupling for the sliding mode to exist.
    """

    tau_plus: np.ndarray
    tau_minus: np.ndarray
    lam: np.ndarray
    switching: Switching

    @classmethod
    def create(
        cls, tau_plus, tau_minus, lam, switching_function="sign", *, width=None, gain=None
    ) -> YoungSetPointVSS:
        plus = np.atleast_1d(np.asarray(tau_plus, dtype=float)).copy()
        n = plus.shape[0]
        minus = np.broadcast_to(np.asarray(tau_minus, dtype=float), (n,)).copy()
        if not (np.all(np.isfinite(plus)) and np.all(np.isfinite(minus))):
            raise ValueError(f"τ⁺, τ⁻ must be finite, got {plus.tolist()}, {minus.tolist()}")
        if np.any(plus <= minus):
            raise ValueError(
                f"need τ⁺ > τ⁻ per joint (e = q_d − q, r > 0 asks for a positive push), "
                f"got τ⁺ = {plus.tolist()}, τ⁻ = {minus.tolist()}"
            )
        for a in (plus, minus):
            a.setflags(write=False)
        return cls(
            tau_plus=plus,
            tau_minus=minus,
            lam=_positive_diagonal(lam, n, "lam"),
            switching=switching(switching_function, width=width, gain=gain),
        )

    def compiled_law(self) -> Law | None:
        """:func:`young_vss_law`; None for a switching function written in Python."""
        n = self.tau_plus.shape[0]
        sw = switching_params(self.switching, n)
        if sw is None:
            return None
        mid = 0.5 * (self.tau_plus + self.tau_minus)
        half = 0.5 * (self.tau_plus - self.tau_minus)
        return Law(
            young_vss_law, pack(mid, half, self.lam, sw), work_size=n, name="YoungSetPointVSS"
        )

    @python_fallback
    def torque(
        self, t: float, measurement: Measurement, reference: Reference, state: np.ndarray
    ) -> np.ndarray:
        """The kernel's torque; for a switching function written in Python, the same law here."""
        if self.built_law() is not None:
            return super().torque(t, measurement, reference, state)
        e, ed = tracking_error(measurement, reference)
        r = ed + self.lam * e
        mid = 0.5 * (self.tau_plus + self.tau_minus)
        half = 0.5 * (self.tau_plus - self.tau_minus)
        return mid + half * self.switching(r)


def design_switching_gain(
    bounds: ElementwiseBounds,
    reference: ReferenceBounds,
    lam: ArrayLike,
    beta,
    *,
    error_bound,
    rate_bound,
) -> np.ndarray:
    """Constant k_i satisfying the sliding condition (5.116) in an operating box.

    k_i = max over the box of |[ΔM q̈_r + ΔV_m q̇_r + ΔG + ΔF + τ_d]_i| + β_i, bounded with the
    element-wise bounds (5.118) at |q̇_r,i| ≤ max|q̇_d,i| + λ_i ē_i, |q̈_r,i| ≤ max|q̈_d,i| +
    λ_i ē'_i, |q̇_i| ≤ max|q̇_d,i| + ē'_i, where |e_i| ≤ ē_i = ``error_bound`` and |ė_i| ≤ ē'_i =
    ``rate_bound``. The guarantee holds while the motion stays in that box (check it).
    """
    n = bounds.n
    lam = _positive_diagonal(lam, n, "lam")
    beta = np.broadcast_to(np.asarray(beta, dtype=float), (n,))
    if not (np.all(np.isfinite(beta)) and np.all(beta > 0)):
        raise ValueError(f"β must be > 0 (book (5.116)), got {beta!r}")
    eb = np.broadcast_to(np.asarray(error_bound, dtype=float), (n,))
    rb = np.broadcast_to(np.asarray(rate_bound, dtype=float), (n,))
    if np.any(eb < 0) or np.any(rb < 0):
        raise ValueError(f"error_bound and rate_bound must be >= 0, got {eb!r}, {rb!r}")
    qd = reference.velocity + rb
    qr_dot = reference.velocity + lam * eb
    qr_ddot = reference.acceleration + lam * rb
    return bounds.uncertainty(qd, qr_dot, qr_ddot) + beta


def sliding_lyapunov(inertia: np.ndarray, s) -> float:
    """V = ½ sᵀ M(q) s (5.110)."""
    s = np.asarray(s, dtype=float)
    return 0.5 * float(s @ inertia @ s)


def reaching_time_bound(mu_max: float, v0: float, beta) -> float:
    """t_r ≤ √(2 λmax(M) V(0)) / min β_i [derived, notes §1.8].

    From V̇ ≤ −Σβ_i|s_i| ≤ −β_min‖s‖ ≤ −β_min √(2V/λmax(M)): d√V/dt ≤ −β_min/√(2λmax(M)).
    """
    beta = np.asarray(beta, dtype=float)
    if not (mu_max > 0 and v0 >= 0 and np.all(beta > 0)):
        raise ValueError(f"need μ_max > 0, V(0) ≥ 0, β > 0; got {mu_max!r}, {v0!r}, {beta!r}")
    return math.sqrt(2.0 * mu_max * v0) / float(np.min(beta))
