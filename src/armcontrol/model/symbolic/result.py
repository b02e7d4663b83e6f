"""The result of a symbolic derivation: M, V_m, G, F, Y and φ as sympy matrices."""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass

import sympy as sp

from .description import SymbolicArm

_FIELDS_LATEX = {
    "inertia": "M(q)",
    "coriolis": r"V_m(q, \dot{q})",
    "gravity": "G(q)",
    "friction": r"F(\dot{q})",
    "regressor": r"Y(q, \dot{q}, v, a)",
    "parameters": r"\phi",
    "potential_energy": "P(q)",
}


def state_symbols(n: int) -> tuple[tuple[sp.Symbol, ...], ...]:
    """(q, q̇, v, a): real symbols ``q_i``, ``qd_i``, ``qv_i``, ``qa_i`` (i = 1..n).

    ``v`` and ``a`` are the regressor's second velocity and acceleration (Slotine–Li q̇_r,
    q̈_r; with v = q̇, a = q̈ the regressor is Craig's W). They are named ``qv_i``/``qa_i``
    (printed \\dot{q}_{r,i}, \\ddot{q}_{r,i}) so as not to clash with the DH lengths ``a_i``.
    """
    q = tuple(sp.Symbol(f"q_{i}", real=True) for i in range(1, n + 1))
    qd = tuple(sp.Symbol(f"qd_{i}", real=True) for i in range(1, n + 1))
    v = tuple(sp.Symbol(f"qv_{i}", real=True) for i in range(1, n + 1))
    a = tuple(sp.Symbol(f"qa_{i}", real=True) for i in range(1, n + 1))
    return q, qd, v, a


def latex_names(n: int) -> dict[sp.Symbol, str]:
    """LaTeX names of the state symbols: \\dot{q}_{i}, \\dot{q}_{r,i}, \\ddot{q}_{r,i}."""
    _, qd, v, a = state_symbols(n)
    names = {}
    for i in range(n):
        names[qd[i]] = rf"\dot{{q}}_{{{i + 1}}}"
        names[v[i]] = rf"\dot{{q}}_{{r,{i + 1}}}"
        names[a[i]] = rf"\ddot{{q}}_{{r,{i + 1}}}"
    return names


@dataclass(frozen=True, eq=False)
class SymbolicDynamics:
    """M(q)q̈ + V_m(q, q̇)q̇ + G(q) + F(q̇) = τ and Y(q, q̇, v, a)φ = M a + V_m v + G + F, symbolically.

    Attributes
    ----------
    arm : SymbolicArm
    inertia : n×n Matrix
        M(q) (3.78), symmetric.
    coriolis : n×n Matrix
        V_m(q, q̇), Christoffel form (3.142)–(3.144).
    gravity : n×1 Matrix
        G(q) = ∂P/∂q (3.90).
    friction : n×1 Matrix
        F(q̇) = F_v q̇ + F_d sgn(q̇) (3.148).
    regressor : n×13n Matrix
        Y(q, q̇, v, a), free of the inertial parameters (3.158).
    parameters : 13n×1 Matrix
        φ, in the order of :mod:`armcontrol.model.regressor`.
    potential_energy : Expr
        P(q) (3.82).
    from_cache : bool
        Whether the derivation was read from the on-disk cache.
    seconds : float
        Time spent deriving or loading.
    """

    arm: SymbolicArm
    inertia: sp.ImmutableMatrix
    coriolis: sp.ImmutableMatrix
    gravity: sp.ImmutableMatrix
    friction: sp.ImmutableMatrix
    regressor: sp.ImmutableMatrix
    parameters: sp.ImmutableMatrix
    potential_energy: sp.Expr
    from_cache: bool = False
    seconds: float = 0.0

    @property
    def n(self) -> int:
        return self.arm.n

    @property
    def q(self) -> sp.Matrix:
        return sp.Matrix(state_symbols(self.n)[0])

    @property
    def qd(self) -> sp.Matrix:
        return sp.Matrix(state_symbols(self.n)[1])

    @property
    def v(self) -> sp.Matrix:
        return sp.Matrix(state_symbols(self.n)[2])

    @property
    def a(self) -> sp.Matrix:
        return sp.Matrix(state_symbols(self.n)[3])

    @property
    def symbols(self) -> dict[str, sp.Symbol]:
        """Every symbol of the result by name (``"q_1"``, ``"qd_2"``, ``"m_1"``, ``"g"``…)."""
        out = {s.name: s for group in state_symbols(self.n) for s in group}
        out.update({s.name: s for s in self.arm.free_symbols()})
        return out

    @property
    def kinetic_energy(self) -> sp.Expr:
        """K = ½ q̇ᵀ M(q) q̇ (3.75)."""
        return (self.qd.T * self.inertia * self.qd)[0, 0] / 2

    def coriolis_vector(self) -> sp.Matrix:
        """V(q, q̇) = V_m(q, q̇) q̇ (3.89)."""
        return sp.Matrix(self.coriolis) * self.qd

    def inertia_dot(self) -> sp.Matrix:
        """Ṁ = Σ_j ∂M/∂q_j q̇_j (3.108)."""
        M = sp.Matrix(self.inertia)
        return sum(
            (M.diff(qj) * qdj for qj, qdj in zip(self.q, self.qd, strict=True)),
            sp.zeros(self.n, self.n),
        )

    def two_velocity(self) -> sp.Matrix:
        """M a + V_m(q, q̇) v + G + F(q̇) in the symbols ``qa_i``, ``qv_i``."""
        return (
            sp.Matrix(self.inertia) * self.a
            + sp.Matrix(self.coriolis) * self.v
            + sp.Matrix(self.gravity)
            + sp.Matrix(self.friction)
        )

    def latex(self, fields: Iterable[str] = ("inertia", "coriolis", "gravity"), **options) -> str:
        """LaTeX equations ``M(q) = …`` etc., one per line, for the chosen fields.

        ``options`` go to :func:`sympy.latex` (e.g. ``mat_delim="("``).
        """
        names = latex_names(self.n)
        names.update(options.pop("symbol_names", {}))
        lines = []
        for name in fields:
            if name not in _FIELDS_LATEX:
                raise ValueError(
                    f"latex: unknown field {name!r}; choose from {tuple(_FIELDS_LATEX)}"
                )
            body = sp.latex(getattr(self, name), symbol_names=names, **options)
            lines.append(f"{_FIELDS_LATEX[name]} = {body}")
        return "\n".join(lines)

    def compile(self, values: Mapping | None = None):
        """Fast numeric functions of the state (see :class:`~.compiled.CompiledDynamics`).

        ``values`` binds symbols (Symbol or name → number) at compile time, e.g.
        ``dyn.compile(dyn.arm.values)``; symbols left free become the ``params`` argument.
        """
        from .compiled import CompiledDynamics

        return CompiledDynamics(self, values or {})
