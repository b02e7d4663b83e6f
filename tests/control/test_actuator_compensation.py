"""Actuator compensation (book §7.4): the RLED and RLFJ corrective controllers.

What the proofs say, checked along simulated closed loops on the single link, the two-link arm
(problems 7.4-2 / 7.4-4: the drives of ex. 7.4-1 / 7.4-2 on both joints) and the PUMA 560 with
dc motors / elastic joints:

* RLED: the current error η = I_d − I obeys η̇ = −K_Ep η exactly (corrected (7.114)), so
  η(t) = η(0)e^{−K_Ep t}; RLFJ: the torque error η = u_L − τ_s obeys η̈ + K_Fv η̇ + K_Fp η = 0
  (the corrected, second-order (7.142)), so it is the matrix exponential's solution — the spring
  torque converges to u_L (the deflection to K⁻¹u_L). Expected values: the closed-form solutions
  from each run's own η(0), η̇(0).
* The Lyapunov functions (7.115) and the corrected (7.143) are non-increasing wherever the
  corrected gain condition of :mod:`armcontrol.control.actuator.lyapunov` holds on the visited
  configurations (m₁ = the smallest eigenvalue of M̄ along the run).
* u̇_L, ü_L, computed from the model by the Taylor-mode Newton–Euler recursion, equal central
  differences of u_L, u̇_L along the run (independent of the recursion), and the recursion's
  derivatives equal finite differences of the library's inverse dynamics on random arms with
  prismatic joints.
* The compiled loop equals the Python loop on the PUMA 560 (the two-link case is in
  tests/catalogue/chapter7_actuators.py).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.linalg import expm

from armcontrol.control.actuator import RLEDCorrective, RLFJCorrective, torque_derivatives
from armcontrol.control.actuator.lyapunov import coupling_bound, link_lyapunov_matrices
from armcontrol.examples import ex_7_4_1, ex_7_4_2
from armcontrol.model import dynamics as dyn
from armcontrol.model import kernels as mk
from armcontrol.model.actuators import DCMotors, FlexibleJointArm, ThirdOrderArmWithMotors
from armcontrol.model.arms.puma560 import nominal_configuration, puma560
from armcontrol.model.arms.two_link import two_link_planar
from armcontrol.sim import Actuation, Sensors, simulate
from armcontrol.sim.plants import ElasticJointArm, ElectricallyDrivenArm
from armcontrol.trajectory import Sinusoid

from arms_for_tests import random_arm

TWO_LINK = two_link_planar(motor_inertia=0.2, gear_ratio=1.0, v1=3.0, v2=3.0)
PUMA = puma560(friction=False)
SERVO = dict(torque_constant=0.26, back_emf=0.26, resistance=1.6, damping=2e-4)
KW = dict(output_interval=1e-3, substeps=2)


def _rled_case(name):
    """(controller, plant, reference, q0, duration) of an RLED run."""
    if name == "single link":
        return (ex_7_4_1.controller(), ex_7_4_1.plant(), ex_7_4_1.reference(), [0.0], 2.0)
    if name == "two-link":
        model = ThirdOrderArmWithMotors(TWO_LINK, ex_7_4_1.model().motors)
        ref = Sinusoid.create([0.4, 0.9], amplitude=0.5, period=3.0)
        return RLEDCorrective.create(model, 25.0, 10.0, 20.0), ElectricallyDrivenArm(model), \
            ref, [0.2, 1.1], 2.0  # fmt: skip
    model = ThirdOrderArmWithMotors(PUMA, DCMotors(**SERVO, inductance=4e-3))
    q0 = nominal_configuration()
    ref = Sinusoid.create(q0, 0.2, 2.0)
    return RLEDCorrective.create(model, 100.0, 20.0, 200.0), ElectricallyDrivenArm(model), \
        ref, q0, 0.5  # fmt: skip


def _rlfj_case(name):
    if name == "single link":
        return (ex_7_4_2.controller(), ex_7_4_2.plant(), ex_7_4_2.reference(), [0.0], 2.0)
    if name == "two-link":
        model = FlexibleJointArm(TWO_LINK, ex_7_4_2.model().motors, stiffness=100.0)
        ref = Sinusoid.create([0.4, 0.9], amplitude=0.5, period=3.0)
        return RLFJCorrective.create(model, 25.0, 10.0, 100.0, 20.0), ElasticJointArm(model), \
            ref, [0.2, 1.1], 2.0  # fmt: skip
    model = FlexibleJointArm(PUMA, DCMotors(**SERVO), stiffness=200.0)
    q0 = nominal_configuration()
    ref = Sinusoid.create(q0, 0.2, 2.0)
    return RLFJCorrective.create(model, 100.0, 20.0, 400.0, 40.0), ElasticJointArm(model), \
        ref, q0, 0.5  # fmt: skip


CASES = ["single link", "two-link", "PUMA 560"]


@pytest.fixture(scope="module")
def rled_runs():
    runs = {}
    for name in CASES:
        c, plant, ref, q0, duration = _rled_case(name)
        runs[name] = (c, ref, simulate(plant, c, ref, duration, q0=q0, **KW))
    return runs


@pytest.fixture(scope="module")
def rlfj_runs():
    runs = {}
    for name in CASES:
        c, plant, ref, q0, duration = _rlfj_case(name)
        runs[name] = (c, ref, simulate(plant, c, ref, duration, q0=q0, **KW))
    return runs


# --- the Taylor-mode recursion --------------------------------------------------------------
@pytest.mark.slow
@pytest.mark.parametrize("robot", [PUMA, random_arm(4, n=5), random_arm(9, n=7, friction=True)],
                         ids=["PUMA 560", "random RP arm", "random RP arm, friction"])  # fmt: skip
def test_taylor_recursion_gives_the_inverse_dynamics_and_its_time_derivatives(robot):
    """τ(t) = M(q)a + V_m q̇ + G + F along q(s) = q + q̇s + q̈s²/2 + q⃛s³/6, a(s) = a + ȧs + äs²/2:
    coefficient 0 is the library's inverse dynamics, τ̇ and τ̈ central differences of it."""
    chain = np.ascontiguousarray(robot.kin.chain)
    rng = np.random.default_rng(7)
    n = robot.n
    q, qd, qdd, q3, a, ad, add = (rng.uniform(-1, 1, n) for _ in range(7))
    qd = qd + np.sign(qd) * 0.5  # velocities away from 0: Coulomb friction is smooth here
    D = torque_derivatives(chain, (q, qd, qdd, q3), (a, ad, add))

    def tau(s):
        out = np.zeros(n)
        mk.inverse_dynamics(
            chain, q + s * qd + s * s / 2 * qdd + s**3 / 6 * q3, qd + s * qdd + s * s / 2 * q3,
            a + s * ad + s * s / 2 * add, True, out,
        )  # fmt: skip
        return out

    h = 1e-4
    d1 = (tau(h) - tau(-h)) / (2 * h)
    d2 = (tau(h) - 2 * tau(0.0) + tau(-h)) / h**2
    np.testing.assert_allclose(D[0], tau(0.0), rtol=0, atol=1e-12 * np.abs(D[0]).max())
    np.testing.assert_allclose(D[1], d1, rtol=0, atol=1e-6 * np.abs(d1).max())
    np.testing.assert_allclose(D[2], d2, rtol=0, atol=1e-5 * np.abs(d2).max())


