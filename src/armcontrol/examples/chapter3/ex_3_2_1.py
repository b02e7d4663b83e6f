"""Example 3.2-1: dynamics of the two-link polar (RP) arm, derived and set beside (3.18)–(3.26).

Book set-up (§3.2.2, Fig. 3.2.3): q = [θ, r] (3.16), τ = [n, f] (3.17); energies (3.18)–(3.19)
with both masses at radius r, Lagrange's equation (3.20)–(3.25), matrix form (3.26). No numbers.

Derived here: the arm description :func:`armcontrol.model.arms.polar.polar_rp` (standard DH, the
point mass m1 + m2 on the radial slider, gravity along −y) with its masses made the book's
symbols, through the symbolic engine (:func:`armcontrol.model.symbolic.lagrange_euler`): M, V_m
(Christoffel), G, P, K = ½q̇ᵀMq̇, the tool position; the Lagrange terms (3.20)–(3.25) are
differentiated from the engine's K and P. The book's own energies (3.18)–(3.19) are also put
through Lagrange's equation, to tell a misprint (does not follow from the book's previous line)
from a difference it inherits.

Findings: (3.23) row 1 has a spurious +(m1+m2)rθ̇² (it does not follow from (3.20); notes T3.1).
(3.18) omits m1's radial kinetic energy ½m1ṙ² although (3.18)–(3.19) put m1 at radius r on the
slider; (3.20)–(3.22), (3.25) and M22 = m2 of (3.26) follow from (3.18) and inherit it: derived
M22 = m1 + m2 (as documented in :mod:`armcontrol.model.arms.polar`). V and G agree (M22 is
constant, so it changes neither).

Documented defaults (the book gives no numbers): m1 = 1.5 kg, m2 = 0.8 kg, g = 9.8 m/s², state
θ = 0.5 rad, r = 1.2 m, θ̇ = 0.7 rad/s, ṙ = −0.4 m/s, θ̈ = 0.3 rad/s², r̈ = 0.9 m/s².
"""

from __future__ import annotations

import sympy as sp

from ...model import fkine, inertia, kinetic_energy, potential_energy, two_velocity
from ...model.arms import get
from ...model.symbolic import state_symbols
from ..declaration import Claim
from .arm import (
    ENERGY,
    LAGRANGE,
    coriolis_gravity_derived,
    coriolis_gravity_specs,
    joint_space,
    numeric_state,
    state_values,
)
from .declare import NOTE_NO_NUMBERS, NOTE_REPORT, Derived, Printed, closed_form_example
from .forms import (
    Check,
    Names,
    book_arm,
    coriolis_from_inertia,
    derive,
    frame_positions,
    is_symmetric,
    lagrange_terms,
    same,
    time_derivative,
    tool_position,
)

TITLE = "dynamics of the two-link polar (RP) arm, (3.16)–(3.27)"

m1, m2, g = sp.symbols("m_1 m_2 g", positive=True)
q, qd, _, qdd = state_symbols(2)
th, r = q
thd, rd = qd
thdd, rdd = qdd

PARAMETERS = {m1: 1.5, m2: 0.8, g: 9.8}
STATE = dict(q=(0.5, 1.2), qd=(0.7, -0.4), qdd=(0.3, 0.9))

NAMES = Names(
    latex={th: r"\theta", r: "r", thd: r"\dot{\theta}", rd: r"\dot{r}",
           thdd: r"\ddot{\theta}", rdd: r"\ddot{r}"},
    text={th: "θ", r: "r", thd: "θ̇", rd: "ṙ", thdd: "θ̈", rdd: "r̈"},
)  # fmt: skip


# --- the book's forms, as printed --------------------------------------------------------------

K_BOOK = m1 * r**2 * thd**2 / 2 + m2 * (rd**2 + r**2 * thd**2) / 2  # (3.18)
P_BOOK = m1 * g * r * sp.sin(th) + m2 * g * r * sp.sin(th)  # (3.19)
L_BOOK = (
    m1 * r**2 * thd**2 / 2
    + m2 * (rd**2 + r**2 * thd**2) / 2
    - m1 * g * r * sp.sin(th)
    - m2 * g * r * sp.sin(th)
)  # (3.20)
DL_DQD_BOOK = sp.Matrix([(m1 + m2) * r**2 * thd, m2 * rd])  # (3.21)
DDT_BOOK = sp.Matrix([(m1 + m2) * r**2 * thdd + 2 * (m1 + m2) * r * rd * thd, m2 * rdd])  # (3.22)
DL_DQ_BOOK = sp.Matrix(
    [
        -(m1 + m2) * g * r * sp.cos(th) + (m1 + m2) * r * thd**2,
        (m1 + m2) * thd**2 * r - (m1 + m2) * g * sp.sin(th),
    ]
)  # (3.23)
EQ_3_24 = (m1 + m2) * r**2 * thdd + 2 * (m1 + m2) * r * rd * thd + (m1 + m2) * g * r * sp.cos(th)
EQ_3_25 = m2 * rdd - (m1 + m2) * r * thd**2 + (m1 + m2) * g * sp.sin(th)
M_BOOK = sp.Matrix([[(m1 + m2) * r**2, 0], [0, m2]])  # (3.26)
V_BOOK = sp.Matrix([2 * (m1 + m2) * r * rd * thd, -(m1 + m2) * r * thd**2])  # (3.26)
G_BOOK = sp.Matrix([(m1 + m2) * g * r * sp.cos(th), (m1 + m2) * g * sp.sin(th)])  # (3.26)


