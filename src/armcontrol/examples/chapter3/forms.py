"""Printed versus derived closed forms of chapter 3's examples, and their report.

A :class:`Form` pairs what the book prints (typed from the translation as a sympy expression:
that is the book's data) with what this library derives (the symbolic engine from an arm
description, or sympy from the example's own equations). :func:`compare` decides symbolically
whether they agree and resolves the form's independent checks (:class:`Compared`); :func:`report`
writes ``example.md`` (LaTeX of both forms, the difference, the correction and a numbers table).
:mod:`.declare` makes each form a claim of the example's declaration.

A form expected to agree is reproduced when printed − derived simplifies to 0 and every
independent check of the derived form passes. A form with a ``misprint`` reason is reproduced
when the two really differ *and* the derived form passes its independent checks (numeric
dynamics, an identity, a second derivation). A form that is not printed is reproduced when its
checks pass.

Helpers for the derivations shared by the examples are here too: the symbolic arm with book
symbols (:func:`book_arm`), its frames and point positions (:func:`frame_positions`), the terms
of Lagrange's equation from K and P (:func:`lagrange_terms`) and V = Ṁq̇ − ½∂(q̇ᵀMq̇)/∂q
(:func:`coriolis_from_inertia`, (3.89)).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import sympy as sp
from sympy.simplify.fu import TR10i

from ..result import Statement

#: Longest plain-text formula put into a statement; longer ones are referred to the report.
TEXT_LIMIT = 150
#: Relative tolerance of the numeric checks against armcontrol.model.
NUMERIC_RTOL = 1e-9
#: What a misprint claim says after the printed form, before the reason.
MISPRINT = "misprint —"


@dataclass(frozen=True)
class Check:
    """An independent check of a derived form: what is checked, whether it passed, the evidence."""

    text: str
    passed: bool
    measured: str = ""


@dataclass(frozen=True)
class Form:
    """One closed form of an example.

    Attributes
    ----------
    label : str
        Equation number and name, e.g. "(3.26) M(q)".
    derived : sympy Expr or Matrix
        This library's form.
    printed : sympy Expr or Matrix, optional
        The book's form as printed (None: the book does not print it).
    misprint : str
        Why the printed form is wrong, by derivation ("" when it is expected to agree).
    checks : sequence of Check
        Independent checks of the derived form.
    agreement : (bool, str), optional
        A comparison made by the example itself (e.g. numbers printed to two figures), with its
        evidence; replaces the symbolic one.
    numeric : array, optional
        armcontrol.model's numeric value at the stated configuration; compared with the derived
        form evaluated there (added as a check).
    section : str
        Heading of the report section the form belongs to.
    note : str
        A remark shown in the report (e.g. where the form comes from).
    """

    label: str
    derived: object
    printed: object = None
    misprint: str = ""
    checks: tuple[Check, ...] = ()
    agreement: tuple[bool, str] | None = None
    numeric: object = None
    section: str = ""
    note: str = ""


# --- symbolic comparison ------------------------------------------------------------------------


def trig_normal(expr):
    """A normal form of an expression rational in q-symbols and the sines and cosines of them.

    Angle sums are expanded (cos(q1 + q2) → cos q1 cos q2 − sin q1 sin q2), each sin a, cos a
    becomes a pair of polynomial variables (s, c), numerator and denominator are reduced modulo
    s² + c² − 1 (a Gröbner basis: the remainders are unique, as in
    :mod:`armcontrol.model.symbolic.chain`) and the fraction is cancelled. An expression is
    identically 0 exactly when the reduced numerator is 0. Much faster than ``trigsimp``.
    """
    expr = sp.expand_trig(sp.sympify(expr))
    angles = sorted({f.args[0] for f in expr.atoms(sp.sin, sp.cos)}, key=sp.default_sort_key)
    if not angles:
        return sp.cancel(expr)
    swap, relations, gens = {}, [], []
    for k, angle in enumerate(angles):
        sk, ck = sp.Dummy(f"s{k}"), sp.Dummy(f"c{k}")
        swap[sp.sin(angle)], swap[sp.cos(angle)] = sk, ck
        relations.append(sk**2 + ck**2 - 1)
        gens += [sk, ck]
    num, den = sp.fraction(sp.cancel(expr.xreplace(swap)))

    def reduce(p):
        if p == 0 or not (p.free_symbols & set(gens)):
            return p
        return sp.reduced(p, relations, *gens, order="lex")[1]

    num = reduce(num)
    if num == 0:
        return sp.Integer(0)
    back = {v: k for k, v in swap.items()}
    return sp.cancel(num / reduce(den)).xreplace(back)


def is_zero(expr) -> bool:
    """Whether a scalar sympy expression is identically 0 (trigonometric and rational)."""
    expr = sp.sympify(expr)
    if expr == 0:
        return True
    if expr.has(sp.Abs):  # |a| − |a'| with a ≡ a' written differently
        expr = expr.replace(
            lambda x: isinstance(x, sp.Abs), lambda x: sp.Abs(sp.expand(sp.expand_trig(x.args[0])))
        )
    e = sp.expand(sp.expand_trig(expr))
    if e == 0:
        return True
    try:
        return trig_normal(e) == 0
    except (sp.PolynomialError, sp.GeneratorsNeeded, sp.CoercionFailed):
        return sp.simplify(e) == 0


def _as_matrix(x) -> sp.Matrix | None:
    if isinstance(x, sp.MatrixBase):
        return sp.Matrix(x)
    return None


def same(a, b) -> bool:
    """Whether two sympy expressions or matrices (same shape) are identical."""
    A, B = _as_matrix(a), _as_matrix(b)
    if A is None and B is None:
        return is_zero(sp.sympify(a) - sp.sympify(b))
    if A is None or B is None or A.shape != B.shape:
        return False
    return all(is_zero(x - y) for x, y in zip(A, B, strict=True))


def tidy(expr):
    """A readable form: cos/sin products recombined into angle sums, common factors pulled out.

    Expressions with a denominator are first put into :func:`trig_normal` form (so that
    sin² + cos² cancels); cheap, no ``simplify``.
    """
    if isinstance(expr, sp.MatrixBase):
        return sp.Matrix(expr).applyfunc(tidy)
    e = sp.expand(sp.expand_trig(sp.sympify(expr)))
    if sp.fraction(sp.together(e))[1] != 1:
        try:
            e = sp.expand(trig_normal(e))
        except (sp.PolynomialError, sp.GeneratorsNeeded, sp.CoercionFailed):
            pass
    if e.has(sp.cos, sp.sin):
        e = TR10i(e)
    return sp.factor_terms(e)


def difference(printed, derived):
    """printed − derived, tidied entry by entry (None when the shapes differ)."""
    A, B = _as_matrix(printed), _as_matrix(derived)
    if A is None and B is None:
        return tidy(sp.sympify(printed) - sp.sympify(derived))
    if A is None or B is None or A.shape != B.shape:
        return None
    return tidy(A - B)


@dataclass(frozen=True)
class Compared:
    """A form with its comparison and checks resolved."""

    form: Form
    agrees: bool | None  # None: not printed
    evidence: str
    diff: object
    checks: tuple[Check, ...]

    @property
    def kind(self) -> str:
        """ "agrees", "misprint" or "derived" (not printed)."""
        if self.form.printed is None:
            return "derived"
        return "misprint" if self.form.misprint else "agrees"

    @property
    def reproduced(self) -> bool:
        ok = all(c.passed for c in self.checks)
        if self.kind == "derived":
            return ok
        if self.kind == "agrees":
            return bool(self.agrees) and ok
        return (self.agrees is False) and ok


def evaluate(expr, values: Mapping) -> np.ndarray | None:
    """The numeric value of an expression or matrix at ``values`` (None if symbols remain)."""
    bind = {k: sp.Float(float(v), 30) for k, v in values.items()}
    if isinstance(expr, sp.MatrixBase):
        m = sp.Matrix(expr).xreplace(bind).evalf(20)
        if m.free_symbols:
            return None
        return np.array(m.tolist(), dtype=float).reshape(m.shape)
    e = sp.sympify(expr).xreplace(bind).evalf(20)
    if e.free_symbols:
        return None
    return np.array(float(e))


def evaluate_numeric(expr, values: Mapping) -> np.ndarray:
    """:func:`evaluate` of an expression that must be numeric at ``values``: a symbol left
    unbound is an error naming it (instead of a None further down the computation)."""
    value = evaluate(expr, values)
    if value is None:
        left = sorted(map(str, sp.sympify(expr).free_symbols - set(values)))
        raise ValueError(f"{expr} is not numeric at the given values: {', '.join(left)} unbound")
    return value


def compare(form: Form, values: Mapping, names: Names) -> Compared:
    """Resolve a form: the printed/derived comparison, the numeric check, the difference."""
    checks = list(form.checks)
    if form.numeric is not None:
        value = evaluate(form.derived, values)
        numeric = np.asarray(form.numeric, dtype=float)
        if value is None or value.size != numeric.size:
            checks.append(
                Check("equals armcontrol.model's numeric value", False, "not numeric or wrong size")
            )
        else:
            numeric = numeric.reshape(value.shape)
            gap = float(np.max(np.abs(value - numeric))) if value.size else 0.0
            scale = max(1.0, float(np.max(np.abs(numeric))) if numeric.size else 1.0)
            checks.append(
                Check(
                    "equals armcontrol.model's numeric value at the stated configuration",
                    gap <= NUMERIC_RTOL * scale,
                    f"max |derived − numeric| = {gap:.1e}",
                )
            )
    if form.printed is None:
        return Compared(form, None, "not printed", None, tuple(checks))
    if form.agreement is not None:
        agrees, evidence = form.agreement
        return Compared(form, bool(agrees), evidence, None, tuple(checks))
    agrees = same(form.printed, form.derived)
    diff = None if agrees else difference(form.printed, form.derived)
    if agrees:
        evidence = "printed − derived = 0 (symbolically)"
    elif diff is None:
        evidence = "printed and derived have different shapes"
    else:
        evidence = f"printed − derived = {plain(diff, names)}"
    return Compared(form, agrees, evidence, diff, tuple(checks))


# --- display --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Names:
    """How the example's symbols are shown: LaTeX and plain-text names (e.g. q_1 → θ)."""

    latex: Mapping[sp.Symbol, str] = field(default_factory=dict)
    text: Mapping[sp.Symbol, str] = field(default_factory=dict)