# --- Lyapunov algebra -----------------------------------------------------------------------
def test_link_lyapunov_matrices_are_the_corrected_ones():
    """With A_L = [[0, I], [−K_Lp, −K_Lv]]: Q_L = diag(½K_Lp, K_Lv − ½I) (derived by hand)."""
    klp, klv = np.array([5.0, 30.0, 2.0]), np.array([5.0, 12.0, 0.8])
    A, P, Q = link_lyapunov_matrices(klp, klv)
    np.testing.assert_allclose(A[:3, :3], 0.0)  # the book's −I block would be here
    np.testing.assert_allclose(Q, np.diag(np.concatenate([klp / 2, klv - 0.5])), atol=1e-14)
    assert np.linalg.eigvalsh(P).min() > 0


@pytest.mark.parametrize("m", [0.3, 1.2, 4.0])
def test_the_coupling_bound_is_sqrt5_over_4m_not_the_printed_one(m):
    """‖P_L [0; M̄⁻¹]‖ for M̄ = mI is √5/(4m); the printed 1/(2√m₁) (7.119) is smaller for
    m < 5/4 (so the printed bound is false there)."""
    _, P, _ = link_lyapunov_matrices(5.0, 5.0)
    B = np.vstack([np.zeros((1, 1)), np.eye(1) / m])
    norm = np.linalg.norm(P @ B, 2)
    assert norm == pytest.approx(coupling_bound(m), rel=1e-14)
    assert (0.5 / math.sqrt(m) < norm) == (m < 1.25)


def test_the_coupling_bound_holds_for_a_coupled_inertia():
    """‖P_L B‖ ≤ √5/(4λ_min(M̄)) on the two-link arm's M̄ at random configurations."""
    _, P, _ = link_lyapunov_matrices([5.0, 5.0], [5.0, 5.0])
    model = ThirdOrderArmWithMotors(TWO_LINK, ex_7_4_1.model().motors)
    for q in np.random.default_rng(2).uniform(-3, 3, (20, 2)):
        M = model.inertia(q)
        B = np.vstack([np.zeros((2, 2)), np.linalg.inv(M)])
        assert np.linalg.norm(P @ B, 2) <= coupling_bound(np.linalg.eigvalsh(M).min()) * (1 + 1e-12)


