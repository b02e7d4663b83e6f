"""Example 3.6-1: a DC motor driving a load through a flexible shaft, beside (3.274)–(3.284).

Book set-up (§3.6): armature circuit (3.274), motor and load (3.275)–(3.276), state
x = [θ_L, θ_m, ω_L, ω_m, i] (3.277) and (A, B) (3.278); (a) rigid shaft: (3.279)–(3.281) and,
with J_m = J_L = 0.1 kg·m², L = 0.5 H, b_m = 0.2 N·m·s/rad, R = 5 Ω, H(s) = 20/((s+2.3)(s+8.7))
(3.282); (b) very flexible shaft, k = 2 N·m/rad, b = 0.2 N·m·s/rad: H_m, H_L (3.283)–(3.284),
the shaft mode −3.4 ± j5.6 (ζ = 0.52, ω = 6.55 rad/s), a pole at 0, and remarks on the step
responses (Figs. 3.6.2–3.6.3). K_T, K_b and the load damping b_L are not given.

Derived here: (A, B) by solving the printed equations (3.274)–(3.276) for the state derivatives
with sympy; the rigid model by setting ω_m = ω_L = ω, θ_m = θ_L = θ and adding the two mechanical
equations (with a load damping b_L ω_L in (3.276), which (3.279) uses); the transfer functions
C(sI − A)⁻¹B. K_T = 2 and K_b = 0.5 are inferred from (3.282) (K_T from its numerator, K_b from
its constant term to the printed precision) and b_L = 0. The numbers are checked against the
library's own model :class:`armcontrol.model.actuators.MotorWithFlexibleShaft` (numeric A and
scipy's ss2tf).

Findings (notes T3.20): (3.278), (3.279)'s matrices and (3.281)–(3.282) agree; the state of
(3.279) is [θ, ω, i], not "[i ω]ᵀ"; the motor-speed output (3.280) is [0 1 0]x, not [0 0 1]x (the
current); (3.283)–(3.284) do not follow from the stated numbers (their numerator s² + 3s + 44
should be ∝ J_L s² + bs + k = s² + 2s + 20, the denominators miss the two real poles,
and H_m is improper); the shaft mode, ζ, ω_n, the pole at 0 and the zero at −10 agree.
"""

from __future__ import annotations

from functools import cache

import numpy as np
import sympy as sp

from ...model.actuators import FLEXIBLE_STATES, MotorWithFlexibleShaft
from ..declaration import Claim
from .declare import NOTE_REPORT, Derived, Printed, closed_form_example
from .forms import Check, Names, same

TITLE = "DC motor with a flexible coupling shaft, (3.274)–(3.284)"

Jm, JL, bm, bL, b, k, L, R, KT, Kb = sp.symbols("J_m J_L b_m b_L b k L R K_T K_b", positive=True)
Jsum = sp.Symbol("J", positive=True)  # J = J_m + J_L of (3.279)
s = sp.Symbol("s")
thL, thm, wL, wm, i, u, th, w = sp.symbols(
    "theta_L theta_m omega_L omega_m i u theta omega", real=True
)
d_thL, d_thm, d_wL, d_wm, d_i, d_th, d_w = sp.symbols(
    "dtheta_L dtheta_m domega_L domega_m di dtheta domega", real=True
)
STATE = sp.Matrix([thL, thm, wL, wm, i])  # (3.277)
RIGID_STATE = sp.Matrix([th, w, i])

#: The stated numbers; K_T, K_b inferred (see :func:`infer_gains`), b_L = 0.
PRINTED_NUMBERS = {Jm: 0.1, JL: 0.1, L: 0.5, bm: 0.2, R: 5.0}
FLEXIBLE_SHAFT = {k: 2.0, b: 0.2}

NAMES = Names(
    latex={thL: r"\theta_L", thm: r"\theta_m", wL: r"\omega_L", wm: r"\omega_m", th: r"\theta",
           w: r"\omega"},
    text={thL: "θ_L", thm: "θ_m", wL: "ω_L", wm: "ω_m", th: "θ", w: "ω"},
)  # fmt: skip

# --- the book's forms, as printed --------------------------------------------------------------

