"""Chapter 3's worked examples (3.2-1 … 3.6-1): printed forms beside armcontrol's derivation.

Each example is a declaration (:mod:`armcontrol.examples.chapter3.declare`): one claim per
closed form, keyed, marking whether the printed form agrees with the symbolic engine's derivation
or is a misprint. The tests hold the expected verdicts, each with its source in
``notes-ch2-3.md`` (§2.B and the T-numbers of §5); they assert the example's numbers (read from
its measured quantities) against thresholds written here, each expected value from the book or
derived in the test; and they check the *derived* forms independently of the example's own
statements: against Pinocchio (an oracle built from the arm description), against finite
differences of armcontrol's kinematics, and against a numeric frequency response of the library's
motor model. They also check that the comparison can fail.
"""

from __future__ import annotations

import math
import re
from types import SimpleNamespace

import numpy as np
import pinocchio as pin
import pytest
import sympy as sp

from armcontrol.cli import main
from armcontrol.examples import EXAMPLES, get, run
from armcontrol.examples.chapter3 import (
    ex_3_2_1,
    ex_3_2_2,
    ex_3_2_3,
    ex_3_3_1,
    ex_3_5_1,
    ex_3_6_1,
)
from armcontrol.examples.chapter3.forms import (
    Check,
    Form,
    Names,
    compare,
    evaluate,
    evaluate_numeric,
    same,
    trig_normal,
)
from armcontrol.model import fkine, jacobian, two_velocity
from armcontrol.model.actuators import MotorWithFlexibleShaft

from oracles import to_pinocchio

pytestmark = pytest.mark.book

IDS = ("3.2-1", "3.2-2", "3.2-3", "3.3-1", "3.5-1", "3.6-1")
MODULES = {i: "armcontrol.examples.chapter3.ex_" + i.replace(".", "_").replace("-", "_")
           for i in IDS}  # fmt: skip

#: The forms (claim keys) each example must mark as misprints, and the source of that verdict.
EXPECTED_MISPRINTS = {
    # T3.1: (3.23) row 1's spurious term; §2.B and armcontrol.model.arms.polar: the printed K
    # (3.18) omits ½m1ṙ², inherited by (3.20)–(3.22), (3.25) and M22 of (3.26)
    "3.2-1": ["k", "l", "dl_dqd", "ddt", "dl_dq", "eq_r", "m"],
    "3.2-2": [],  # §2.B: "all verified by sympy"
    "3.2-3": ["m"],  # §2.B convention of ex. 3.2-1; armcontrol.model.arms.cylindrical
    "3.3-1": ["vm2", "s", "vv", "phi"],  # T3.9 (V_m2, S), T3.6 (V_v), T3.10 (φ order)
    "3.5-1": ["m", "m_prime"],  # T3.16 and M33 of ex. 3.2-3
    "3.6-1": ["rigid_state", "c_rigid", "h_m", "h_l"],  # T3.20
}

#: Printed forms that must agree (a sample per example; §2.B and the notes' ✓ marks).
EXPECTED_AGREEING = {
    "3.2-1": ["p", "eq_theta", "v", "g"],
    "3.2-2": ["xy2", "v2_squared", "eq", "m", "v", "g"],
    "3.2-3": ["v", "g"],
    "3.3-1": ["m", "upper", "vb", "vm1", "v_1", "v_2", "w"],
    "3.5-1": ["jacobian", "jacobian_inv"],
    "3.6-1": ["a", "a_rigid", "h", "h_num", "shaft_zeta_omega"],
}

#: The further claims (not closed forms) of each example.
FURTHER_CLAIMS = {
    "3.2-1": ["coriolis_centripetal_terms", "dependencies"],
    "3.2-2": ["structure"],
    "3.2-3": ["v_depends_on_q"],
    "3.3-1": ["lower_bound", "linear_in_phi", "eigenvalue_bounds"],
    "3.5-1": [],
    "3.6-1": ["bibo", "faster_pole", "motor_rises_faster", "load_lag", "whip"],
}


def _module(example):
    return get(example)


@pytest.fixture(scope="module")
def outcomes(tmp_path_factory):
    root = tmp_path_factory.mktemp("chapter3")
    return {i: run(i, out_dir=root / i, quick=True) for i in IDS}


def _measured(example) -> SimpleNamespace:
    """The example's measured quantities (its ``measure``; the derivation is cached, so this
    costs little after :func:`outcomes`)."""
    m = SimpleNamespace(quick=True, runs={}, labels={})
    vars(m).update(_module(example).EXAMPLE.measure(m))
    return m


