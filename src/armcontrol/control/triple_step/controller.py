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
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from ...model import two_velocity
from ..base import Controller, Measurement, Reference, tracking_error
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
    a = np.asarray(value, dtype=float)
    if a.ndim == 0:
        a = np.full(n, float(a))
    if a.shape != (n,):
        raise ValueError(f"gain {name} must be a number or {n} numbers, got shape {a.shape}")
    if not (np.all(np.isfinite(a)) and np.all(a > 0)):
        raise ValueError(f"gain {name} must be finite and > 0, got {a.tolist()}")
    a.setflags(write=False)
    return a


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

    @classmethod
    def create(
        cls,
        form: AffineForm,
        k0=PAPER_GAINS["k0"],
        k1=PAPER_GAINS["k1"],
        k2=PAPER_GAINS["k2"],
        integral0=None,
    ) -> TripleStep:
        """The controller with gains k₀, k₁, k₂ > 0 (defaults: the paper's table 1)."""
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

    def torque(
        self, t: float, measurement: Measurement, reference: Reference, state: np.ndarray
    ) -> np.ndarray:
        """u = u_s + u_f + u_e (18)."""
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

    def state_rate(
        self, t: float, measurement: Measurement, reference: Reference, state: np.ndarray
    ) -> np.ndarray:
        """χ̇ = e₁."""
        return reference.q - measurement.q

    def compiled_law(self):
        """For a :class:`RigidArmForm` (with no friction beyond the Robot's, or a
        :class:`~armcontrol.model.smooth_friction.SmoothFriction`), the reduced form (17) as
        ("computed_torque_pid", …) for a compiled loop: the same torque as the three parts to
        rounding (tests). None otherwise, or for a subclass that changes any part of the law."""
        from ...model.smooth_friction import SmoothFriction

        form = self.form
        parts = ("torque", "parts", "state_rate", "initial_state", "discrete_update")
        if any(getattr(type(self), name) is not getattr(TripleStep, name) for name in parts):
            return None
        if type(form) is not RigidArmForm:
            return None
        friction = form.extra_friction
        if friction is not None and not isinstance(friction, SmoothFriction):
            return None
        data = {
            "kp": np.diag(self.kp),
            "kv": np.diag(self.kd),
            "ki": np.diag(self.ki),
            "chain": form.model.kin.chain,
            "friction": None if friction is None else friction.table(),
        }
        return ("computed_torque_pid", data)

    def lyapunov(self, measurement: Measurement, reference: Reference, state: np.ndarray) -> float:
        """V₂ = ½k₀χ² + ½e₁² + ½e₃² summed over joints (after (20)); V̇₂ = −k₁e₁² − k₂e₃² ≤ 0
        along the exact closed loop."""
        e1 = reference.q - measurement.q
        e1d = reference.qd - self.form.output_rate(measurement.q, measurement.qd)
        e3 = -self.k1 * e1 - self.k0 * state - e1d
        return float(0.5 * np.sum(self.k0 * state**2 + e1**2 + e3**2))


__all__ = ["TripleStep", "TripleStepParts", "PAPER_GAINS"]