EQ_3_274 = L * d_i + R * i + Kb * wm - u
EQ_3_275 = Jm * d_wm + bm * wm + b * (wm - wL) + k * (thm - thL) - KT * i
EQ_3_276 = JL * d_wL - b * (wm - wL) - k * (thm - thL)
A_BOOK = sp.Matrix(
    [
        [0, 0, 1, 0, 0],
        [0, 0, 0, 1, 0],
        [-k / JL, k / JL, -b / JL, b / JL, 0],
        [k / Jm, -k / Jm, b / Jm, -(b + bm) / Jm, KT / Jm],
        [0, 0, 0, -Kb / L, -R / L],
    ]
)  # (3.278)
B_BOOK = sp.Matrix([0, 0, 0, 0, 1 / L])  # (3.278)
A_RIGID_BOOK = sp.Matrix([[0, 1, 0], [0, -(bm + bL) / Jsum, KT / Jsum], [0, -Kb / L, -R / L]]).subs(
    Jsum, Jm + JL
)  # (3.279), J = J_m + J_L
B_RIGID_BOOK = sp.Matrix([0, 0, 1 / L])  # (3.279)
RIGID_STATE_BOOK = sp.Matrix([i, w])  # "x = [i ω]ᵀ" after (3.279)
C_RIGID_BOOK = sp.Matrix([[0, 0, 1]])  # (3.280)
H_BOOK = KT / ((L * s + R) * ((Jm + JL) * s + (bm + bL)) + KT * Kb)  # (3.281)
H_NUM_BOOK = 20 / ((s + sp.Rational(23, 10)) * (s + sp.Rational(87, 10)))  # (3.282)
RIGID_POLES_BOOK = (-2.3, -8.7)  # after (3.282)
_MODE = (s + sp.Rational(34, 10)) ** 2 + sp.Rational(56, 10) ** 2
H_M_BOOK = 20 * s * (s**2 + 3 * s + 44) / ((s + 10) * _MODE)  # (3.283)
H_L_BOOK = sp.Mul(
    40 * (s + 10),
    sp.Pow(sp.Mul(s + 10, _MODE, evaluate=False), -1, evaluate=False),
    evaluate=False,
)  # (3.284), printed with (s + 10) above and below
SHAFT_POLE_BOOK = complex(-3.4, 5.6)
ZETA_BOOK, OMEGA_BOOK = 0.52, 6.55
LAG_BOOK = 0.1  # "ω_L shows a delay of about 0.1 s"
#: I/u of the book's rigid model (3.279): (Js + b_m + b_L)/((Ls + R)(Js + b_m + b_L) + K_T K_b),
#: what the printed output matrix C = [0 0 1] of (3.280) picks (derived by hand from (3.279)).
CURRENT_TF = ((Jm + JL) * s + bm + bL) / ((L * s + R) * ((Jm + JL) * s + bm + bL) + KT * Kb)
#: The poles of the flexible model (b) as the misprint reason of (3.283) states them.
FLEXIBLE_POLES_STATED = (0.0, complex(-3.40, 5.58), complex(-3.40, -5.58), -3.05, -6.14)


def state_equations(load_damping: bool = False) -> tuple[sp.Matrix, sp.Matrix]:
    """(A, B) of ẋ = Ax + Bu from (3.274)–(3.276) (with b_L ω_L in (3.276) if asked)."""
    eq3 = EQ_3_276 + (bL * wL if load_damping else 0)
    sol = sp.solve([EQ_3_274, EQ_3_275, eq3], [d_i, d_wm, d_wL], dict=True)[0]
    f = sp.Matrix([wL, wm, sol[d_wL], sol[d_wm], sol[d_i]])
    return f.jacobian(STATE).applyfunc(sp.simplify), f.jacobian([u]).applyfunc(sp.simplify)


def rigid_equations() -> tuple[sp.Matrix, sp.Matrix]:
    """(A, B) of the rigid shaft: ω_m = ω_L = ω, θ_m = θ_L = θ, (3.275) + (3.276) (with b_L)."""
    rigid = {wm: w, wL: w, thm: th, thL: th, d_wm: d_w, d_wL: d_w}
    mech = (EQ_3_275 + EQ_3_276 + bL * wL).xreplace(rigid)  # the shaft torque cancels
    elec = EQ_3_274.xreplace(rigid)
    sol = sp.solve([mech, elec], [d_w, d_i], dict=True)[0]
    f = sp.Matrix([w, sol[d_w], sol[d_i]])
    return f.jacobian(RIGID_STATE).applyfunc(sp.simplify), f.jacobian([u]).applyfunc(sp.simplify)