def _metric(outcome, quantity) -> str:
    (value,) = [v for _, q, v in outcome.metrics if q == quantity]
    return value


def _numbers(text: str) -> list[float]:
    return [float(x) for x in re.findall(r"-?\d+(?:\.\d+)?(?:e[-+]\d+)?", text)]


def test_registered():
    for i in IDS:
        assert EXAMPLES[i] == MODULES[i]
        assert _module(i).EXAMPLE.id == i


@pytest.mark.slow
@pytest.mark.parametrize("example", IDS)
def test_verdicts(outcomes, example):
    """Every statement is reproduced; exactly the expected forms are misprints."""
    r = outcomes[example]
    specs = _module(example).FORMS
    assert r.example == example and r.results == {}
    assert [s.key for s in r.statements] == [f.key for f in specs] + FURTHER_CLAIMS[example]
    assert [s.text for s in r.statements if not s.reproduced] == []
    assert [f.key for f in specs if f.kind == "misprint"] == EXPECTED_MISPRINTS[example]
    agreeing = [f.key for f in specs if f.kind == "agrees"]
    assert set(EXPECTED_AGREEING[example]) <= set(agreeing)
    for key in EXPECTED_MISPRINTS[example]:
        s = r.statement(key)
        assert s.source == "derived" and "misprint —" in s.text and "; derived " in s.measured
    compared = _measured(example).compared
    for key in agreeing:
        s = r.statement(key)
        assert s.source == "book"
        if compared[key].form.agreement is None:  # else numbers to the printed digits
            assert s.measured.startswith("printed − derived = 0 (symbolically)")


@pytest.mark.slow
@pytest.mark.parametrize("example", IDS)
def test_numeric_forms_equal_armcontrol_model(outcomes, example):
    """Derived: a closed form evaluated at the stated configuration equals armcontrol.model's
    numeric value there to rounding (threshold 1e-12, a few hundred ulps of values ≤ 40); the
    numbers table has a row exactly for the forms numeric there."""
    m = _measured(example)
    for spec in _module(example).FORMS:
        c = m.compared[spec.key]
        for check in c.checks:
            if check.text.startswith("equals armcontrol.model's numeric value"):
                (gap,) = _numbers(check.measured)
                assert gap < 1e-12, (spec.key, check.measured)
        assert spec.table == (evaluate(c.form.derived, m.values) is not None), spec.key
    labels = [q for _, q, _ in outcomes[example].metrics]
    assert labels == [s.label for s in _module(example).FORMS if s.table]


@pytest.mark.slow
def test_321_322_323_numbers_at_the_stated_configuration(outcomes):
    """Derived here from the closed forms at the examples' stated numbers: 3.2-1 M = diag((m1 +
    m2) r², m1 + m2) = diag(2.3·1.44, 2.3) at r = 1.2 with the printed M22 = m2 = 0.8; 3.2-2
    M22 = m2 a2² = 0.8·0.49; 3.2-3 M11 = J + (m1 + m2) r² = 0.6 + 2.3·1.44, G2 = (m1 + m2) g."""
    book, derived, _ = _metric(outcomes["3.2-1"], "(3.26) M(q)").split(" | ")
    assert _numbers(derived)[:4] == pytest.approx([2.3 * 1.44, 0, 0, 2.3], abs=1e-4)
    assert _numbers(book)[:4] == pytest.approx([2.3 * 1.44, 0, 0, 0.8], abs=1e-4)
    M = np.array(_measured("3.2-2").compared["m"].form.numeric)
    assert M[1, 1] == pytest.approx(0.8 * 0.49, abs=1e-12)
    m = _measured("3.2-3")
    M, G = m.compared["m"].form.numeric, m.compared["g"].form.numeric
    assert M[0, 0] == pytest.approx(0.6 + 2.3 * 1.44, abs=1e-12)
    assert G == pytest.approx([0, 2.3 * 9.8, 0], abs=1e-12)


