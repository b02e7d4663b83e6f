"""The triple-step tracking controller (Yu et al. 2020, §3, eqs. (6)–(18)).

For the affine system (4) with A(x), B(x) of eq. (5) (:mod:`.affine_form`), e₁ = y* − y,
χ = ∫e₁ dt, and gains k₀, k₁, k₂ > 0, the control is built in three named steps:

1. quasi-steady-state control (ẏ = ÿ = 0):  u_s = −g₂⁻¹ f₂                          (6)
   (the paper writes −f₂/g₂ for this matrix quotient);
2. reference-variable feed-forward (ẏ = ẏ*, ÿ = ÿ*):  u_f = B⁻¹ ÿ* − B⁻¹ A ẏ*         (7)
3. error feedback by backstepping: with the virtual control e₂* = −k₁e₁ − k₀χ (11) and
   e₃ = e₂* − ė₁, V₂ = ½k₀χ² + ½e₁² + ½e₃² has V̇₂ = −k₁e₁² − k₂e₃² for
   u_e = B⁻¹(k₁ + A)ė₁ + B⁻¹(1 + k₀)e₁ − B⁻¹k₂e₃                                      (16)
       = B⁻¹[(1 + k₀ + k₁k₂)e₁ + k₀k₂χ + (k₁ + k₂ + A)ė₁]                              (17)

and u = u_s + u_f + u_e (18). With u_s, u_f the closed loop is ë₁ = Aė₁ − Bu_e (the paper's
(8) prints ė₁ on the left), so the error obeys, per joint, with K_p = 1 + k₀ + k₁k₂,
K_i = k₀k₂, K_d = k₁ + k₂:

    χ⃛ + K_d χ̈ + K_p χ̇ + K_i χ = 0   (χ̇ = e₁)                                       (20)–(22)

For a rigid arm (A = 0, B = M⁻¹, u_s = V_m q̇ + G + F, u_f = M q̈*) the controller is exactly
computed torque with a PID outer loop, u = M(q̈* + K_p e + K_i χ + K_d ė) + V_m q̇ + G + F
(book (4.69)); :meth:`TripleStep.reduced_torque` evaluates that form in one Newton–Euler pass.
Corrections to the printed text (notes-triple-step §1): "when k₃ > 0" after (16) is k₂ > 0;
the (13) text drops −k₀χ from ė₁.

Gains may be scalars (the paper: k₀ = 5, k₁ = 15, k₂ = 38) or one value per joint (diagonal
gains commute, so (17) holds joint by joint). The internal state is χ (n entries); a digital
implementation advances it by forward Euler, χ_{k+1} = χ_k + T e₁,k (base class).

Compiled forms (:meth:`TripleStep.compiled_law`), for a :class:`RigidArmForm` whose extra
friction is none or a :class:`~armcontrol.model.smooth_friction.SmoothFriction`: the literal
three parts (:func:`triple_step_parts_law`: M(q) by the composite-rigid-body algorithm,
f₂ = −M⁻¹N, g₂ = B = M⁻¹, A = 0, then (6), (7), (16), each inverse of g₂ or B applied as M), or
with ``reduced=True`` the one-pass form (17) (computed torque with PID). On any other
:class:`AffineForm` (Python functions f₁, g₁, f₂, g₂) the controller runs its Python
:meth:`TripleStep.parts`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from ...jit import kernel
from ...model import kernels as mk
from ...model import two_velocity
from ...model.smooth_friction import SmoothFriction
from ..base import (
    Controller,
    Measurement,
    Reference,
    check_entries,
    python_fallback,
    tracking_error,
)
from ..computed_torque_pid import pid_law
from ..law import Law, pack, take_matrix, take_vector
from .affine_form import AffineForm, RigidArmForm

#: The paper's gains, table 1.
PAPER_GAINS = {"k0": 5.0, "k1": 15.0, "k2": 38.0}


class TripleStepParts(NamedTuple):
    """The three parts of u = u_s + u_f + u_e (eqs. (6), (7), (16))."""

    steady_state: np.ndarray
    feedforward: np.ndarray
    feedback: np.ndarray

    @property
    def total(self) -> np.ndarray:
        return self.steady_state + self.feedforward + self.feedback


def _positive_gain(name: str, value, n: int) -> np.ndarray:
    """k_i > 0: a number or n numbers, refused in the words of a job file
    (:func:`~armcontrol.control.base.check_entries`)."""
    return check_entries(value, n, name, gt=0)


@kernel
def triple_step_parts_law(t, period, measured, reference, state, params, work):
    """u = u_s + u_f + u_e (6), (7), (16), (18) on a rigid arm's affine form, and χ̇ = e₁;
    params (k₀, k₁, k₂ per joint, model, smooth friction rows (c_i, k) or none).

    The arm's form: f₁ = 0, g₁ = I (so ẏ = q̇ and A = 0), f₂ = −M⁻¹N, g₂ = B = M⁻¹, with
    N = V_m q̇ + G + F (+ the smooth friction). The parts are formed one by one, as the paper
    writes them: f₂ by a Cholesky solve of M, and every g₂⁻¹x = B⁻¹x as M x (the inverse of
    M⁻¹, exactly), so no matrix is inverted:
    u_s = −g₂⁻¹f₂, u_f = B⁻¹(ÿ* − Aẏ*), u_e = B⁻¹[(k₁ + A)ė₁ + (1 + k₀)e₁ − k₂e₃],
    e₃ = −k₁e₁ − k₀χ − ė₁ (11), e₁ = y* − y, ė₁ = ẏ* − ẏ.
    """
    n = measured.q.shape[0]
    q = measured.q
    qd = measured.qd
    k0, o = take_vector(params, 0, n)
    k1, o = take_vector(params, o, n)
    k2, o = take_vector(params, o, n)
    chain, o = take_matrix(params, o, n + 1, mk.CHAIN_WIDTH)
    nf = int(params[o])
    fr, o = take_matrix(params, o + 1, nf, 2)
    M, w = take_matrix(work, 0, n, n)
    N, w = take_vector(work, w, n)
    f2, w = take_vector(work, w, n)
    zero, w = take_vector(work, w, n)
    b_f, w = take_vector(work, w, n)
    b_e, w = take_vector(work, w, n)
    tau, w = take_vector(work, w, n)
    rate, w = take_vector(work, w, n)
    mk.crba(chain, q, M)
    for i in range(n):
        zero[i] = 0.0
    mk.rnea_two_velocity(chain, q, qd, qd, zero, 1.0, N)
    mk.friction(chain, qd, N)
    for i in range(nf):
        N[i] += fr[i, 0] * np.arctan(fr[i, 1] * qd[i])
    mk.cholesky_solve(M, N, f2)  # M⁻¹N
    for i in range(n):
        f2[i] = -f2[i]  # f₂ = −M⁻¹N
    for i in range(n):
        e1 = reference[0, i] - q[i]
        e1d = reference[1, i] - qd[i]  # ẏ = f₁ + g₁ q̇ = q̇
        e3 = -k1[i] * e1 - k0[i] * state[i] - e1d
        b_f[i] = reference[2, i]  # ÿ* − A ẏ*, A = 0
        b_e[i] = k1[i] * e1d + (1.0 + k0[i]) * e1 - k2[i] * e3  # (k₁ + A)ė₁ + …
        rate[i] = e1
    for i in range(n):  # g₂⁻¹ = B⁻¹ = M
        u_s = 0.0
        u_f = 0.0
        u_e = 0.0
        for j in range(n):
            u_s -= M[i, j] * f2[j]
            u_f += M[i, j] * b_f[j]
            u_e += M[i, j] * b_e[j]
        tau[i] = u_s + u_f + u_e
    return tau, rate


@dataclass(frozen=True, eq=False)
class TripleStep(Controller):
    """The triple-step controller of eqs. (6), (7), (16)–(18) for an :class:`AffineForm`.

    State: χ = ∫ e₁ dt (n entries, zero at t₀ unless ``integral0`` is given).
    """

    form: AffineForm
    k0: np.ndarray
    k1: np.ndarray
    k2: np.ndarray
    integral0: np.ndarray
    reduced: bool = False

    @classmethod
    def create(
        cls,
        form: AffineForm,
        k0: ArrayLike = PAPER_GAINS["k0"],
        k1: ArrayLike = PAPER_GAINS["k1"],
        k2: ArrayLike = PAPER_GAINS["k2"],
        integral0=None,
        reduced: bool = False,
    ) -> TripleStep:
        """The controller with gains k₀, k₁, k₂ > 0 (defaults: the paper's table 1);
        ``reduced`` evaluates the rigid arm's one-pass form (17) instead of the three parts."""
        n = form.n
        z0 = np.zeros(n) if integral0 is None else np.asarray(integral0, dtype=float)
        if z0.shape != (n,) or not np.all(np.isfinite(z0)):
            raise ValueError(f"integral0 must be {n} finite numbers, got {integral0!r}")
        return cls(
            form=form,
            k0=_positive_gain("k0", k0, n),
            k1=_positive_gain("k1", k1, n),
            k2=_positive_gain("k2", k2, n),
            integral0=z0,
            reduced=bool(reduced),
        )

    @property
    def n(self) -> int:
        return self.form.n

    # -- the equivalent PID outer loop ----------------------------------------------------
    @property
    def kp(self) -> np.ndarray:
        """K_p = 1 + k₀ + k₁k₂ (per joint)."""
        return 1.0 + self.k0 + self.k1 * self.k2

    @property
    def ki(self) -> np.ndarray:
        """K_i = k₀k₂ (per joint)."""
        return self.k0 * self.k2

    @property
    def kd(self) -> np.ndarray:
        """K_d = k₁ + k₂ (per joint)."""
        return self.k1 + self.k2

    # -- Controller interface --------------------------------------------------------------
    def state_size(self) -> int:
        return self.n

    def state_names(self) -> list[str]:
        return [f"chi{i + 1}" for i in range(self.n)]

    def initial_state(
        self, t0: float, measurement: Measurement, reference: Reference
    ) -> np.ndarray:
        return self.integral0.copy()

    def parts(
        self, t: float, measurement: Measurement, reference: Reference, state: np.ndarray
    ) -> TripleStepParts:
        """u_s, u_f, u_e as the paper builds them, eqs. (6), (7), (16)."""
        q, qd = measurement.q, measurement.qd
        e1 = reference.q - q
        e1d = reference.qd - self.form.output_rate(q, qd)  # ė₁ = ẏ* − ẏ
        chi = state
        f2, g2, A, B = self.form.terms(q, qd)
        u_s = -np.linalg.solve(g2, f2)
        u_f = np.linalg.solve(B, reference.qdd - A @ reference.qd)
        e3 = -self.k1 * e1 - self.k0 * chi - e1d  # e₃ = e₂* − e₂, (11)
        u_e = np.linalg.solve(
            B, (self.k1[:, None] * np.eye(self.n) + A) @ e1d + (1.0 + self.k0) * e1 - self.k2 * e3
        )
        return TripleStepParts(u_s, u_f, u_e)

    @python_fallback
    def torque(
        self, t: float, measurement: Measurement, reference: Reference, state: np.ndarray
    ) -> np.ndarray:
        """u = u_s + u_f + u_e (18): the compiled law where there is one, else :meth:`parts`."""
        if self.built_law() is not None:
            return super().torque(t, measurement, reference, state)
        if self.reduced:
            return self.reduced_torque(t, measurement, reference, state)
        return self.parts(t, measurement, reference, state).total

    def reduced_torque(
        self, t: float, measurement: Measurement, reference: Reference, state: np.ndarray
    ) -> np.ndarray:
        """(17) for a rigid arm: M(q̈* + K_p e + K_i χ + K_d ė) + V_m q̇ + G + F, one RNEA pass."""
        form = self.form
        if not isinstance(form, RigidArmForm):
            raise TypeError(f"the reduced form needs a RigidArmForm, got {type(form).__name__}")
        e, ed = tracking_error(measurement, reference)
        a = reference.qdd + self.kp * e + self.ki * state + self.kd * ed
        q, qd = measurement.q, measurement.qd
        u = two_velocity(form.model, q, qd, qd, a)
        if form.extra_friction is not None:
            u = u + np.asarray(form.extra_friction(qd), dtype=float)
        return u

    @python_fallback
    def state_rate(
        self, t: float, measurement: Measurement, reference: Reference, state: np.ndarray
    ) -> np.ndarray:
        """χ̇ = e₁."""
        if self.built_law() is not None:
            return super().state_rate(t, measurement, reference, state)
        return reference.q - measurement.q

    def compiled_law(self) -> Law | None:
        """For a :class:`RigidArmForm` with no friction beyond the Robot's, or a
        :class:`~armcontrol.model.smooth_friction.SmoothFriction`: the literal three parts
        (:func:`triple_step_parts_law`), or the reduced form (17) with ``reduced``. None on any
        other form (the Python :meth:`parts` run)."""
        form = self.form
        if type(form) is not RigidArmForm:
            return None
        friction = form.extra_friction
        if friction is not None and not isinstance(friction, SmoothFriction):
            return None
        table = None if friction is None else friction.table()
        if self.reduced:
            return pid_law(
                form.model, np.diag(self.kp), np.diag(self.kd), np.diag(self.ki), table,
                name="TripleStep (reduced form (17))",
            )  # fmt: skip
        fr = np.zeros((0, 2)) if table is None else table
        params = pack(self.k0, self.k1, self.k2, form.model.kin.chain, fr.shape[0], fr)
        n = self.n
        return Law(triple_step_parts_law, params, n, "rate", n * n + 7 * n, name="TripleStep")

    def lyapunov(self, measurement: Measurement, reference: Reference, state: np.ndarray) -> float:
        """V₂ = ½k₀χ² + ½e₁² + ½e₃² summed over joints (after (20)); V̇₂ = −k₁e₁² − k₂e₃² ≤ 0
        along the exact closed loop."""
        e1 = reference.q - measurement.q
        e1d = reference.qd - self.form.output_rate(measurement.q, measurement.qd)
        e3 = -self.k1 * e1 - self.k0 * state - e1d
        return float(0.5 * np.sum(self.k0 * state**2 + e1**2 + e3**2))


__all__ = ["TripleStep", "TripleStepParts", "PAPER_GAINS"]
