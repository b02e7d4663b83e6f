"""Linearity in the parameters:  M(q)a + V_m(q, q̇)v + G(q) + F(q̇) = Y(q, q̇, v, a) φ   (3.158).

The parameter vector φ holds 13 numbers per link, link by link::

    [m, m·cx, m·cy, m·cz, Ixx, Ixy, Ixz, Iyy, Iyz, Izz, I_a, f_v, f_c]

with the centre of mass c and the inertia tensor (about the link frame's *origin*, tensor sign
convention Ixy = −∫xy dm) in the link's own frame (its DH frame, or its URDF frame), then the
joint-level armature inertia I_a and the viscous and Coulomb friction coefficients of its joint.
The book's hand regressors (e.g. ex. 3.3-1's W with φ = [(m1+m2)a1², m2a2², …]) are linear
combinations of these; their base parameters (below) span the same space.

Craig's W(q, q̇, q̈) = Y(q, q̇, q̇, q̈); Slotine–Li's Y(q, q̇, q̇_r, q̈_r); the desired-trajectory
regressor Y_d = Y(q_d, q̇_d, q̇_d, q̈_d).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import kernels as _k
from .dynamics import _REFUSED, _vec
from .link import ModelError
from .robot import PARAMETERS_PER_LINK, Robot
from .spatial import PARAMETER_NAMES, body_from_parameters, parameters_from_body


def regressor(robot: Robot, q, qd, v, a) -> np.ndarray:
    """Y(q, q̇, v, a) (n × 13n) with Y φ = M(q)a + V_m(q, q̇)v + G(q) + F(q̇).

    Friction columns use the measured velocity q̇, as in :func:`dynamics.two_velocity`.
    """
    k = robot.kin
    Y = np.empty((robot.n, PARAMETERS_PER_LINK * robot.n))
    nd = np.ndarray
    if type(q) is nd and type(qd) is nd and type(v) is nd and type(a) is nd:
        try:
            _k.regressor_link_frames(k.chain, k.param_map, q, qd, v, a, Y)
            return Y
        except _REFUSED:
            pass
    _k.regressor_link_frames(
        k.chain,
        k.param_map,
        _vec(robot, q, "q"),
        _vec(robot, qd, "qd"),
        _vec(robot, v, "v"),
        _vec(robot, a, "a"),
        Y,
    )
    return Y


def regressor_desired(robot: Robot, q_d, qd_d, qdd_d) -> np.ndarray:
    """Y_d = Y(q_d, q̇_d, q̇_d, q̈_d): the regressor on the desired trajectory (Sadegh–Horowitz)."""
    return regressor(robot, q_d, qd_d, qd_d, qdd_d)


def parameter_names(robot: Robot) -> list[str]:
    """Names of the entries of φ, e.g. ``"m_2"``, ``"Izz_3"``, ``"fv_1"`` (1-based link index)."""
    names = []
    for i in range(1, robot.n + 1):
        names += [f"{p}_{i}" for p in PARAMETER_NAMES] + [f"Ia_{i}", f"fv_{i}", f"fc_{i}"]
    return names


def parameters(robot: Robot) -> np.ndarray:
    """φ of a robot (13n,)."""
    out = []
    for L in robot.links:
        out.append(parameters_from_body(L.mass, L.com, L.inertia))
        out.append([L.armature, L.viscous, L.coulomb])
    return np.concatenate(out)


def robot_from_parameters(robot: Robot, phi, *, check_inertia: bool = True) -> Robot:
    """A copy of ``robot`` (same kinematics, limits, drives) carrying the parameters φ.

    Refuses a φ that is not physical (negative mass, first moment without mass, inertia that is
    not positive semi-definite or breaks the triangle inequality), naming the link and field,
    unless ``check_inertia=False``.
    """
    phi = np.asarray(phi, dtype=float)
    if phi.shape != (PARAMETERS_PER_LINK * robot.n,):
        raise ModelError(f"phi must have length 13·n = {13 * robot.n}, got shape {phi.shape}")
    links = []
    for i, L in enumerate(robot.links):
        block = phi[13 * i : 13 * i + 13]
        if block[0] == 0.0 and np.any(block[1:4] != 0.0):
            raise ModelError(
                f"link {i + 1}: a first moment m·c = {block[1:4].tolist()} needs a mass > 0"
            )
        m, c, I = body_from_parameters(block[:10])
        try:
            links.append(
                L.replace(
                    mass=m,
                    com=c,
                    inertia=0.5 * (I + I.T),
                    armature=block[10],
                    viscous=block[11],
                    coulomb=block[12],
                    check_inertia=check_inertia,
                )
            )
        except ModelError as exc:
            raise ModelError(f"link {i + 1}: {exc}") from None
    return robot.replace(links=tuple(links))


@dataclass(frozen=True)
class BaseParameters:
    """Base (identifiable) parameters: φ_b = P φ, with Y φ = Y[:, independent] φ_b for all motions.

    Found by QR with column pivoting of the regressor stacked over random samples (Gautier 1990):
    Y = [Y₁ Y₂] with Y₂ = Y₁ K, so φ_b = φ₁ + K φ₂.
    """

    independent: np.ndarray  # column indices of Y kept (ascending)
    P: np.ndarray  # (n_b, 13n)
    names: tuple[str, ...]
    rank: int

    def of(self, phi) -> np.ndarray:
        """φ_b = P φ."""
        return self.P @ np.asarray(phi, dtype=float)

    def reduce(self, Y) -> np.ndarray:
        """Y_b = Y[:, independent], so Y φ = Y_b φ_b."""
        return np.asarray(Y)[..., self.independent]


def base_parameters(
    robot: Robot, samples: int | None = None, seed: int = 0, tol: float = 1e-8
) -> BaseParameters:
    """The base parameters of a robot's regressor (see :class:`BaseParameters`).

    Samples q in the joint limits (a ±π box where a limit is infinite; ±1 m for prismatic),
    q̇, v, a uniformly in ±2.
    """
    rng = np.random.default_rng(seed)
    n, p = robot.n, PARAMETERS_PER_LINK * robot.n
    samples = samples or max(20, 3 * p // n)
    hi = robot.qlim[:, 1].copy()
    lo = robot.qlim[:, 0].copy()
    box = np.where(np.array([L.joint == "R" for L in robot.links]), np.pi, 1.0)
    lo = np.where(np.isfinite(lo), lo, -box)
    hi = np.where(np.isfinite(hi), hi, box)
    W = np.vstack(
        [
            regressor(robot, rng.uniform(lo, hi), *rng.uniform(-2, 2, size=(3, n)))
            for _ in range(samples)
        ]
    )
    scale = np.linalg.norm(W, axis=0)
    scale[scale == 0] = 1.0
    import scipy.linalg  # here: scipy.linalg costs ~0.25 s to import

    _, R, piv = scipy.linalg.qr(W / scale, mode="economic", pivoting=True)
    diag = np.abs(np.diag(R))
    rank = int(np.sum(diag > tol * diag[0]))
    order = np.argsort(piv[:rank])
    indep = piv[:rank][order]
    dep = np.sort(piv[rank:])
    # Y_dep = Y_indep K   (least squares, exact up to round-off)
    K, *_ = np.linalg.lstsq(W[:, indep], W[:, dep], rcond=None)
    K[np.abs(K) < 1e-10] = 0.0
    P = np.zeros((rank, p))
    P[np.arange(rank), indep] = 1.0
    P[:, dep] = K
    names = tuple(np.array(parameter_names(robot))[indep])
    return BaseParameters(independent=indep, P=P, names=names, rank=rank)
