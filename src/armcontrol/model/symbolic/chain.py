"""Link frames of a DH chain as exact polynomials in the cosines and sines of its angles.

Every angle that is not a multiple of π/2 — each revolute joint's θ_i = q_i + θ_i⁰ and each
constant twist α_i or prismatic offset θ_i — gets a pair of polynomial variables (c, s). All
algebra (products of transforms, ∂/∂q_j, Gram products) is done in the polynomial ring over
ℚ and reduced modulo s² + c² − 1 after each step. The relations have pairwise coprime leading
monomials s_k², so they are a Gröbner basis and the reduced form is unique: identities such
as cos²q + sin²q = 1 cancel exactly, without any call to trigsimp. This is what keeps the
derivation fast (a 3-link spatial arm in about a second). Hand-written because sympy's
``trigsimp`` on the expanded Lagrange–Euler sums is orders of magnitude slower.

∂/∂q_i acts on a revolute pair as −s_i ∂/∂c_i + c_i ∂/∂s_i (d cos θ/dq = −sin θ) and on a
prismatic joint variable as the ordinary derivative.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import sympy as sp
from sympy.polys.domains import EX, QQ
from sympy.polys.rings import ring

from .description import SymbolicArm

#: Rationals with a larger denominator came from floats and are shown as floats again.
BIG_DENOMINATOR = 10**6


def _is_quarter_turn(angle: sp.Expr) -> bool:
    if not angle.is_number:
        return False
    return bool((2 * angle / sp.pi).is_integer)


def _display_cos_sin(angle: sp.Expr) -> tuple[sp.Expr, sp.Expr]:
    """cos/sin of a constant angle as it should appear in results (floats for plain numbers)."""
    c, s = sp.cos(angle), sp.sin(angle)
    if angle.is_number and (isinstance(c, sp.cos) or isinstance(s, sp.sin)):
        x = float(angle)
        return sp.Float(math.cos(x)), sp.Float(math.sin(x))
    return c, s


def _display_offset(offset: sp.Expr) -> sp.Expr:
    if offset.is_number and not _is_quarter_turn(offset) and offset.is_Rational:
        return sp.Float(float(offset))
    return offset


@dataclass
class _Pair:
    c: sp.Symbol
    s: sp.Symbol
    cos: sp.Expr  # what c stands for in results
    sin: sp.Expr
    joint: int | None  # the joint whose q moves this angle (0-based), or None


class PolynomialChain:
    """The frames T_i (i = 1..n, in frame 0) of a symbolic DH arm and their joint derivatives.

    Attributes
    ----------
    q : list of Symbol
        Joint variables q_1..q_n.
    frames : list of 3×4 nested lists of ring elements
        Top three rows of T_i = A_1 ⋯ A_i (the fourth row is [0 0 0 1]).
    """

    def __init__(
        self,
        arm: SymbolicArm,
        q: list[sp.Symbol],
        extra: Sequence[sp.Symbol] = (),
        extra_exprs: Sequence[sp.Expr] = (),
    ):
        self.arm = arm
        self.q = q
        pairs: list[_Pair] = []
        self._angle_of: dict[tuple[int, str], int | tuple[sp.Expr, sp.Expr]] = {}
        for i, link in enumerate(arm.links):
            specs: dict[str, tuple[sp.Expr, int | None]] = {"alpha": (link.alpha, None)}
            if link.joint == "R":
                specs["theta"] = (link.theta, i)
            else:
                specs["theta"] = (link.theta, None)
            for name, (angle, joint) in specs.items():
                if joint is None and _is_quarter_turn(angle):
                    self._angle_of[(i, name)] = (sp.cos(angle), sp.sin(angle))
                    continue
                k = len(pairs)
                if joint is None:
                    cos, sin = _display_cos_sin(angle)
                else:
                    total = q[i] + _display_offset(angle)
                    cos, sin = sp.cos(total), sp.sin(total)
                pairs.append(_Pair(sp.Dummy(f"c{k}"), sp.Dummy(f"s{k}"), cos, sin, joint))
                self._angle_of[(i, name)] = k
        self.pairs = pairs
        lengths: set[sp.Symbol] = set()
        for link in arm.links:
            lengths |= link.a.free_symbols | link.d.free_symbols
        prismatic = [q[i] for i, link in enumerate(arm.links) if link.joint == "P"]
        extra_symbols = set(extra)
        for e in extra_exprs:
            extra_symbols |= e.free_symbols
        others = sorted((lengths | extra_symbols) - set(prismatic), key=lambda s: s.name)
        gens = [p.s for p in pairs] + [p.c for p in pairs] + prismatic + others
        exprs = [link.a for link in arm.links] + [link.d for link in arm.links] + list(extra_exprs)
        domain = QQ
        if not all(self._polynomial_over_qq(e, others) for e in exprs):
            domain = EX
        self.ring, *gen_elems = ring(gens, domain)
        self._gen = dict(zip(gens, gen_elems, strict=False))
        self._relations = [self._gen[p.s] ** 2 + self._gen[p.c] ** 2 - 1 for p in pairs]
        back = {}
        for p in pairs:
            back[p.c] = p.cos
            back[p.s] = p.sin
        self._gen_exprs = [back.get(g, g) for g in gens]
        self.frames = self._build_frames()

    @staticmethod
    def _polynomial_over_qq(expr: sp.Expr, gens) -> bool:
        try:
            poly = sp.Poly(expr, *gens) if gens else sp.Poly(expr, sp.Dummy())
        except sp.PolynomialError:
            return False
        return all(c.is_Rational for c in poly.coeffs())

    # --- ring helpers --------------------------------------------------------------------------
    def element(self, expr: sp.Expr):
        """A sympy expression (in the ring's generators) as a ring element."""
        return self.ring.from_expr(expr)

    def reduce(self, f):
        """f modulo s_k² + c_k² − 1 (unique normal form)."""
        if not self._relations or f == 0:
            return f
        return f.rem(self._relations)

    def diff(self, f, j: int):
        """∂f/∂q_j, reduced."""
        if f == 0:
            return f
        if self.arm.links[j].joint == "P":
            return f.diff(self._gen[self.q[j]])
        pair = next(p for p in self.pairs if p.joint == j)
        c, s = self._gen[pair.c], self._gen[pair.s]
        return self.reduce(-s * f.diff(c) + c * f.diff(s))

    def to_expr(self, f) -> sp.Expr:
        """A ring element back as a sympy expression in cos/sin of the arm's angles.

        Built term by term (faster than ``as_expr`` followed by a substitution); rationals
        with huge denominators (floats of a numeric robot) come back as floats.
        """
        if f == 0:
            return sp.Integer(0)
        domain = self.ring.domain
        terms = []
        for monom, coeff in f.terms():
            c = domain.to_sympy(coeff)
            if c.is_Rational and c.q > BIG_DENOMINATOR:
                c = sp.Float(c, 17)
            factors = [c]
            for gen, e in zip(self._gen_exprs, monom, strict=True):
                if e:
                    factors.append(gen if e == 1 else gen**e)
            terms.append(sp.Mul(*factors))
        return sp.Add(*terms)

    # --- frames --------------------------------------------------------------------------------
    def _cos_sin(self, i: int, name: str):
        spec = self._angle_of[(i, name)]
        if isinstance(spec, tuple):
            return self.ring(spec[0]), self.ring(spec[1])
        p = self.pairs[spec]
        return self._gen[p.c], self._gen[p.s]

    def _link_transform(self, i: int):
        link = self.arm.links[i]
        ct, st = self._cos_sin(i, "theta")
        ca, sa = self._cos_sin(i, "alpha")
        a = self.element(link.a)
        d = self.element(link.d)
        if link.joint == "P":
            d = d + self._gen[self.q[i]]
        zero = self.ring(0)
        if self.arm.convention == "standard":  # Rz(θ) Tz(d) Tx(a) Rx(α), (A.2.1)
            return [
                [ct, -st * ca, st * sa, a * ct],
                [st, ct * ca, -ct * sa, a * st],
                [zero, sa, ca, d],
            ]
        # modified (Craig): Rx(α_{i−1}) Tx(a_{i−1}) Rz(θ_i) Tz(d_i)
        return [
            [ct, -st, zero, a],
            [st * ca, ct * ca, -sa, -d * sa],
            [st * sa, ct * sa, ca, d * ca],
        ]

    def _build_frames(self):
        frames = []
        T = None
        for i in range(self.arm.n):
            A = self._link_transform(i)
            if T is None:
                T = A
            else:
                T = [
                    [
                        self.reduce(
                            sum((T[r][k] * A[k][col] for k in range(3)), self.ring(0))
                            + (T[r][3] if col == 3 else 0)
                        )
                        for col in range(4)
                    ]
                    for r in range(3)
                ]
            frames.append(T)
        return frames
