"""The set-up the arm examples of chapter 3 share (3.2-1, 3.2-2, 3.2-3, 3.3-1, 3.5-1).

The stated configuration as symbol → number (:func:`state_values`) and as arrays
(:func:`numeric_state`), the report's sections of a Lagrange derivation, the joint-space forms of
the engine's derivation (:func:`joint_space`), and the V(q, q̇), G(q) and Christoffel V_m forms
every arm's matrix form has, with the checks each one gets (:func:`coriolis_gravity_specs`,
:func:`coriolis_gravity_derived`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from types import SimpleNamespace

import numpy as np
import sympy as sp

from ...model import coriolis, coriolis_vector, gravity
from .declare import Derived, Printed
from .forms import Check, Names, coriolis_from_inertia, inertia_dot, is_skew, plain, same, tidy

#: Report sections of the examples that derive the dynamics by Lagrange's equation.
ENERGY = "a. Kinetic and potential energy"
LAGRANGE = "b. Lagrange's equation"


def numeric_state(state: Mapping) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(q, q̇, q̈) of the stated ``state`` ({"q": .., "qd": .., "qdd": ..}) as arrays."""
    q, qd, qdd = (np.array(state[k], dtype=float) for k in ("q", "qd", "qdd"))
    return q, qd, qdd


def state_values(parameters: Mapping, symbols: Sequence, state: Mapping) -> dict:
    """Symbol → number: ``parameters`` and the stated ``state`` ({"q": .., "qd": .., "qdd": ..})
    bound to ``symbols`` = (q, q̇, q̈)."""
    out = dict(parameters)
    for syms, key in zip(symbols, ("q", "qd", "qdd"), strict=True):
        out.update(dict(zip(syms, state[key], strict=True)))
    return out


def joint_space(dyn, qd) -> SimpleNamespace:
    """M, V_m, V = V_m q̇, G, K, P of the engine's derivation ``dyn`` (expanded)."""
    Vm = sp.Matrix(dyn.coriolis)
    return SimpleNamespace(
        M=sp.Matrix(dyn.inertia),
        Vm=Vm,
        V=(Vm * sp.Matrix(qd)).applyfunc(sp.expand),
        G=sp.Matrix(dyn.gravity),
        K=sp.expand(dyn.kinetic_energy),
        P=sp.expand(dyn.potential_energy),
    )


def coriolis_gravity_specs(equation: str, V_book, G_book, section: str) -> tuple[Printed, ...]:
    """The forms V(q, q̇), G(q) of ``equation`` (keys "v", "g") and the Christoffel V_m (3.144)
    (key "vm", not printed)."""
    return (
        Printed("v", f"{equation} V(q, q̇)", V_book, section=section),
        Printed("g", f"{equation} G(q)", G_book, section=section),
        Printed("vm", "V_m(q, q̇) Christoffel matrix (3.144)", section=section),
    )


def coriolis_gravity_derived(
    j: SimpleNamespace, q, qd, robot, x, xd, names: Names, v_checks=()
) -> dict[str, Derived]:
    """The derived halves of :func:`coriolis_gravity_specs`, with the checks every arm's
    derivation has: V = Ṁq̇ − ½∂(q̇ᵀMq̇)/∂q (3.89), G = ∂P/∂q (3.90), V_m q̇ = V and Ṁ − 2V_m
    skew-symmetric, and armcontrol.model's V, G, V_m at the state (``x``, ``xd``) of ``robot``;
    ``v_checks``: further checks of V."""
    S = (inertia_dot(j.M, q, qd) - 2 * j.Vm).applyfunc(sp.expand)
    v_of_m = Check("V = Ṁq̇ − ½∂(q̇ᵀMq̇)/∂q (3.89) of the derived M",
                   same(j.V, coriolis_from_inertia(j.M, q, qd)), "sympy")  # fmt: skip
    g_of_p = Check("G = ∂P/∂q (3.90)", same(j.G, sp.Matrix([sp.diff(j.P, v) for v in q])), "sympy")
    x, xd = np.asarray(x, dtype=float), np.asarray(xd, dtype=float)
    return {
        "v": Derived(j.V, (v_of_m, *v_checks), numeric=coriolis_vector(robot, x, xd)),
        "g": Derived(j.G, (g_of_p,), numeric=gravity(robot, x)),
        "vm": Derived(
            j.Vm,
            (
                Check("V_m q̇ = V", same(j.Vm * sp.Matrix(qd), j.V), "sympy"),
                Check("Ṁ − 2V_m is skew-symmetric", is_skew(S), f"S = {plain(tidy(S), names)}"),
            ),
            numeric=coriolis(robot, x, xd),
        ),
    }
