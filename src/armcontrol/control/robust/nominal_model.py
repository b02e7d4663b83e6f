"""The controller's nominal model M̂, V̂_m, Ĝ, F̂ of chapter 5's robust laws.

Chapter 5 designs against estimates: (5.11) τ = M̂ν + N̂, (5.106) M̂q̈_r + V̂_m q̇_r + Ĝ, (5.131)
M̂q̈_d + V̂_m q̇_d + Ĝ. The estimate is either a full arm (its own :class:`~armcontrol.model.Robot`,
e.g. a perturbed copy of the plant) or the crude "non-model-based" choice of the examples,
a constant inertia with nothing else: (5.140), (5.148) M̂ = 6I, V̂_m = 0, Ĝ = 0.
:func:`nominal_model` turns either into a :class:`NominalModel`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...model import Robot, coriolis, friction, gravity, inertia, two_velocity


class NominalModel:
    """M̂(q), V̂_m(q, q̇), Ĝ(q), F̂(q̇) and the two-velocity form M̂a + V̂_m v + Ĝ + F̂."""

    n: int

    def inertia(self, q) -> np.ndarray:
        raise NotImplementedError

    def coriolis(self, q, qd) -> np.ndarray:
        raise NotImplementedError

    def gravity(self, q) -> np.ndarray:
        raise NotImplementedError

    def friction(self, qd) -> np.ndarray:
        raise NotImplementedError

    def friction_coefficients(self) -> tuple[np.ndarray, np.ndarray]:
        """(viscous, Coulomb) per joint of F̂(q̇) = F_v q̇ + F_c sgn(q̇)."""
        raise NotImplementedError

    def two_velocity(self, q, qd, v, a) -> np.ndarray:
        """M̂(q)a + V̂_m(q, q̇)v + Ĝ(q) + F̂(q̇)."""
        return self.inertia(q) @ a + self.coriolis(q, qd) @ v + self.gravity(q) + self.friction(qd)


@dataclass(frozen=True, eq=False)
class RobotNominal(NominalModel):
    """The estimate is an arm model: M̂ = M_robot(q), V̂_m, Ĝ, F̂ of ``robot`` (Christoffel V_m)."""

    robot: Robot

    @property
    def n(self) -> int:
        return self.robot.n

    def inertia(self, q) -> np.ndarray:
        return inertia(self.robot, q)

    def coriolis(self, q, qd) -> np.ndarray:
        return coriolis(self.robot, q, qd)

    def gravity(self, q) -> np.ndarray:
        return gravity(self.robot, q)

    def friction(self, qd) -> np.ndarray:
        return friction(self.robot, qd)

    def friction_coefficients(self) -> tuple[np.ndarray, np.ndarray]:
        return np.asarray(self.robot.viscous, dtype=float), np.asarray(
            self.robot.coulomb, dtype=float
        )

    def two_velocity(self, q, qd, v, a) -> np.ndarray:
        # one Newton–Euler pass (model.two_velocity)
        return two_velocity(self.robot, q, qd, v, a)


@dataclass(frozen=True, eq=False)
class ConstantInertiaNominal(NominalModel):
    """M̂ = a constant symmetric positive-definite matrix, V̂_m = 0, Ĝ = 0, F̂ = 0 ((5.140))."""

    matrix: np.ndarray

    @classmethod
    def create(cls, matrix, n: int | None = None) -> ConstantInertiaNominal:
        """``matrix``: an n×n SPD matrix, or a number / n numbers (a diagonal, needs ``n``
        for a number)."""
        a = np.asarray(matrix, dtype=float)
        if a.ndim == 0:
            if n is None:
                raise ValueError("ConstantInertiaNominal: give n with a scalar inertia")
            a = float(a) * np.eye(n)
        elif a.ndim == 1:
            a = np.diag(a)
        if a.ndim != 2 or a.shape[0] != a.shape[1]:
            raise ValueError(f"nominal inertia M̂ must be square, got shape {a.shape}")
        if n is not None and a.shape[0] != n:
            raise ValueError(f"nominal inertia M̂ must be {n}×{n}, got {a.shape}")
        if not np.all(np.isfinite(a)) or not np.allclose(a, a.T):
            raise ValueError(f"nominal inertia M̂ must be finite and symmetric, got {a.tolist()}")
        if np.linalg.eigvalsh(a)[0] <= 0:
            raise ValueError(f"nominal inertia M̂ must be positive definite, got {a.tolist()}")
        a = a.copy()
        a.setflags(write=False)
        return cls(matrix=a)

    @property
    def n(self) -> int:
        return self.matrix.shape[0]

    def inertia(self, q) -> np.ndarray:
        return self.matrix.copy()

    def coriolis(self, q, qd) -> np.ndarray:
        return np.zeros((self.n, self.n))

    def gravity(self, q) -> np.ndarray:
        return np.zeros(self.n)

    def friction(self, qd) -> np.ndarray:
        return np.zeros(self.n)

    def friction_coefficients(self) -> tuple[np.ndarray, np.ndarray]:
        return np.zeros(self.n), np.zeros(self.n)

    def two_velocity(self, q, qd, v, a) -> np.ndarray:
        return self.matrix @ np.asarray(a, dtype=float)


def nominal_model(model) -> NominalModel:
    """A :class:`NominalModel` from a Robot (its dynamics) or a NominalModel (unchanged)."""
    if isinstance(model, NominalModel):
        return model
    if isinstance(model, Robot):
        return RobotNominal(model)
    raise TypeError(
        "nominal model must be a Robot or a NominalModel "
        "(e.g. ConstantInertiaNominal.create(6, n=2)),"
        f" got {type(model).__name__}"
    )