def robot():
    """The named arm with the stated numbers."""
    return get("polar", m1=PARAMETERS[m1], m2=PARAMETERS[m2], g=PARAMETERS[g])


def derivation() -> dict:
    """The arm's symbolic description and the engine's derivation (see the module docstring)."""
    rb = robot()
    arm = book_arm(rb, {2: {"mass": m1 + m2}}, g, PARAMETERS)
    return dict(robot=rb, arm=arm, dyn=derive(arm))


def values() -> dict:
    """Symbol → number at the stated configuration."""
    return state_values(PARAMETERS, (q, qd, qdd), STATE)


INHERITED = (
    "it follows from the book's K (3.18), which omits m1's radial kinetic energy ½m1ṙ²; "
    "with it, the m2 of {} becomes m1 + m2"
)
KIN = "Kinematics (ex. A.2-3, used by (3.19))"
MAT = "c. Manipulator dynamics (3.26)–(3.27)"

FORMS = (
    Printed("p_tool", "p(q) tool position (ex. A.2-3)", section=KIN,
            note="The slider's end, where the point mass m1 + m2 sits; its height r sin θ is "
            "the one (3.19) uses."),
    Printed("k", "(3.18) K", K_BOOK, section=ENERGY,
            misprint="(3.18)–(3.19) put m1 at radius r on the slider (½m1r²θ̇², m1gr sin θ), so "
            "m1 moves radially with ṙ and has ½m1(ṙ² + r²θ̇²); (3.18) omits ½m1ṙ². Derived: "
            "K = ½q̇ᵀMq̇ = ½(m1 + m2)(ṙ² + r²θ̇²), the point-mass energy at the slider's end"),
    Printed("p", "(3.19) P", P_BOOK, section=ENERGY),
    Printed("l", "(3.20) L", L_BOOK, section=LAGRANGE,
            misprint="L = K − P with the K of (3.18): it lacks ½m1ṙ²"),
    Printed("dl_dqd", "(3.21) ∂L/∂q̇", DL_DQD_BOOK, misprint=INHERITED.format("row 2"),
            section=LAGRANGE),
    Printed("ddt", "(3.22) d/dt ∂L/∂q̇", DDT_BOOK, misprint=INHERITED.format("row 2"),
            section=LAGRANGE),
    Printed("dl_dq", "(3.23) ∂L/∂q", DL_DQ_BOOK, section=LAGRANGE,
            misprint="L depends on θ only through P, so ∂L/∂θ = −(m1+m2)gr cos θ; the printed "
            "+(m1+m2)rθ̇² of row 1 is spurious (it belongs to ∂L/∂r, row 2). The book's own L "
            "(3.20) gives the derived form too (notes T3.1)"),
    Printed("eq_theta", "(3.24) equation of θ (= n)", EQ_3_24, section=LAGRANGE),
    Printed("eq_r", "(3.25) equation of r (= f)", EQ_3_25,
            misprint=INHERITED.format("the r̈ term"), section=LAGRANGE),
    Printed("m", "(3.26) M(q)", M_BOOK, section=MAT,
            misprint="M22 = m2 follows from (3.18) (M = ∂²K/∂q̇²), which omits ½m1ṙ²; the "
            "point mass m1 + m2 on the slider gives M22 = m1 + m2. No rigid arm with "
            "non-negative masses has the printed M with the printed V and G: V and G need "
            "m1 + m2 on the slider (armcontrol.model.arms.polar)"),
    *coriolis_gravity_specs("(3.26)", V_BOOK, G_BOOK, MAT),
)  # fmt: skip


