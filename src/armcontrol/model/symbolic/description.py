"""A symbolic arm description: DH links whose fields are numbers or sympy expressions.

:class:`~armcontrol.model.Link` keeps floats only, so a symbolic derivation reads its own light
description, :class:`SymbolicArm`. :func:`symbolic_arm` makes one from a numeric
:class:`~armcontrol.model.Robot`, turning the fields you name into symbols (``a_1``, ``m_2``,
``g``, …) and remembering their numeric values in :attr:`SymbolicArm.values`.
"""

from __future__ import annotations

import hashlib
import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

import sympy as sp

from ..link import ModelError
from ..robot import Robot

CONVENTIONS = ("standard", "modified")

#: Scalar fields of a link, and how :func:`link_symbol` names their symbols (1-based link index).
SCALAR_FIELDS = {
    "a": "a",
    "alpha": "alpha",
    "d": "d",
    "theta": "theta",
    "mass": "m",
    "armature": "Ia",
    "viscous": "fv",
    "coulomb": "fc",
}
VECTOR_FIELDS = {"com": ("cx", "cy", "cz")}
TENSOR_FIELDS = {"inertia": ("xx", "xy", "xz", "yy", "yz", "zz")}
ANGLE_FIELDS = ("alpha", "theta")
SYMBOL_FIELDS = (*SCALAR_FIELDS, *VECTOR_FIELDS, *TENSOR_FIELDS, "gravity")


def link_symbol(name: str, index: int) -> sp.Symbol:
    """The real symbol ``name_index`` (e.g. ``m_1``, ``Ixx_2``) used for a link parameter."""
    return sp.Symbol(f"{name}_{index}", real=True)


def gravity_symbol() -> sp.Symbol:
    """The gravity magnitude symbol ``g`` (positive)."""
    return sp.Symbol("g", positive=True)


def _exact(value, where: str, name: str, *, angle: bool = False) -> sp.Expr:
    """A field as an exact sympy expression: floats become rationals, so that the derivation's
    polynomial algebra is exact; an angle within 1e-12 of a multiple of π/2 becomes that
    multiple (so cos α is exactly 0 or ±1)."""
    try:
        expr = sp.sympify(value)
    except (sp.SympifyError, TypeError) as exc:
        raise ModelError(
            f"{where}: {name} must be a number or sympy expression, got {value!r}"
        ) from exc
    if not isinstance(expr, sp.Expr):
        raise ModelError(f"{where}: {name} must be a scalar expression, got {value!r}")
    floats = expr.atoms(sp.Float)
    if floats:
        expr = expr.xreplace({f: sp.Rational(repr(float(f))) for f in floats})
    if expr.is_number:
        if expr.is_real is False or expr.is_finite is False:
            raise ModelError(f"{where}: {name} must be real and finite, got {value!r}")
        if angle and expr != 0:
            k = float(2 * expr / sp.pi)
            if abs(k - round(k)) < 1e-12:
                return sp.Integer(round(k)) * sp.pi / 2
    return expr


