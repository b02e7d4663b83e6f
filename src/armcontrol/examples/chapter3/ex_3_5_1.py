"""Example 3.5-1: Cartesian dynamics of the three-link cylindrical arm, beside (3.253)–(3.256).

Book set-up (§3.5): the arm of ex. 3.2-3, y = h(q) its tool position; Jacobian (3.253) (from
ex. A.3-1), its inverse (3.254), M (3.255) = (3.52), and M' = J⁻ᵀMJ⁻¹ (3.240) printed as (3.256)
with J' = J/r² + m1 + m2. N' is "computed similarly" (left as exercise 3.5-1). No numbers.

Derived here: the engine's derivation of ex. 3.2-3 (:mod:`.ex_3_2_3`); y = h(q) from the engine's
symbolic frames, J = ∂h/∂q, J⁻¹, M' = J⁻ᵀMJ⁻¹ (3.240), and the terms the book leaves to the
reader: G' = J⁻ᵀG (3.250), V'_m (3.245), N' (3.241). The book symbol J (base inertia) and the
Jacobian J are kept apart: the Jacobian is 𝒥 in the report's text.

Findings: (3.253) and (3.254) agree. (3.255) repeats (3.52) with M33 = m2 (see ex. 3.2-3).
(3.256) is a misprint even for the book's own M (notes T3.16): it is M' written in the
cylindrical unit vectors (e_θ, e_z, e_r), i.e. Qᵀ(J⁻ᵀMJ⁻¹)Q with Q = [e_θ e_z e_r]; in the
Cartesian y = (x, y, z) of (3.232) the rotation by θ stays: M'11 = J' sin²θ + μ cos²θ,
M'12 = (μ − J') sin θ cos θ, M'22 = J' cos²θ + μ sin²θ, M'33 = m1 + m2 (μ = M33). The printed
J' is right: it is the apparent mass along e_θ.

Documented defaults: the numbers of ex. 3.2-3.
"""

from __future__ import annotations

import numpy as np
import sympy as sp

from ...model import inertia, jacobian
from ...model.cartesian import task_space_dynamics
from . import ex_3_2_3 as cyl
from .arm import numeric_state
from .declare import NOTE_REPORT, Derived, Printed, closed_form_example
from .forms import (
    Check,
    evaluate_numeric,
    is_skew,
    is_symmetric,
    same,
    tidy,
    time_derivative,
    trig_normal,
)

TITLE = "Cartesian dynamics of the three-link cylindrical arm, (3.253)–(3.256)"

m1, m2, Jb, g = cyl.m1, cyl.m2, cyl.Jb, cyl.g
q, qd = cyl.q, cyl.qd
th, h, r = q
NAMES = cyl.NAMES
STATE = cyl.STATE

# --- the book's forms, as printed --------------------------------------------------------------

JACOBIAN_BOOK = sp.Matrix(
    [[-r * sp.sin(th), 0, sp.cos(th)], [r * sp.cos(th), 0, sp.sin(th)], [0, 1, 0]]
)  # (3.253)
JACOBIAN_INV_BOOK = sp.Matrix(
    [[-sp.sin(th) / r, sp.cos(th) / r, 0], [0, 0, 1], [sp.cos(th), sp.sin(th), 0]]
)  # (3.254)
M_BOOK = cyl.M_BOOK  # (3.255) = (3.52)
MPRIME_BOOK = sp.diag((Jb + m1 * r**2 + m2 * r**2) / r**2, m1 + m2, m2)  # (3.256)
JPRIME_BOOK = Jb / r**2 + m1 + m2  # printed beside (3.256)

#: Unit vectors of the cylindrical coordinates at θ: e_θ (tangential), e_z, e_r (radial).
E_THETA = sp.Matrix([-sp.sin(th), sp.cos(th), 0])
E_Z = sp.Matrix([0, 0, 1])
E_R = sp.Matrix([sp.cos(th), sp.sin(th), 0])


def _simplify(m):
    return sp.Matrix(m).applyfunc(lambda e: sp.factor_terms(trig_normal(e)))


