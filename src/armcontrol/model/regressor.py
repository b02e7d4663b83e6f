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

import warnings
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import kernels as _k
from .dynamics import _REFUSED, _vec
from .link import ModelError
from .robot import PARAMETERS_PER_LINK, Robot
from .spatial import PARAMETER_NAMES, body_from_parameters, parameters_from_body


def regressor(
    robot: Robot, q: ArrayLike, qd: ArrayLike, v: ArrayLike, a: ArrayLike
) -> NDArray[np.float64]:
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


def regressor_desired(
    robot: Robot, q_d: ArrayLike, qd_d: ArrayLike, qdd_d: ArrayLike
) -> NDArray[np.float64]:
    """Y_d = Y(q_d, q̇_d, q̇_d, q̈_d): the regressor on the desired trajectory (Sadegh–Horowitz)."""
    return regressor(robot, q_d, qd_d, qd_d, qdd_d)


def parameter_names(robot: Robot) -> list[str]:
    """Names of the entries of φ, e.g. ``"m_2"``, ``"Izz_3"``, ``"fv_1"`` (1-based link index)."""
    names = []
    for i in range(1, robot.n + 1):
        names += [f"{p}_{i}" for p in PARAMETER_NAMES] + [f"Ia_{i}", f"fv_{i}", f"fc_{i}"]
    return names


def parameters(robot: Robot) -> NDArray[np.float64]:
    """φ of a robot (13n,)."""
    out: list[ArrayLike] = []
    for L in robot.links:
        out.append(parameters_from_body(L.mass, L.com, L.inertia))
        out.append([L.armature, L.viscous, L.coulomb])
    return np.concatenate(out)


