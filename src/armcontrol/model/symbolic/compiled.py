"""Numeric functions generated from a symbolic derivation (sympy ``lambdify`` with numpy, cse).

For small arms the generated code — one flat expression per entry, common subexpressions
shared — evaluates M, V_m, G or Y in microseconds, without the recursive algorithms' loops.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import sympy as sp
from numpy.typing import ArrayLike

from .result import SymbolicDynamics, state_symbols


class CompiledDynamics:
    """M(q), V_m(q, q̇), G(q), F(q̇), Y(q, q̇, v, a) and the two-velocity torque as numpy functions.

    Every method takes arrays of shape (n,) and, when the derivation has symbols not bound at
    compile time, ``params``: their values in the order of :attr:`parameter_symbols`.
    """

    def __init__(self, dynamics: SymbolicDynamics, values: Mapping):
        self.dynamics = dynamics
        n = self.n = dynamics.n
        by_name = dynamics.symbols
        bind = {}
        for key, value in values.items():
            sym = by_name.get(key) if isinstance(key, str) else key
            if sym is None or not isinstance(sym, sp.Symbol):
                raise ValueError(f"compile: values names an unknown symbol {key!r}")
            bind[sym] = sp.Float(float(value))
        q, qd, v, a = state_symbols(n)
        state = set(q) | set(qd) | set(v) | set(a)
        exprs = {
            "inertia": dynamics.inertia,
            "coriolis": dynamics.coriolis,
            "gravity": dynamics.gravity,
            "friction": dynamics.friction,
            "regressor": dynamics.regressor,
            "parameters": dynamics.parameters,
        }
        exprs = {k: e.xreplace(bind) for k, e in exprs.items()}
        free = set().union(*(e.free_symbols for e in exprs.values())) - state
        self.parameter_symbols: tuple[sp.Symbol, ...] = tuple(sorted(free, key=lambda s: s.name))
        p = list(self.parameter_symbols)
        args = [list(q), list(qd), list(v), list(a), p]
        self._f = {k: sp.lambdify(args, e, modules="numpy", cse=True) for k, e in exprs.items()}

    def _params(self, params) -> list[float]:
        if params is None:
            if self.parameter_symbols:
                names = ", ".join(s.name for s in self.parameter_symbols)
                raise ValueError(f"params must give values for the free symbols ({names})")
            return []
        params = np.asarray(params, dtype=float).reshape(-1)
        if params.shape != (len(self.parameter_symbols),):
            raise ValueError(
                f"params must have length {len(self.parameter_symbols)} "
                f"({', '.join(s.name for s in self.parameter_symbols)}), got shape {params.shape}"
            )
        return list(params)

    def _vec(self, x, name: str) -> np.ndarray:
        arr = np.asarray(x, dtype=float)
        if arr.shape != (self.n,):
            raise ValueError(f"{name} must have shape ({self.n},), got {arr.shape}")
        return arr

    def _call(self, which: str, q, qd, v, a, params) -> np.ndarray:
        out = self._f[which](q, qd, v, a, self._params(params))
        return np.array(out, dtype=float)

    def inertia(self, q: ArrayLike, params=None) -> np.ndarray:
        """M(q), n×n."""
        z = np.zeros(self.n)
        return self._call("inertia", self._vec(q, "q"), z, z, z, params)

    def coriolis(self, q: ArrayLike, qd: ArrayLike, params=None) -> np.ndarray:
        """V_m(q, q̇), n×n."""
        z = np.zeros(self.n)
        return self._call("coriolis", self._vec(q, "q"), self._vec(qd, "qd"), z, z, params)

    def gravity(self, q: ArrayLike, params=None) -> np.ndarray:
        """G(q), (n,)."""
        z = np.zeros(self.n)
        return self._call("gravity", self._vec(q, "q"), z, z, z, params).reshape(self.n)

    def friction(self, qd: ArrayLike, params=None) -> np.ndarray:
        """F(q̇), (n,)."""
        z = np.zeros(self.n)
        return self._call("friction", z, self._vec(qd, "qd"), z, z, params).reshape(self.n)

    def regressor(self, q: ArrayLike, qd: ArrayLike, v, a, params=None) -> np.ndarray:
        """Y(q, q̇, v, a), n × 13n."""
        return self._call(
            "regressor",
            self._vec(q, "q"),
            self._vec(qd, "qd"),
            self._vec(v, "v"),
            self._vec(a, "a"),
            params,
        )

    def parameters(self, params=None) -> np.ndarray:
        """φ (13n,)."""
        z = np.zeros(self.n)
        return self._call("parameters", z, z, z, z, params).reshape(-1)

    def two_velocity(self, q: ArrayLike, qd: ArrayLike, v, a, params=None) -> np.ndarray:
        """M(q)a + V_m(q, q̇)v + G(q) + F(q̇)."""
        a = self._vec(a, "a")
        v = self._vec(v, "v")
        return (
            self.inertia(q, params) @ a
            + self.coriolis(q, qd, params) @ v
            + self.gravity(q, params)
            + self.friction(qd, params)
        )
