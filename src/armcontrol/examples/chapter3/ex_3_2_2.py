"""Example 3.2-2: dynamics of the two-link planar elbow (RR) arm, beside (3.28)–(3.50).

Book set-up (§3.2.2, Fig. 3.2.4): point masses m1, m2 at the link ends, q = [θ1, θ2] (3.28);
the tip kinematics (3.32)–(3.35), the energies (3.30)–(3.38), Lagrange's equation (3.39)–(3.46)
and the matrices M, V, G (3.47)–(3.49). No numbers.

Derived here: the arm description :func:`armcontrol.model.arms.two_link.two_link_planar`
(standard DH (θ1, 0, a1, 0), (θ2, 0, a2, 0), point masses at the link-frame origins, gravity −y)
with a1, a2, m1, m2, g made the book's symbols, through the symbolic engine: M, V_m
(Christoffel), G, P and K = ½q̇ᵀMq̇; the link positions from the engine's symbolic frames; the
per-link energies K_i = ½m_i|ṗ_i|², P_i = m_i g y_i from those positions (an independent route to
K and P); the Lagrange terms differentiated from the engine's K and P.

Findings: every printed form agrees (notes-ch2-3.md §2.B: "all verified by sympy").

Documented defaults (the book gives no numbers): m1 = 1.5 kg, m2 = 0.8 kg, a1 = 1.1 m,
a2 = 0.7 m, g = 9.8 m/s²; θ = (0.4, 0.9) rad, θ̇ = (0.6, −0.5) rad/s, θ̈ = (0.2, −0.3) rad/s².
"""

from __future__ import annotations

import numpy as np
import sympy as sp

from ...model import fkine, inertia, jacobian, kinetic_energy, potential_energy, two_velocity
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
    derive,
    frame_positions,
    is_symmetric,
    lagrange_terms,
    plain,
    same,
    tidy,
    time_derivative,
)

TITLE = "dynamics of the two-link planar elbow (RR) arm, (3.28)–(3.50)"

m1, m2, a1, a2, g = sp.symbols("m_1 m_2 a_1 a_2 g", positive=True)
q, qd, _, qdd = state_symbols(2)
th1, th2 = q
th1d, th2d = qd
th1dd, th2dd = qdd
c1, s1 = sp.cos(th1), sp.sin(th1)
c2, s2 = sp.cos(th2), sp.sin(th2)
c12, s12 = sp.cos(th1 + th2), sp.sin(th1 + th2)

PARAMETERS = {m1: 1.5, m2: 0.8, a1: 1.1, a2: 0.7, g: 9.8}
STATE = dict(q=(0.4, 0.9), qd=(0.6, -0.5), qdd=(0.2, -0.3))


def _names() -> Names:
    latex, text = {}, {}
    for i in range(2):
        latex[q[i]] = rf"\theta_{{{i + 1}}}"
        latex[qd[i]] = rf"\dot{{\theta}}_{{{i + 1}}}"
        latex[qdd[i]] = rf"\ddot{{\theta}}_{{{i + 1}}}"
        text[q[i]], text[qd[i]], text[qdd[i]] = f"θ{i + 1}", f"θ̇{i + 1}", f"θ̈{i + 1}"
    return Names(latex, text)


NAMES = _names()

# --- the book's forms, as printed --------------------------------------------------------------

