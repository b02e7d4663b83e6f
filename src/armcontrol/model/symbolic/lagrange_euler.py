"""Lagrange–Euler derivation of M(q), V_m(q, q̇), G(q), F(q̇) and the regressor Y (book §3.2.3, §3.3).

The dynamics are linear in each link's 10 inertial parameters φ_i = [m, m c, Ī] (link frame,
tensor about the frame origin), so the derivation is done once per parameter and summed:

* Pseudo-inertia (3.73), in tensor form: J_i = [[½ tr(Ī)·1 − Ī, m c], [m cᵀ, m]] = Σ_l φ_il E_l.
* Inertia matrix (3.78): m_jk = Σ_{i ≥ max(j,k)} tr(∂T_i/∂q_j J_i ∂T_iᵀ/∂q_k), plus the
  armature I_a on the diagonal. With the Gram products Γ^{ijk}_{pr} = (∂T_i/∂q_j)_{:,p} ·
  (∂T_i/∂q_k)_{:,r} this is m_jk = Σ_i Σ_l φ_il Σ_pr (E_l)_pr Γ^{ijk}_{pr}.
* V_m by Christoffel symbols of the first kind (3.142)–(3.144):
  v_ijk = ½(∂m_kj/∂q_i + ∂m_ki/∂q_j − ∂m_ij/∂q_k), (V_m)_kj = Σ_i v_ijk q̇_i,
  so Ṁ − 2V_m is skew-symmetric.
* Potential energy (3.82) in the form the book intends for (3.83) (notes T3.3):
  P = −Σ_i gᵀ T_i J_i e_4 = −Σ_i gᵀ T_i [m c; m]; G = ∂P/∂q (3.90).
* Friction (3.148)–(3.153): F = F_v q̇ + F_d sgn(q̇).
* Regressor (3.158): the column of φ_il is K_il a + C_il(q̇) v + G_il, where K_il, C_il, G_il are
  the coefficients of φ_il in M, V_m and G; armature, viscous and Coulomb columns are a_i,
  q̇_i and sgn(q̇_i). So Y(q, q̇, v, a) φ = M a + V_m(q, q̇) v + G + F(q̇) exactly, for the φ
  of :mod:`armcontrol.model.regressor`.

Gravity is first turned into frame 0 (g₀ = R_baseᵀ g); the base translation does not enter.
"""

from __future__ import annotations

import time
from typing import Any

import sympy as sp
from sympy.simplify.fu import TR10i

from ..link import ModelError
from ..robot import PARAMETERS_PER_LINK, Robot
from . import cache as _cache
from .chain import PolynomialChain
from .description import SymbolicArm, symbolic_arm
from .result import SymbolicDynamics, state_symbols

#: (E_l)_pr of the pseudo-inertia for φ_l in [m, hx, hy, hz, Ixx, Ixy, Ixz, Iyy, Iyz, Izz].
_HALF = sp.Rational(1, 2)
PSEUDO_INERTIA_BASIS = (
    {(3, 3): 1},
    {(0, 3): 1, (3, 0): 1},
    {(1, 3): 1, (3, 1): 1},
    {(2, 3): 1, (3, 2): 1},
    {(0, 0): -_HALF, (1, 1): _HALF, (2, 2): _HALF},
    {(0, 1): -1, (1, 0): -1},
    {(0, 2): -1, (2, 0): -1},
    {(0, 0): _HALF, (1, 1): -_HALF, (2, 2): _HALF},
    {(1, 2): -1, (2, 1): -1},
    {(0, 0): _HALF, (1, 1): _HALF, (2, 2): -_HALF},
)
#: Column of T_i that φ_l's first moment picks out in P (m → origin, hx → x axis, …).
_GRAVITY_COLUMN = {0: 3, 1: 0, 2: 1, 3: 2}
#: Entries with more operations than this are left in their exact expanded form by ``simplify``
#: (the cost of recombining grows steeply with size; the expanded form is already cancelled).
SIMPLIFY_MAX_OPS = 150


def pseudo_inertia(phi10) -> sp.Matrix:
    """J = Σ_l φ_l E_l (3.73): [[½ tr(Ī)·1 − Ī, m c], [m cᵀ, m]] (Ī with tensor signs)."""
    J = sp.zeros(4, 4)
    for value, basis in zip(phi10, PSEUDO_INERTIA_BASIS, strict=True):
        for (p, r), e in basis.items():
            J[p, r] += e * value
    return J