def transfer(A, B, C) -> sp.Expr:
    """C(sI − A)⁻¹B, cancelled."""
    n = A.shape[0]
    x = (s * sp.eye(n) - A).LUsolve(B)
    return sp.factor(sp.cancel((C * x)[0]))


def laplace_transfer() -> dict[str, sp.Expr]:
    """ω_m/u and ω_L/u straight from (3.274)–(3.276) in the Laplace domain (θ = ω/s).

    A second route to the transfer functions, not through (A, B).
    """
    Wm, WL, I, U = sp.symbols("W_m W_L I U")
    lap = {d_i: s * I, i: I, d_wm: s * Wm, wm: Wm, d_wL: s * WL, wL: WL, thm: Wm / s,
           thL: WL / s, u: U}  # fmt: skip
    eqs = [e.xreplace(lap) for e in (EQ_3_274, EQ_3_275, EQ_3_276)]
    sol = sp.solve(eqs, [Wm, WL, I], dict=True)[0]
    return {"omega_m": sp.cancel(sol[Wm] / U), "omega_L": sp.cancel(sol[WL] / U)}


def infer_gains(H) -> dict:
    """K_T, K_b from (3.282): numerator 20 = K_T/(L J); constant term = 2.3·8.7 (printed).

    K_b is taken to the printed precision (two decimals): the product of the rounded poles
    is 20.01, not 20.
    """
    num, den = sp.fraction(sp.cancel(H.subs({bL: 0, **PRINTED_NUMBERS})))
    den_p = sp.Poly(den, s)
    lead = den_p.LC()
    kt = sp.solve(sp.Eq(sp.Poly(num, s).LC() / lead, 20), KT)[0]
    product = -RIGID_POLES_BOOK[0] * -RIGID_POLES_BOOK[1]
    kb_raw = sp.solve(sp.Eq((den_p.TC() / lead).subs(KT, kt), product), Kb)[0]
    return {KT: float(kt), Kb: round(float(kb_raw), 2), "Kb_raw": float(kb_raw)}


def _step_times(A, B, C, levels=(0.1, 0.5, 0.9), t_end=3.0, n=6001):
    from scipy import signal

    t = np.linspace(0.0, t_end, n)
    _, y = signal.step((A, B, C, np.zeros((1, 1))), T=t)
    y = y / y[-1]
    return {lv: float(t[np.argmax(y >= lv)]) for lv in levels}


def values() -> dict:
    """The numbers of the example (K_T, K_b inferred, b_L = 0, shaft of case b)."""
    gains = infer_gains(_rigid_transfer())
    return {**PRINTED_NUMBERS, bL: 0.0, KT: gains[KT], Kb: gains[Kb], **FLEXIBLE_SHAFT}


@cache
def _rigid_transfer() -> sp.Expr:
    Ar, Br = rigid_equations()
    return transfer(Ar, Br, sp.Matrix([[0, 1, 0]]))


SEC = "State equations (3.274)–(3.278)"
SEC_A = "a. Rigid coupling shaft (3.279)–(3.282)"
SEC_B = "b. Very flexible shaft (3.283)–(3.284), k = 2, b = 0.2"