K1_BOOK = m1 * a1**2 * th1d**2 / 2  # (3.30)
P1_BOOK = m1 * g * a1 * s1  # (3.31)
XY2_BOOK = sp.Matrix([a1 * c1 + a2 * c12, a1 * s1 + a2 * s12])  # (3.32)–(3.33)
XY2_DOT_BOOK = sp.Matrix(
    [-a1 * s1 * th1d - a2 * s12 * (th1d + th2d), a1 * c1 * th1d + a2 * c12 * (th1d + th2d)]
)  # (3.34)–(3.35)
V2_SQUARED_BOOK = (
    a1**2 * th1d**2 + a2**2 * (th1d + th2d) ** 2 + 2 * a1 * a2 * (th1d + th2d) * th1d * c2
)  # (3.36)
K2_BOOK = (
    m2 * a1**2 * th1d**2 / 2
    + m2 * a2**2 * (th1d + th2d) ** 2 / 2
    + m2 * a1 * a2 * (th1d + th2d) * th1d * c2
)  # (3.37)
P2_BOOK = m2 * g * (a1 * s1 + a2 * s12)  # (3.38)
L_BOOK = (
    (m1 + m2) * a1**2 * th1d**2 / 2
    + m2 * a2**2 * (th1d + th2d) ** 2 / 2
    + m2 * a1 * a2 * (th1d + th2d) * th1d * c2
    - (m1 + m2) * g * a1 * s1
    - m2 * g * a2 * s12
)  # (3.40)–(3.42)
DL_DQD_BOOK = sp.Matrix(
    [
        (m1 + m2) * a1**2 * th1d
        + m2 * a2**2 * (th1d + th2d)
        + m2 * a1 * a2 * (2 * th1d + th2d) * c2,
        m2 * a2**2 * (th1d + th2d) + m2 * a1 * a2 * th1d * c2,
    ]
)  # (3.43)
DDT_BOOK = sp.Matrix(
    [
        (m1 + m2) * a1**2 * th1dd
        + m2 * a2**2 * (th1dd + th2dd)
        + m2 * a1 * a2 * (2 * th1dd + th2dd) * c2
        - m2 * a1 * a2 * (2 * th1d + th2d) * th2d * s2,
        m2 * a2**2 * (th1dd + th2dd) + m2 * a1 * a2 * th1dd * c2 - m2 * a1 * a2 * th1d * th2d * s2,
    ]
)  # (3.44)
DL_DQ_BOOK = sp.Matrix(
    [
        -(m1 + m2) * g * a1 * c1 - m2 * g * a2 * c12,
        -m2 * a1 * a2 * (th1d + th2d) * th1d * s2 - m2 * g * a2 * c12,
    ]
)  # (3.45)
EQ_BOOK = sp.Matrix(
    [
        ((m1 + m2) * a1**2 + m2 * a2**2 + 2 * m2 * a1 * a2 * c2) * th1dd
        + (m2 * a2**2 + m2 * a1 * a2 * c2) * th2dd
        - m2 * a1 * a2 * (2 * th1d + th2d) * th2d * s2
        + (m1 + m2) * g * a1 * c1
        + m2 * g * a2 * c12,
        (m2 * a2**2 + m2 * a1 * a2 * c2) * th1dd
        + m2 * a2**2 * th2dd
        + m2 * a1 * a2 * th1d**2 * s2
        + m2 * g * a2 * c12,
    ]
)  # (3.46)
M_BOOK = sp.Matrix(
    [
        [(m1 + m2) * a1**2 + m2 * a2**2 + 2 * m2 * a1 * a2 * c2, m2 * a2**2 + m2 * a1 * a2 * c2],
        [m2 * a2**2 + m2 * a1 * a2 * c2, m2 * a2**2],
    ]
)  # (3.47), (3.49); repeated as (3.159)
V_BOOK = sp.Matrix(
    [-m2 * a1 * a2 * (2 * th1d + th2d) * th2d * s2, m2 * a1 * a2 * th1d**2 * s2]
)  # (3.48); repeated as (3.160)
G_BOOK = sp.Matrix(
    [(m1 + m2) * g * a1 * c1 + m2 * g * a2 * c12, m2 * g * a2 * c12]
)  # (3.48); repeated as (3.161)


def robot(**extra):
    """The named arm with the stated numbers (``extra``: friction etc. for ex. 3.3-1)."""
    p = {str(k).replace("_", ""): v for k, v in PARAMETERS.items()}
    return get("two_link", **p, **extra)


def derivation(rb=None, replacements=None, parameters=None) -> dict:
    """The arm's symbolic description and the engine's derivation (see the module docstring)."""
    rb = robot() if rb is None else rb
    links = {1: {"a": a1, "mass": m1}, 2: {"a": a2, "mass": m2}}
    for i, fields in (replacements or {}).items():
        links[i] = {**links[i], **fields}
    arm = book_arm(rb, links, g, parameters or PARAMETERS)
    return dict(robot=rb, arm=arm, dyn=derive(arm))


def values() -> dict:
    """Symbol → number at the stated configuration."""
    return state_values(PARAMETERS, (q, qd, qdd), STATE)


KIN = "Kinematics of link 2 (ex. A.2-2)"
MAT = "c. Manipulator dynamics (3.47)–(3.50)"

FORMS = (
    Printed("xy2", "(3.32)–(3.33) x2, y2", XY2_BOOK, section=KIN),
    Printed("xy2_dot", "(3.34)–(3.35) ẋ2, ẏ2", XY2_DOT_BOOK, section=KIN),
    Printed("v2_squared", "(3.36) v2²", V2_SQUARED_BOOK, section=KIN),
    Printed("k1", "(3.30) K1", K1_BOOK, section=ENERGY),
    Printed("p1", "(3.31) P1", P1_BOOK, section=ENERGY),
    Printed("k2", "(3.37) K2", K2_BOOK, section=ENERGY),
    Printed("p2", "(3.38) P2", P2_BOOK, section=ENERGY),
    Printed("l", "(3.39)–(3.42) L = K1 + K2 − P1 − P2", L_BOOK, section=LAGRANGE),
    Printed("dl_dqd", "(3.43) ∂L/∂q̇", DL_DQD_BOOK, section=LAGRANGE),
    Printed("ddt", "(3.44) d/dt ∂L/∂q̇", DDT_BOOK, section=LAGRANGE),
    Printed("dl_dq", "(3.45) ∂L/∂q", DL_DQ_BOOK, section=LAGRANGE),
    Printed("eq", "(3.46) equations of motion (= τ)", EQ_BOOK, section=LAGRANGE),
    Printed("m", "(3.47), (3.49) M(q)", M_BOOK, section=MAT),
    *coriolis_gravity_specs("(3.48)", V_BOOK, G_BOOK, MAT),
)