def latex(expr, names: Names) -> str:
    """LaTeX of an expression or matrix with the example's symbol names."""
    return sp.latex(expr, symbol_names=dict(names.latex))


def plain(expr, names: Names) -> str:
    """A one-line text form of an expression or matrix with the example's symbol names."""
    if expr is None:
        return "—"
    expr = sp.sympify(expr)
    swap = {s: sp.Symbol(name) for s, name in names.text.items()}
    if isinstance(expr, sp.MatrixBase):
        m = sp.Matrix(expr).xreplace(swap)
        if m.shape[1] == 1:
            return "[" + "; ".join(sp.sstr(e) for e in m) + "]"
        rows = ["[" + ", ".join(sp.sstr(e) for e in m.row(i)) + "]" for i in range(m.shape[0])]
        return "[" + ", ".join(rows) + "]"
    return sp.sstr(expr.xreplace(swap))


def short(expr, names: Names) -> str:
    """:func:`plain`, or a reference to the report when longer than :data:`TEXT_LIMIT`."""
    text = plain(expr, names)
    return text if len(text) <= TEXT_LIMIT else "(see example.md)"


def number(x, digits: int = 5) -> str:
    """A number, vector or matrix in a compact text form."""
    if x is None:
        return "—"
    a = np.asarray(x, dtype=float)
    a = np.where(np.abs(a) < 1e-12 * max(1.0, float(np.max(np.abs(a), initial=0.0))), 0.0, a)
    if a.ndim == 0:
        return f"{float(a):.{digits}g}"
    if a.ndim == 1 or 1 in a.shape:
        return "[" + ", ".join(f"{v:.{digits}g}" for v in a.reshape(-1)) + "]"
    return "[" + ", ".join(number(row, digits) for row in a) + "]"