@pytest.mark.slow
def test_331_bounds_on_the_box(outcomes):
    """Parameter set "ex3.3-1" (m1 = m2 = a1 = a2 = 1, g = 9.8); derived here:
    max ‖M‖₁ = (m1+m2)a1² + 2m2a2² + 3m2a1a2 = 7 (3.163, book's form) at θ2 = 0, min = column 1
    at θ2 = ±π/2 = 4, (3.164) = (m1+m2)a1² + m2a2² − 2m2a1a2 = 1 < 4, v_b = m2a1a2 = 1 (3.165),
    g_b = (m1+m2)ga1 + 2m2ga2 = 39.2; M(θ2 = 0) = [[5, 2], [2, 1]] has the eigenvalues 3 ± 2√2,
    the extremes μ1, μ2 over the box (own numbers, the book computes none)."""
    m = _measured("3.3-1")
    assert m.norms.max() == pytest.approx(7.0, abs=1e-12)
    assert m.norms.min() == pytest.approx(4.0, abs=1e-12)
    assert m.at(ex_3_3_1.LOWER_BOOK) == pytest.approx(1.0, abs=1e-12)
    assert m.vratio == pytest.approx(1.0, abs=1e-9)
    assert m.gnorms.max() == pytest.approx(39.2, abs=1e-12)
    assert m.eigs[:, 0].min() == pytest.approx(3 - 2 * math.sqrt(2), abs=1e-9)
    assert m.eigs[:, 1].max() == pytest.approx(3 + 2 * math.sqrt(2), abs=1e-9)
    s = outcomes["3.3-1"].statement("eigenvalue_bounds")
    assert s.reproduced and "μ1 = 0.1716, μ2 = 5.8284" in s.measured


@pytest.mark.slow
def test_361_poles_and_step_responses(outcomes):
    """Book (3.282): rigid poles −2.3, −8.7 (printed to 0.1, threshold 0.05); the shaft mode
    −3.4 ± j5.6 (to 0.1), ζ = 0.52 (to 0.01), ω_n = 6.55 (|−3.4 + j5.6| = 6.553 of the rounded
    pole, threshold 0.03); "ω_L lags ω_m by about 0.1 s" (threshold: 0.05–0.15 s); ω_m rises
    faster and ω_L settles faster than the rigid shaft (Figs. 3.6.2–3.6.3). Derived here: the
    sum of the rigid poles −(L b_m + R J)/(L J) = −(0.1 + 1)/0.1 = −11."""
    m = _measured("3.6-1")
    poles = sorted(m.rigid_pole_values)
    assert poles == pytest.approx([-8.7, -2.3], abs=0.05)
    assert sum(poles) == pytest.approx(-(0.5 * 0.2 + 5.0 * 0.2) / (0.5 * 0.2), abs=1e-9)
    mode = m.eig[np.argmax(m.eig.imag)]
    assert (mode.real, mode.imag) == pytest.approx((-3.4, 5.6), abs=0.05)
    assert -mode.real / abs(mode) == pytest.approx(0.52, abs=0.01)
    assert abs(mode) == pytest.approx(6.55, abs=0.03)
    assert 0.05 <= m.t_L[0.5] - m.t_m[0.5] <= 0.15
    assert m.t_m[0.1] < m.t_rigid[0.1] and m.t_L[0.9] < m.t_rigid[0.9]
    # independent: numpy's eigenvalues of the library's model, the poles (3.283)'s reason states
    A, _ = MotorWithFlexibleShaft.book_example().state_space()
    eig = np.sort_complex(np.linalg.eigvals(A))
    np.testing.assert_allclose(
        np.round(eig, 2), np.sort_complex(np.array(ex_3_6_1.FLEXIBLE_POLES_STATED)), atol=1e-12
    )
    for key in ("bibo", "faster_pole", "motor_rises_faster", "load_lag", "whip"):
        assert outcomes["3.6-1"].statement(key).reproduced


@pytest.mark.slow
@pytest.mark.parametrize("example", IDS)
def test_report_has_both_forms_and_numbers(outcomes, example):
    r = outcomes[example]
    specs = _module(example).FORMS
    assert [f.name for f in r.files] == ["example.md"]
    text = r.files[0].read_text(encoding="utf-8")
    assert text.startswith(f"# Example {example}:")
    assert text.count("**misprint**") == len(EXPECTED_MISPRINTS[example])
    assert text.count("Book (as printed):") == sum(f.printed is not None for f in specs)
    assert "$$\n\\left[\\begin{matrix}" in text or "$$\n\\frac" in text
    assert "## Numbers at the stated configuration" in text
    for f in specs:
        assert f"### {f.label} — " in text


@pytest.mark.slow
def test_no_out_dir_writes_nothing():
    assert run("3.2-3").files == []


# --- the comparison itself can fail ---------------------------------------------------------------