def derive_forms() -> dict:
    """Every form's derivation and checks (see the module docstring), and M, V, G for the
    further claim."""
    d = derivation()
    rb, arm = d["robot"], d["arm"]
    x, xd, xdd = numeric_state(STATE)
    j = joint_space(d["dyn"], qd)
    eng = lagrange_terms(j.K, j.P, q, qd, qdd)
    p1, p2 = frame_positions(arm, rb)
    v1, v2 = (time_derivative(p, q, qd) for p in (p1, p2))
    gvec = sp.Matrix(arm.gravity)
    K1 = sp.expand(m1 * (v1.T * v1)[0, 0] / 2)
    K2 = sp.expand(m2 * (v2.T * v2)[0, 0] / 2)
    P1 = sp.expand(-m1 * (gvec.T * p1)[0, 0])
    P2 = sp.expand(-m2 * (gvec.T * p2)[0, 0])
    christoffel_lhs = (j.M * sp.Matrix(qdd) + j.V + j.G).applyfunc(sp.expand)
    tip_velocity = jacobian(rb, x)[:3] @ xd
    forms = {
        "xy2": Derived(
            sp.Matrix(p2[:2]),
            (Check("the arm moves in the plane z = 0", p2[2] == 0, f"z2 = {p2[2]}"),),
            numeric=fkine(rb, x)[:2, 3],
        ),
        "xy2_dot": Derived(sp.Matrix(v2[:2]), numeric=tip_velocity[:2]),
        "v2_squared": Derived(sp.expand((v2.T * v2)[0, 0]),
                              numeric=float(np.sum(tip_velocity**2))),
        "k1": Derived(K1),
        "p1": Derived(P1),
        "k2": Derived(K2),
        "p2": Derived(P2),
        "l": Derived(
            eng["L"],
            (Check("the engine's K = ½q̇ᵀMq̇ equals K1 + K2 of the point masses (two routes)",
                   same(j.K, K1 + K2), "sympy"),
             Check("the engine's P equals P1 + P2 of the point masses", same(j.P, P1 + P2),
                   "sympy")),
            numeric=kinetic_energy(rb, x, xd) - potential_energy(rb, x),
        ),
        "dl_dqd": Derived(eng["dL_dqd"]),
        "ddt": Derived(eng["ddt"]),
        "dl_dq": Derived(eng["dL_dq"]),
        "eq": Derived(
            eng["lhs"],
            (Check("Lagrange's equation from the engine's K and P equals M q̈ + V_m q̇ + G of "
                   "the engine (Christoffel route)", same(eng["lhs"], christoffel_lhs),
                   "two derivation routes, sympy"),),
            numeric=two_velocity(rb, x, xd, xd, xdd),
        ),
        "m": Derived(
            j.M,
            (Check("M is symmetric (stated after (3.50))", is_symmetric(j.M), "sympy"),),
            numeric=inertia(rb, x),
        ),
        **coriolis_gravity_derived(j, q, qd, rb, x, xd, NAMES),
    }  # fmt: skip
    return {"forms": forms, "M": j.M, "V": j.V, "G": j.G}


def _structure(m):
    M, V, G = m.M, m.V, m.G
    Mq = M.free_symbols & set(q)
    quadratic = all(
        sp.Poly(e, *qd).is_homogeneous and sp.Poly(e, *qd).total_degree() == 2 for e in V
    )
    times_sin = all(th2 not in sp.cancel(e / s2).free_symbols for e in V)
    holds = Mq == {th2} and quadratic and times_sin and not (G.free_symbols & set(qd))
    return holds, f"M's joint symbols {sorted(map(str, Mq))}; V = {plain(tidy(V), NAMES)}"


EXAMPLE = closed_form_example(
    "3.2-2",
    TITLE,
    FORMS,
    derive_forms,
    values,
    names=NAMES,
    intro=[
        "Book: point masses m1, m2 at the link ends, q = [θ1, θ2]; kinematics of link 2 "
        "(3.32)–(3.36), energies (3.30)–(3.38), Lagrange's equation (3.39)–(3.46), matrices "
        "(3.47)–(3.49). Derived: the arm description "
        "`armcontrol.model.arms.two_link.two_link_planar` (standard DH, point masses at the "
        "link-frame origins, gravity −y) with the book's symbols, through "
        "`armcontrol.model.symbolic.lagrange_euler`; link positions from the engine's "
        "symbolic frames; per-link energies from those positions; the Lagrange terms from "
        "the engine's K and P.",
    ],
    configuration="the book gives no numbers; this implementation's choice m1 = 1.5 kg, "
    "m2 = 0.8 kg, a1 = 1.1 m, a2 = 0.7 m, g = 9.8 m/s²; θ = (0.4, 0.9) rad, "
    "θ̇ = (0.6, −0.5) rad/s, θ̈ = (0.2, −0.3) rad/s².",
    claims=(
        Claim(
            "structure",
            "M depends on θ2 only; V is quadratic in θ̇ and a multiple of sin θ2; G is free of θ̇",
            "book",
            _structure,
        ),
    ),
    notes=(NOTE_NO_NUMBERS, NOTE_REPORT),
)