# --- statements, report, result -------------------------------------------------------------------


def _heading(c: Compared) -> str:
    return {"agrees": "agrees", "misprint": "**misprint**", "derived": "derived, not printed"}[
        c.kind
    ]


def report(
    example: str,
    title: str,
    intro: Sequence[str],
    configuration: str,
    compared: Sequence[Compared],
    values: Mapping,
    names: Names,
    extra: Sequence[Statement] = (),
) -> str:
    """The markdown/LaTeX report of an example (written by :mod:`.declare`)."""
    n_printed = sum(c.kind != "derived" for c in compared)
    n_agree = sum(c.kind == "agrees" and c.reproduced for c in compared)
    n_mis = sum(c.kind == "misprint" and c.reproduced for c in compared)
    n_bad = sum(not c.reproduced for c in compared)
    lines = [f"# Example {example}: {title}", ""]
    for paragraph in intro:
        lines += [paragraph, ""]
    lines += [f"**Stated configuration.** {configuration}", ""]
    lines += [
        f"{n_printed} printed forms compared with the derivation: {n_agree} agree, "
        f"{n_mis} misprints (marked, with the corrected form); "
        f"{sum(c.kind == 'derived' for c in compared)} forms derived that the book does not "
        f"print; {n_bad} not reproduced.",
        "",
    ]
    section = None
    for c in compared:
        f = c.form
        if f.section != section:
            section = f.section
            if section:
                lines += [f"## {section}", ""]
        lines += [f"### {f.label} — {_heading(c)}", ""]
        if f.note:
            lines += [f.note, ""]
        if f.printed is not None:
            lines += ["Book (as printed):", "", "$$", latex(f.printed, names), "$$", ""]
        lines += ["Derived:", "", "$$", latex(tidy(f.derived), names), "$$", ""]
        if c.kind == "misprint":
            if c.diff is not None:
                lines += ["Printed − derived:", "", "$$", latex(c.diff, names), "$$", ""]
            lines += [f"**Misprint; the corrected form is the derived one.** {f.misprint}", ""]
        elif c.kind == "agrees":
            lines += [f"Comparison: {c.evidence}.", ""]
        if c.kind == "misprint" and c.diff is None:
            lines += [f"Comparison: {c.evidence}.", ""]
        for k in c.checks:
            mark = "✓" if k.passed else "✗ FAILED"
            lines.append(f"- {mark} {k.text}" + (f" ({k.measured})" if k.measured else ""))
        if c.checks:
            lines.append("")
    if extra:
        lines += ["## Further statements", ""]
        for s in extra:
            mark = "✓" if s.reproduced else "✗ NOT REPRODUCED"
            lines += [f"- {mark} [{s.source}] {s.text} — {s.measured}"]
        lines.append("")
    lines += ["## Numbers at the stated configuration", ""]
    lines += [
        "| form | book (printed) | derived | armcontrol.model (numeric) |",
        "|---|---|---|---|",
    ]
    for c in compared:
        row = numbers_row(c, values)
        if row is not None:
            lines.append("| " + " | ".join(cell.replace("|", "\\|") for cell in row) + " |")
    lines.append("")
    return "\n".join(lines)


