"""One link of a serial arm: its joint, kinematic parameters, inertia, friction, limits, drive."""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field, fields, replace
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike


class ModelError(ValueError):
    """A robot description that cannot be a physical arm; the message names link and field."""


def _frozen_array(value, shape, where: str, name: str) -> np.ndarray:
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ModelError(f"{where}: {name} must be numeric, got {value!r}") from exc
    if arr.shape != shape:
        raise ModelError(f"{where}: {name} must have shape {shape}, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ModelError(f"{where}: {name} must be finite, got {arr.tolist()}")
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True, eq=False)
class Link:
    """A link and the joint that moves it.

    Kinematics, by the robot's convention:

    * ``"standard"`` DH (app. A, (A.2.1)): A_i = Rz(θ_i) Tz(d_i) Tx(a_i) Rx(α_i); the link frame
      sits at the outer end of the link and the joint moves about / along z_{i−1}.
    * ``"modified"`` (Craig) DH: A_i = Rx(α_{i−1}) Tx(a_{i−1}) Rz(θ_i) Tz(d_i); ``a`` and
      ``alpha`` then hold a_{i−1}, α_{i−1}.
    * ``"urdf"``: the joint frame is ``placement`` (4×4, in the parent link's frame) and the
      joint moves about / along the unit vector ``axis`` of that frame.

    For a revolute joint (``joint="R"``) θ_i = q_i + ``theta`` and ``d`` is fixed; for a
    prismatic one (``"P"``) d_i = q_i + ``d`` and ``theta`` is fixed.

    Inertia: ``mass`` (kg), centre of mass ``com`` and the inertia tensor ``inertia`` about the
    centre of mass (kg m²), both in the link frame. Zero inertia (a point mass, as in the book's
    examples) is allowed, so the tensor must be symmetric positive *semi*-definite and obey the
    triangle inequality of principal moments. ``check_inertia=False`` accepts a tabulated
    set that breaks this (the PUMA 560's, see ``arms.puma560``) with a warning instead.

    ``armature`` (kg m² or kg) is a joint-level inertia added to M_ii: a rotor seen through its
    gear (J_M·G²), or the joint inertias I1, I2, I3 of the triple-step paper's arm (eq. 1).

    Friction at the joint (3.150)–(3.151): F_i = ``viscous``·q̇_i + ``coulomb``·sgn(q̇_i).
    Drive (used by the actuator models of §3.6): ``motor_inertia`` J_M (kg m², at the motor)
    and ``gear_ratio`` (motor turns per joint turn; sign gives direction); reflected inertia is
    J_M·G².
    """

    joint: str = "R"
    a: float = 0.0
    alpha: float = 0.0
    d: float = 0.0
    theta: float = 0.0
    mass: float = 0.0
    com: np.ndarray = field(default_factory=lambda: np.zeros(3))
    inertia: np.ndarray = field(default_factory=lambda: np.zeros((3, 3)))
    armature: float = 0.0
    viscous: float = 0.0
    coulomb: float = 0.0
    qlim: tuple[float, float] = (-math.inf, math.inf)
    qdlim: float = math.inf
    taulim: float = math.inf
    motor_inertia: float = 0.0
    gear_ratio: float = 1.0
    placement: np.ndarray = field(default_factory=lambda: np.eye(4))
    axis: np.ndarray = field(default_factory=lambda: np.array([0.0, 0.0, 1.0]))
    name: str = ""
    check_inertia: bool = True

    if TYPE_CHECKING:  # the signature for type checkers: array fields take any array-like

        def __init__(
            self,
            joint: str = "R",
            a: float = 0.0,
            alpha: float = 0.0,
            d: float = 0.0,
            theta: float = 0.0,
            mass: float = 0.0,
            com: ArrayLike = ...,
            inertia: ArrayLike = ...,
            armature: float = 0.0,
            viscous: float = 0.0,
            coulomb: float = 0.0,
            qlim: tuple[float, float] = (-math.inf, math.inf),
            qdlim: float = math.inf,
            taulim: float = math.inf,
            motor_inertia: float = 0.0,
            gear_ratio: float = 1.0,
            placement: ArrayLike = ...,
            axis: ArrayLike = ...,
            name: str = "",
            check_inertia: bool = True,
        ) -> None: ...

    def __post_init__(self) -> None:
        self.validate("link")

    def validate(self, where: str) -> None:
        """Check every field; ``where`` names the link in error messages (e.g. "link 3")."""
        if self.name:
            where = f"{where} ({self.name})"
        if self.joint not in ("R", "P"):
            raise ModelError(
                f"{where}: joint must be 'R' (revolute) or 'P' (prismatic), got {self.joint!r}"
            )
        for name in (
            "a",
            "alpha",
            "d",
            "theta",
            "mass",
            "armature",
            "viscous",
            "coulomb",
            "motor_inertia",
            "gear_ratio",
        ):
            value = getattr(self, name)
            try:
                value = float(value)
            except (TypeError, ValueError) as exc:
                raise ModelError(f"{where}: {name} must be a number, got {value!r}") from exc
            if not math.isfinite(value):
                raise ModelError(f"{where}: {name} must be finite, got {value!r}")
            object.__setattr__(self, name, value)
        for name in ("mass", "armature", "viscous", "coulomb", "motor_inertia"):
            if getattr(self, name) < 0.0:
                raise ModelError(f"{where}: {name} must be >= 0, got {getattr(self, name)!r}")
        if self.gear_ratio == 0.0:
            raise ModelError(f"{where}: gear_ratio must be nonzero, got 0.0")
        object.__setattr__(self, "com", _frozen_array(self.com, (3,), where, "com"))
        inertia = np.array(self.inertia, dtype=float) if np.ndim(self.inertia) else self.inertia
        if np.shape(inertia) == (3,):  # principal moments given
            inertia = np.diag(inertia)
        inertia = _frozen_array(inertia, (3, 3), where, "inertia")
        if self.check_inertia:
            _check_inertia(inertia, where)
        else:
            try:
                _check_inertia(inertia, where)
            except ModelError as exc:
                warnings.warn(f"accepted as given (check_inertia=False): {exc}", stacklevel=4)
        object.__setattr__(self, "inertia", inertia)
        object.__setattr__(
            self, "placement", _frozen_array(self.placement, (4, 4), where, "placement")
        )
        axis = _frozen_array(self.axis, (3,), where, "axis")
        norm = float(np.linalg.norm(axis))
        if abs(norm - 1.0) > 1e-9:
            if norm == 0.0:
                raise ModelError(f"{where}: axis must be a nonzero vector, got {axis.tolist()}")
            axis = _frozen_array(axis / norm, (3,), where, "axis")
        object.__setattr__(self, "axis", axis)
        try:
            lo, hi = (float(v) for v in self.qlim)
        except (TypeError, ValueError) as exc:
            raise ModelError(
                f"{where}: qlim must be a pair (lower, upper), got {self.qlim!r}"
            ) from exc
        if math.isnan(lo) or math.isnan(hi) or not lo < hi:
            raise ModelError(f"{where}: qlim must satisfy lower < upper, got {self.qlim!r}")
        object.__setattr__(self, "qlim", (lo, hi))
        for name in ("qdlim", "taulim"):
            value = float(getattr(self, name))
            if math.isnan(value) or value <= 0.0:
                raise ModelError(f"{where}: {name} must be > 0 (inf for none), got {value!r}")
            object.__setattr__(self, name, value)

    def replace(self, **changes) -> Link:
        """A copy with some fields changed (and validated again)."""
        return replace(self, **changes)

    def as_dict(self) -> dict:
        out = {}
        for f in fields(self):
            v = getattr(self, f.name)
            out[f.name] = v.tolist() if isinstance(v, np.ndarray) else v
        return out


def _check_inertia(inertia: np.ndarray, where: str) -> None:
    scale = max(1.0, float(np.max(np.abs(inertia))))
    if np.max(np.abs(inertia - inertia.T)) > 1e-12 * scale:
        raise ModelError(f"{where}: inertia must be symmetric, got {inertia.tolist()}")
    eig = np.linalg.eigvalsh(0.5 * (inertia + inertia.T))
    tol = 1e-12 * scale
    if eig[0] < -tol:
        raise ModelError(
            f"{where}: inertia must be positive semi-definite, got principal moments {eig.tolist()}"
        )
    # Triangle inequality of principal moments: each is at most the sum of the other two.
    if eig[2] > eig[0] + eig[1] + tol:
        raise ModelError(
            f"{where}: inertia breaks the triangle inequality (largest principal moment "
            f"{eig[2]:.6g} > {eig[0]:.6g} + {eig[1]:.6g}); no mass distribution has it"
        )
