"""Saturation-type controllers (thm 5.3-4 Spong, thm 5.3-5 Dawson): structure and UUB vs ε."""

import math

import numpy as np
import pytest

from armcontrol.control.base import Measurement
from armcontrol.control.robust.bounds import (
    ReferenceBounds,
    dawson_bounding_function,
    spong_bounding_function,
)
from armcontrol.control.robust.nominal_model import ConstantInertiaNominal
from armcontrol.control.robust.saturation_type import (
    DawsonSaturation,
    SpongSaturation,
    lyapunov_direction,
    robust_term,
)
from armcontrol.model.arms.two_link import two_link_planar
from armcontrol.sim import RigidArm, simulate
from armcontrol.trajectory import Sinusoid

ARM = two_link_planar("ex5.2-1")
NOM = ConstantInertiaNominal.create(6.0, n=2)
REF = Sinusoid.create([0.0, 0.0], 1.0, 2 * math.pi, phase=[0.0, math.pi / 2])
RB = ReferenceBounds.create(1.0, 1.0, 2)


def test_lyapunov_direction_default_is_book_p_with_unit_inertia():
    """Q = diag(K_p, 2K_v − I) ⇒ P = [[K_p + ½K_v, ½I], [½I, I]] ((5.139), M → I);
    BᵀPx = ė + ½e."""
    kp, kv = 50.0 * np.eye(2), 25.0 * np.eye(2)
    d = lyapunov_direction(kp, kv)
    assert np.allclose(d, np.hstack([0.5 * np.eye(2), np.eye(2)]))
    with pytest.raises(ValueError, match="positive definite"):
        lyapunov_direction(kp, 0.4 * np.eye(2))


def test_robust_term_is_continuous_unit_vector_of_magnitude_rho():
    w = np.array([3.0, 4.0])
    assert np.allclose(robust_term(w, 2.0, 1.0), [1.2, 1.6])
    assert np.allclose(robust_term(0.1 * w, 2.0, 1.0), 2.0 * 0.1 * w)  # inside: ρ w/ε
    assert np.allclose(robust_term(np.zeros(2), 2.0, 0.0), 0.0)
    # continuity at ‖w‖ = ε
    assert np.allclose(robust_term(w / 5.0 * 1.000001, 2.0, 1.0), robust_term(w / 5.0, 2.0, 1.0))


@pytest.mark.slow
def test_laws_match_their_formulas():
    rng = np.random.default_rng(3)
    q, qd = rng.normal(size=2), rng.normal(size=2)
    ref = REF(0.4)
    e, ed = ref.q - q, ref.qd - qd
    sp = SpongSaturation.create(NOM, 50, 25, 7.0, 0.0)
    w = ed + 0.5 * e
    expect = 6 * ref.qdd + 25 * ed + 50 * e + 7.0 * w / np.linalg.norm(w)
    assert np.allclose(sp.torque(0.4, Measurement(q, qd), ref, np.zeros(0)), expect)
    dw = DawsonSaturation.create(NOM, 5, 100, 20, 7.0, 0.0)
    s = ed + 5 * e
    expect = 6 * (ref.qdd + 5 * ed) + 20 * s + 100 * e + 7.0 * s / np.linalg.norm(s)
    assert np.allclose(dw.torque(0.4, Measurement(q, qd), ref, np.zeros(0)), expect)


def _late_error(controller, duration=3.5):
    res = simulate(
        RigidArm(ARM),
        controller,
        REF,
        duration,
        q0=[0.0, 1.0],
        qd0=[1.0, 0.0],
        period=5e-4,
        substeps=1,
    )
    return np.abs(res.error[res.t >= duration - 1.5]).max()


@pytest.mark.slow
def test_spong_ultimate_bound_shrinks_as_epsilon_decreases():
    rho = spong_bounding_function(ARM, NOM, RB, samples=512)
    bounds = [_late_error(SpongSaturation.create(NOM, 50, 25, rho, eps)) for eps in (1.0, 0.3, 0.1)]
    assert bounds[0] > bounds[1] > bounds[2]
    assert bounds[2] < 0.3 * bounds[0]


@pytest.mark.slow
def test_dawson_ultimate_bound_shrinks_as_epsilon_decreases():
    rho = dawson_bounding_function(ARM, NOM, RB, 5.0, samples=512)
    bounds = [
        _late_error(DawsonSaturation.create(NOM, 5, 100, 20, rho, eps)) for eps in (1.0, 0.3, 0.1)
    ]
    assert bounds[0] > bounds[1] > bounds[2]
    assert bounds[2] < 0.3 * bounds[0]


def _lyapunov_run(controller):
    return simulate(
        RigidArm(ARM), controller, REF, 2.0, q0=[-0.5, 1.5], qd0=[1.0, 0.0], period=5e-4, substeps=1
    )


@pytest.mark.slow
def test_spong_lyapunov_function_of_book_p_decreases():
    """V = ½xᵀP_M x with the book's (5.139) P_M = [[K_p + ½K_v, ½M], [½M, M]] (true M(q)) is a
    Lyapunov function of the printed law (5.131) with w = ė + ½e (module docstring): from
    e(0) = (0.5, −0.5) it decreases at every sample while outside the ultimate set."""
    from armcontrol.model import inertia

    rho = spong_bounding_function(ARM, NOM, RB, samples=512)
    res = _lyapunov_run(SpongSaturation.create(NOM, 50, 25, rho, 0.1))
    v = np.array(
        [
            0.5 * 62.5 * e @ e + 0.5 * e @ inertia(ARM, q) @ ed + 0.5 * ed @ inertia(ARM, q) @ ed
            for e, ed, q in zip(res.error, res.error_rate, res.q, strict=True)
        ]
    )
    assert np.all(np.diff(v) < 0) and v[-1] < 0.15 * v[0]


def test_dawson_lyapunov_function_decreases_to_its_ultimate_set():
    """(5.145) corrected, V = ½sᵀMs + ½eᵀK_pe: V̇ = −sᵀK_v s − eᵀK_pΛe + sᵀ(w̃ − v_r) < 0
    outside a small set; V falls monotonically from 31 to below 1 % of V(0), then stays there."""
    from armcontrol.model import inertia

    rho = dawson_bounding_function(ARM, NOM, RB, 5.0, samples=512)
    res = _lyapunov_run(DawsonSaturation.create(NOM, 5, 100, 20, rho, 0.1))
    s = res.error_rate + 5.0 * res.error
    rows = zip(s, res.error, res.q, strict=True)
    v = np.array([0.5 * si @ inertia(ARM, q) @ si + 50.0 * e @ e for si, e, q in rows])
    k = int(np.argmax(v < 0.01 * v[0]))
    assert k > 0 and np.all(np.diff(v[: k + 1]) < 0)
    assert np.all(v[k:] < 0.01 * v[0])
