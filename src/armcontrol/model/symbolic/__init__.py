"""Symbolic Lagrange–Euler derivation (book §3.2.3, §3.3) with sympy.

From a DH description (standard or modified, R and P joints, numeric or symbolic fields) it
derives M(q) (3.78), V_m(q, q̇) by Christoffel symbols (3.142)–(3.144), G = ∂P/∂q (3.82),
(3.90), friction (3.148) and the regressor Y(q, q̇, v, a) for the 13-per-link φ of
:mod:`armcontrol.model.regressor`; prints them as LaTeX and compiles them to numpy functions.
Derivations are cached on disk (see :mod:`.cache`).

Example
-------
>>> from armcontrol.model.symbolic import lagrange_euler
>>> dyn = lagrange_euler(robot, symbols=["a", "mass", "gravity"])   # doctest: +SKIP
>>> print(dyn.latex())                                               # doctest: +SKIP
>>> f = dyn.compile(dyn.arm.values); f.inertia(q)                    # doctest: +SKIP

Not imported by ``armcontrol.model`` (sympy is slow to import); import it explicitly.
"""

from .compiled import CompiledDynamics
from .description import SymbolicArm, SymbolicLink, gravity_symbol, link_symbol, symbolic_arm
from .lagrange_euler import derive, lagrange_euler, pseudo_inertia
from .result import SymbolicDynamics, state_symbols

__all__ = [
    "CompiledDynamics",
    "SymbolicArm",
    "SymbolicDynamics",
    "SymbolicLink",
    "derive",
    "gravity_symbol",
    "lagrange_euler",
    "link_symbol",
    "pseudo_inertia",
    "state_symbols",
    "symbolic_arm",
]
