"""Example 3.3-1: structure and bounds of the two-link planar arm, beside (3.159)–(3.185).

Book set-up (§3.3): the arm of ex. 3.2-2 (M, V, G (3.159)–(3.161)) with joint limits
|θ1|, |θ2| ≤ π/2 and the 1-norm: (a) ‖M‖₁ (3.162) and its bounds (3.163)–(3.164); (b) v_b
(3.165) (g_b is announced but not printed); (c) the structure matrices V_m1, V_m2 (3.167)–(3.168),
S (3.169), V_1, V_2 (3.170)–(3.171), V_p, V_v (3.172)–(3.173); (d) the regressor τ = Wφ (3.174)
with φ (3.176) and W (3.177)–(3.185), friction F = diag(v_i)q̇ + diag(k_i) sgn q̇ included.
μ1, μ2 are "not computed". No numbers.

Derived here: the engine's derivation of the arm description of ex. 3.2-2 (:mod:`.ex_3_2_2`),
with friction v_i, k_i made symbols; Ṁ (3.108), U (3.107) in the consistent form of notes T3.4,
the Christoffel V_m, V_k = ½∂²V_k/∂q̇² (3.116), the Kronecker V_v(q) with V = V_v(q)(q̇⊗q̇), the
column sums of M, and W, φ by reading τ = M q̈ + V_m q̇ + G + F as a polynomial in the masses,
lengths and friction coefficients. The bounds are checked on a grid of the joint box with
armcontrol.model's numeric dynamics.

Findings (notes T3.9, T3.10, T3.6): (3.159)–(3.163), (3.165), (3.167), (3.170)–(3.172) and
(3.177)–(3.185) agree; (3.164) is a valid but loose lower bound (tight: (m1+m2)a1² + 2m2a2²).
Misprints: (3.168) V_m2 is V_m1ᵀ, not a factorisation; (3.169) S has the opposite sign of
Ṁ − 2V_m1; (3.173) V_v(q̇) does not give V (the intended V_v(q) is 2×4, Kronecker);
(3.176) lists φ as [.., v1, v2, k1, k2] but W pairs its columns as [v1, k1, v2, k2].

Documented defaults: parameter set "ex3.3-1" of the two-link arm (m1 = m2 = 1 kg,
a1 = a2 = 1 m, g = 9.8 m/s², |θ| ≤ π/2) with friction v = (0.3, 0.2), k = (0.5, 0.4) (this
implementation's numbers: the book gives none); state θ = (0.4, 0.9) rad,
θ̇ = (0.6, −0.5) rad/s, θ̈ = (0.2, −0.3) rad/s².
"""

from __future__ import annotations

import numpy as np
import sympy as sp

from ...model import coriolis, coriolis_vector, gravity, inertia, two_velocity
from ...model.arms import get
from ...model.arms.two_link import book_parameters
from ..declaration import Claim
from . import ex_3_2_2 as rr
from .arm import joint_space, numeric_state, state_values
from .declare import NOTE_NO_NUMBERS, NOTE_REPORT, Derived, Printed, closed_form_example
from .forms import Check, evaluate_numeric, inertia_dot, is_skew, plain, same, tidy

TITLE = "structure and bounds of the two-link planar arm, (3.159)–(3.185)"

m1, m2, a1, a2, g = rr.m1, rr.m2, rr.a1, rr.a2, rr.g
v1, v2, k1, k2 = sp.symbols("v_1 v_2 k_1 k_2", nonnegative=True)
q, qd, qdd = rr.q, rr.qd, rr.qdd
th1, th2 = q
th1d, th2d = qd
th1dd, th2dd = qdd
c1, c2, s2, c12 = rr.c1, rr.c2, rr.s2, rr.c12
NAMES = rr.NAMES
PARAMETER_SET = "ex3.3-1"
FRICTION = {v1: 0.3, v2: 0.2, k1: 0.5, k2: 0.4}
STATE = rr.STATE
#: Grid of the joint box |θ1|, |θ2| ≤ π/2 (odd, so θ = 0 and ±π/2 are on it).
GRID = 41
#: Directions of q̇ on the 1-norm unit circle for the sup of ‖V‖₁/‖q̇‖₁² (multiple of 4, so
#: (±1, 0) and (0, ±1) are on it).
DIRECTIONS = 72

