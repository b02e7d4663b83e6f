"""Example 3.2-3: dynamics of the three-link cylindrical (RPP) arm, derived and set beside (3.52).

Book set-up (§3.2.2, printed as "习题 3.2-3", cited as ex. 3.2.3; Fig. 3.2.5): q = [θ, h, r]
(3.51), τ = [n, f_h, f_r] (3.53), J the base link's inertia; "prove that" M, V, G are (3.52).
No energies, no numbers.

Derived here: the arm description :func:`armcontrol.model.arms.cylindrical.cylindrical`
(standard DH, base link with inertia J about the vertical axis, the point mass m1 + m2 on the
radial slider, gravity −z) with J, m1, m2, g made the book's symbols, through the symbolic
engine: M, V_m (Christoffel), G, P, K = ½q̇ᵀMq̇ and the tool position.

Findings: V and G agree. M33 = m2 is the book's modelling convention of ex. 3.2-1 (m1 at radius r
without ½m1ṙ²; notes-ch2-3.md §2.B): (3.52) is self-consistent (its V follows from its M by
(3.89)) but the m1 + m2 that V and M11 put on the radial slider moves with ṙ, so M33 = m1 + m2
(as documented in :mod:`armcontrol.model.arms.cylindrical`).

Documented defaults (the book gives no numbers): m1 = 1.5 kg, m2 = 0.8 kg, J = 0.6 kg·m²,
g = 9.8 m/s²; q = (0.5 rad, 0.3 m, 1.2 m), q̇ = (0.7 rad/s, 0.2 m/s, −0.4 m/s),
q̈ = (0.3, −0.1, 0.9).
"""

from __future__ import annotations

import sympy as sp

from ...model import fkine, inertia, kinetic_energy
from ...model.arms import get
from ...model.symbolic import state_symbols
from ..declaration import Claim
from .arm import (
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
    plain,
    same,
    tidy,
    time_derivative,
    tool_position,
)

TITLE = "dynamics of the three-link cylindrical (RPP) arm, (3.51)–(3.53)"

m1, m2, Jb, g = sp.symbols("m_1 m_2 J g", positive=True)
q, qd, _, qdd = state_symbols(3)
th, h, r = q
thd, hd, rd = qd

PARAMETERS = {m1: 1.5, m2: 0.8, Jb: 0.6, g: 9.8}
STATE = dict(q=(0.5, 0.3, 1.2), qd=(0.7, 0.2, -0.4), qdd=(0.3, -0.1, 0.9))

NAMES = Names(
    latex={th: r"\theta", h: "h", r: "r", thd: r"\dot{\theta}", hd: r"\dot{h}", rd: r"\dot{r}",
           qdd[0]: r"\ddot{\theta}", qdd[1]: r"\ddot{h}", qdd[2]: r"\ddot{r}"},
    text={th: "θ", h: "h", r: "r", thd: "θ̇", hd: "ḣ", rd: "ṙ",
          qdd[0]: "θ̈", qdd[1]: "ḧ", qdd[2]: "r̈"},
)  # fmt: skip

# --- the book's forms, as printed (3.52) -------------------------------------------------------

M_BOOK = sp.diag(Jb + m1 * r**2 + m2 * r**2, m1 + m2, m2)
V_BOOK = sp.Matrix([2 * (m1 + m2) * r * rd * thd, 0, -(m1 + m2) * r * thd**2])
G_BOOK = sp.Matrix([0, (m1 + m2) * g, 0])


def robot():
    """The named arm with the stated numbers."""
    return get("cylindrical", m1=PARAMETERS[m1], m2=PARAMETERS[m2], J=PARAMETERS[Jb],
               g=PARAMETERS[g])  # fmt: skip


def derivation() -> dict:
    """The arm's symbolic description and the engine's derivation (see the module docstring)."""
    rb = robot()
    arm = book_arm(
        rb, {1: {"inertia": sp.diag(Jb / 2, Jb / 2, Jb)}, 3: {"mass": m1 + m2}}, g, PARAMETERS
    )
    return dict(robot=rb, arm=arm, dyn=derive(arm))


def values() -> dict:
    """Symbol → number at the stated configuration."""
    return state_values(PARAMETERS, (q, qd, qdd), STATE)


def joint_space_forms(d: dict):
    """M, V_m, V, G, K, P of the engine and the tool position p (shared with ex. 3.5-1)."""
    j = joint_space(d["dyn"], qd)
    j.p = tool_position(d["arm"], d["robot"])
    return j