def _coefficients(chain: PolynomialChain, n: int):
    """Per-parameter coefficient matrices, as ring elements.

    Returns K[i][l] (n×n nested lists: ∂M/∂φ_il) and D[i][j] (3×4: ∂T_i/∂q_j).
    """
    R = chain.ring
    zero = R(0)
    D: list[list[Any]] = [[None] * n for _ in range(n)]
    for i in range(n):
        T = chain.frames[i]
        for j in range(i + 1):
            D[i][j] = [[chain.diff(T[r][c], j) for c in range(4)] for r in range(3)]
    K = [[[[zero] * n for _ in range(n)] for _ in range(10)] for _ in range(n)]
    for i in range(n):
        for j in range(i + 1):
            for k in range(j, i + 1):
                Dj, Dk = D[i][j], D[i][k]
                gram: dict[tuple[int, int], Any] = {}
                for p in range(4):
                    for r in range(4):
                        if j == k and r < p:
                            gram[p, r] = gram[r, p]
                            continue
                        acc = zero
                        for row in range(3):
                            if Dj[row][p] and Dk[row][r]:
                                acc += Dj[row][p] * Dk[row][r]
                        gram[p, r] = chain.reduce(acc)
                for l, basis in enumerate(PSEUDO_INERTIA_BASIS):
                    acc = zero
                    for pr, e in basis.items():
                        acc += gram[pr] * e
                    K[i][l][j][k] = K[i][l][k][j] = acc
    return K, D


def _christoffel(chain: PolynomialChain, Kmat, qd):
    """(V_m)_kj = Σ_i v_ijk q̇_i with v_ijk of (3.142), for one coefficient matrix (ring)."""
    n = len(Kmat)
    zero = chain.ring(0)
    dK = [
        [[chain.diff(Kmat[a][b], m) if b >= a else None for b in range(n)] for a in range(n)]
        for m in range(n)
    ]

    def d(m, a, b):
        return dK[m][a][b] if b >= a else dK[m][b][a]

    half = chain.ring.domain.convert(sp.Rational(1, 2))
    C = [[zero] * n for _ in range(n)]
    for k in range(n):
        for j in range(n):
            acc = zero
            for i in range(n):
                v = d(i, k, j) + d(j, k, i) - d(k, i, j)
                if v:
                    acc += v * qd[i]
            C[k][j] = acc * half
    return C


def _finish(expr: sp.Expr, simplify: bool) -> sp.Expr:
    """Products of cosines and sines recombined into angle sums (fu's TR10i: cos q₁cos q₂ −
    sin q₁sin q₂ → cos(q₁ + q₂)), when asked and the entry is small enough for it to be quick.

    Not ``trigsimp``: on the expanded Lagrange–Euler sums it takes tens of seconds for a 3-link
    arm and prefers double angles (cos 2q₂) to the squares engineers read. The cancellations
    (cos² + sin² = 1) are already exact without it (see :mod:`.chain`).
    """
    if simplify and expr != 0 and sp.count_ops(expr) <= SIMPLIFY_MAX_OPS:
        expr = TR10i(expr)
    return expr