hb = m2 * a1 * a2 * s2  # the book's recurring m2 a1 a2 sin θ2

# --- the book's forms, as printed --------------------------------------------------------------

NORM_M_BOOK = sp.Abs((m1 + m2) * a1**2 + m2 * a2**2 + 2 * m2 * a1 * a2 * c2) + sp.Abs(
    m2 * a2**2 + m2 * a1 * a2 * c2
)  # (3.162)
UPPER_BOOK = (m1 + m2) * a1**2 + 2 * m2 * a2**2 + 3 * m2 * a1 * a2  # (3.163)
LOWER_BOOK = (m1 + m2) * a1**2 + m2 * a2**2 - 2 * m2 * a1 * a2  # (3.164)
VB_BOOK = m2 * a1 * a2  # (3.165)
VM1_BOOK = sp.Matrix([[-hb * th2d, -hb * (th1d + th2d)], [hb * th1d, 0]])  # (3.167)
VM2_BOOK = sp.Matrix([[-hb * th2d, hb * th1d], [-hb * (th1d + th2d), 0]])  # (3.168)
S_BOOK = sp.Matrix([[0, -hb * (2 * th1d + th2d)], [hb * (2 * th1d + th2d), 0]])  # (3.169)
V1_BOOK = sp.Matrix([[0, -hb], [-hb, -hb]])  # (3.170)
V2_BOOK = sp.Matrix([[hb, 0], [0, 0]])  # (3.171)
VP_BOOK = sp.Matrix([[0, -hb * (2 * th1d + th2d)], [hb * th1d, 0]])  # (3.172)
VV_BOOK = sp.Matrix([[-hb * th2d, -hb * th2d], [0, 0]])  # (3.173)
PHI_BOOK = sp.Matrix(
    [m1 * a1**2 + m2 * a1**2, m2 * a2**2, m2 * a1 * a2, m1 * a1 + m2 * a1, m2 * a2, v1, v2, k1, k2]
)  # (3.176)
W_BOOK = sp.Matrix(
    [
        [
            th1dd,  # w11 (3.178)
            th1dd + th2dd,  # w12 (3.179)
            (2 * th1dd + th2dd) * c2 - (2 * th1d * th2d + th2d**2) * s2,  # w13 (3.180)
            g * c1,  # w14 (3.181)
            g * c12,  # w15 (3.182)
            th1d,
            sp.sign(th1d),
            0,
            0,
        ],
        [
            0,
            th1dd + th2dd,  # w22 (3.183)
            th1dd * c2 + th1d**2 * s2,  # w23 (3.184)
            0,
            g * c12,  # w25 (3.185)
            0,
            0,
            th2d,
            sp.sign(th2d),
        ],
    ]
)  # (3.177)

#: The entries of φ and the monomial of the masses/lengths/friction that each one's regressor
#: column is read from (the order of (3.175): v1, k1, v2, k2).
PHI_ENTRIES = (
    ((m1 + m2) * a1**2, m1 * a1**2),
    (m2 * a2**2, m2 * a2**2),
    (m2 * a1 * a2, m2 * a1 * a2),
    ((m1 + m2) * a1, m1 * a1),
    (m2 * a2, m2 * a2),
    (v1, v1),
    (k1, k1),
    (v2, v2),
    (k2, k2),
)


def parameters() -> dict:
    """The stated numbers of the masses, lengths, gravity and friction."""
    rb = robot()
    out = {m1: rb.links[0].mass, m2: rb.links[1].mass, a1: rb.links[0].a, a2: rb.links[1].a,
           g: float(np.linalg.norm(rb.gravity))}  # fmt: skip
    out.update(FRICTION)
    return out