FORMS = (
    Printed("a", "(3.278) A", A_BOOK, section=SEC),
    Printed("b", "(3.278) B", B_BOOK, section=SEC),
    Printed("a_rigid", "(3.279) A (rigid shaft, J = J_m + J_L)", A_RIGID_BOOK, section=SEC_A,
            note="Derived from (3.275) + (3.276) with ω_m = ω_L = ω (the shaft torque cancels) "
            "and a load damping b_L ω_L, which (3.279) uses but (3.276) lacks."),
    Printed("b_rigid", "(3.279) B (rigid shaft)", B_RIGID_BOOK, section=SEC_A),
    Printed("rigid_state", "(3.279) state x", RIGID_STATE_BOOK, section=SEC_A, table=False,
            misprint="(3.279)'s A is 3×3 and its first row makes ẋ1 = x2: x1 is the angle θ, "
            'x2 = ω and x3 = i (the last row is the armature circuit (3.274)); "x = [i ω]ᵀ" '
            "has the wrong size and order"),
    Printed("c_rigid", "(3.280) output y = Cx (motor speed)", C_RIGID_BOOK, section=SEC_A,
            misprint="the motor speed is x2 = ω of x = [θ, ω, i], so C = [0 1 0]; the printed "
            f"[0 0 1] picks the current i and gives {sp.sstr(sp.factor(CURRENT_TF))} instead "
            "of (3.281)"),
    Printed("h", "(3.281) H(s) = ω/u", H_BOOK, section=SEC_A, table=False),
    Printed("h_num", "(3.282) H(s) at the stated numbers", H_NUM_BOOK, section=SEC_A,
            table=False),
    Printed("rigid_poles", "(3.282) rigid poles",
            sp.Matrix([sp.Float(p, 3) for p in sorted(RIGID_POLES_BOOK)]), section=SEC_A),
    Printed("h_m", "(3.283) H_m(s) = ω_m/u", H_M_BOOK, section=SEC_B, table=False,
            misprint="from (3.275)–(3.276), ω_m/u = s K_T(J_L s² + bs + k)/(s·det), whose "
            "numerator is ∝ s² + 2s + 20 at J_L = 0.1, b = 0.2, k = 2 (not s² + 3s + 44); the "
            "denominator has the poles 0, −3.40 ± j5.58, −3.05, −6.14 — the printed one lacks "
            "the real poles and has −10 (the zero of bs + k), and the printed H_m is not "
            "strictly proper. Derived form after cancelling the pole-zero pair at s = 0"),
    Printed("h_l", "(3.284) H_L(s) = ω_L/u", H_L_BOOK, section=SEC_B, table=False,
            misprint="ω_L/u = s K_T(bs + k)/(s·det): the zero at −10 (bs + k) is right but the "
            "gain is 80, not 40, for DC gain 1, and the denominator is the quartic of (3.283), "
            "not (s + 10)((s + 3.4)² + 5.6²) (which also cancels the zero it prints)"),
    Printed("shaft_pole", "shaft mode pole (re, im)",
            sp.Matrix([sp.Float(SHAFT_POLE_BOOK.real, 3), sp.Float(SHAFT_POLE_BOOK.imag, 3)]),
            section=SEC_B),
    Printed("shaft_zeta_omega", "shaft mode ζ, ω_n",
            sp.Matrix([sp.Float(ZETA_BOOK, 3), sp.Float(OMEGA_BOOK, 3)]), section=SEC_B),
    Printed("real_poles", "real poles", section=SEC_B,
            note="Not printed (the book's denominators lack them); the pole at 0 is stated."),
)  # fmt: skip


def _model():
    """The library's motor model with the shaft of case (b)."""
    return MotorWithFlexibleShaft.book_example(shaft_stiffness=FLEXIBLE_SHAFT[k],
                                               shaft_damping=FLEXIBLE_SHAFT[b])  # fmt: skip


def _ss2tf_check(H_sym, A_model, B_model, output: str) -> Check:
    """H_sym against scipy.signal.ss2tf of the model's ``output`` at 3 complex points."""
    from scipy import signal

    num, den = signal.ss2tf(A_model, B_model, np.eye(5)[[FLEXIBLE_STATES.index(output)]],
                            np.zeros((1, 1)))  # fmt: skip
    points = (0.7, 2.0 + 1.5j, -1.2 + 4.0j)
    ours = [complex(H_sym.subs(s, z)) for z in points]
    theirs = [np.polyval(num[0], z) / np.polyval(den, z) for z in points]
    agrees = bool(np.allclose(ours, theirs, rtol=1e-9, atol=0))
    return Check("equals scipy.signal.ss2tf of MotorWithFlexibleShaft.state_space()", agrees,
                 "at 3 complex points")  # fmt: skip