def derive_forms() -> dict:
    """Every form's derivation and checks (see the module docstring), and M, V, G for the
    further claims."""
    d = derivation()
    rb, arm = d["robot"], d["arm"]
    x, xd, xdd = numeric_state(STATE)
    j = joint_space(d["dyn"], qd)
    eng = lagrange_terms(j.K, j.P, q, qd, qdd)
    book = lagrange_terms(K_BOOK, P_BOOK, q, qd, qdd)
    v_mass = time_derivative(frame_positions(arm, rb)[1], q, qd)
    K_point = sp.expand((m1 + m2) * (v_mass.T * v_mass)[0, 0] / 2)
    christoffel_lhs = (j.M * sp.Matrix(qdd) + j.V + j.G).applyfunc(sp.expand)
    tv = two_velocity(rb, x, xd, xd, xdd)

    def follows(printed, key, row=None):
        target = book[key] if row is None else book[key][row]
        return Check(
            "the printed form follows from the book's own (3.18)–(3.19), so the difference is "
            "inherited from (3.18)",
            same(printed, target),
            "Lagrange's equation applied to (3.18)–(3.19) by sympy",
        )

    routes = Check(
        "Lagrange's equation from the engine's K and P equals M q̈ + V_m q̇ + G of the engine "
        "(Christoffel route)",
        same(eng["lhs"], christoffel_lhs),
        "two derivation routes, sympy",
    )
    own_dl_dq = same(book["dL_dq"], eng["dL_dq"]) and not same(DL_DQ_BOOK, book["dL_dq"])
    forms = {
        "p_tool": Derived(tool_position(arm, rb), numeric=fkine(rb, x)[:3, 3]),
        "k": Derived(
            j.K,
            (Check("K = ½(m1 + m2)|ṗ|² of the point mass m1 + m2 at the slider's end, ṗ from "
                   "the engine's symbolic kinematics", same(j.K, K_point), "sympy"),),
            numeric=kinetic_energy(rb, x, xd),
        ),
        "p": Derived(j.P, numeric=potential_energy(rb, x)),
        "l": Derived(eng["L"]),
        "dl_dqd": Derived(eng["dL_dqd"], (follows(DL_DQD_BOOK, "dL_dqd"),)),
        "ddt": Derived(eng["ddt"], (follows(DDT_BOOK, "ddt"),)),
        "dl_dq": Derived(
            eng["dL_dq"],
            (Check("the book's own L (3.20) gives the derived ∂L/∂q, not the printed one",
                   own_dl_dq, "sympy"),),
        ),
        "eq_theta": Derived(eng["lhs"][0], (routes,), numeric=tv[0]),
        "eq_r": Derived(eng["lhs"][1], (follows(EQ_3_25, "lhs", 1), routes), numeric=tv[1]),
        "m": Derived(
            j.M,
            (Check("the printed M is ∂²K/∂q̇² of the book's own K (3.18)",
                   same(M_BOOK, sp.hessian(K_BOOK, qd)), "sympy"),
             Check("M is symmetric", is_symmetric(j.M), "sympy")),
            numeric=inertia(rb, x),
        ),
        **coriolis_gravity_derived(
            j, q, qd, rb, x, xd, NAMES,
            v_checks=(Check("unchanged by the M22 correction: (3.89) of the printed M gives the "
                            "same V", same(j.V, coriolis_from_inertia(M_BOOK, q, qd)), "sympy"),),
        ),
    }  # fmt: skip
    return {"forms": forms, "M": j.M, "V": j.V, "G": j.G}


def _terms_kind(m):
    v1 = sp.Poly(m.V[0], thd, rd).monoms()
    v2 = sp.Poly(m.V[1], thd, rd).monoms()
    return v1 == [(1, 1)] and v2 == [(2, 0)], f"monomials of V in (θ̇, ṙ): row 1 {v1}, row 2 {v2}"


def _dependencies(m):
    M, V, G = m.M, m.V, m.G
    holds = (
        M.free_symbols & set(q) == {r}
        and not (M.free_symbols & set(qd))
        and bool(V.free_symbols & set(qd))
        and not (G.free_symbols & set(qd))
    )
    return holds, (
        f"symbols: M {sorted(map(str, M.free_symbols))}, G {sorted(map(str, G.free_symbols))}"
    )


EXAMPLE = closed_form_example(
    "3.2-1",
    TITLE,
    FORMS,
    derive_forms,
    values,
    names=NAMES,
    intro=[
        "Book: q = [θ, r], τ = [n, f]; energies (3.18)–(3.19), Lagrange's equation "
        "(3.20)–(3.25), matrix form (3.26). Derived: the arm description "
        "`armcontrol.model.arms.polar.polar_rp` (standard DH, point mass m1 + m2 on the "
        "radial slider, gravity −y) with the book's symbols, through "
        "`armcontrol.model.symbolic.lagrange_euler`; the Lagrange terms are differentiated "
        "from the engine's K and P.",
        "A misprint either does not follow from the book's previous line ((3.23)) or follows "
        "from the book's K (3.18), which omits ½m1ṙ², and inherits it ((3.20)–(3.22), "
        "(3.25), M22 of (3.26)).",
    ],
    configuration="the book gives no numbers; this implementation's choice m1 = 1.5 kg, "
    "m2 = 0.8 kg, g = 9.8 m/s²; θ = 0.5 rad, r = 1.2 m, θ̇ = 0.7 rad/s, ṙ = −0.4 m/s, "
    "θ̈ = 0.3 rad/s², r̈ = 0.9 m/s².",
    claims=(
        Claim(
            "coriolis_centripetal_terms",
            "the second term of (3.24) is a Coriolis term (a product θ̇ṙ) and the second term "
            "of (3.25) a centripetal term (a square θ̇²)",
            "book",
            _terms_kind,
        ),
        Claim(
            "dependencies",
            "M is a function of q (of r), V of q and q̇, G of q",
            "book",
            _dependencies,
        ),
    ),  # fmt: skip
    notes=(NOTE_NO_NUMBERS, NOTE_REPORT),
)