def robot():
    """The two-link arm of parameter set "ex3.3-1" with the stated friction."""
    return get("two_link", parameter_set=PARAMETER_SET,
               **{str(k).replace("_", ""): v for k, v in FRICTION.items()})  # fmt: skip


def derivation() -> dict:
    """The engine's derivation, friction included (see the module docstring)."""
    rb = robot()
    return rr.derivation(
        rb,
        {1: {"viscous": v1, "coulomb": k1}, 2: {"viscous": v2, "coulomb": k2}},
        parameters(),
    )


def values() -> dict:
    """Symbol → number at the stated configuration."""
    return state_values(parameters(), (q, qd, qdd), STATE)


def u_matrix(M) -> sp.Matrix:
    """U of (3.106)–(3.107) in the consistent form of notes T3.4: U_kj = Σ_i q̇_i ∂m_ij/∂q_k."""
    n = M.shape[0]
    return sp.Matrix(
        n, n, lambda k, j: sp.expand(sum(qd[i] * sp.diff(M[i, j], q[k]) for i in range(n)))
    )


def kronecker_vv(V) -> sp.Matrix:
    """V_v(q) (n × n²) with V = V_v(q)(q̇ ⊗ q̇): row k is vec(V_k)ᵀ, V_k = ½∂²V_k/∂q̇²."""
    rows = [list(sp.hessian(e, qd) / 2) for e in V]
    return sp.Matrix(rows).applyfunc(sp.expand)


def regressor(tau) -> tuple[sp.Matrix, sp.Matrix]:
    """(W, φ) read off τ: column j is the coefficient of PHI_ENTRIES[j]'s monomial."""
    gens = (m1, m2, a1, a2, v1, k1, v2, k2)
    columns = []
    for _, monomial in PHI_ENTRIES:
        columns.append([sp.Poly(e, *gens).coeff_monomial(monomial) for e in tau])
    W = sp.Matrix(columns).T.applyfunc(sp.expand)
    return W, sp.Matrix([entry for entry, _ in PHI_ENTRIES])


def _grid():
    t = np.linspace(-np.pi / 2, np.pi / 2, GRID)
    return [np.array([a, b]) for a in t for b in t]


DYN = "Dynamics (3.159)–(3.161) (= ex. 3.2-2)"
SEC_A = "a. Bounds of the inertia matrix (1-norm, |θ1|, |θ2| ≤ π/2)"
SEC_B = "b. Bounds of the Coriolis/centripetal and gravity terms"
SEC_C = "c. Coriolis/centripetal structure matrices"
SEC_D = "d. The regressor W, τ = Wφ (3.174)"
H_NOTE = "h = m2 a1 a2 sin θ2."
QD = sp.Matrix(qd)

