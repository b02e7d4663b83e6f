"""Armature-controlled DC motors, one per joint (book §3.6.1–3.6.2, (3.258), (3.259), (3.266)).

Per motor i, with armature current I_i, voltage v_i and rotor angle q_Mi:

    electrical (3.266):  L_i İ_i + R_ai I_i + K_bi q̇_Mi = v_i
    mechanical (3.267):  J_Mi q̈_Mi + B_Mi q̇_Mi + F_Mi + (load at the rotor) = K_Ti I_i

With the inductance neglected (L_i → 0) the current is algebraic, I = R_a⁻¹(v − K_b q̇_M), and
the motor torque becomes K_M v − K_M K_b q̇_M with K_M = diag{K_Ti / R_ai} (3.259). The book
lists K_bi but never uses it in (3.258); the back-emf term K_M K_b is a damping that adds to B_M
(notes A3.16, T3.17). The rotor inertia J_M and the gear live on the
:class:`~armcontrol.model.Robot` (``Link.motor_inertia``, ``Link.gear_ratio``); this value
holds the rest.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from ..link import ModelError

_POSITIVE = ("torque_constant", "resistance")
_NONNEGATIVE = ("back_emf", "inductance", "damping", "coulomb")


def _frozen(a: np.ndarray) -> np.ndarray:
    a = np.array(a, dtype=float)
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class DCMotors:
    """Electrical and rotor-friction parameters of n armature-controlled DC motors.

    Every field is a scalar (same for all motors) or a length-n sequence; scalars are broadcast to
    the length of the longest field. All-scalar parameters make one motor, which the arm models
    copy to every joint.

    Attributes
    ----------
    torque_constant : K_T (N m/A), > 0.
    back_emf : K_b (V s/rad), ≥ 0.
    resistance : armature resistance R_a (Ω), > 0.
    inductance : armature inductance L (H), ≥ 0; 0 means "neglected" (§3.6.1).
    damping : rotor viscous damping B_M (N m s/rad, at the motor), ≥ 0.
    coulomb : rotor Coulomb friction level, F_M = coulomb · sgn(q̇_M) (N m, at the motor), ≥ 0.
    """

    torque_constant: np.ndarray
    back_emf: np.ndarray
    resistance: np.ndarray
    # stored as arrays by __post_init__; the float defaults are the constructor's
    inductance: np.ndarray = 0.0  # type: ignore[assignment]
    damping: np.ndarray = 0.0  # type: ignore[assignment]
    coulomb: np.ndarray = 0.0  # type: ignore[assignment]

    if TYPE_CHECKING:  # the signature for type checkers: every field takes an array-like

        def __init__(
            self,
            torque_constant: ArrayLike,
            back_emf: ArrayLike,
            resistance: ArrayLike,
            inductance: ArrayLike = 0.0,
            damping: ArrayLike = 0.0,
            coulomb: ArrayLike = 0.0,
        ) -> None: ...

    def __post_init__(self) -> None:
        values = {}
        for f in fields(self):
            raw = getattr(self, f.name)
            try:
                arr = np.atleast_1d(np.asarray(raw, dtype=float))
            except (TypeError, ValueError) as exc:
                raise ModelError(f"DCMotors: {f.name} must be numeric, got {raw!r}") from exc
            if arr.ndim != 1:
                raise ModelError(
                    f"DCMotors: {f.name} must be a scalar or 1-D, got shape {arr.shape}"
                )
            if not np.all(np.isfinite(arr)):
                raise ModelError(f"DCMotors: {f.name} must be finite, got {arr.tolist()}")
            values[f.name] = arr
        n = max(a.size for a in values.values())
        for name, arr in values.items():
            if arr.size not in (1, n):
                raise ModelError(f"DCMotors: {name} has {arr.size} entries, expected 1 or {n}")
            if name in _POSITIVE and np.any(arr <= 0):
                raise ModelError(f"DCMotors: {name} must be > 0, got {arr.tolist()}")
            if name in _NONNEGATIVE and np.any(arr < 0):
                raise ModelError(f"DCMotors: {name} must be >= 0, got {arr.tolist()}")
            object.__setattr__(self, name, _frozen(np.broadcast_to(arr, (n,))))

    @classmethod
    def torque_source(cls, n: int) -> DCMotors:
        """Ideal torque sources: K_T = R_a = 1, K_b = L = B_M = F_M = 0, so K_M v = v (N m)."""
        return cls(torque_constant=np.ones(n), back_emf=0.0, resistance=1.0)

    @property
    def n(self) -> int:
        """Number of motors."""
        return self.torque_constant.size

    @property
    def motor_gain(self) -> np.ndarray:
        """K_M = K_T / R_a (3.259): rotor torque per volt at standstill (N m/V)."""
        return self.torque_constant / self.resistance

    @property
    def back_emf_damping(self) -> np.ndarray:
        """K_M K_b = K_T K_b / R_a: the electrical damping of §3.6.1 (N m s/rad, at the motor)."""
        return self.motor_gain * self.back_emf

    @property
    def electrical_time_constant(self) -> np.ndarray:
        """T = L / R_a (s), the matrix T of (3.270) (undefined in the text, notes T3.18)."""
        return self.inductance / self.resistance

    def for_joints(self, n: int, where: str) -> DCMotors:
        """These motors for an n-joint arm: itself, or n copies of a single motor.

        Raises ``ModelError`` if there are neither 1 nor n motors.
        """
        if self.n == n:
            return self
        if self.n == 1:
            return DCMotors(**{f.name: np.repeat(getattr(self, f.name), n) for f in fields(self)})
        raise ModelError(f"{where}: motors has {self.n} entries but the robot has {n} joints")

    def rotor_friction(self, motor_velocity: ArrayLike) -> np.ndarray:
        """B_M q̇_M + F_M(q̇_M), with F_M = coulomb·sgn(q̇_M) (3.258), (3.261)."""
        w = np.asarray(motor_velocity, dtype=float)
        return self.damping * w + self.coulomb * np.sign(w)

    def steady_current(self, voltage: ArrayLike, motor_velocity: ArrayLike) -> np.ndarray:
        """I = R_a⁻¹ (v − K_b q̇_M): (3.266) with L = 0."""
        return (np.asarray(voltage, dtype=float) - self.back_emf * motor_velocity) / self.resistance

    def current_rate(
        self, current: ArrayLike, voltage: ArrayLike, motor_velocity: ArrayLike
    ) -> np.ndarray:
        """İ = L⁻¹ (v − R_a I − K_b q̇_M) (3.266); needs every L_i > 0."""
        if np.any(self.inductance <= 0):
            raise ModelError(
                f"DCMotors: current_rate needs inductance > 0, got {self.inductance.tolist()} "
                "(use the reduced, inductance-neglected model instead)"
            )
        return (
            np.asarray(voltage, dtype=float)
            - self.resistance * current
            - self.back_emf * motor_velocity
        ) / self.inductance

    def torque(self, current) -> np.ndarray:
        """Electromagnetic rotor torque K_T I (3.267)."""
        return self.torque_constant * np.asarray(current, dtype=float)

    def torque_at_steady_current(self, voltage, motor_velocity) -> np.ndarray:
        """K_T I with I from :meth:`steady_current`: K_M v − K_M K_b q̇_M (§3.6.1)."""
        return self.torque(self.steady_current(voltage, motor_velocity))
