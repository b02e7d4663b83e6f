"""The controller's nominal model M̂, V̂_m, Ĝ, F̂ of chapter 5's robust laws.

Chapter 5 designs against estimates: (5.11) τ = M̂ν + N̂, (5.106) M̂q̈_r + V̂_m q̇_r + Ĝ, (5.131)
M̂q̈_d + V̂_m q̇_d + Ĝ. The estimate is either a full arm (its own :class:`~armcontrol.model.Robot`,
e.g. a perturbed copy of the plant) or the crude "non-model-based" choice of the examples,
a constant inertia with nothing else: (5.140), (5.148) M̂ = 6I, V̂_m = 0, Ĝ = 0.
:func:`nominal_model` turns either into a :class:`NominalModel`.

The laws' kernels read a nominal model from their flat parameters: :meth:`NominalModel.packed`
stores it ([kind, rows of a smooth friction, data]: a Robot's model chain, or the constant M̂),
:func:`take_nominal` reads it back, :func:`nominal_two_velocity` evaluates M̂a + V̂_m v + Ĝ + F̂
and :func:`nominal_inertia` M̂(q) for either kind. A NominalModel written in Python (its own
``two_velocity``) has no packed form (``packed()`` is None): a law on it runs in Python.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from ...jit import kernel
from ...model import Robot, coriolis, friction, gravity, inertia, two_velocity
from ...model import kernels as mk
from ..law import pack, take_matrix

if TYPE_CHECKING:
    from ...model.smooth_friction import SmoothFriction

#: Kind codes of a packed nominal model.
NOMINAL_ROBOT, NOMINAL_CONSTANT = 0.0, 1.0


class NominalModel:
    """M̂(q), V̂_m(q, q̇), Ĝ(q), F̂(q̇) and the two-velocity form M̂a + V̂_m v + Ĝ + F̂."""

    if TYPE_CHECKING:  # the number of joints: a property of every subclass

        @property
        def n(self) -> int: ...

    def inertia(self, q: ArrayLike) -> np.ndarray:
        raise NotImplementedError

    def coriolis(self, q: ArrayLike, qd: ArrayLike) -> np.ndarray:
        raise NotImplementedError

    def gravity(self, q: ArrayLike) -> np.ndarray:
        raise NotImplementedError

    def friction(self, qd: ArrayLike) -> np.ndarray:
        raise NotImplementedError

    def friction_coefficients(self) -> tuple[np.ndarray, np.ndarray]:
        """(viscous, Coulomb) per joint of F̂(q̇) = F_v q̇ + F_c sgn(q̇)."""
        raise NotImplementedError

    def two_velocity(self, q: ArrayLike, qd: ArrayLike, v, a) -> np.ndarray:
        """M̂(q)a + V̂_m(q, q̇)v + Ĝ(q) + F̂(q̇)."""
        return self.inertia(q) @ a + self.coriolis(q, qd) @ v + self.gravity(q) + self.friction(qd)

    def packed(self) -> np.ndarray | None:
        """The model as kernel data (:func:`take_nominal`), or None: a model written in Python,
        which the kernels cannot evaluate (the laws on it run their Python form)."""
        return None


@dataclass(frozen=True, eq=False)
class RobotNominal(NominalModel):
    """The estimate is an arm model: M̂ = M_robot(q), V̂_m, Ĝ, F̂ of ``robot`` (Christoffel V_m),
    plus an optional :class:`~armcontrol.model.smooth_friction.SmoothFriction` in F̂ (a friction
    law the Robot cannot express, e.g. the triple-step paper's c arctan(100 q̇))."""

    robot: Robot
    smooth_friction: SmoothFriction | None = None

    @property
    def n(self) -> int:
        return self.robot.n

    def inertia(self, q: ArrayLike) -> np.ndarray:
        return inertia(self.robot, q)

    def coriolis(self, q: ArrayLike, qd: ArrayLike) -> np.ndarray:
        return coriolis(self.robot, q, qd)

    def gravity(self, q: ArrayLike) -> np.ndarray:
        return gravity(self.robot, q)

    def friction(self, qd: ArrayLike) -> np.ndarray:
        out = friction(self.robot, qd)
        return out if self.smooth_friction is None else out + self.smooth_friction(qd)

    def friction_coefficients(self) -> tuple[np.ndarray, np.ndarray]:
        return np.asarray(self.robot.viscous, dtype=float), np.asarray(
            self.robot.coulomb, dtype=float
        )

    def two_velocity(self, q: ArrayLike, qd: ArrayLike, v, a) -> np.ndarray:
        # one Newton–Euler pass (model.two_velocity)
        out = two_velocity(self.robot, q, qd, v, a)
        return out if self.smooth_friction is None else out + self.smooth_friction(qd)

    def packed(self) -> np.ndarray:
        return pack_robot_nominal(self.robot, self.smooth_friction)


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

    def inertia(self, q: ArrayLike) -> np.ndarray:
        return self.matrix.copy()

    def coriolis(self, q: ArrayLike, qd: ArrayLike) -> np.ndarray:
        return np.zeros((self.n, self.n))

    def gravity(self, q: ArrayLike) -> np.ndarray:
        return np.zeros(self.n)

    def friction(self, qd: ArrayLike) -> np.ndarray:
        return np.zeros(self.n)

    def friction_coefficients(self) -> tuple[np.ndarray, np.ndarray]:
        return np.zeros(self.n), np.zeros(self.n)

    def two_velocity(self, q: ArrayLike, qd: ArrayLike, v, a) -> np.ndarray:
        return self.matrix @ np.asarray(a, dtype=float)

    def packed(self) -> np.ndarray:
        return pack(NOMINAL_CONSTANT, 0, self.matrix)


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


# --------------------------------------------------------------------------- kernel form


def pack_robot_nominal(robot: Robot, smooth_friction=None) -> np.ndarray:
    """[NOMINAL_ROBOT, rows, chain, rows × (c_i, k)]: the model of ``robot``, plus an optional
    :class:`~armcontrol.model.smooth_friction.SmoothFriction` c_i arctan(k q̇_i) the Robot
    cannot express (e.g. a NominalModel that adds the triple-step paper's friction)."""
    table = np.zeros((0, 2)) if smooth_friction is None else np.asarray(smooth_friction.table())
    return pack(NOMINAL_ROBOT, table.shape[0], robot.kin.chain, table)


def _defining_class(cls: type, name: str) -> type:
    return next(c for c in cls.__mro__ if name in c.__dict__)


def packed_nominal(model: NominalModel) -> np.ndarray | None:
    """``model.packed()``, or None for a model written in Python: one without a packed form, or
    a subclass that redefines its model (``two_velocity``, ``inertia``, …) below the class that
    packs it (its Python methods are then the model, not the packed data)."""
    cls = type(model)
    if not isinstance(model, NominalModel):
        return None
    packer = _defining_class(cls, "packed")
    for name in ("two_velocity", "inertia", "coriolis", "gravity", "friction"):
        if not issubclass(packer, _defining_class(cls, name)):
            return None
    return model.packed()


@kernel(inline="always")
def take_nominal(params, offset, n):
    """((kind, data, friction rows), next offset): a nominal model stored by
    :meth:`NominalModel.packed` at ``offset``; data is the Robot's chain (n+1, CHAIN_WIDTH) or
    the constant M̂ (n, n)."""
    kind = params[offset]
    rows = int(params[offset + 1])
    o = offset + 2
    if kind == NOMINAL_ROBOT:
        data, o = take_matrix(params, o, n + 1, mk.CHAIN_WIDTH)
    else:
        data, o = take_matrix(params, o, n, n)
    table, o = take_matrix(params, o, rows, 2)
    return (kind, data, table), o


@kernel
def nominal_two_velocity(nominal, q, qd, v, a, out):
    """out ← M̂(q)a + V̂_m(q, q̇)v + Ĝ(q) + F̂(q̇) (+ Σ c_i arctan(k q̇_i)) of a
    :func:`take_nominal` model: one Newton–Euler pass of a Robot, or M̂a for a constant M̂."""
    kind, data, table = nominal
    n = q.shape[0]
    if kind == NOMINAL_ROBOT:
        mk.rnea_two_velocity(data, q, qd, v, a, 1.0, out)
        mk.friction(data, qd, out)
        for i in range(table.shape[0]):
            out[i] += table[i, 0] * np.arctan(table[i, 1] * qd[i])
    else:
        for i in range(n):
            s = 0.0
            for j in range(n):
                s += data[i, j] * a[j]
            out[i] = s


@kernel
def nominal_inertia(nominal, q, out):
    """out (n × n) ← M̂(q) of a :func:`take_nominal` model."""
    kind, data, _ = nominal
    if kind == NOMINAL_ROBOT:
        mk.crba(data, q, out)
    else:
        n = q.shape[0]
        for i in range(n):
            for j in range(n):
                out[i, j] = data[i, j]