FORMS = (
    Printed("m", "(3.159) M(q)", rr.M_BOOK, section=DYN),
    Printed("v", "(3.160) V(q, q̇)", rr.V_BOOK, section=DYN),
    Printed("g", "(3.161) G(q)", rr.G_BOOK, section=DYN),
    Printed("norm_m", "(3.162) ‖M(q)‖₁ = |m11| + |m21| (column 1)", NORM_M_BOOK, section=SEC_A),
    Printed("upper", "(3.163) upper bound of ‖M‖₁ (the book's m_2)", UPPER_BOOK, section=SEC_A),
    Printed("lower_tight", "tight lower bound of ‖M‖₁ = column 1 at θ2 = ±π/2", section=SEC_A,
            note="Not printed: (3.164) is valid but loose (see the statements below)."),
    Printed("vb", "(3.165) v_b = sup_q ‖V_v(q)‖₁ (3.119)", VB_BOOK, section=SEC_B),
    Printed("gb", "g_b = max ‖G‖₁ on the box (announced, not printed)", section=SEC_B,
            note="‖G‖₁ ≤ (m1+m2)ga1|cos θ1| + 2m2ga2|cos(θ1+θ2)|, attained at θ1 = θ2 = 0."),
    Printed("vm1", "(3.167) V_m1(q, q̇)", VM1_BOOK, section=SEC_C,
            note=H_NOTE + " The engine's Christoffel V_m (3.142)–(3.144)."),
    Printed("vm2", "(3.168) V_m2(q, q̇)", VM2_BOOK, section=SEC_C, note=H_NOTE,
            misprint="V_m2 q̇ must equal V (3.124), but the printed V_m2 is V_m1ᵀ and gives "
            f"V_m2 q̇ = {plain(tidy(VM2_BOOK * QD), NAMES)} ≠ V. The factorisation "
            "of (3.106), V = [Ṁ − ½U]q̇ with U_kj = Σ_i q̇_i ∂m_ij/∂q_k (notes T3.4), gives "
            "V_m2 = Ṁ − ½U; unlike V_m1 it does not make Ṁ − 2V_m skew (only the Christoffel "
            "form does, notes T3.5)"),
    Printed("s", "(3.169) S = Ṁ − 2V_m", S_BOOK, section=SEC_C, note=H_NOTE,
            misprint="with the Christoffel V_m = V_m1 (3.167), S = Ṁ − 2V_m1 has the opposite "
            "sign of (3.169); the printed S is Ṁ − 2V_m2 with the printed (non-factorising) "
            "V_m2 = V_m1ᵀ (notes T3.9). Both are skew, but only V_m1 is a factorisation of the "
            "dynamics (3.186), whose S enters the energy balance (3.188)–(3.189)"),
    Printed("v_1", "(3.170) V_1(q) = ½∂²V_1/∂q̇²", V1_BOOK, section=SEC_C),
    Printed("v_2", "(3.171) V_2(q) = ½∂²V_2/∂q̇²", V2_BOOK, section=SEC_C),
    Printed("vp", "(3.172) V_p q̇ (a factorisation: must equal V)",
            (VP_BOOK * QD).applyfunc(sp.expand), section=SEC_C,
            note="V_p is printed as V_p(q) but depends on q̇."),
    Printed("vv", "(3.173) V_v", VV_BOOK, section=SEC_C,
            misprint="(3.118) says V = V_v(q̇)q̇, but the printed V_v(q̇)q̇ = "
            f"{plain(tidy(VV_BOOK * QD), NAMES)} ≠ V. The intended factorisation "
            "(notes T3.6) is V = V_v(q)(q̇⊗q̇) with V_v(q) ∈ R^{2×4}, row k = vec(V_k)ᵀ, so that "
            "‖V‖ ≤ ‖V_v(q)‖‖q̇‖² and v_b = sup‖V_v(q)‖ (3.119)"),
    Printed("w", "(3.177)–(3.185) W(q, q̇, q̈)", W_BOOK, section=SEC_D,
            note="Derived: column j is the coefficient of φ_j in τ = M q̈ + V + F + G, φ in "
            "the friction order of (3.175) (v1, k1, v2, k2)."),
    Printed("phi", "(3.176) φ", PHI_BOOK, section=SEC_D,
            misprint="W's columns 6–9 are [θ̇1, 0], [sgn θ̇1, 0], [0, θ̇2], [0, sgn θ̇2]: they "
            "multiply v1, k1, v2, k2 in this order (as (3.175) lists them); (3.176) lists "
            "v1, v2, k1, k2, which pairs sgn θ̇1 with v2 (notes T3.10)"),
    Printed("tau", "(3.174) τ = Wφ (printed W, φ in W's order)",
            (W_BOOK * sp.Matrix([e for e, _ in PHI_ENTRIES])).applyfunc(sp.expand),
            section=SEC_D, note="τ = M q̈ + V + F_v q̇ + F_d + G of the engine; numeric: "
            "armcontrol.model.two_velocity (friction included)."),
)  # fmt: skip


