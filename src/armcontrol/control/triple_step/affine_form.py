"""The affine state-space form of the triple-step paper, eq. (4), and its A(x), B(x) of eq. (5).

    ẋ₁ = f₁(x₁) + g₁(x₁) x₂,   ẋ₂ = f₂(x) + g₂(x) u,   y = x₁                        (4)

Differentiating the output twice (eq. (5); the paper prints A(x)ẋ₂ where the chain rule gives
A(x)ẋ₁, notes-triple-step §1):

    ÿ = A(x) ẋ₁ + g₁(x₁) f₂(x) + B(x) u,
    A(x) = ∂f₁/∂x₁ + ∂(g₁(x₁) x₂)/∂x₁ (x₂ held),   B(x) = g₁(x₁) g₂(x).

:class:`AffineForm` is the general form (A by central differences unless a subclass knows it);
:class:`RigidArmForm` is a rigid arm M(q)q̈ + V_m(q, q̇)q̇ + G(q) + F(q̇) = u written this way:
x₁ = q, x₂ = q̇, f₁ = 0, g₁ = I, f₂ = −M⁻¹(V_m q̇ + G + F), g₂ = M⁻¹, hence A = 0 and B = M⁻¹.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from ...model import Robot, coriolis, friction, gravity, inertia


class AffineTerms(NamedTuple):
    """f₂(x), g₂(x), A(x), B(x) at one state, what the triple-step law needs."""

    f2: np.ndarray
    g2: np.ndarray
    A: np.ndarray
    B: np.ndarray


class AffineForm:
    """ẋ₁ = f₁(x₁) + g₁(x₁)x₂, ẋ₂ = f₂(x) + g₂(x)u, y = x₁ (eq. (4)); subclasses give f, g."""

    n: int

    def terms(self, x1: np.ndarray, x2: np.ndarray) -> AffineTerms:
        """f₂, g₂, A, B at x (a subclass may share work between them)."""
        return AffineTerms(self.f2(x1, x2), self.g2(x1, x2), self.A(x1, x2), self.B(x1, x2))

    def f1(self, x1: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def g1(self, x1: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def f2(self, x1: np.ndarray, x2: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def g2(self, x1: np.ndarray, x2: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def output_rate(self, x1: np.ndarray, x2: np.ndarray) -> np.ndarray:
        """ẏ = ẋ₁ = f₁(x₁) + g₁(x₁) x₂."""
        return self.f1(x1) + self.g1(x1) @ x2

    def A(self, x1: np.ndarray, x2: np.ndarray, step: float = 1e-6) -> np.ndarray:
        """A(x) = ∂(f₁ + g₁x₂)/∂x₁ at fixed x₂ (eq. (5)), by central differences."""
        x1 = np.asarray(x1, dtype=float)
        out = np.empty((x1.size, x1.size))
        for j in range(x1.size):
            h = step * max(1.0, abs(x1[j]))
            up, down = x1.copy(), x1.copy()
            up[j] += h
            down[j] -= h
            out[:, j] = (self.output_rate(up, x2) - self.output_rate(down, x2)) / (2.0 * h)
        return out

    def B(self, x1: np.ndarray, x2: np.ndarray) -> np.ndarray:
        """B(x) = g₁(x₁) g₂(x) (eq. (5))."""
        return self.g1(x1) @ self.g2(x1, x2)


@dataclass(frozen=True, eq=False)
class RigidArmForm(AffineForm):
    """A rigid arm in the form (4): f₁ = 0, g₁ = I, f₂ = −M⁻¹(V_m q̇ + G + F), g₂ = M⁻¹.

    ``model`` is the controller's arm; ``extra_friction`` an optional q̇ ↦ (n,) friction law the
    engine's F_v q̇ + F_c sgn(q̇) cannot express (the paper's c·arctan(100 q̇)), added to F.
    """

    model: Robot
    extra_friction: Callable | None = None

    @property
    def n(self) -> int:  # type: ignore[override]
        return self.model.n

    def nonlinear(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """N(q, q̇) = V_m(q, q̇)q̇ + G(q) + F(q̇)."""
        out = coriolis(self.model, q, qd) @ qd + gravity(self.model, q) + friction(self.model, qd)
        if self.extra_friction is not None:
            out = out + np.asarray(self.extra_friction(qd), dtype=float)
        return out

    def terms(self, x1, x2) -> AffineTerms:
        """One inertia evaluation for f₂ = −M⁻¹N, g₂ = B = M⁻¹, A = 0."""
        Minv = np.linalg.inv(inertia(self.model, x1))
        return AffineTerms(-Minv @ self.nonlinear(x1, x2), Minv, np.zeros((self.n, self.n)), Minv)

    def f1(self, x1):
        return np.zeros(self.n)

    def g1(self, x1):
        return np.eye(self.n)

    def f2(self, x1, x2):
        return -np.linalg.solve(inertia(self.model, x1), self.nonlinear(x1, x2))

    def g2(self, x1, x2):
        return np.linalg.inv(inertia(self.model, x1))

    def A(self, x1, x2, step: float = 1e-6):
        """A = 0: f₁ = 0 and g₁ = I do not depend on q."""
        return np.zeros((self.n, self.n))

    def B(self, x1, x2):
        """B = M(q)⁻¹."""
        return np.linalg.inv(inertia(self.model, x1))


__all__ = ["AffineForm", "AffineTerms", "RigidArmForm"]
