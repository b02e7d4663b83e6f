"""Youla/Bezout compensators for 1/s² (thms 5.2-3, 5.2-4) and the Sugie 2-DOF law (thm 5.2-5).

The printed Ex 5.2-3 data (5.72)–(5.79) and Ex 5.2-5 K2 (5.89) must fail; the corrected forms
(notes-ch5-6 §2, §4 item 7, §5 #11–#12) must pass.
"""

import math

import numpy as np
import pytest
from numpy.polynomial import Polynomial
from scipy.linalg import expm

from armcontrol.control.robust.dynamic_compensator import (
    LinearCompensator,
    Rational,
    Realisation,
    TwoDegreeOfFreedom,
    bezout_family,
    bezout_residual,
    closed_loop_characteristic,
    double_integrator,
    integral_action_parameter,
    is_hurwitz,
    satisfies_bezout,
    sugie_pid,
    sugie_prefilter,
    youla_controller,
)
from armcontrol.examples.chapter5_misprints import printed_example_5_2_3, sugie_printed_k2
from armcontrol.model.arms.two_link import two_link_planar
from armcontrol.sim import RigidArm, simulate
from armcontrol.trajectory import Sinusoid


def test_printed_bezout_pair_fails():
    """(5.72): Y D + X N = (s²(s+1)² + 2s + 1)/(s+1)⁴ ≠ 1."""
    p = printed_example_5_2_3(225.0)
    assert not satisfies_bezout(p.y, p.x, p.n, p.d)
    r = bezout_residual(p.y, p.x, p.n, p.d)
    assert abs(r(0.7)) > 0.01
    with pytest.raises(ValueError, match="Bezout"):
        youla_controller(p.x, p.y, p.n, p.d)


def test_printed_youla_parameter_is_not_stable():
    p = printed_example_5_2_3(225.0)
    assert not p.q.is_stable()
    f = bezout_family(225.0)
    with pytest.raises(ValueError, match="stable"):
        f.controller(p.q)


@pytest.mark.parametrize("k", [1.0, 25.0, 150.0, 225.0])
def test_printed_compensators_destabilise_the_double_integrator(k):
    """(5.74): s⁴+2s³+s²+2s+1 (Re = +0.207); (5.76) and (5.78)–(5.79) unstable too.

    (5.78)–(5.79) give C = (1+2k) + k(2+k)/(s+1), closed loop s³ + s² + (1+2k)s + k² + 4k + 1
    (the notes print the constant as (1+k)²; unstable either way by Routh: 1+2k < k²+4k+1).
    """
    p = printed_example_5_2_3(k)
    c74 = closed_loop_characteristic(p.central)
    assert np.allclose(c74.coef, [1, 2, 1, 2, 1])
    assert max(c74.roots().real) == pytest.approx(0.2071, abs=1e-3)
    assert not is_hurwitz(c74)
    assert not is_hurwitz(closed_loop_characteristic(p.parametrised))
    c79 = closed_loop_characteristic(p.realised)
    assert np.allclose(c79.coef / c79.coef[-1], [k * k + 4 * k + 1, 1 + 2 * k, 1, 1])
    assert not is_hurwitz(c79)


def test_pd_bezout_pair():
    """Y = 1, X = 2s + 1 with the printed N, D: Bezout holds, C = 2s + 1 gives (s+1)²."""
    p = printed_example_5_2_3(1.0)
    x, y = Rational.of([1.0, 2.0]), Rational.of(1.0)
    assert satisfies_bezout(y, x, p.n, p.d)
    c = youla_controller(x, y, p.n, p.d)
    assert closed_loop_characteristic(c).roots() == pytest.approx([-1.0, -1.0], abs=1e-6)