def _box_numbers(rb) -> dict:
    """‖M‖₁, the eigenvalues of M and ‖G‖₁ on the grid of the box, whether column 1 has the
    largest sum everywhere, and the sampled sup of ‖V(q, q̇)‖₁/‖q̇‖₁² (armcontrol.model)."""
    grid = _grid()
    Ms = [inertia(rb, p) for p in grid]
    phis = np.linspace(0, 2 * np.pi, DIRECTIONS, endpoint=False)
    dirs = [np.array([np.cos(f), np.sin(f)]) / (abs(np.cos(f)) + abs(np.sin(f))) for f in phis]
    t2 = np.linspace(-np.pi / 2, np.pi / 2, GRID)
    return dict(
        norms=np.array([np.linalg.norm(Mi, 1) for Mi in Ms]),
        dominant=all(int(np.argmax(np.abs(Mi).sum(axis=0))) == 0 for Mi in Ms),
        eigs=np.array([np.linalg.eigvalsh(Mi) for Mi in Ms]),
        gnorms=np.array([np.abs(gravity(rb, p)).sum() for p in grid]),
        vratio=max(np.abs(coriolis_vector(rb, np.array([0.0, b]), w)).sum()
                   for b in t2 for w in dirs),
    )  # fmt: skip


def _v_k_check(Vv, k: int, V) -> Check:
    Vk = sp.Matrix(2, 2, list(Vv.row(k - 1)))
    return Check(f"q̇ᵀV_{k}q̇ = V_{k} (3.116)", same((QD.T * Vk * QD)[0], V[k - 1]), "sympy")