def test_trig_normal_identities():
    a, b = sp.symbols("a b", real=True)
    assert trig_normal(sp.sin(a) ** 2 + sp.cos(a) ** 2 - 1) == 0
    assert trig_normal(sp.cos(a + b) - sp.cos(a) * sp.cos(b) + sp.sin(a) * sp.sin(b)) == 0
    assert trig_normal(sp.sin(a) ** 2 / a - (1 - sp.cos(a) ** 2) / a) == 0
    assert trig_normal(sp.sin(a) ** 2 - sp.cos(a) ** 2) != 0


def test_evaluate_numeric_refuses_an_unbound_symbol():
    a, b = sp.symbols("a b", real=True)
    assert float(evaluate_numeric(2 * a, {a: 1.5})) == 3.0
    assert evaluate(a + b, {a: 1.0}) is None
    with pytest.raises(ValueError, match="a \\+ b is not numeric at the given values: b unbound"):
        evaluate_numeric(a + b, {a: 1.0})


def test_comparison_detects_wrong_expectations():
    x = sp.Symbol("x")
    names = Names()
    assert compare(Form("agrees", x**2, x**2), {}, names).reproduced
    # printed differs but no misprint was declared: not reproduced
    assert not compare(Form("undeclared", x**2, x**2 + x), {}, names).reproduced
    # a misprint declared where the forms agree: not reproduced
    assert not compare(Form("false alarm", x**2, x**2, misprint="?"), {}, names).reproduced
    # a numeric check that fails makes even an agreeing form not reproduced
    assert not compare(Form("numeric", x**2, x**2, numeric=5.0), {x: 2.0}, names).reproduced
    assert compare(Form("numeric", x**2, x**2, numeric=4.0), {x: 2.0}, names).reproduced
    assert not compare(Form("size", x**2, x**2, numeric=[4.0, 4.0]), {x: 2.0}, names).reproduced
    # a derived-only form is reproduced exactly when its checks pass
    assert not compare(Form("derived", x, checks=(Check("fails", False),)), {}, names).reproduced
    assert not same(ex_3_2_2.M_BOOK, ex_3_2_2.M_BOOK + sp.Matrix([[0, 0], [0, 1e-9]]))


# --- independent checks of the derived forms ------------------------------------------------------


def _numeric(expr, values, args):
    bound = sp.Matrix(expr).xreplace({k: sp.Float(v) for k, v in values.items()})
    return sp.lambdify(args, bound, modules="numpy")


def _pinocchio_terms(robot, q, qd):
    model = to_pinocchio(robot)
    data = model.createData()
    M = pin.crba(model, data, q)
    M = np.triu(M) + np.triu(M, 1).T
    G = pin.computeGeneralizedGravity(model, data, q)
    V = pin.rnea(model, data, q, qd, np.zeros_like(q)) - G
    return M, V, G


CASES = {
    "3.2-1": (ex_3_2_1, lambda rng: np.array([rng.uniform(-3, 3), rng.uniform(0.3, 2.0)])),
    "3.2-2": (ex_3_2_2, lambda rng: rng.uniform(-3, 3, 2)),
    "3.2-3": (ex_3_2_3, lambda rng: np.array([rng.uniform(-3, 3), rng.uniform(-1, 1),
                                              rng.uniform(0.3, 2.0)])),
    "3.3-1": (ex_3_3_1, lambda rng: rng.uniform(-1.5, 1.5, 2)),
}  # fmt: skip


@pytest.mark.oracle
@pytest.mark.parametrize("example", list(CASES))
def test_derived_M_V_G_equal_pinocchio(example):
    """The derived closed forms (M, V_m q̇, G) equal Pinocchio's CRBA / RNEA of the same arm
    description at random states; the derived M is symmetric and Ṁ − 2V_m skew-symmetric."""
    module, sample = CASES[example]
    d = module.derivation()
    dyn, robot = d["dyn"], d["robot"]
    values = module.parameters() if example == "3.3-1" else module.PARAMETERS
    q, qd = dyn.q, dyn.qd
    M = _numeric(dyn.inertia, values, [list(q)])
    V = _numeric(sp.Matrix(dyn.coriolis) * qd, values, [list(q), list(qd)])
    G = _numeric(dyn.gravity, values, [list(q)])
    S = _numeric(dyn.inertia_dot() - 2 * sp.Matrix(dyn.coriolis), values, [list(q), list(qd)])
    rng = np.random.default_rng(31)
    for _ in range(5):
        x, xd = sample(rng), rng.uniform(-2, 2, robot.n)
        Mp, Vp, Gp = _pinocchio_terms(robot, x, xd)
        np.testing.assert_allclose(M(x), Mp, rtol=0, atol=1e-10)
        np.testing.assert_allclose(np.ravel(V(x, xd)), Vp, rtol=0, atol=1e-10)
        np.testing.assert_allclose(np.ravel(G(x)), Gp, rtol=0, atol=1e-10)
        Sx = S(x, xd)
        np.testing.assert_allclose(Sx, -Sx.T, rtol=0, atol=1e-12)