def _central(u, t):
    """The fourth-order central difference (u₋₂ − 8u₋₁ + 8u₁ − u₂)/(12h) at samples 2 … N−2."""
    h = t[1] - t[0]
    return (u[:-4] - 8 * u[1:-3] + 8 * u[3:-1] - u[4:]) / (12 * h)


# --- the RLED corrective controller ---------------------------------------------------------
@pytest.mark.slow
@pytest.mark.parametrize("name", CASES)
def test_rled_current_error_decays_exponentially(rled_runs, name):
    c, ref, result = rled_runs[name]
    assert result.completed
    sig = c.signals(result, ref)
    eta = sig["current_error"]
    expected = eta[0] * np.exp(-c.kep * result.t[:, None])
    scale = np.abs(eta[0]).max()
    assert scale > 0.1  # the run starts off the desired current
    # RK4 at 0.5 ms: the error of e^{−K_Ep h} is (K_Ep h)⁵/120 per step (≈1e-7 for K_Ep = 200)
    np.testing.assert_allclose(eta, expected, rtol=0, atol=2e-6 * scale)
    # the measured current is the plant's state, and I_d − I is what the law drove to zero
    np.testing.assert_allclose(eta, sig["desired_current"] - result.state[:, 2 * c.n :])


@pytest.mark.slow
@pytest.mark.parametrize("name", CASES)
def test_rled_lyapunov_function_is_non_increasing(rled_runs, name):
    c, ref, result = rled_runs[name]
    m1 = min(np.linalg.eigvalsh(c.model.inertia(q)).min() for q in result.q)
    condition = c.gain_condition(m1)
    assert condition.holds, condition
    V = c.lyapunov(result, ref)
    assert V[-1] < 0.1 * V[0]
    assert np.diff(V).max() <= 1e-10 * V[0]


@pytest.mark.parametrize("name", ["two-link", "PUMA 560"])
def test_rled_desired_torque_rate_is_the_derivative_along_the_run(rled_runs, name):
    """u̇_L from the model (q̈ = M̄⁻¹(K I − N)) equals the central difference of the logged u_L
    (1 ms samples, fourth-order stencil)."""
    c, ref, result = rled_runs[name]
    sig = c.signals(result, ref)
    u, du = sig["desired_torque"], sig["desired_torque_rate"]
    # after 10 current-loop time constants (the PUMA's 1/K_Ep = 5 ms is not resolved at 1 ms)
    late = result.t[2:-2] >= 10.0 / c.kep.max()
    np.testing.assert_allclose(du[2:-2][late], _central(u, result.t)[late], rtol=0,
                               atol=1e-6 * np.abs(du).max())  # fmt: skip


def test_rled_reads_the_measured_current():
    """u_E depends on ``measured.current`` at fixed q, q̇, t through R I, −L K_Ep I and q̈ in u̇_L:
    for the single link u_E is affine in I with slope L(K_T⁻¹∂u̇_L/∂I − K_Ep) + R,
    ∂u̇_L/∂I = (f_d − m̄K_Lv)K_T/m̄ (from (7.125), (7.128) by hand)."""
    from armcontrol.control.law import measured, reference_rows

    c = ex_7_4_1.controller()
    law = c.compiled_law()
    ref = reference_rows(ex_7_4_1.reference()(0.3, 1), 1)
    v = [law.evaluate(0.3, 0.0, measured([0.1], [0.2], current=[i]), ref, [])[0][0]
         for i in (0.0, 1.0)]  # fmt: skip
    mbar, kt = 1.2, ex_7_4_1.TORQUE_CONSTANT
    rate_slope = (ex_7_4_1.VISCOUS - mbar * ex_7_4_1.KLV) * kt / mbar
    slope = ex_7_4_1.INDUCTANCE * (rate_slope / kt - ex_7_4_1.KEP) + ex_7_4_1.RESISTANCE
    assert v[1] - v[0] == pytest.approx(slope, rel=1e-12)