def numbers_row(c: Compared, values: Mapping) -> tuple[str, str, str, str] | None:
    """(label, printed, derived, numeric) at the stated configuration, or None if not numeric."""
    derived = evaluate(c.form.derived, values)
    if derived is None:
        return None
    printed = None if c.form.printed is None else evaluate(c.form.printed, values)
    return (c.form.label, number(printed), number(derived), number(c.form.numeric))


# --- derivation helpers ---------------------------------------------------------------------------


def book_arm(robot, replacements: Mapping[int, Mapping[str, object]], g: sp.Symbol, values):
    """The symbolic description of ``robot`` with the book's symbols put into its fields.

    ``robot`` is the named arm built *with the stated numbers*; ``replacements`` maps a 1-based
    link number to {field: expression in the book's symbols} (e.g. {2: {"mass": m1 + m2}});
    gravity becomes ``g`` times the unit direction of ``robot.gravity``. Every replaced field is
    checked against the robot's number at ``values``, so the symbols describe that arm.
    """
    from ...model.symbolic import symbolic_arm

    arm = symbolic_arm(robot)
    bind = {k: sp.Float(v, 30) for k, v in values.items()}
    links = []
    for i, link in enumerate(arm.links, start=1):
        fields: dict[str, Any] = dict(replacements.get(i, {}))
        for name, expr in fields.items():
            expr = sp.Matrix(expr) if name == "inertia" else sp.sympify(expr)
            numeric = np.array(sp.Matrix(getattr(link, name)) if name == "inertia"
                               else getattr(link, name), dtype=float)  # fmt: skip
            value = np.array(expr.xreplace(bind).evalf(), dtype=float)
            if not np.allclose(value, numeric, rtol=1e-12, atol=1e-12):
                raise ValueError(
                    f"book_arm: link {i} {name} = {expr} is {value} at the stated numbers, but "
                    f"the arm {robot.name!r} has {numeric}"
                )
        links.append(dataclasses.replace(link, **fields))
    gravity = np.asarray(robot.gravity, dtype=float)
    magnitude = float(np.linalg.norm(gravity))
    if not np.isclose(magnitude, float(values[g]), rtol=1e-12):
        raise ValueError(f"book_arm: |gravity| = {magnitude}, but g = {values[g]}")
    direction = [sp.nsimplify(round(v / magnitude, 12)) for v in gravity]
    return dataclasses.replace(arm, links=tuple(links), gravity=tuple(g * d for d in direction))


def derive(arm):
    """The symbolic engine's derivation of ``arm`` (not cached: it takes well under a second)."""
    from ...model.symbolic import lagrange_euler

    return lagrange_euler(arm, cache=False)