@dataclass(frozen=True, eq=False)
class SymbolicLink:
    """One DH link with numeric or symbolic fields (meaning as in :class:`~armcontrol.model.Link`).

    ``com`` (3,) and ``inertia`` (3×3, about the centre of mass, tensor convention) are in the
    link frame. ``inertia`` may also be given as three principal moments. Floats are stored as
    exact rationals (see :func:`_exact`).
    """

    joint: str = "R"
    a: sp.Expr = 0
    alpha: sp.Expr = 0
    d: sp.Expr = 0
    theta: sp.Expr = 0
    mass: sp.Expr = 0
    com: tuple = (0, 0, 0)
    inertia: sp.ImmutableMatrix = field(default_factory=lambda: sp.zeros(3, 3))
    armature: sp.Expr = 0
    viscous: sp.Expr = 0
    coulomb: sp.Expr = 0
    name: str = ""

    def __post_init__(self):
        self.validate("link")

    def validate(self, where: str) -> None:
        """Convert and check every field; ``where`` names the link in error messages."""
        if self.name:
            where = f"{where} ({self.name})"
        if self.joint not in ("R", "P"):
            raise ModelError(
                f"{where}: joint must be 'R' (revolute) or 'P' (prismatic), got {self.joint!r}"
            )
        for name in SCALAR_FIELDS:
            value = _exact(getattr(self, name), where, name, angle=name in ANGLE_FIELDS)
            object.__setattr__(self, name, value)
        com = self.com
        if isinstance(com, sp.MatrixBase):
            com = tuple(com)
        try:
            com = tuple(com)
        except TypeError as exc:
            raise ModelError(f"{where}: com must be a 3-vector, got {self.com!r}") from exc
        if len(com) != 3:
            raise ModelError(f"{where}: com must be a 3-vector, got {self.com!r}")
        object.__setattr__(self, "com", tuple(_exact(c, where, "com") for c in com))
        inertia = self.inertia
        try:
            inertia = sp.Matrix(inertia)
        except (TypeError, ValueError, sp.SympifyError) as exc:
            raise ModelError(
                f"{where}: inertia must be 3×3 or 3 principal moments, got {self.inertia!r}"
            ) from exc
        if inertia.shape in ((3, 1), (1, 3)):
            inertia = sp.diag(*inertia)
        if inertia.shape != (3, 3):
            raise ModelError(
                f"{where}: inertia must be 3×3 or 3 principal moments, got shape {inertia.shape}"
            )
        inertia = inertia.applyfunc(lambda v: _exact(v, where, "inertia"))
        for i in range(3):
            for j in range(i):
                diff = sp.expand(inertia[i, j] - inertia[j, i])
                if diff == 0:
                    continue
                if diff.is_number and abs(float(diff)) <= 1e-12 * max(
                    1.0, abs(float(inertia[j, i]))
                ):
                    inertia[i, j] = inertia[j, i]  # round-off of a numeric tensor
                    continue
                raise ModelError(f"{where}: inertia must be symmetric, got {inertia.tolist()}")
        object.__setattr__(self, "inertia", sp.ImmutableMatrix(inertia))

    def parameters(self) -> sp.ImmutableMatrix:
        """φ of the link (13,): [m, m c, Ī about the link-frame origin (6), I_a, f_v, f_c].

        Same order and conventions as :func:`armcontrol.model.parameters`; Ī = I_c + m([c]×)ᵀ[c]×.
        """
        m = self.mass
        c = sp.Matrix(self.com)
        S = sp.Matrix([[0, -c[2], c[1]], [c[2], 0, -c[0]], [-c[1], c[0], 0]])
        Io = self.inertia + m * S.T * S
        return sp.ImmutableMatrix(
            [
                m,
                m * c[0],
                m * c[1],
                m * c[2],
                Io[0, 0],
                Io[0, 1],
                Io[0, 2],
                Io[1, 1],
                Io[1, 2],
                Io[2, 2],
                self.armature,
                self.viscous,
                self.coulomb,
            ]
        ).applyfunc(sp.expand)


