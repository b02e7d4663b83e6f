"""A DC motor driving a load through a flexible shaft, and its rigid reduction (book ex. 3.6-1).

Equations (3.274)–(3.276), with a load damping b_L added to (3.276) (the book uses b_L in the
rigid model (3.279) but has none in (3.276); b_L = 0 reproduces the book):

    L di/dt + R i + K_b ω_m = u
    J_m ω̇_m + b_m ω_m + b(ω_m − ω_L) + k(θ_m − θ_L) = K_T i
    J_L ω̇_L + b_L ω_L − b(ω_m − ω_L) − k(θ_m − θ_L) = 0

State x = [θ_L, θ_m, ω_L, ω_m, i] (3.277), matrices (3.278). Rigid shaft (ω_m = ω_L = ω,
J = J_m + J_L): state [θ, ω, i] with output ω, i.e. C = [0 1 0]. The printed (3.279) calls the
state [i ω]ᵀ and (3.280) prints C = [0 0 1] (the current); both are corrected (notes T3.20).

The book gives no K_T, K_b. K_T = 2, K_b = 0.5 (b_L = 0) reproduce (3.282) exactly
(H = 20/(s² + 11s + 20)); :meth:`MotorWithFlexibleShaft.book_example` uses them. The printed
flexible transfer functions (3.283)–(3.284) do not follow from the stated numbers (their
numerator s² + 3s + 44 should be J_L s² + b s + k ∝ s² + 2s + 20, and they miss the pole at 0 and
the real poles); the shaft-mode pair −3.4 ± j5.6, ζ = 0.52, ω_n = 6.55 and the zero at −10 agree.
Transfer functions come from :func:`scipy.signal.ss2tf`.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from ..link import ModelError

FLEXIBLE_STATES = ("theta_L", "theta_m", "omega_L", "omega_m", "current")
RIGID_STATES = ("theta", "omega", "current")


@dataclass(frozen=True)
class MotorWithFlexibleShaft:
    """Parameters of ex. 3.6-1 (SI units: kg m², N m s/rad, N m/rad, H, Ω, N m/A, V s/rad)."""

    motor_inertia: float
    load_inertia: float
    motor_damping: float
    shaft_stiffness: float
    shaft_damping: float
    inductance: float
    resistance: float
    torque_constant: float
    back_emf: float
    load_damping: float = 0.0

    def __post_init__(self):
        for f in fields(self):
            value = float(getattr(self, f.name))
            positive = f.name in (
                "motor_inertia",
                "load_inertia",
                "inductance",
                "resistance",
                "torque_constant",
            )
            if not np.isfinite(value) or value < 0 or (positive and value == 0):
                rule = "> 0" if positive else ">= 0"
                raise ModelError(
                    f"MotorWithFlexibleShaft: {f.name} must be finite and {rule}, "
                    f"got {getattr(self, f.name)!r}"
                )
            object.__setattr__(self, f.name, value)

    @classmethod
    def book_example(
        cls, *, shaft_stiffness: float = 2.0, shaft_damping: float = 0.2
    ) -> MotorWithFlexibleShaft:
        """Ex. 3.6-1: J_m = J_L = 0.1, L = 0.5, b_m = 0.2, R = 5; k = 2, b = 0.2 (case b).

        K_T = 2 and K_b = 0.5 are inferred (they reproduce (3.282)); b_L = 0.
        """
        return cls(
            motor_inertia=0.1,
            load_inertia=0.1,
            motor_damping=0.2,
            shaft_stiffness=shaft_stiffness,
            shaft_damping=shaft_damping,
            inductance=0.5,
            resistance=5.0,
            torque_constant=2.0,
            back_emf=0.5,
        )

    # --- flexible shaft, 5 states (3.277)–(3.278) ---------------------------------------------
    def state_space(self) -> tuple[np.ndarray, np.ndarray]:
        """(A, B) of ẋ = A x + B u for x = [θ_L, θ_m, ω_L, ω_m, i] (3.278)."""
        Jm, JL, k, b = (
            self.motor_inertia,
            self.load_inertia,
            self.shaft_stiffness,
            self.shaft_damping,
        )
        A = np.array(
            [
                [0, 0, 1, 0, 0],
                [0, 0, 0, 1, 0],
                [-k / JL, k / JL, -(b + self.load_damping) / JL, b / JL, 0],
                [
                    k / Jm,
                    -k / Jm,
                    b / Jm,
                    -(b + self.motor_damping) / Jm,
                    self.torque_constant / Jm,
                ],
                [0, 0, 0, -self.back_emf / self.inductance, -self.resistance / self.inductance],
            ],
            dtype=float,
        )
        B = np.array([[0.0], [0.0], [0.0], [0.0], [1.0 / self.inductance]])
        return A, B

    def transfer_function(self, output: str) -> tuple[np.ndarray, np.ndarray]:
        """(num, den) from u to ``output`` (one of FLEXIBLE_STATES), unreduced (degree 5)."""
        if output not in FLEXIBLE_STATES:
            raise ValueError(f"output must be one of {FLEXIBLE_STATES}, got {output!r}")
        A, B = self.state_space()
        C = np.eye(5)[[FLEXIBLE_STATES.index(output)]]
        from scipy import signal  # here: scipy.signal costs ~0.5 s to import

        num, den = signal.ss2tf(A, B, C, np.zeros((1, 1)))
        return num[0], den

    def zeros_poles_gain(
        self, output: str, *, cancel: bool = True, tol: float = 1e-9, cancel_tol: float = 1e-6
    ) -> tuple[np.ndarray, np.ndarray, float]:
        """(zeros, poles, gain) from u to ``output``.

        Numerator coefficients below ``tol`` times the largest are round-off from ss2tf and are
        dropped. With ``cancel``, pole-zero pairs closer than ``cancel_tol`` (relative) are
        removed: the s = 0 pair of the speed outputs, which makes them BIBO stable.
        """
        num, den = self.transfer_function(output)
        num = num[np.argmax(np.abs(num) > tol * np.max(np.abs(num))) :]
        from scipy import signal

        zeros, poles, gain = signal.tf2zpk(num, den)
        zeros, poles = list(zeros), list(poles)
        if cancel:
            for z in list(zeros):
                hit = [p for p in poles if abs(p - z) <= cancel_tol * max(1.0, abs(z))]
                if hit:
                    zeros.remove(z)
                    poles.remove(hit[0])
        return np.array(zeros), np.array(poles), float(gain)

    def shaft_mode(self) -> tuple[float, float]:
        """(ω_n, ζ) of the complex eigenvalue pair of A (the shaft mode)."""
        eig = np.linalg.eigvals(self.state_space()[0])
        complex_pair = eig[np.abs(eig.imag) > 1e-9]
        if complex_pair.size == 0:
            raise ValueError("the shaft mode is overdamped: A has no complex eigenvalues")
        s = complex_pair[np.argmax(complex_pair.imag)]
        wn = float(abs(s))
        return wn, float(-s.real / wn)

    # --- rigid shaft (3.279)–(3.281), corrected ------------------------------------------------
    def rigid_state_space(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(A, B, C) for x = [θ, ω, i], output ω (corrected (3.279)–(3.280))."""
        J = self.motor_inertia + self.load_inertia
        damping = self.motor_damping + self.load_damping
        A = np.array(
            [
                [0, 1, 0],
                [0, -damping / J, self.torque_constant / J],
                [0, -self.back_emf / self.inductance, -self.resistance / self.inductance],
            ],
            dtype=float,
        )
        B = np.array([[0.0], [0.0], [1.0 / self.inductance]])
        C = np.array([[0.0, 1.0, 0.0]])
        return A, B, C

    def rigid_transfer_function(self) -> tuple[np.ndarray, np.ndarray]:
        """H(s) = K_T / ((Ls + R)[(J_m + J_L)s + b_m + b_L] + K_T K_b) (3.281), as (num, den)."""
        J = self.motor_inertia + self.load_inertia
        den = np.polymul(
            [self.inductance, self.resistance], [J, self.motor_damping + self.load_damping]
        )
        den = np.polyadd(den, [self.torque_constant * self.back_emf])
        return np.array([self.torque_constant]), den