def _eigen_check(text: str, poles, A_model) -> Check:
    gaps = [np.min(np.abs(np.linalg.eigvals(A_model) - p)) for p in np.atleast_1d(poles)]
    return Check(text, bool(max(gaps) < 1e-9), "numpy")


def derive_forms() -> dict:
    """Every form's derivation and checks (see the module docstring), and the poles and step
    response times the further claims read."""
    A, B = state_equations()
    Ar, Br = rigid_equations()
    Cr = sp.Matrix([[0, 1, 0]])  # ω of [θ, ω, i]
    H = _rigid_transfer()
    H_printed_C = transfer(Ar, Br, C_RIGID_BOOK)
    gains = infer_gains(H)
    numbers = {**PRINTED_NUMBERS, bL: 0.0, KT: gains[KT], Kb: gains[Kb]}
    exact = {key: sp.nsimplify(v) for key, v in numbers.items()}
    flex = {**exact, **{key: sp.nsimplify(v) for key, v in FLEXIBLE_SHAFT.items()}}
    H_num = sp.factor(sp.cancel(H.subs(exact)))
    rigid_poles = sorted(float(sp.re(p)) for p in sp.Poly(sp.fraction(H_num)[1], s).nroots())
    A_num = A.subs(flex)
    Hm = transfer(A_num, B.subs(flex), sp.Matrix([[0, 0, 0, 1, 0]]))
    HL = transfer(A_num, B.subs(flex), sp.Matrix([[0, 0, 1, 0, 0]]))
    lap = laplace_transfer()
    eig = np.array([complex(e) for e in sp.Poly(A_num.charpoly(s).as_expr(), s).nroots()])
    mode = eig[np.argmax(eig.imag)]
    wn, zeta = abs(mode), -mode.real / abs(mode)
    real_poles = np.sort(eig[np.abs(eig.imag) < 1e-9].real)
    model = _model()
    A_model, B_model = model.state_space()
    Ar_model, Br_model, Cr_model = model.rigid_state_space()
    hm_num, hm_den = sp.fraction(sp.cancel(Hm))
    hl_num = sp.fraction(sp.cancel(HL))[0]
    k_factor = sp.rem(sp.Poly(sp.fraction(sp.cancel(lap["omega_m"]))[0], s),
                      sp.Poly(JL * s**2 + b * s + k, s))  # fmt: skip
    stated = np.array(FLEXIBLE_POLES_STATED)
    poles_as_stated = len(eig) == len(stated) and all(
        np.min(np.abs(np.round(eig.real, 2) + 1j * np.round(eig.imag, 2) - p)) < 1e-9
        for p in stated
    )
    poles_text = ", ".join(f"{p:.4g}" for p in rigid_poles)
    flexible_agrees = bool(np.allclose(np.array(A_num, dtype=float), A_model))
    rigid_agrees = bool(np.allclose(np.array(Ar.subs(exact), dtype=float), Ar_model))
    forms = {
        "a": Derived(A, (Check("A at the numbers of (b) equals MotorWithFlexibleShaft."
                               "state_space()", flexible_agrees, "numpy"),)),
        "b": Derived(B),
        "a_rigid": Derived(Ar, (Check("at the numbers equals MotorWithFlexibleShaft."
                                      "rigid_state_space()", rigid_agrees, "numpy"),)),
        "b_rigid": Derived(Br),
        "rigid_state": Derived(
            RIGID_STATE,
            (Check("the derived A has first row [0 1 0] and its last row is (3.274) solved for "
                   "di/dt", list(Ar.row(0)) == [0, 1, 0]
                   and same(Ar.row(2) * RIGID_STATE, sp.Matrix([(-R * i - Kb * w) / L])),
                   "sympy"),),
        ),
        "c_rigid": Derived(
            Cr,
            (Check("C(sI − A)⁻¹B with C = [0 1 0] is (3.281)", same(H, H_BOOK), "sympy"),
             Check("the printed C gives a different transfer function (the current's, as "
                   "stated)", not same(H_printed_C, H_BOOK) and same(H_printed_C, CURRENT_TF),
                   "sympy")),
        ),
        "h": Derived(H),
        "h_num": Derived(
            H_num,
            agreement=(
                all(abs(p - round(p, 1)) < 0.05 and round(p, 1) in RIGID_POLES_BOOK
                    for p in rigid_poles)
                and len(rigid_poles) == 2
                and same(sp.fraction(H_num)[0] / sp.Poly(sp.fraction(H_num)[1], s).LC(), 20),
                f"derived poles {poles_text} round to the printed −2.3, −8.7; numerator 20",
            ),
            note=f"K_T = {gains[KT]:g} (numerator 20 = K_T/(LJ)) and K_b = {gains[Kb]:g} "
            f"(constant term 2.3·8.7 = (R b_m + K_T K_b)/(LJ) gives {gains['Kb_raw']:.4f}) are "
            "inferred: the book gives neither; b_L = 0.",
        ),
        "rigid_poles": Derived(
            sp.Matrix(rigid_poles),
            (Check("their sum −11 follows from L, R, J_m, J_L, b_m alone (not from the "
                   "inferred K_T, K_b): −(L b_m + R J)/(L J)",
                   abs(sum(rigid_poles) - sum(RIGID_POLES_BOOK)) < 1e-9,
                   f"sum {sum(rigid_poles):.6f}"),),
            agreement=(bool(np.allclose(rigid_poles, sorted(RIGID_POLES_BOOK), atol=0.05)),
                       f"derived {poles_text}"),
        ),
        "h_m": Derived(
            Hm,
            (Check("equals ω_m/u solved from (3.274)–(3.276) in the Laplace domain",
                   same(Hm, lap["omega_m"].subs(flex)), "two derivation routes, sympy"),
             Check("the ω_m numerator contains the factor J_L s² + bs + k (symbolically)",
                   k_factor.is_zero, "polynomial remainder 0"),
             _ss2tf_check(Hm, A_model, B_model, "omega_m"),
             Check("strictly proper, DC gain 1",
                   sp.degree(hm_num, s) < sp.degree(hm_den, s) and Hm.subs(s, 0) == 1,
                   f"H_m(0) = {Hm.subs(s, 0)}"),
             Check("the poles of (A, B) are the stated 0, −3.40 ± j5.58, −3.05, −6.14 (to two "
                   "decimals)", poles_as_stated,
                   f"eigenvalues {np.round(np.sort_complex(eig), 4).tolist()}")),
        ),
        "h_l": Derived(
            HL,
            (_ss2tf_check(HL, A_model, B_model, "omega_L"),
             Check("equals ω_L/u solved from (3.274)–(3.276) in the Laplace domain",
                   same(HL, lap["omega_L"].subs(flex)), "two derivation routes, sympy"),
             Check("DC gain 1", HL.subs(s, 0) == 1, f"H_L(0) = {HL.subs(s, 0)}"),
             Check("zero at s = −10",
                   sp.Poly(hl_num, s).eval(-10) == 0 and sp.degree(hl_num, s) == 1,
                   f"numerator {sp.factor(hl_num)}")),
        ),
        "shaft_pole": Derived(
            sp.Matrix([mode.real, mode.imag]),
            (_eigen_check("eigenvalue of MotorWithFlexibleShaft.state_space()", mode, A_model),),
            agreement=(round(mode.real, 1) == SHAFT_POLE_BOOK.real
                       and round(mode.imag, 1) == SHAFT_POLE_BOOK.imag,
                       f"derived {mode.real:.4f} ± j{mode.imag:.4f}"),
        ),
        "shaft_zeta_omega": Derived(
            sp.Matrix([zeta, wn]),
            agreement=(round(zeta, 2) == ZETA_BOOK and abs(wn - OMEGA_BOOK) < 0.02,
                       f"derived ζ = {zeta:.4f}, ω_n = {wn:.4f}; the book's 6.55 is "
                       f"|−3.4 + j5.6| = {abs(SHAFT_POLE_BOOK):.4f} of the rounded pole"),
        ),
        "real_poles": Derived(
            sp.Matrix(sorted(real_poles.tolist())),
            (_eigen_check("eigenvalues of MotorWithFlexibleShaft.state_space()", real_poles,
                          A_model),),
        ),
    }  # fmt: skip
    return {
        "forms": forms,
        "eig": eig,
        "speed_tf": (Hm, HL),
        "rigid_pole_values": rigid_poles,
        "motor_poles": real_poles[np.abs(real_poles) > 1e-9],  # without the integrator at 0
        "t_rigid": _step_times(Ar_model, Br_model, Cr_model),
        "t_m": _step_times(A_model, B_model, np.eye(5)[[3]]),
        "t_L": _step_times(A_model, B_model, np.eye(5)[[2]]),
    }