M33_WHY = (
    "V3 = −(m1+m2)rθ̇² (the centripetal force of m1 + m2 at radius r) and M11's (m1+m2)r² put "
    "m1 + m2 on the radial slider, which then also moves with ṙ: K holds ½(m1+m2)ṙ² and "
    "M33 = m1 + m2. The printed M33 = m2 is the convention of ex. 3.2-1 ((3.18) omits ½m1ṙ²); "
    "(3.52) is self-consistent (its V follows from its M by (3.89)), but no rigid arm with "
    "non-negative masses has it"
)
SEC = "Manipulator dynamics (3.52)"

FORMS = (
    Printed("p_tool", "p(q) tool position (ex. A.2-1)", section="Kinematics (ex. A.2-1)"),
    Printed("m", "(3.52) M(q)", M_BOOK, misprint=M33_WHY, section=SEC),
    *coriolis_gravity_specs("(3.52)", V_BOOK, G_BOOK, SEC),
    Printed("k", "K = ½q̇ᵀM(q)q̇ (3.75)", section=SEC,
            note="Not printed in this example; the notes infer "
            "K = ½Jθ̇² + ½m1(r²θ̇² + ḣ²) + ½m2(ṙ² + r²θ̇² + ḣ²) for the printed (3.52)."),
)  # fmt: skip


def derive_forms() -> dict:
    """Every form's derivation and checks (see the module docstring), and V for the further
    claim."""
    d = derivation()
    rb, arm = d["robot"], d["arm"]
    x, xd, _ = numeric_state(STATE)
    j = joint_space_forms(d)
    v_mass = time_derivative(frame_positions(arm, rb)[2], q, qd)
    K_point = sp.expand(Jb * thd**2 / 2 + (m1 + m2) * (v_mass.T * v_mass)[0, 0] / 2)
    forms = {
        "p_tool": Derived(j.p, numeric=fkine(rb, x)[:3, 3]),
        "m": Derived(
            j.M,
            (Check("the printed (3.52) is self-consistent: its V is (3.89) of its M",
                   same(V_BOOK, coriolis_from_inertia(M_BOOK, q, qd)), "sympy"),
             Check("K = ½q̇ᵀMq̇ equals ½Jθ̇² + ½(m1 + m2)|ṗ|² of the point mass on the slider, "
                   "ṗ from the engine's symbolic kinematics", same(j.K, K_point), "sympy"),
             Check("M is symmetric", is_symmetric(j.M), "sympy")),
            numeric=inertia(rb, x),
        ),
        **coriolis_gravity_derived(j, q, qd, rb, x, xd, NAMES),
        "k": Derived(j.K, numeric=kinetic_energy(rb, x, xd)),
    }  # fmt: skip
    return {"forms": forms, "V": j.V}


def _v_depends_on_q(m):
    holds = all(r in sp.Poly(e, *qd).coeffs()[0].free_symbols for e in m.V if e != 0)
    return holds, f"V = {plain(tidy(m.V), NAMES)}"


EXAMPLE = closed_form_example(
    "3.2-3",
    TITLE,
    FORMS,
    derive_forms,
    values,
    names=NAMES,
    intro=[
        "Book: q = [θ, h, r], τ = [n, f_h, f_r], J the base link's inertia; (3.52) M, V, G "
        '(an exercise: "prove"). Derived: the arm description '
        "`armcontrol.model.arms.cylindrical.cylindrical` (standard DH, base inertia J about "
        "the vertical, point mass m1 + m2 on the radial slider, gravity −z) with the book's "
        "symbols, through `armcontrol.model.symbolic.lagrange_euler`.",
    ],
    configuration="the book gives no numbers; this implementation's choice m1 = 1.5 kg, "
    "m2 = 0.8 kg, J = 0.6 kg·m², g = 9.8 m/s²; q = (0.5 rad, 0.3 m, 1.2 m), "
    "q̇ = (0.7 rad/s, 0.2 m/s, −0.4 m/s).",
    claims=(
        Claim(
            "v_depends_on_q",
            "V has a quadratic term in q̇ multiplied by r, so v_b depends on q (§3.3.2, citing "
            "ex. 3.2.3)",
            "book",
            _v_depends_on_q,
        ),
    ),
    notes=(NOTE_NO_NUMBERS, NOTE_REPORT),
)