def frame_positions(arm, robot) -> list[sp.Matrix]:
    """World positions of each link's centre of mass, from the engine's symbolic frames.

    p_i = base · T_i · [c_i; 1] with T_i the DH frames of
    :class:`~armcontrol.model.symbolic.chain.PolynomialChain` and c_i the link's centre of mass
    in its own frame (the point mass of the book's arms).
    """
    from ...model.symbolic import state_symbols
    from ...model.symbolic.chain import PolynomialChain

    q = list(state_symbols(arm.n)[0])
    chain = PolynomialChain(arm, q)
    base = sp.Matrix(arm.base)
    out = []
    for i, link in enumerate(arm.links):
        T = sp.Matrix(
            [[chain.to_expr(chain.frames[i][r][c]) for c in range(4)] for r in range(3)]
            + [[0, 0, 0, 1]]
        )
        p = base * T * sp.Matrix([*link.com, 1])
        out.append(tidy(sp.Matrix(p[:3])))
    return out


def tool_position(arm, robot) -> sp.Matrix:
    """World position of the tool point: base · T_n · tool · [0, 0, 0, 1]."""
    from ...model.symbolic import state_symbols
    from ...model.symbolic.chain import PolynomialChain

    q = list(state_symbols(arm.n)[0])
    chain = PolynomialChain(arm, q)
    n = arm.n - 1
    T = sp.Matrix(
        [[chain.to_expr(chain.frames[n][r][c]) for c in range(4)] for r in range(3)]
        + [[0, 0, 0, 1]]
    )
    tool = sp.Matrix(np.asarray(robot.tool, dtype=float)).applyfunc(
        lambda v: sp.nsimplify(round(float(v), 12))
    )
    p = sp.Matrix(arm.base) * T * tool * sp.Matrix([0, 0, 0, 1])
    return tidy(sp.Matrix(p[:3]))


def time_derivative(expr, q, qd, qdd=None):
    """d/dt of an expression or matrix in q, q̇ (chain rule; q̈ = ``qdd`` when given)."""
    if isinstance(expr, sp.MatrixBase):
        return sp.Matrix(expr).applyfunc(lambda e: time_derivative(e, q, qd, qdd))
    out = sum((sp.diff(expr, qi) * vi for qi, vi in zip(q, qd, strict=True)), sp.Integer(0))
    if qdd is not None:
        out += sum((sp.diff(expr, vi) * ai for vi, ai in zip(qd, qdd, strict=True)), sp.Integer(0))
    return out


def lagrange_terms(K, P, q, qd, qdd) -> dict[str, sp.Matrix]:
    """The terms of Lagrange's equation (3.14) from K and P (3.15).

    Returns L, ∂L/∂q̇, d/dt ∂L/∂q̇ (with q̈ = ``qdd``), ∂L/∂q and the left-hand side
    d/dt ∂L/∂q̇ − ∂L/∂q (= τ).
    """
    L = sp.expand(K - P)
    dL_dqd = sp.Matrix([sp.expand(sp.diff(L, v)) for v in qd])
    ddt = sp.Matrix([sp.expand(time_derivative(e, q, qd, qdd)) for e in dL_dqd])
    dL_dq = sp.Matrix([sp.expand(sp.diff(L, x)) for x in q])
    return dict(L=L, dL_dqd=dL_dqd, ddt=ddt, dL_dq=dL_dq, lhs=(ddt - dL_dq).applyfunc(sp.expand))


def inertia_dot(M, q, qd) -> sp.Matrix:
    """Ṁ = Σ_j ∂M/∂q_j q̇_j (3.108)."""
    return time_derivative(sp.Matrix(M), q, qd)


def coriolis_from_inertia(M, q, qd) -> sp.Matrix:
    """V(q, q̇) = Ṁq̇ − ½ ∂(q̇ᵀMq̇)/∂q (3.89), from an inertia matrix alone."""
    M = sp.Matrix(M)
    qdv = sp.Matrix(qd)
    quad = (qdv.T * M * qdv)[0, 0]
    V = inertia_dot(M, q, qd) * qdv - sp.Matrix([sp.diff(quad, x) for x in q]) / 2
    return V.applyfunc(sp.expand)


def is_skew(S) -> bool:
    """Whether S + Sᵀ = 0 identically."""
    S = sp.Matrix(S)
    return all(is_zero(e) for e in S + S.T)


def is_symmetric(M) -> bool:
    """Whether M − Mᵀ = 0 identically."""
    M = sp.Matrix(M)
    return all(is_zero(e) for e in M - M.T)