def derive(arm: SymbolicArm, *, simplify: bool = True) -> dict:
    """The derivation itself (no cache): a dict of the :class:`SymbolicDynamics` fields."""
    n = arm.n
    q, qd, v, a = state_symbols(n)
    base_rotation = sp.Matrix(arm.base[:3, :3])
    g0 = list(base_rotation.T * sp.Matrix(arm.gravity))
    phi = arm.parameters()
    chain = PolynomialChain(arm, list(q), extra=[*qd, *v, *a], extra_exprs=[*g0, *phi])
    R = chain.ring
    zero = R(0)
    qd_, v_, a_ = ([chain.element(x) for x in group] for group in (qd, v, a))
    g0_ = [chain.element(x) for x in g0]
    phi_ = [chain.element(x) for x in phi]
    K, D = _coefficients(chain, n)

    M = [[zero] * n for _ in range(n)]
    Vm = [[zero] * n for _ in range(n)]
    G = [zero] * n
    P = zero
    Y = sp.zeros(n, PARAMETERS_PER_LINK * n)
    for i in range(n):
        for l in range(10):
            Kil = K[i][l]
            Cil = _christoffel(chain, Kil, qd_)
            Gil = [zero] * n
            Pil = zero
            if l in _GRAVITY_COLUMN:
                col = _GRAVITY_COLUMN[l]
                Pil = -sum((g0_[x] * chain.frames[i][x][col] for x in range(3)), zero)
                for j in range(i + 1):
                    Gil[j] = -sum((g0_[x] * D[i][j][x][col] for x in range(3)), zero)
            for r in range(n):
                column = Gil[r]
                for c in range(n):
                    column += Kil[r][c] * a_[c] + Cil[r][c] * v_[c]
                Y[r, PARAMETERS_PER_LINK * i + l] = chain.to_expr(column)
            value = phi_[PARAMETERS_PER_LINK * i + l]
            if value:
                for r in range(n):
                    G[r] += value * Gil[r]
                    for c in range(n):
                        M[r][c] += value * Kil[r][c]
                        Vm[r][c] += value * Cil[r][c]
                P += value * Pil
        base = PARAMETERS_PER_LINK * i
        Y[i, base + 10] = a[i]
        Y[i, base + 11] = qd[i]
        Y[i, base + 12] = sp.sign(qd[i])
        M[i][i] += phi_[base + 10]
    F = sp.Matrix(
        [
            phi[PARAMETERS_PER_LINK * i + 11] * qd[i]
            + phi[PARAMETERS_PER_LINK * i + 12] * sp.sign(qd[i])
            for i in range(n)
        ]
    )

    def finish(f):
        return _finish(chain.to_expr(f), simplify)

    Msym = sp.zeros(n, n)
    for r in range(n):
        for c in range(r, n):
            Msym[r, c] = Msym[c, r] = finish(M[r][c])
    return dict(
        inertia=sp.ImmutableMatrix(Msym),
        coriolis=sp.ImmutableMatrix(n, n, [finish(Vm[r][c]) for r in range(n) for c in range(n)]),
        gravity=sp.ImmutableMatrix([finish(x) for x in G]),
        friction=sp.ImmutableMatrix(F),
        regressor=sp.ImmutableMatrix(Y),
        parameters=sp.ImmutableMatrix([chain.to_expr(x) for x in phi_]),
        potential_energy=finish(P),
    )


def lagrange_euler(
    arm: SymbolicArm | Robot,
    *,
    symbols=(),
    simplify: bool = True,
    cache: bool | None = None,
    cache_dir=None,
) -> SymbolicDynamics:
    """Symbolic M(q), V_m(q, q̇), G(q), F(q̇) and Y(q, q̇, v, a) of a DH arm (book §3.2.3, §3.3).

    Parameters
    ----------
    arm : SymbolicArm or Robot
        The arm; a :class:`~armcontrol.model.Robot` is first turned into a
        :class:`SymbolicArm` by :func:`symbolic_arm` with ``symbols``.
    symbols : see :func:`symbolic_arm`
        Only used when ``arm`` is a Robot.
    simplify : bool
        Recombine cos q₁cos q₂ − sin q₁sin q₂ into cos(q₁+q₂) in the entries of M, V_m, G and
        P that have at most :data:`SIMPLIFY_MAX_OPS` operations (see :func:`_finish`); the
        exact cancellations are done without it (see :mod:`.chain`). The regressor is left
        expanded.
    cache : bool, optional
        Read/write the on-disk cache (default: on unless ``ARMCONTROL_SYMBOLIC_CACHE=0``).
    cache_dir : path, optional
        Override the cache directory (see :mod:`.cache`).

    Returns
    -------
    SymbolicDynamics
        With ``from_cache`` telling whether the derivation was read from disk.
    """
    if isinstance(arm, Robot):
        arm = symbolic_arm(arm, symbols)
    elif not isinstance(arm, SymbolicArm):
        raise ModelError(
            f"lagrange_euler: arm must be a SymbolicArm or Robot, got {type(arm).__name__}"
        )
    elif symbols:
        raise ModelError(
            "lagrange_euler: symbols applies only when arm is a Robot; a SymbolicArm "
            "already says which fields are symbols"
        )
    use_cache = _cache.enabled(cache)
    key = _cache.entry_key(arm.key(), f"simplify={bool(simplify)}")
    start = time.perf_counter()
    if use_cache:
        data = _cache.load(key, cache_dir)
        if data is not None:
            return SymbolicDynamics(
                arm=arm, **data, from_cache=True, seconds=time.perf_counter() - start
            )
    data = derive(arm, simplify=simplify)
    if use_cache:
        _cache.store(key, data, cache_dir)
    return SymbolicDynamics(arm=arm, **data, from_cache=False, seconds=time.perf_counter() - start)