@dataclass(frozen=True, eq=False)
class SymbolicArm:
    """A serial DH arm for symbolic derivation.

    Parameters
    ----------
    links : sequence of SymbolicLink
        From the base outwards.
    convention : {"standard", "modified"}
        DH convention (see :class:`~armcontrol.model.Link`).
    gravity : 3 expressions
        Gravity acceleration in the world frame, e.g. ``(0, -g, 0)``.
    base : 4×4
        World → frame 0. Only its rotation matters for the dynamics (it turns gravity into
        frame 0); kinetic energy does not depend on where the base stands.
    name : str
    values : mapping Symbol → float
        Numeric values of the symbols (filled by :func:`symbolic_arm`); not part of the
        derivation, so not part of :meth:`key`.
    """

    links: tuple[SymbolicLink, ...]
    convention: str = "standard"
    gravity: tuple = (0, 0, -sp.Rational(981, 100))
    base: sp.ImmutableMatrix = field(default_factory=lambda: sp.eye(4))
    name: str = "arm"
    values: Mapping = field(default_factory=dict)

    def __post_init__(self):
        links = tuple(self.links)
        if not links:
            raise ModelError("arm: links must hold at least one SymbolicLink, got none")
        for i, link in enumerate(links):
            if not isinstance(link, SymbolicLink):
                raise ModelError(f"link {i + 1}: must be a SymbolicLink, got {type(link).__name__}")
        object.__setattr__(self, "links", links)
        if self.convention not in CONVENTIONS:
            raise ModelError(
                f"arm: convention must be one of {CONVENTIONS} for symbolic derivation, "
                f"got {self.convention!r}"
            )
        gravity = tuple(self.gravity)
        if len(gravity) != 3:
            raise ModelError(f"arm: gravity must be a 3-vector, got {self.gravity!r}")
        object.__setattr__(self, "gravity", tuple(_exact(g, "arm", "gravity") for g in gravity))
        base = sp.Matrix(self.base)
        if base.shape != (4, 4):
            raise ModelError(f"arm: base must be 4×4, got shape {base.shape}")
        object.__setattr__(
            self, "base", sp.ImmutableMatrix(base.applyfunc(lambda v: _exact(v, "arm", "base")))
        )
        object.__setattr__(self, "values", MappingProxyType(dict(self.values)))

    @property
    def n(self) -> int:
        """Number of joints."""
        return len(self.links)

    @property
    def joint_types(self) -> str:
        return "".join(link.joint for link in self.links)

    def parameters(self) -> sp.ImmutableMatrix:
        """φ (13n,), link by link (see :meth:`SymbolicLink.parameters`)."""
        return sp.ImmutableMatrix(sp.Matrix.vstack(*[link.parameters() for link in self.links]))

    def free_symbols(self) -> set[sp.Symbol]:
        """Every symbol in the description (parameters, not joint variables)."""
        out = set()
        for link in self.links:
            for name in SCALAR_FIELDS:
                out |= getattr(link, name).free_symbols
            for c in link.com:
                out |= c.free_symbols
            out |= link.inertia.free_symbols
        for g in self.gravity:
            out |= g.free_symbols
        return out | self.base.free_symbols

    def key(self) -> str:
        """A hash of everything the derivation reads (used to cache it on disk)."""
        parts = [self.convention, sp.srepr(self.gravity), sp.srepr(self.base[:3, :3])]
        for link in self.links:
            parts.append(link.joint)
            parts += [sp.srepr(getattr(link, name)) for name in SCALAR_FIELDS]
            parts += [sp.srepr(link.com), sp.srepr(link.inertia)]
        return hashlib.sha256("\x1f".join(parts).encode()).hexdigest()


def _unit_component(x: float) -> sp.Expr:
    """A direction cosine, exact 0 / ±1 when within 1e-12 of it (so ``(0, 0, -g)`` stays clean)."""
    for exact in (0, 1, -1):
        if abs(x - exact) < 1e-12:
            return sp.Integer(exact)
    return sp.Rational(repr(x))


def _which_links(spec, n: int, field_name: str) -> list[int]:
    if spec is True:
        return list(range(1, n + 1))
    if spec is False or spec is None:
        return []
    if isinstance(spec, int):
        spec = [spec]
    try:
        links = [int(i) for i in spec]
    except (TypeError, ValueError) as exc:
        raise ModelError(
            f"symbols[{field_name!r}] must be True or 1-based link numbers, got {spec!r}"
        ) from exc
    for i in links:
        if not 1 <= i <= n:
            raise ModelError(f"symbols[{field_name!r}]: link number must lie in 1..{n}, got {i}")
    return links