def derive_forms() -> dict:
    """Every form's derivation and checks (see the module docstring), and the bounds and the
    torque for the further claims."""
    d = derivation()
    rb = d["robot"]
    vals = values()
    x, xd, xdd = numeric_state(STATE)
    j = joint_space(d["dyn"], qd)
    M, Vm, V, G = j.M, j.Vm, j.V, j.G
    F = sp.Matrix(d["dyn"].friction)
    Md = inertia_dot(M, q, qd).applyfunc(sp.expand)
    U = u_matrix(M)
    S = (Md - 2 * Vm).applyfunc(sp.expand)
    Vm2 = (Md - U / 2).applyfunc(sp.expand)
    tau = (M * sp.Matrix(qdd) + V + G + F).applyfunc(sp.expand)
    Vv = kronecker_vv(V)
    qdqd = sp.Matrix([qd[i] * qd[j] for i in range(2) for j in range(2)])
    W, phi = regressor(tau)
    box = _box_numbers(rb)
    norms, gnorms, vratio = box["norms"], box["gnorms"], box["vratio"]
    col1 = sp.expand(M[0, 0] + M[1, 0])
    col2 = sp.expand(M[0, 1] + M[1, 1])
    c = sp.Symbol("c", nonnegative=True)
    gap = sp.expand(col1 - col2).subs(c2, c)
    slope = sp.Poly(col1.subs(c2, c), c)
    upper = col1.subs(th2, 0)
    lower = col1.subs(th2, sp.pi / 2)
    vv_norm = sp.Max(*[sum(sp.Abs(e) for e in Vv.col(j)) for j in range(Vv.shape[1])])
    vb = sp.simplify(vv_norm.subs(th2, sp.pi / 2))
    gb = sp.expand(sp.Add(*G).subs({th1: 0, th2: 0}))
    fd = 1e-6
    Md_num = (inertia(rb, x + fd * xd) - inertia(rb, x - fd * xd)) / (2 * fd)
    S_gap = float(np.max(np.abs(evaluate_numeric(S, vals) - (Md_num - 2 * coriolis(rb, x, xd)))))

    def at(expr):
        return float(evaluate_numeric(expr, vals))

    forms = {
        "m": Derived(M, numeric=inertia(rb, x)),
        "v": Derived(V, numeric=coriolis_vector(rb, x, xd)),
        "g": Derived(G, numeric=gravity(rb, x)),
        "norm_m": Derived(
            sp.Abs(M[0, 0]) + sp.Abs(M[1, 0]),
            (Check("column 1 dominates on the box: col1 − col2 = "
                   f"{plain(tidy(col1 - col2), NAMES)} ≥ 0 for cos θ2 ≥ 0",
                   bool(gap.is_nonnegative), "sympy, cos θ2 = c ≥ 0"),
             Check("the largest column sum is column 1 at every grid point (armcontrol.model)",
                   box["dominant"], f"{GRID}×{GRID} grid")),
            numeric=np.linalg.norm(inertia(rb, x), 1),
        ),
        "upper": Derived(
            upper,
            (Check("column 1 grows with cos θ2 (coefficient "
                   f"{plain(slope.coeffs()[0], NAMES)} > 0), so its maximum is at θ2 = 0",
                   slope.degree() == 1 and bool(slope.coeffs()[0].is_positive), "sympy"),
             Check("max ‖M‖₁ on the grid equals it (armcontrol.model)",
                   abs(norms.max() - at(upper)) <= 1e-12 * at(upper),
                   f"grid max {norms.max():.6f}, bound {at(upper):.6f}")),
        ),
        "lower_tight": Derived(
            lower,
            (Check("min ‖M‖₁ on the grid equals it (armcontrol.model)",
                   abs(norms.min() - at(lower)) <= 1e-12 * at(lower),
                   f"grid min {norms.min():.6f}, bound {at(lower):.6f}"),),
        ),
        "vb": Derived(
            vb,
            (Check("‖V_v(q)‖₁ = m2a1a2|sin θ2| (largest column sum), largest at θ2 = ±π/2",
                   same(vv_norm, sp.Abs(hb)), "sympy"),
             Check("sup ‖V(q, q̇)‖₁/‖q̇‖₁² over the box and q̇ directions equals it "
                   "(armcontrol.model)", abs(vratio - at(vb)) <= 1e-9 * at(vb),
                   f"sampled sup {vratio:.9f}, v_b {at(vb):.9f}")),
        ),
        "gb": Derived(
            gb,
            (Check("max ‖G‖₁ on the grid equals it, at θ = 0 (armcontrol.model)",
                   abs(gnorms.max() - at(gb)) <= 1e-12 * at(gb),
                   f"grid max {gnorms.max():.6f}"),),
        ),
        "vm1": Derived(
            Vm,
            (Check("V_m1 q̇ = V", same(Vm * QD, V), "sympy"),
             Check("V_m1 = ½(Ṁ + Uᵀ − U) (notes T3.5)", same(Vm, (Md + U.T - U) / 2), "sympy")),
            numeric=coriolis(rb, x, xd),
        ),
        "vm2": Derived(
            Vm2,
            (Check("the derived V_m2 q̇ = V", same(Vm2 * QD, V), "sympy"),
             Check("the printed V_m2 q̇ ≠ V, and the printed V_m2 = V_m1ᵀ",
                   not same(VM2_BOOK * QD, V) and same(VM2_BOOK, VM1_BOOK.T), "sympy")),
        ),
        "s": Derived(
            S,
            (Check("S is skew-symmetric", is_skew(S), "sympy"),
             Check("the printed S = Ṁ − 2·(printed V_m2)", same(S_BOOK, Md - 2 * VM2_BOOK),
                   "sympy"),
             Check("S = Ṁ − 2V_m of armcontrol.model (Ṁ by central differences)",
                   S_gap < 1e-7, f"max gap {S_gap:.1e}")),
        ),
        "v_1": Derived(sp.Matrix(2, 2, list(Vv.row(0))), (_v_k_check(Vv, 1, V),)),
        "v_2": Derived(sp.Matrix(2, 2, list(Vv.row(1))), (_v_k_check(Vv, 2, V),)),
        "vp": Derived(V),
        "vv": Derived(
            Vv,
            (Check("V_v(q)(q̇⊗q̇) = V", same(Vv * qdqd, V), "sympy"),
             Check("the printed V_v(q̇)q̇ ≠ V", not same(VV_BOOK * QD, V), "sympy")),
        ),
        "w": Derived(W, (Check("Wφ = τ = M q̈ + V_m q̇ + G + F (engine)", same(W * phi, tau),
                               "sympy"),)),
        "phi": Derived(
            phi,
            (Check("printed W times the derived φ = τ", same(W_BOOK * phi, tau), "sympy"),
             Check("printed W times the printed φ ≠ τ", not same(W_BOOK * PHI_BOOK, tau),
                   f"residual {plain(tidy(W_BOOK * PHI_BOOK - tau), NAMES)}")),
            numeric=book_parameters(
                PARAMETER_SET, **{str(k).replace("_", ""): v for k, v in FRICTION.items()}
            ),
        ),
        "tau": Derived(tau, numeric=two_velocity(rb, x, xd, xd, xdd)),
    }  # fmt: skip
    return {"forms": forms, "tau": tau, "lower": lower, "at": at, **box}