SEC_KIN = "Jacobian (3.253)–(3.254) (ex. A.3-1)"
SEC = "Cartesian inertia (3.240), (3.255)–(3.256)"
SEC_N = "N' (left to the reader, exercise 3.5-1)"

FORMS = (
    Printed("jacobian", "(3.253) Jacobian 𝒥 = ∂y/∂q", JACOBIAN_BOOK, section=SEC_KIN),
    Printed("jacobian_inv", "(3.254) 𝒥⁻¹", JACOBIAN_INV_BOOK, section=SEC_KIN),
    Printed("m", "(3.255) M (= (3.52))", M_BOOK, misprint="repeats (3.52): " + cyl.M33_WHY,
            section=SEC),
    Printed("m_prime", "(3.256) M' = 𝒥⁻ᵀM𝒥⁻¹", MPRIME_BOOK, section=SEC,
            misprint="(3.256) is not 𝒥⁻ᵀM𝒥⁻¹ even for the book's own 𝒥⁻¹ (3.254) and M (3.255): "
            "since 𝒥 = [r e_θ, e_z, e_r], 𝒥⁻ᵀM𝒥⁻¹ = Q diag(M11/r², M22, M33) Qᵀ with "
            "Q = [e_θ e_z e_r]; (3.256) is the middle factor (M' in the cylindrical unit "
            "vectors) and drops the rotation by θ. The corrected form also has M33 = m1 + m2 "
            "(ex. 3.2-3)"),
    Printed("m_prime_book_model", "M' from the book's M (3.255) by (3.240)", section=SEC,
            note="The corrected (3.256) for the book's own model (M33 = m2)."),
    Printed("j_prime", "J' = J/r² + m1 + m2 (printed beside (3.256)) = e_θᵀ M' e_θ",
            JPRIME_BOOK, section=SEC, note="The apparent mass along the tangential direction e_θ."),
    Printed("g_prime", "G' = 𝒥⁻ᵀG (3.250)", section=SEC_N),
    Printed("vm_prime", "V'_m = 𝒥⁻ᵀV_m𝒥⁻¹ − 𝒥⁻ᵀM𝒥⁻¹𝒥̇𝒥⁻¹ (3.245)", section=SEC_N),
    Printed("n_prime", "N' = 𝒥⁻ᵀ[N − M𝒥⁻¹𝒥̇q̇] (3.241), N = V + G", section=SEC_N),
)  # fmt: skip