def _bibo(m):
    holds = bool(np.min(np.abs(m.eig)) < 1e-12) and all(
        sp.degree(sp.fraction(sp.cancel(e))[1], s) == 4 for e in m.speed_tf
    )
    return holds, (
        f"eigenvalues {np.round(np.sort_complex(m.eig), 4).tolist()}; speed transfer "
        "functions of degree 4 after cancelling s"
    )


def _faster_pole(m):
    rigid, flexible = max(m.rigid_pole_values), float(m.motor_poles.max())
    return flexible < rigid, f"slowest real pole: rigid {rigid:.4f} → flexible {flexible:.4f}"


def _rise(m):
    t_m, t_r = m.t_m[0.1], m.t_rigid[0.1]
    return t_m < t_r, f"10 % rise: flexible ω_m {t_m:.3f} s, rigid ω {t_r:.3f} s"


def _lag(m):
    lag = m.t_L[0.5] - m.t_m[0.5]
    return 0.5 * LAG_BOOK <= lag <= 1.5 * LAG_BOOK, (
        f"50 % crossing: ω_L {m.t_L[0.5]:.3f} s, ω_m {m.t_m[0.5]:.3f} s, lag {lag:.3f} s"
    )


def _whip(m):
    t_L, t_r = m.t_L[0.9], m.t_rigid[0.9]
    return t_L < t_r, f"90 % rise: ω_L {t_L:.3f} s, rigid ω {t_r:.3f} s"