def symbolic_arm(robot: Robot, symbols: Mapping[str, object] | Iterable[str] = ()) -> SymbolicArm:
    """The symbolic description of a numeric DH robot, with chosen fields made symbols.

    Parameters
    ----------
    robot : Robot
        A ``"standard"`` or ``"modified"`` DH robot.
    symbols : mapping field → True | link numbers, or an iterable of field names
        Which fields become symbols: ``{"a": True, "mass": [2]}`` makes every ``a_i`` and only
        ``m_2`` symbolic; ``["a", "mass", "gravity"]`` means every link. Fields: ``a, alpha,
        d, theta, mass, com`` (→ ``cx_i, cy_i, cz_i``), ``inertia`` (about the centre of mass,
        → ``Ixx_i, Ixy_i, Ixz_i, Iyy_i, Iyz_i, Izz_i``), ``armature`` (``Ia_i``), ``viscous``
        (``fv_i``), ``coulomb`` (``fc_i``) and ``gravity`` (→ ``g`` times the unit direction of
        ``robot.gravity``). All other fields keep their numbers (as exact rationals).

    Returns
    -------
    SymbolicArm
        With :attr:`SymbolicArm.values` holding each symbol's number from ``robot``.
    """
    if not isinstance(robot, Robot):
        raise ModelError(f"symbolic_arm: robot must be a Robot, got {type(robot).__name__}")
    if robot.convention not in CONVENTIONS:
        raise ModelError(
            f"symbolic_arm: robot convention must be one of {CONVENTIONS}, got {robot.convention!r}"
        )
    if not isinstance(symbols, Mapping):
        symbols = {name: True for name in symbols}
    for name in symbols:
        if name not in SYMBOL_FIELDS:
            raise ModelError(
                f"symbolic_arm: unknown field {name!r} in symbols; choose from {SYMBOL_FIELDS}"
            )
    n = robot.n
    chosen = {
        name: set(_which_links(spec, n, name))
        for name, spec in symbols.items()
        if name != "gravity"
    }
    values: dict[sp.Symbol, float] = {}
    links = []
    for i, L in enumerate(robot.links, start=1):
        kw = {}
        for name, short in SCALAR_FIELDS.items():
            value = float(getattr(L, name))
            if i in chosen.get(name, ()):
                sym = link_symbol(short, i)
                values[sym] = value
                kw[name] = sym
            else:
                kw[name] = value
        if i in chosen.get("com", ()):
            com = []
            for short, value in zip(VECTOR_FIELDS["com"], L.com, strict=True):
                sym = link_symbol(short, i)
                values[sym] = float(value)
                com.append(sym)
            kw["com"] = tuple(com)
        else:
            kw["com"] = tuple(float(c) for c in L.com)
        if i in chosen.get("inertia", ()):
            index = {"x": 0, "y": 1, "z": 2}
            inertia = sp.zeros(3, 3)
            for short in TENSOR_FIELDS["inertia"]:
                r, c = index[short[0]], index[short[1]]
                sym = link_symbol(f"I{short}", i)
                values[sym] = float(L.inertia[r, c])
                inertia[r, c] = inertia[c, r] = sym
            kw["inertia"] = inertia
        else:
            kw["inertia"] = [[float(v) for v in row] for row in L.inertia]
        links.append(SymbolicLink(joint=L.joint, name=L.name, **kw))
    gravity = [float(v) for v in robot.gravity]
    if symbols.get("gravity"):
        magnitude = math.sqrt(sum(v * v for v in gravity))
        if magnitude == 0.0:
            raise ModelError("symbolic_arm: gravity is zero, so it has no direction to scale by g")
        g = gravity_symbol()
        values[g] = magnitude
        gravity = [g * _unit_component(v / magnitude) for v in gravity]
    base = [[float(v) for v in row] for row in robot.base]
    return SymbolicArm(
        links=tuple(links),
        convention=robot.convention,
        gravity=tuple(gravity),
        base=base,
        name=robot.name,
        values=values,
    )