def _lower_bound(m):
    diff_lower = sp.expand(m.lower - LOWER_BOOK)
    low = m.at(LOWER_BOOK)
    holds = bool(diff_lower.is_positive) and m.norms.min() >= low
    return holds, (
        f"tight minimum − (3.164) = {plain(tidy(diff_lower), NAMES)} > 0 (loose); "
        f"grid min ‖M‖₁ = {m.norms.min():.4f} ≥ {low:.4f}"
    )


def _linear_in_phi(m):
    params = (m1, m2, v1, k1, v2, k2)
    linear = all(sp.diff(e, a, b) == 0 for e in m.tau for a in params for b in params)
    return linear, "all second derivatives of τ in these parameters vanish (sympy)"


def _eigenvalue_bounds(m):
    mu1, mu2 = float(m.eigs[:, 0].min()), float(m.eigs[:, 1].max())
    holds = mu1 > 0 and mu2 <= m.norms.max() + 1e-12
    return holds, (
        f"μ1 = {mu1:.4f}, μ2 = {mu2:.4f}; {GRID}×{GRID} grid, armcontrol.model.inertia; "
        f"max ‖M‖₁ = {m.norms.max():.4f}"
    )


EXAMPLE = closed_form_example(
    "3.3-1",
    TITLE,
    FORMS,
    derive_forms,
    values,
    names=NAMES,
    intro=[
        "Book: the arm of ex. 3.2-2 with |θ1|, |θ2| ≤ π/2 and the 1-norm; bounds of M, "
        "V, G; the structure matrices of §3.3.2; the regressor W with φ (3.176). "
        "Derived: the engine's derivation of `armcontrol.model.arms.two_link."
        "two_link_planar` with friction, and from it Ṁ, U (notes T3.4), V_k, the Kronecker "
        "V_v(q), the column sums of M, and W, φ read off τ; bounds checked on a grid of the "
        "box with armcontrol.model.",
        "The book's m_1, m_2 of (3.163)–(3.164) are bounds, not the masses.",
    ],
    configuration='parameter set "ex3.3-1" (m1 = m2 = 1 kg, a1 = a2 = 1 m, '
    "g = 9.8 m/s², |θ| ≤ π/2), friction v = (0.3, 0.2), k = (0.5, 0.4) (the book gives "
    "no numbers); θ = (0.4, 0.9) rad, θ̇ = (0.6, −0.5) rad/s, θ̈ = (0.2, −0.3) rad/s².",
    claims=(
        Claim(
            "lower_bound",
            "(3.164) m_1 = (m1+m2)a1² + m2a2² − 2m2a1a2 is a lower bound of ‖M‖₁ on the box",
            "book",
            _lower_bound,
        ),
        Claim(
            "linear_in_phi",
            "τ is linear in φ = [m1, m2, v1, k1, v2, k2] (3.175)",
            "book",
            _linear_in_phi,
        ),
        Claim(
            "eigenvalue_bounds",
            "μ1 = min λ(M) and μ2 = max λ(M) on the box (the book does "
            "not compute them): μ1 > 0 and μ2 ≤ max ‖M‖₁ (an induced norm bounds the "
            "eigenvalues)",
            "own",
            _eigenvalue_bounds,
        ),
    ),  # fmt: skip
    notes=(
        NOTE_NO_NUMBERS,
        '"M_2 和 M_1 是常数" after (3.164) should read m_2, m_1 (the bounds)',
        NOTE_REPORT,
    ),
)