EXAMPLE = closed_form_example(
    "3.6-1",
    TITLE,
    FORMS,
    derive_forms,
    values,
    names=NAMES,
    intro=[
        "Book: (3.274)–(3.276), state (3.277)–(3.278); (a) rigid shaft (3.279)–(3.282) with "
        "J_m = J_L = 0.1 kg·m², L = 0.5 H, b_m = 0.2 N·m·s/rad, R = 5 Ω; (b) flexible shaft "
        "k = 2 N·m/rad, b = 0.2 N·m·s/rad (3.283)–(3.284). Derived: (A, B) by solving the "
        "printed equations with sympy, the rigid reduction, C(sI − A)⁻¹B; numbers beside "
        "`armcontrol.model.actuators.MotorWithFlexibleShaft`.",
        "K_T, K_b and b_L are not given: K_T = 2 and K_b = 0.5 are inferred from (3.282), b_L = 0.",
    ],
    configuration="J_m = J_L = 0.1 kg·m², L = 0.5 H, b_m = 0.2 N·m·s/rad, R = 5 Ω (book); "
    "K_T = 2 N·m/A, K_b = 0.5 V·s/rad (inferred), b_L = 0; k = 2 N·m/rad, b = 0.2 N·m·s/rad "
    "(case b).",
    claims=(
        Claim(
            "bibo",
            "the system is marginally stable (a pole at s = 0) but BIBO stable from u "
            "to the speeds (the pole at 0 cancels)",
            "book",
            _bibo,
        ),
        Claim(
            "faster_pole",
            "shaft flexibility speeds up the slowest real motor pole",
            "book",
            _faster_pole,
        ),
        Claim(
            "motor_rises_faster",
            "ω_m initially rises faster than in the rigid case (only J_m is felt at first)",
            "book",
            _rise,
        ),
        Claim("load_lag", "ω_L lags ω_m by about 0.1 s", "book", _lag),
        Claim(
            "whip",
            'ω_L approaches its steady state faster than the rigid shaft ("whip" action)',
            "book",
            _whip,
        ),
    ),  # fmt: skip
    notes=(
        "K_T and K_b are inferred from (3.282); b_L = 0 (the load equation (3.276) has none)",
        "tidy transfer functions are shown after cancelling the pole-zero pair at s = 0",
        NOTE_REPORT,
    ),
)