def _fd_velocity(robot, x, xd, h=1e-6):
    return (fkine(robot, x + h * xd)[:3, 3] - fkine(robot, x - h * xd)[:3, 3]) / (2 * h)


def test_321_corrected_K_is_the_point_mass_energy():
    """Independent: K = ½(m1 + m2)|ṗ|² of the slider's point mass, ṗ by finite differences of
    armcontrol's fkine. The derived K (3.18 corrected) matches; the printed one is ½m1ṙ² short."""
    d = ex_3_2_1.derivation()
    dyn, robot = d["dyn"], d["robot"]
    p = ex_3_2_1.PARAMETERS
    args = [list(dyn.q), list(dyn.qd)]
    K = _numeric(sp.Matrix([dyn.kinetic_energy]), p, args)
    K_book = _numeric(sp.Matrix([ex_3_2_1.K_BOOK]), p, args)
    mass = p[ex_3_2_1.m1] + p[ex_3_2_1.m2]
    rng = np.random.default_rng(5)
    for _ in range(5):
        x = np.array([rng.uniform(-3, 3), rng.uniform(0.3, 2.0)])
        xd = rng.uniform(-2, 2, 2)
        K_point = 0.5 * mass * np.sum(_fd_velocity(robot, x, xd) ** 2)
        assert float(K(x, xd)[0, 0]) == pytest.approx(K_point, rel=1e-8)
        gap = K_point - float(K_book(x, xd)[0, 0])
        assert gap == pytest.approx(0.5 * p[ex_3_2_1.m1] * xd[1] ** 2, rel=1e-6)


def test_321_printed_dL_dq_is_not_the_gradient_of_the_printed_L():
    """Independent of the engine: central differences of the book's own L (3.20) give the
    derived ∂L/∂q, and differ from the printed (3.23) by (m1 + m2) r θ̇² in row 1."""
    m = ex_3_2_1
    args = [list(m.q), list(m.qd)]
    L = _numeric(sp.Matrix([m.L_BOOK]), m.PARAMETERS, args)
    printed = _numeric(m.DL_DQ_BOOK, m.PARAMETERS, args)
    mass = m.PARAMETERS[m.m1] + m.PARAMETERS[m.m2]
    x, xd, h = np.array([0.4, 1.3]), np.array([0.9, -0.2]), 1e-6
    grad = np.array(
        [(L(x + h * e, xd)[0, 0] - L(x - h * e, xd)[0, 0]) / (2 * h) for e in np.eye(2)]
    )
    gap = np.ravel(printed(x, xd)) - grad
    assert gap[0] == pytest.approx(mass * x[1] * xd[0] ** 2, rel=1e-6)
    assert abs(gap[1]) < 1e-6


def test_331_regressor_with_corrected_phi_is_the_numeric_torque():
    """Independent: printed W (3.177) times φ in W's order equals armcontrol.model's
    M q̈ + V + F + G (friction included) at random states; the printed (3.176) order does not."""
    m = ex_3_3_1
    robot = m.robot()
    values = m.parameters()
    args = [list(m.q), list(m.qd), list(m.qdd)]
    m1, m2, a1, a2 = m.m1, m.m2, m.a1, m.a2
    # notes T3.10: φ in the order of W's columns (friction v1, k1, v2, k2)
    phi = sp.Matrix(
        [(m1 + m2) * a1**2, m2 * a2**2, m2 * a1 * a2, (m1 + m2) * a1, m2 * a2,
         m.v1, m.k1, m.v2, m.k2]
    )  # fmt: skip
    W = _numeric(m.W_BOOK, values, args)
    phi_num = np.ravel(_numeric(phi, values, [])())
    phi_printed = np.ravel(_numeric(m.PHI_BOOK, values, [])())
    rng = np.random.default_rng(7)
    for _ in range(5):
        x, xd, xdd = (rng.uniform(-1.5, 1.5, 2) for _ in range(3))
        tau = two_velocity(robot, x, xd, xd, xdd)
        np.testing.assert_allclose(W(x, xd, xdd) @ phi_num, tau, rtol=0, atol=1e-10)
        assert np.abs(W(x, xd, xdd) @ phi_printed - tau).max() > 1e-3


