"""Which parameters an adaptive law estimates: φ = φ₀ + B θ inside the general regressor.

The dynamics are linear in the 13 parameters per link of :mod:`armcontrol.model.regressor`
(book (3.158)): M(q)a + V_m(q, q̇)v + G(q) + F(q̇) = Y(q, q̇, v, a) φ. An adaptive controller
rarely estimates all 13n of them: the book's two-link examples estimate the two link masses
(ex. 6.2-2, 6.3-1), a payload study estimates the payload. A :class:`LinearParametrisation`
states that choice as an affine map from the estimated vector θ (p entries) to φ,

    φ(θ) = φ₀ + B θ,    so    Y φ = (Y B) θ + Y φ₀ = Y_θ θ + τ₀,

with Y_θ = Y B (n × p) the regressor of the estimated parameters and τ₀ = Y φ₀ the torque of
the parameters the law takes as known. Every adaptive law of ch. 6 is written on (Y_θ, τ₀), so it
runs on any arm; the book's hand regressors are special cases (the two-link arm with
:meth:`LinearParametrisation.link_masses` gives exactly the W of (6.8)–(6.10) and the Y of
(6.70)–(6.72), corrected; proven in ``tests/control/adaptive/test_parametrisation.py``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ...model import Robot, parameter_names, parameters, regressor
from ...model.link import ModelError
from ...model.robot import PARAMETERS_PER_LINK
from ...model.spatial import parameters_from_body, transform_parameters
from ..law import pack

_P = PARAMETERS_PER_LINK


@dataclass(frozen=True, eq=False)
class LinearParametrisation:
    """φ = φ₀ + B θ for the controller's model ``model`` (kinematics and fixed parameters).

    ``basis`` is B (13n × p), ``offset`` φ₀ (13n,), ``names`` the labels of θ.
    """

    model: Robot
    basis: np.ndarray
    offset: np.ndarray
    names: tuple[str, ...]

    def __post_init__(self):
        rows = _P * self.model.n
        basis = np.ascontiguousarray(self.basis, dtype=float)
        offset = np.ascontiguousarray(self.offset, dtype=float)
        if basis.ndim != 2 or basis.shape[0] != rows or basis.shape[1] == 0:
            raise ModelError(f"basis must have shape ({rows}, p >= 1), got {basis.shape}")
        if offset.shape != (rows,):
            raise ModelError(f"offset must have shape ({rows},), got {offset.shape}")
        if len(self.names) != basis.shape[1]:
            raise ModelError(f"names must label the {basis.shape[1]} columns of basis")
        if not (np.all(np.isfinite(basis)) and np.all(np.isfinite(offset))):
            raise ModelError("basis and offset must be finite")
        basis.setflags(write=False)
        offset.setflags(write=False)
        object.__setattr__(self, "basis", basis)
        object.__setattr__(self, "offset", offset)
        object.__setattr__(self, "names", tuple(self.names))

    @property
    def size(self) -> int:
        """p, the number of estimated parameters."""
        return self.basis.shape[1]

    # -- constructors ---------------------------------------------------------------------
    @classmethod
    def full(cls, model: Robot) -> LinearParametrisation:
        """All 13n parameters estimated (θ = φ, B = I, φ₀ = 0)."""
        rows = _P * model.n
        return cls(model, np.eye(rows), np.zeros(rows), tuple(parameter_names(model)))

    @classmethod
    def link_masses(cls, model: Robot, links=None) -> LinearParametrisation:
        """θ_i = m_i, the mass of each chosen link, its mass distribution fixed.

        Column i of B is link i's inertial parameters divided by its mass (its centre of mass
        and radius of gyration are kept), so for point-mass links, as the book's two-link arm,
        this is exact: φ_i = m_i [1, c, c cᵀ-terms]. The other links, armature and friction
        are in φ₀. ``links`` are 0-based indices (default: every link with a mass > 0).
        """
        phi = parameters(model)
        chosen = _links(model, links, need_mass=True)
        basis = np.zeros((phi.size, len(chosen)))
        offset = phi.copy()
        for col, i in enumerate(chosen):
            block = slice(_P * i, _P * i + 10)
            basis[block, col] = phi[block] / model.links[i].mass
            offset[block] = 0.0
        return cls(model, basis, offset, tuple(f"m_{i + 1}" for i in chosen))

    @classmethod
    def inertial(cls, model: Robot, links=None) -> LinearParametrisation:
        """The 10 inertial parameters of each chosen link estimated (default: all links);
        armature, friction and the other links fixed in φ₀."""
        phi = parameters(model)
        names = parameter_names(model)
        chosen = _links(model, links, need_mass=False)
        cols = [_P * i + k for i in chosen for k in range(10)]
        basis = np.zeros((phi.size, len(cols)))
        basis[cols, np.arange(len(cols))] = 1.0
        offset = phi.copy()
        offset[cols] = 0.0
        return cls(model, basis, offset, tuple(names[c] for c in cols))

    @classmethod
    def payload(cls, model: Robot, com: ArrayLike = (0.0, 0.0, 0.0)) -> LinearParametrisation:
        """θ = (payload mass): a point mass at ``com`` in the tool frame, the arm known (φ₀)."""
        unit = parameters_from_body(1.0, com, np.zeros((3, 3)))
        column = np.zeros(_P * model.n)
        last = _P * (model.n - 1)
        column[last : last + 10] = transform_parameters(unit, model.tool[:3, :3], model.tool[:3, 3])
        return cls(model, column[:, None], parameters(model), ("m_payload",))

    # -- use ------------------------------------------------------------------------------
    def phi(self, theta: ArrayLike) -> np.ndarray:
        """φ₀ + B θ."""
        return self.offset + self.basis @ np.asarray(theta, dtype=float)

    def theta_of(self, robot: Robot) -> np.ndarray:
        """The θ that reproduces ``robot``'s parameters, least squares B⁺(φ − φ₀).

        For the true plant this is θ*, the value the estimates should converge to; it raises
        when the plant's φ is not of the form φ₀ + Bθ (the parametrisation cannot represent it).
        """
        phi = parameters(robot)
        theta, *_ = np.linalg.lstsq(self.basis, phi - self.offset, rcond=None)
        residual = np.abs(self.phi(theta) - phi).max()
        if residual > 1e-9 * max(1.0, np.abs(phi).max()):
            raise ModelError(
                f"{robot.name}'s parameters are not φ₀ + Bθ for this parametrisation "
                f"(residual {residual:.3g})"
            )
        return theta

    def packed(self) -> np.ndarray:
        """B, φ₀, the model's chain and parameter map, flat, as the law kernels read them
        (:func:`~.slotine_li.unpack_parametrisation`)."""
        kin = self.model.kin
        return pack(self.basis, self.offset, kin.chain, kin.param_map)

    def regressor(self, q: ArrayLike, qd: ArrayLike, v, a) -> tuple[np.ndarray, np.ndarray]:
        """(Y_θ, τ₀) = (Y B, Y φ₀) with Y = Y(q, q̇, v, a) of the model (3.158)."""
        Y = regressor(self.model, q, qd, v, a)
        return Y @ self.basis, Y @ self.offset


def _links(model: Robot, links, *, need_mass: bool) -> list[int]:
    if links is None:
        chosen = [i for i, L in enumerate(model.links) if L.mass > 0 or not need_mass]
    else:
        chosen = [int(i) for i in np.atleast_1d(links)]
    if not chosen:
        raise ModelError(f"{model.name}: no link to estimate")
    for i in chosen:
        if not 0 <= i < model.n:
            raise ModelError(f"link index {i} is not in 0..{model.n - 1}")
        if need_mass and not model.links[i].mass > 0:
            raise ModelError(f"link {i + 1} has no mass, so its mass cannot scale its parameters")
    if len(set(chosen)) != len(chosen):
        raise ModelError(f"links repeat an index: {chosen}")
    return chosen


__all__ = ["LinearParametrisation"]