# --- the RLFJ corrective controller ---------------------------------------------------------
@pytest.mark.slow
@pytest.mark.parametrize("name", CASES)
def test_rlfj_torque_error_obeys_the_second_order_law(rlfj_runs, name):
    c, ref, result = rlfj_runs[name]
    assert result.completed
    sig = c.signals(result, ref)
    eta, eta1 = sig["torque_error"], sig["torque_error_rate"]
    expected = np.empty_like(eta)
    for j in range(c.n):
        A = np.array([[0.0, 1.0], [-c.kfp[j], -c.kfv[j]]])
        x0 = np.array([eta[0, j], eta1[0, j]])
        expected[:, j] = [(expm(A * t) @ x0)[0] for t in result.t]
    scale = np.abs(eta[0]).max()
    assert scale > 0.1
    np.testing.assert_allclose(eta, expected, rtol=0, atol=1e-7 * scale)
    # the elastic coordinate: deflection − K⁻¹u_L = −η/K → 0 as the closed form says
    n = c.n
    gear, ks = c.model.gear, c.model.stiffness
    deflection = result.state[:, n : 2 * n] / gear - result.state[:, :n]
    np.testing.assert_allclose(deflection - sig["desired_torque"] / ks, -expected / ks,
                               rtol=0, atol=1e-7 * scale / ks.min())  # fmt: skip


@pytest.mark.slow
@pytest.mark.parametrize("name", CASES)
def test_rlfj_lyapunov_function_is_non_increasing(rlfj_runs, name):
    """The corrected V = xᵀP_L x + w ξᵀP_F ξ with the weight w the condition needs (1, except
    on the PUMA, whose wrist links have λ_min(M̄) ≈ 4e-5 kg·m²)."""
    c, ref, result = rlfj_runs[name]
    m1 = min(np.linalg.eigvalsh(dyn.inertia(c.model.robot, q)).min() for q in result.q)
    base = c.gain_condition(m1)
    weight = 1.0 if base.holds else 4.0 * base.coupling**2 / (base.link * base.actuator)
    condition = c.gain_condition(m1, weight)
    assert condition.holds, condition
    V = c.lyapunov(result, ref, weight)
    assert V[-1] < 0.1 * V[0]
    assert np.diff(V).max() <= 1e-10 * V[0]


@pytest.mark.parametrize("name", ["two-link", "PUMA 560"])
def test_rlfj_desired_torque_rates_are_the_derivatives_along_the_run(rlfj_runs, name):
    """u̇_L and ü_L from the model (q̈, q⃛ from q, q̇, q_M, q̇_M) equal central differences of the
    logged u_L and u̇_L."""
    c, ref, result = rlfj_runs[name]
    sig = c.signals(result, ref)
    for f, df in (("desired_torque", "desired_torque_rate"),
                  ("desired_torque_rate", "desired_torque_second")):  # fmt: skip
        u, du = sig[f], sig[df]
        np.testing.assert_allclose(du[2:-2], _central(u, result.t), rtol=0,
                                   atol=1e-6 * np.abs(du).max())  # fmt: skip


def test_rlfj_refuses_shaft_damping_and_bad_gains():
    model = FlexibleJointArm(TWO_LINK, ex_7_4_2.model().motors, stiffness=100.0,
                             shaft_damping=0.5)  # fmt: skip
    with pytest.raises(ValueError, match="shaft damping"):
        RLFJCorrective.create(model, 5.0, 5.0, 10.0, 10.0)
    good = FlexibleJointArm(TWO_LINK, ex_7_4_2.model().motors, stiffness=100.0)
    with pytest.raises(ValueError, match=r"gain kfv = \[10.0, -1.0\]: must be > 0"):
        RLFJCorrective.create(good, 5.0, 5.0, 10.0, [10.0, -1.0])
    with pytest.raises(ValueError, match="diagonal"):
        RLEDCorrective.create(
            ThirdOrderArmWithMotors(TWO_LINK, ex_7_4_1.model().motors),
            [[5.0, 1.0], [1.0, 5.0]],
            5.0,
            5.0,
        )


# --- both loops on the PUMA 560 ---------------------------------------------------------------
@pytest.mark.parametrize("case", [_rled_case, _rlfj_case], ids=["RLED", "RLFJ"])
@pytest.mark.parametrize("digital", [False, True], ids=["continuous", "digital"])
def test_puma_compiled_loop_equals_python_loop(case, digital):
    c, plant, ref, q0, _ = case("PUMA 560")
    if digital:
        kw = dict(period=1e-3, substeps=2, sensors=Sensors(resolution=1e-6, position_noise=1e-6,
                  seed=3), actuation=Actuation(delay=1))  # fmt: skip
    else:
        kw = KW
    a = simulate(plant, c, ref, 0.05, q0=q0, compiled=False, **kw)
    b = simulate(plant, c, ref, 0.05, q0=q0, compiled=True, **kw)
    assert (a.info["loop"], b.info["loop"]) == ("python", "compiled")
    for name in ("state", "torque", "q_measured"):
        x, y = getattr(a, name), getattr(b, name)
        np.testing.assert_allclose(x, y, rtol=0, atol=1e-12 * max(1.0, np.abs(x).max()))