def test_331_printed_S_is_minus_the_skew_matrix_of_pinocchio():
    """Independent: Ṁ from central differences of Pinocchio's CRBA and Pinocchio's Coriolis
    matrix C give Ṁ − 2C = −(3.169) at random states (C q̇ = V for both)."""
    m = ex_3_3_1
    robot = m.robot()
    model = to_pinocchio(robot)
    data = model.createData()
    S_book = _numeric(m.S_BOOK, m.parameters(), [list(m.q), list(m.qd)])
    rng = np.random.default_rng(11)
    h = 1e-6
    for _ in range(5):
        x, xd = rng.uniform(-1.5, 1.5, 2), rng.uniform(-2, 2, 2)

        def crba(y):
            M = pin.crba(model, data, y)
            return np.triu(M) + np.triu(M, 1).T

        Mdot = (crba(x + h * xd) - crba(x - h * xd)) / (2 * h)
        C = pin.computeCoriolisMatrix(model, data, x, xd)
        np.testing.assert_allclose(Mdot - 2 * C, -S_book(x, xd), rtol=0, atol=1e-7)


@pytest.mark.slow
def test_351_corrected_cartesian_inertia_against_pinocchio_and_fkine():
    """Independent: M' = 𝒥⁻ᵀM𝒥⁻¹ with M from Pinocchio and 𝒥 from central differences of
    fkine equals the derived M'; the printed (3.256) does not."""
    m = ex_3_5_1
    robot = ex_3_2_3.robot()
    args = [list(m.q)]
    Mp = _measured("3.5-1").compared["m_prime"].form.derived
    derived = _numeric(Mp, ex_3_2_3.PARAMETERS, args)
    printed = _numeric(m.MPRIME_BOOK, ex_3_2_3.PARAMETERS, args)
    rng = np.random.default_rng(3)
    for _ in range(4):
        x = np.array([rng.uniform(-3, 3), rng.uniform(-1, 1), rng.uniform(0.3, 2.0)])
        J = np.column_stack([_fd_velocity(robot, x, e) for e in np.eye(3)])
        np.testing.assert_allclose(J, jacobian(robot, x)[:3], atol=1e-8)
        M = _pinocchio_terms(robot, x, np.zeros(3))[0]
        Jinv = np.linalg.inv(J)
        np.testing.assert_allclose(derived(x), Jinv.T @ M @ Jinv, rtol=0, atol=1e-7)
        assert np.abs(printed(x) - Jinv.T @ M @ Jinv).max() > 1e-2


@pytest.mark.slow
def test_361_transfer_functions_against_a_numeric_frequency_response():
    """Independent: C(jωI − A)⁻¹B of MotorWithFlexibleShaft by numpy equals the derived H_m,
    H_L and differs from the printed (3.283)–(3.284); the rigid (3.282) within its rounding."""
    model = MotorWithFlexibleShaft.book_example()
    A, B = model.state_space()
    by = {key: c.form for key, c in _measured("3.6-1").compared.items()}
    s = ex_3_6_1.s
    for key, row in (("h_m", 3), ("h_l", 2)):
        H = sp.lambdify(s, by[key].derived, modules="numpy")
        P = sp.lambdify(s, by[key].printed, modules="numpy")
        for w in (0.3, 2.0, 7.0):
            z = 1j * w
            ref = (np.eye(5)[row] @ np.linalg.solve(z * np.eye(5) - A, B))[0]
            assert H(z) == pytest.approx(ref, rel=1e-10)
            assert abs(P(z) - ref) > 1e-2 * abs(ref)
    Ar, Br, Cr = model.rigid_state_space()
    H = sp.lambdify(s, by["h_num"].derived, modules="numpy")
    for w in (0.3, 2.0, 7.0):
        z = 1j * w
        ref = (Cr @ np.linalg.solve(z * np.eye(3) - Ar, Br))[0, 0]
        assert H(z) == pytest.approx(ref, rel=1e-10)
        printed = 20 / ((z + 2.3) * (z + 8.7))
        assert abs(printed - ref) < 2e-3 * abs(ref)


# --- command line ---------------------------------------------------------------------------------


@pytest.mark.slow
def test_cli_lists_and_runs(tmp_path, capsys):
    assert main(["example", "--list"]) == 0
    listed = capsys.readouterr().out
    assert all(i in listed for i in IDS)
    assert main(["example", "3.2-3", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "misprint —" in out and "Statements of the book" in out
    assert str(tmp_path / "example.md") in out
