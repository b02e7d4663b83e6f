"""Digital versions of a continuous compensator (book §4.5.1, (4.107)–(4.111)).

A continuous LTI compensator from the tracking error ξ to the command v,

    ẋ = A x + B ξ,   v = C x + D ξ              (transfer matrix K(s) = C (sI − A)⁻¹ B + D)

is approximated by a discrete one x_{k+1} = Φ x_k + Γ ξ_k, v_k = C_d x_k + D_d ξ_k by
replacing s with

* Euler (4.110), s ≈ (z − 1)/T:  Φ = I + T A, Γ = T B, C_d = C, D_d = D;
* bilinear / Tustin (4.111), s ≈ (2/T)(z − 1)/(z + 1) (trapezoidal rule; maps the open left
  half plane into the unit disc): with W = (I − T A/2)⁻¹,
  Φ = W (I + T A/2), Γ = T W B, C_d = C W, D_d = D + (T/2) C W B.

Both are computed by :func:`scipy.signal.cont2discrete` (methods "euler" and "bilinear"); the
tests check these closed forms and K_d(z) = K(s(z)) at sample points. Euler of a PID's
derivative (z − 1)/T is non-causal as a difference equation (notes-ch4 C7), so here the
compensator is given in state space with a proper K(s) (e.g. a PD with a lead/filter pole, or
the derivative taken from the measured ė as an input).

:class:`DigitalLTIController` runs such a discrete compensator on the tracking error, either
alone (τ = v, an independent-joint law) or as the outer loop of computed torque,
τ = M̂(q̈_d + v) + N̂, i.e. (4.35) with u = −v = −K e (4.108), which gives ë = −v with an
exact model (4.37).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.signal import cont2discrete

from ..model import Robot, two_velocity
from .base import Controller, Measurement, Reference, tracking_error

METHODS = ("euler", "bilinear")


def _matrix(value, name: str) -> np.ndarray:
    a = np.atleast_2d(np.asarray(value, dtype=float))
    if a.ndim != 2 or not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be a finite matrix, got {value!r}")
    return a


@dataclass(frozen=True, eq=False)
class StateSpace:
    """A state-space system (A, B, C, D); ``period`` None means continuous, else discrete."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    period: float | None = None

    @classmethod
    def create(cls, A, B, C, D, period: float | None = None) -> StateSpace:
        A, B, C, D = (_matrix(m, name) for m, name in ((A, "A"), (B, "B"), (C, "C"), (D, "D")))
        nx = A.shape[0]
        if A.shape != (nx, nx):
            raise ValueError(f"A must be square, got shape {A.shape}")
        if nx == 0 or B.shape[0] != nx or C.shape[1] != nx:
            raise ValueError(
                f"shapes do not fit: A {A.shape}, B {B.shape}, C {C.shape} "
                "(need B with A's rows and C with A's columns)"
            )
        if D.shape != (C.shape[0], B.shape[1]):
            raise ValueError(f"D must have shape {(C.shape[0], B.shape[1])}, got {D.shape}")
        if period is not None and not (np.isfinite(period) and period > 0):
            raise ValueError(f"period must be > 0, got {period!r}")
        return cls(A, B, C, D, None if period is None else float(period))

    @property
    def inputs(self) -> int:
        return self.B.shape[1]

    @property
    def outputs(self) -> int:
        return self.C.shape[0]

    @property
    def states(self) -> int:
        return self.A.shape[0]

    def frequency_response(self, point: complex) -> np.ndarray:
        """C (pI − A)⁻¹ B + D at the complex point p (s for continuous, z for discrete)."""
        nx = self.states
        return self.C @ np.linalg.solve(point * np.eye(nx) - self.A, self.B) + self.D


def discretise(system: StateSpace, period: float, method: str = "bilinear") -> StateSpace:
    """The discrete (Φ, Γ, C_d, D_d) of a continuous compensator by Euler (4.110) or bilinear
    (Tustin, 4.111) substitution, via :func:`scipy.signal.cont2discrete`."""
    if system.period is not None:
        raise ValueError("system is already discrete (period set); give a continuous one")
    if method not in METHODS:
        raise ValueError(f"method must be one of {METHODS}, got {method!r}")
    if not (np.isfinite(period) and period > 0):
        raise ValueError(f"period must be > 0, got {period!r}")
    Phi, Gamma, Cd, Dd, _ = cont2discrete(
        (system.A, system.B, system.C, system.D), float(period), method=method
    )
    return StateSpace.create(Phi, Gamma, Cd, Dd, period=float(period))