def robot_from_parameters(robot: Robot, phi: ArrayLike, *, check_inertia: bool = True) -> Robot:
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

    Found from the regressor stacked over random samples, W (Gautier 1990): W = [W₁ W₂] with
    W₂ = W₁ K, so Y φ = Y₁ (φ₁ + K φ₂) and φ_b = φ₁ + K φ₂ (see :func:`base_parameters` for how
    the rank and the columns W₁ are decided).

    Attributes
    ----------
    independent : (n_b,) int array
        Columns of Y kept, ascending.
    P : (n_b, 13n) array
        φ_b = P φ; P[:, independent] is the identity.
    names : tuple of str
        The parameter names (:func:`parameter_names`) of the kept columns.
    rank : int
        n_b, the numerical rank of W.
    singular_values : (13n,) array
        Those of W, divided by the largest (σ_i/σ_1, descending): the rank decision's evidence.
    tolerance : float
        The relative threshold used: σ_i/σ_1 > tolerance counts.
    """

    independent: np.ndarray
    P: np.ndarray
    names: tuple[str, ...]
    rank: int
    singular_values: np.ndarray
    tolerance: float

    @property
    def gap(self) -> tuple[float, float]:
        """(σ_r/σ_1, σ_r+1/σ_1): the smallest singular value kept and the largest dropped."""
        s = self.singular_values
        r = self.rank
        return float(s[r - 1]) if r else 0.0, float(s[r]) if r < s.size else 0.0

    def of(self, phi) -> np.ndarray:
        """φ_b = P φ."""
        return self.P @ np.asarray(phi, dtype=float)

    def reduce(self, Y) -> np.ndarray:
        """Y_b = Y[:, independent], so Y φ = Y_b φ_b."""
        return np.asarray(Y)[..., self.independent]


def _sample_box(robot: Robot) -> tuple[np.ndarray, np.ndarray]:
    """Joint-position sampling box: the limits, ±π (revolute) or ±1 m (prismatic) where infinite."""
    box = np.where(np.array([L.joint == "R" for L in robot.links]), np.pi, 1.0)
    lo, hi = robot.qlim[:, 0], robot.qlim[:, 1]
    return np.where(np.isfinite(lo), lo, -box), np.where(np.isfinite(hi), hi, box)


def stacked_regressor(robot: Robot, samples: int, seed: int = 0) -> np.ndarray:
    """W: the regressor Y(q, q̇, v, a) at ``samples`` random states, stacked ((samples·n) × 13n).

    q uniform in :func:`_sample_box`, q̇, v, a uniform in ±2 (rad or m per s, per s²).
    """
    rng = np.random.default_rng(seed)
    lo, hi = _sample_box(robot)
    n = robot.n
    return np.vstack(
        [
            regressor(robot, rng.uniform(lo, hi), *rng.uniform(-2, 2, size=(3, n)))
            for _ in range(samples)
        ]
    )


def base_parameters(
    robot: Robot, samples: int | None = None, seed: int = 0, tol: float | None = None
) -> BaseParameters:
    """The base parameters of a robot's regressor (see :class:`BaseParameters`).

    Parameters
    ----------
    robot : Robot
    samples : int, optional
        States stacked into W (default 39: W has 3× as many rows as columns), q in the joint
        limits (a ±π box where a limit is infinite; ±1 m for prismatic), q̇, v, a in ±2.
    seed : int
        Of the sampling.
    tol : float, optional
        Relative rank threshold on σ_i/σ_1; default max(m, p)·ε (below).

    Notes
    -----
    *Rank.* W (m × p, m = samples·n, p = 13n) is computed in floating point, so each entry
    carries a rounding error of order ε‖W‖ (ε = 2.2e-16): a column that is zero in exact
    arithmetic, from cos(±π/2) in a DH twist or a URDF rpy, comes out ~1e-17‖W‖, not 0.
    Singular values below τ = max(m, p)·ε·σ₁ cannot be told from that rounding (the standard
    threshold of MATLAB's ``rank`` and ``numpy.linalg.matrix_rank``), so the rank is the
    number of σ_i > τ. It is *relative to the regressor's scale σ₁ = ‖W‖₂*, and W's columns are
    not scaled first: scaling each column to unit norm turns such a residue into a unit column,
    an independent parameter that is not one (the error this replaced). On a well-excited W the
    gap is wide — on every named arm σ_r/σ₁ > 1e-3 while σ_r+1/σ₁ < 1e-15 (``gap``). A warning
    says when σ_r/σ₁ < √ε = 1.5e-8: such a combination is identifiable in exact arithmetic but
    moves the torques by less than 1.5e-8 of their scale, below any measurement; descriptions
    written to ~12 digits leave them near the threshold (a URDF's π as 3.14159265359 tilts an
    axis by 2e-13 rad), where two computations of the rank may disagree; ``tol=1.5e-8`` drops
    them.

    *Columns and K.* QR with column pivoting of the same W, W Π = Q [R₁₁ R₁₂]: the first r
    pivots are the independent columns (the diagonal |R_ii|/σ₁ crosses τ at r too: checked),
    and K = R₁₁⁻¹ R₁₂ by back substitution — the basic solution of W₁K = W₂, stable since the
    pivoting keeps R₁₁ well conditioned (cond R₁₁ is about σ₁/σ_r). K entries whose
    contribution |K_ij|·‖w_i‖ is below τσ₁ are rounding and are set to 0.
    """
    n, p = robot.n, PARAMETERS_PER_LINK * robot.n
    W = stacked_regressor(robot, samples or 3 * p // n, seed)
    import scipy.linalg  # here: scipy.linalg costs ~0.25 s to import

    m = W.shape[0]
    sigma = scipy.linalg.svdvals(W)
    if sigma[0] == 0.0:
        raise ModelError(f"base_parameters: the regressor of {robot.name} is zero at every sample")
    rel = sigma / sigma[0]
    tol = max(m, p) * np.finfo(float).eps if tol is None else float(tol)
    rank = int(np.sum(rel > tol))
    _, R, piv = scipy.linalg.qr(W, mode="economic", pivoting=True)
    diag = np.abs(np.diag(R)) / sigma[0]
    qr_rank = int(np.sum(diag > tol))
    weak = rank > 0 and rel[rank - 1] < np.sqrt(np.finfo(float).eps)
    if weak:
        warnings.warn(
            f"base_parameters: {robot.name}: the weakest base parameter has σ_r/σ₁ = "
            f"{rel[rank - 1]:.1e} (threshold {tol:.1e}): identifiable in exact arithmetic only "
            f"(a description written to ~12 digits, e.g. π as 3.14159265359, leaves such "
            f"combinations); tol=1.5e-8 drops it",
            stacklevel=2,
        )
    elif qr_rank != rank:
        raise ModelError(
            f"base_parameters: {robot.name}: {rank} singular values of the stacked regressor "
            f"exceed {tol:.1e}·σ₁ but {qr_rank} pivots of its QR do; try more samples"
        )
    K = scipy.linalg.solve_triangular(R[:rank, :rank], R[:rank, rank:])
    kept, dropped = piv[:rank], piv[rank:]
    norms = np.linalg.norm(W[:, kept], axis=0)
    K[np.abs(K) * norms[:, None] <= tol * sigma[0]] = 0.0
    order = np.argsort(kept)
    indep = kept[order]
    P = np.zeros((rank, p))
    P[np.arange(rank), indep] = 1.0
    P[:, dropped] = K[order]
    names = tuple(np.array(parameter_names(robot))[indep])
    return BaseParameters(
        independent=indep,
        P=P,
        names=names,
        rank=rank,
        singular_values=rel,
        tolerance=tol,
    )