def derive_forms() -> dict:
    """Every printed form's derivation and checks, and the terms the book leaves as an
    exercise (see the module docstring)."""
    d = cyl.derivation()
    rb = d["robot"]
    x, xd, _ = numeric_state(STATE)
    j = cyl.joint_space_forms(d)
    M, Vm, V, G = j.M, j.Vm, j.V, j.G
    Jac = tidy(j.p.jacobian(q))
    Jinv = _simplify(Jac.adjugate() / trig_normal(Jac.det()))
    Jdot = time_derivative(Jac, q, qd)
    Mp = _simplify(Jinv.T * M * Jinv)
    Mp_book = _simplify(JACOBIAN_INV_BOOK.T * M_BOOK * JACOBIAN_INV_BOOK)
    Q = sp.Matrix.hstack(E_THETA, E_Z, E_R)
    Gp = _simplify(Jinv.T * G)
    Vmp = _simplify(Jinv.T * Vm * Jinv - Jinv.T * M * Jinv * Jdot * Jinv)
    yd = Jac * sp.Matrix(qd)
    Vp = _simplify(Jinv.T * (V - M * Jinv * Jdot * sp.Matrix(qd)))  # (3.243)
    Np = _simplify(Jinv.T * (V + G - M * Jinv * Jdot * sp.Matrix(qd)))  # (3.241), N = V + G
    Sp = _simplify(time_derivative(Mp, q, qd) - 2 * Vmp)
    ts = task_space_dynamics(rb, x, xd, rows=(0, 1, 2))
    eig = np.linalg.eigvalsh(ts.inertia)
    Mp_num = evaluate_numeric(Mp, cyl.values())
    model_agrees = bool(np.allclose(Mp_num, ts.inertia, rtol=0, atol=1e-12) and np.all(eig > 0))
    forms = {
        "jacobian": Derived(Jac, numeric=jacobian(rb, x)[:3]),
        "jacobian_inv": Derived(Jinv, (Check("𝒥⁻¹𝒥 = I", same(Jinv * Jac, sp.eye(3)), "sympy"),),
                                numeric=np.linalg.inv(jacobian(rb, x)[:3])),
        "m": Derived(M, numeric=inertia(rb, x)),
        "m_prime": Derived(
            Mp,
            (Check("(3.240) applied to the book's own (3.254)–(3.255) does not give (3.256)",
                   not same(MPRIME_BOOK, Mp_book), "sympy"),
             Check("(3.256) = Qᵀ(𝒥⁻ᵀM𝒥⁻¹)Q with the book's M and Q = [e_θ e_z e_r]",
                   same(MPRIME_BOOK, Q.T * Mp_book * Q), "sympy"),
             Check("M' is symmetric", is_symmetric(Mp), "sympy"),
             Check("M' equals armcontrol.model.cartesian.task_space_dynamics(...).inertia, "
                   "and is positive definite, at the stated configuration", model_agrees,
                   f"eig = {np.round(eig, 5).tolist()}")),
        ),
        "m_prime_book_model": Derived(Mp_book, (Check("symmetric", is_symmetric(Mp_book),
                                                      "sympy"),)),
        "j_prime": Derived(sp.factor_terms(trig_normal((E_THETA.T * Mp * E_THETA)[0, 0]))),
        "g_prime": Derived(Gp, numeric=ts.gravity),
        "vm_prime": Derived(
            Vmp,
            (Check("V'_m ẏ = V' = 𝒥⁻ᵀ(V − M𝒥⁻¹𝒥̇q̇) (3.243)–(3.244)", same(Vmp * yd, Vp), "sympy"),
             Check("Ṁ' − 2V'_m is skew-symmetric (3.246)", is_skew(Sp), "sympy")),
            numeric=ts.coriolis,
        ),
        "n_prime": Derived(Np, (Check("N' = V'_m ẏ + G'", same(Np, Vmp * yd + Gp), "sympy"),),
                           numeric=ts.nonlinear),
    }  # fmt: skip
    return {"forms": forms}


EXAMPLE = closed_form_example(
    "3.5-1",
    TITLE,
    FORMS,
    derive_forms,
    cyl.values,
    names=NAMES,
    intro=[
        "Book: the arm of ex. 3.2-3 in Cartesian coordinates y = (x, y, z) of its tool "
        "point; Jacobian (3.253), inverse (3.254), M (3.255), M' (3.256) with "
        "J' = J/r² + m1 + m2; N' left to the reader. Derived: y = h(q) from the engine's "
        "symbolic frames of `armcontrol.model.arms.cylindrical.cylindrical`, 𝒥 = ∂h/∂q, "
        "M' = 𝒥⁻ᵀM𝒥⁻¹ (3.240) with the engine's M, and G', V'_m, N' (3.241)–(3.250); "
        "numbers beside `armcontrol.model.cartesian.task_space_dynamics`.",
        "Symbols: J is the base inertia (the book's overloaded J); 𝒥 is the Jacobian.",
    ],
    configuration="that of ex. 3.2-3: m1 = 1.5 kg, m2 = 0.8 kg, J = 0.6 kg·m², "
    "g = 9.8 m/s²; q = (0.5 rad, 0.3 m, 1.2 m), q̇ = (0.7 rad/s, 0.2 m/s, −0.4 m/s).",
    notes=(
        "the book prints no numbers; the numbers table is at this implementation's stated "
        "configuration, with armcontrol.model's numeric task-space dynamics beside",
        NOTE_REPORT,
    ),
)