def pd_lead(kp, kd, pole, n: int | None = None) -> StateSpace:
    """A PD with a lead (filter) pole N, per joint: K(s) = k_p + k_d N s/(s + N).

    Gains are scalars or per-joint arrays; ``n`` repeats scalars over n joints.

    Realisation (diagonal over joints): ẋ = −N x + ξ, v = −k_d N² x + (k_p + k_d N) ξ, since
    k_d N s/(s + N) = k_d N − k_d N²/(s + N). As N → ∞ it tends to the PD k_p + k_d s of (4.109).
    """
    kp, kd, N = (np.atleast_1d(np.asarray(v, dtype=float)) for v in (kp, kd, pole))
    kp, kd, N = np.broadcast_arrays(kp, kd, N)
    if n is not None:
        if kp.size not in (1, n):
            raise ValueError(f"gains have {kp.size} entries, expected 1 or n = {n}")
        kp, kd, N = (np.broadcast_to(v, (n,)) for v in (kp, kd, N))
    if np.any(N <= 0):
        raise ValueError(f"lead pole must be > 0, got {N.tolist()}")
    return StateSpace.create(np.diag(-N), np.eye(N.size), np.diag(-kd * N**2), np.diag(kp + kd * N))


@dataclass(frozen=True, eq=False)
class DigitalLTIController(Controller):
    """A discrete compensator on the tracking error, state advanced once per sample.

    Input ξ_k = e_k (``use_velocity=False``, position-only sensing) or [e_k; ė_k]; output
    v_k = C_d x_k + D_d ξ_k; state x_{k+1} = Φ x_k + Γ ξ_k in :meth:`discrete_update`.
    Torque: τ = v_k, or with a ``model``, the computed-torque law τ = M̂(q̈_d + v_k) + N̂.
    """

    compensator: StateSpace
    n: int
    model: Robot | None = None
    use_velocity: bool = False
    continuous = False

    @classmethod
    def create(
        cls, compensator: StateSpace, n: int, model: Robot | None = None, use_velocity=False
    ) -> DigitalLTIController:
        if compensator.period is None:
            raise ValueError("compensator is continuous: discretise it first (discretise(...))")
        width = 2 * n if use_velocity else n
        if compensator.inputs != width or compensator.outputs != n:
            raise ValueError(
                f"compensator must have {width} inputs and {n} outputs, got "
                f"{compensator.inputs} inputs and {compensator.outputs} outputs"
            )
        if model is not None and model.n != n:
            raise ValueError(f"model has {model.n} joints, expected n = {n}")
        return cls(compensator=compensator, n=n, model=model, use_velocity=bool(use_velocity))

    def state_size(self) -> int:
        return self.compensator.states

    def state_names(self) -> list[str]:
        return [f"compensator_x{i + 1}" for i in range(self.state_size())]

    def _input(self, measurement: Measurement, reference: Reference) -> np.ndarray:
        e, ed = tracking_error(measurement, reference)
        return np.concatenate([e, ed]) if self.use_velocity else e

    def torque(
        self, t: float, measurement: Measurement, reference: Reference, state: np.ndarray
    ) -> np.ndarray:
        c = self.compensator
        v = c.C @ state + c.D @ self._input(measurement, reference)
        if self.model is None:
            return v
        q, qd = measurement.q, measurement.qd
        return two_velocity(self.model, q, qd, qd, reference.qdd + v)

    def discrete_update(
        self,
        t: float,
        measurement: Measurement,
        reference: Reference,
        state: np.ndarray,
        period: float,
    ) -> np.ndarray:
        c = self.compensator
        if abs(period - c.period) > 1e-12 * c.period:
            raise ValueError(
                f"the compensator was discretised for T = {c.period} s but runs at {period} s"
            )
        return c.A @ state + c.B @ self._input(measurement, reference)