@pytest.mark.parametrize(("k", "pole"), [(1.0, 1.0), (225.0, 1.0), (150.0, 1.0), (50.0, 10.0)])
def test_corrected_family_satisfies_bezout_and_places_the_poles(k, pole):
    f = bezout_family(k, pole)
    assert satisfies_bezout(f.y, f.x, f.n, f.d)
    assert f.n.is_stable() and f.d.is_stable() and f.x.is_stable() and f.y.is_stable()
    c = f.controller()
    char = closed_loop_characteristic(c)
    assert np.allclose(np.sort(char.roots().real), np.sort([-k, -pole, -pole]), rtol=1e-5)
    if pole == 1.0:  # the notes' form ((1+2k)s + k)/(s + k + 2)
        assert c.equals(Rational.of([k, 1 + 2 * k], [k + 2, 1]))


@pytest.mark.parametrize(
    "q",
    [0.5, -3.0, Rational.of(2.0, [3.0, 1.0]), Rational.of([1.0, 4.0], [2.0, 3.0, 1.0])],
)
def test_every_stable_youla_parameter_stabilises(q):
    """D(Y − QN) + N(X + QD) = 1 ⇒ closed-loop poles are those of the stable factors."""
    f = bezout_family(20.0, 2.0)
    c = f.controller(q)
    assert (f.d * (f.y - q * f.n) + f.n * (f.x + q * f.d)).equals(1.0)
    assert is_hurwitz(closed_loop_characteristic(c))


def test_integral_action_parameter_gives_a_pole_at_zero():
    f = bezout_family(50.0, 10.0)
    c = f.controller(integral_action_parameter(f))
    assert abs(c.den(0.0)) < 1e-9 * np.abs(c.den.coef).max()
    assert is_hurwitz(closed_loop_characteristic(c))


@pytest.mark.parametrize(
    "tf",
    [
        Rational.of([1.0, 2.0]),  # PD 2s + 1
        Rational.of([225.0, 451.0], [227.0, 1.0]),
        Rational.of([1728.0, 1440.0, 120.0], [0.0, 1.0]),  # PID (b2ω2s² + b1ω2²s + ω2³)/s
        Rational.of([3.0], [2.0, 3.0, 1.0]),
    ],
)
def test_realisation_round_trip(tf):
    r = Realisation.of(tf)
    assert r.transfer_function().equals(tf, 1e-8)


def test_realisation_refuses_improper_beyond_pd():
    with pytest.raises(ValueError, match="relative degree"):
        Realisation.of(Rational.of([0.0, 0.0, 1.0]))


@pytest.mark.slow
def test_linear_compensator_exact_model_matches_linear_closed_loop():
    """Exact M̂, N̂: ë = −C(s)e; the simulated error equals expm of the [e, ė, x] system."""
    arm = two_link_planar("ex5.2-1")
    c = bezout_family(20.0, 3.0).controller(0.7)
    ctrl = LinearCompensator.create(arm, c)
    r = ctrl.realisation
    ref = Sinusoid.create([0.0, 0.0], 1.0, 2 * math.pi, phase=[0.0, 0.5 * math.pi])
    res = simulate(RigidArm(arm), ctrl, ref, 1.0, q0=[0.1, 1.2], qd0=[0.8, 0.0],
                   output_interval=2e-3, substeps=1)  # fmt: skip
    m = r.order
    a = np.zeros((2 + m, 2 + m))  # one joint: [e, ė, x]
    a[0, 1] = 1.0
    a[1, 0], a[1, 1], a[1, 2:] = -r.d, -r.derivative, -r.c
    a[2:, 0], a[2:, 2:] = r.b, r.a
    for j, (e0, ed0) in enumerate([(-0.1, 0.2), (-0.2, 0.0)]):
        x0 = np.zeros(2 + m)
        x0[:2] = e0, ed0
        expected = np.array([expm(a * t) @ x0 for t in res.t])[:, 0]
        assert np.max(np.abs(res.error[:, j] - expected)) < 1e-6


def test_printed_sugie_k2_is_unstable_and_not_pid():
    """(5.89) with 1/s²: s⁴ + 10s³ + 10s² + 2s + 12, roots 0.241 ± 0.887j."""
    k2 = sugie_printed_k2(2.0, 12.0, 10.0, 10.0)
    char = closed_loop_characteristic(k2)
    assert np.allclose(char.coef, [12, 2, 10, 10, 1])
    assert not is_hurwitz(char)
    assert max(char.roots().real) == pytest.approx(0.241, abs=1e-3)
    assert k2(0.0) != np.inf  # no integrator: not a PID


def test_inferred_sugie_pid_closed_loop():
    """K2 = (b2ω2s² + b1ω2²s + ω2³)/s ⇒ ω2³ p(s/ω2), p = x³ + 10x² + 10x + 1."""
    w2 = 12.0
    char = closed_loop_characteristic(sugie_pid(w2, 10.0, 10.0))
    expected = Polynomial([1.0, 10.0, 10.0, 1.0])(Polynomial([0.0, 1.0 / w2])) * w2**3
    assert np.allclose(char.coef, expected.coef)
    assert np.sort(char.roots().real) / w2 == pytest.approx([-8.8875, -1.0, -0.11252], abs=1e-4)
    k1 = sugie_prefilter(8.0, 1.0)
    assert k1(0.0) == pytest.approx(1.0) and k1.relative_degree() == 2 and k1.is_stable()


@pytest.mark.slow
def test_two_degree_of_freedom_output_follows_the_prefilter():
    """Thm 5.2-5 (5.87): with the exact model q → K1 q_d (q − w → 0, w the prefilter state)."""
    arm = two_link_planar("ex5.2-1")
    ctrl = TwoDegreeOfFreedom.create(arm, 8.0, 1.0, sugie_pid(12.0, 10.0, 10.0),
                                     prefilter_at_reference=True)  # fmt: skip
    ref = Sinusoid.create([0.0, 0.0], 1.0, 2 * math.pi, phase=[0.0, 0.5 * math.pi])
    res = simulate(RigidArm(arm), ctrl, ref, 7.0, q0=[0.0, 1.0], qd0=[1.0, 0.0],
                   output_interval=2e-3, substeps=1)  # fmt: skip
    names = ctrl.state_names()
    w = res.controller_state[:, [names.index("w1"), names.index("w2")]]
    late = res.t > 6.0
    assert np.max(np.abs(res.q[late] - w[late])) < 1e-3
    with pytest.raises(ValueError, match="omega1"):
        TwoDegreeOfFreedom.create(arm, -1.0, 1.0, sugie_pid(12.0, 10.0, 10.0))


def test_double_integrator():
    g = double_integrator()
    assert g(2.0) == pytest.approx(0.25) and g.relative_degree() == 2


def test_python_control_transfer_functions_go_in_and_out():
    """Rational ↔ control.TransferFunction keeps the function (evaluated at s = 2j, 0.5), and a
    LinearCompensator built from the python-control form has the same realisation."""
    import control as ct

    c = bezout_family(20.0, 3.0).controller(0.7)
    tf = c.to_control()
    for s in (2j, 0.5):
        assert complex(tf(s)) == pytest.approx(complex(c(s)), rel=1e-12)
    assert Rational.from_control(tf).equals(c, 1e-12)
    arm = two_link_planar("ex5.2-1")
    a, b = LinearCompensator.create(arm, c), LinearCompensator.create(arm, tf)
    np.testing.assert_allclose(a.realisation.packed(), b.realisation.packed(), rtol=1e-12)
    with pytest.raises(ValueError, match="single-input"):
        Rational.from_control(ct.tf([[[1.0], [1.0]]], [[[1.0, 1.0], [1.0, 2.0]]]))


def test_reduced_cancels_the_common_root():
    """(s+1)(s+2)/((s+1)(s+3)) → (s+2)/(s+3) (python-control's minreal); no common root: as is."""
    f = Rational.of(Polynomial.fromroots([-1.0, -2.0]), Polynomial.fromroots([-1.0, -3.0]))
    r = f.reduced()
    assert r.relative_degree() == 0 and len(r.poles()) == 1
    assert r.equals(Rational.of([2.0, 1.0], [3.0, 1.0]), 1e-9)
    g = Rational.of([2.0, 1.0], [3.0, 1.0])
    assert len(g.reduced().poles()) == 1
