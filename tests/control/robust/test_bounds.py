"""Bounds of bounds.py really bound M, V_m, G on random states (hypothesis)."""

import math
from functools import cache

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from armcontrol.control.robust.bounds import (
    BoundingFunction,
    ReferenceBounds,
    dawson_bounding_function,
    elementwise_bounds,
    inertia_eigenvalue_bounds,
    inertia_mismatch,
    model_norm_bounds,
    spong_bounding_function,
)
from armcontrol.control.robust.nominal_model import ConstantInertiaNominal
from armcontrol.model import coriolis, gravity, inertia
from armcontrol.model.arms.two_link import two_link_planar
from armcontrol.trajectory import Sinusoid

ARM = two_link_planar("ex5.2-1")
NOMINAL = ConstantInertiaNominal.create(6.0, n=2)
SAMPLES = 1024


@cache
def _bounds():
    """(eig M bounds, own norm bounds, norm bounds of M − M̂, element-wise bounds), computed on
    first use, not when the module is collected."""
    return (
        inertia_eigenvalue_bounds(ARM, samples=SAMPLES),
        model_norm_bounds(ARM, samples=SAMPLES),
        model_norm_bounds(ARM, NOMINAL, samples=SAMPLES),
        elementwise_bounds(ARM, NOMINAL, samples=SAMPLES),
    )


angle = st.floats(-10.0, 10.0, allow_nan=False)
rate = st.floats(-20.0, 20.0, allow_nan=False)


def test_inertia_eigenvalues_bracket_the_exact_ones():
    """Two-link arm m = a = 1: eig M ∈ [3 − 2√2, 3 + 2√2] (notes §4 item 6), widened by 5 %."""
    lo, hi = 3 - 2 * math.sqrt(2), 3 + 2 * math.sqrt(2)
    MU = _bounds()[0]
    assert lo * 0.94 <= MU[0] <= lo and hi <= MU[1] <= hi * 1.06


def test_mismatch_of_six_identity():
    a = inertia_mismatch(ARM, NOMINAL, samples=SAMPLES)
    assert 1 - (3 - 2 * math.sqrt(2)) / 6 <= a < 1.0


@pytest.mark.slow
@settings(max_examples=60, deadline=None)
@given(angle, angle, rate, rate)
def test_bounds_hold_on_random_states(q1, q2, w1, w2):
    MU, OWN, ERR, ELEM = _bounds()
    q, qd = np.array([q1, q2]), np.array([w1, w2])
    m, c, g = inertia(ARM, q), coriolis(ARM, q, qd), gravity(ARM, q)
    ev = np.linalg.eigvalsh(m)
    assert MU[0] <= ev[0] and ev[-1] <= MU[1]
    speed = np.linalg.norm(qd)
    assert np.linalg.norm(c, 2) <= OWN.coriolis * speed + 1e-12
    assert np.linalg.norm(g) <= OWN.gravity
    assert np.linalg.norm(m - 6 * np.eye(2), 2) <= ERR.inertia
    # element-wise (5.118) for true − nominal (nominal V̂_m = Ĝ = 0)
    assert np.all(np.abs(m - 6 * np.eye(2)) <= ELEM.inertia)
    assert np.all(np.abs(c) <= ELEM.coriolis_at(qd) + 1e-12)
    assert np.all(np.abs(g) <= ELEM.gravity)


def test_bounds_against_a_perturbed_nominal_robot():
    nom = ARM.replace_link(1, mass=1.2)
    b = elementwise_bounds(ARM, nom, samples=SAMPLES)
    rng = np.random.default_rng(1)
    for _ in range(200):
        q, qd = rng.uniform(-4, 4, 2), rng.uniform(-5, 5, 2)
        dm = inertia(ARM, q) - inertia(nom, q)
        dc = coriolis(ARM, q, qd) - coriolis(nom, q, qd)
        assert np.all(np.abs(dm) <= b.inertia + 1e-12)
        assert np.all(np.abs(dc) <= b.coriolis_at(qd) + 1e-12)


def test_bounding_function_and_reference_bounds():
    rho = BoundingFunction(1.0, 2.0, 3.0, 0.5)
    assert rho(2.0) == pytest.approx((1 + 4 + 12) / 0.5)
    with pytest.raises(ValueError, match="a must be in"):
        BoundingFunction(1.0, a=1.0)
    with pytest.raises(ValueError, match="beta1"):
        BoundingFunction(1.0, -1.0)
    ref = Sinusoid.create([0.0, 0.0], 1.0, 2 * math.pi, phase=[0.0, math.pi / 2])
    rb = ReferenceBounds.of(ref, 2 * math.pi)
    assert np.allclose(rb.velocity, 1.0, atol=1e-5) and np.allclose(rb.acceleration, 1.0, atol=1e-5)


def test_prismatic_without_limits_is_refused():
    from armcontrol.control.robust.bounds import joint_space_samples
    from armcontrol.model.arms import get

    robot = get("cartesian_pp")
    if all(math.isfinite(x) for x in np.ravel(robot.qlim)):
        pytest.skip("the cartesian arm has finite limits")
    with pytest.raises(ValueError, match="prismatic"):
        joint_space_samples(robot, 10)


box = st.floats(-1.0, 1.0, allow_nan=False)
RB = ReferenceBounds.create(1.0, 1.0, 2)


@cache
def _bounding_functions():
    """Spong's and Dawson's ρ for the reference bounds RB (on first use)."""
    return (
        spong_bounding_function(ARM, NOMINAL, RB, samples=SAMPLES),
        dawson_bounding_function(ARM, NOMINAL, RB, 5.0, samples=SAMPLES),
    )


@pytest.mark.slow
@settings(max_examples=60, deadline=None)
@given(angle, angle, rate, rate, box, box, box, box, rate, rate, angle, angle)
def test_sliding_uncertainty_and_bounding_functions_bound_the_residual(
    q1, q2, w1, w2, v1, v2, a1, a2, r1, r2, z1, z2
):
    """|[ΔM q̈_r + ΔV_m q̇_r + ΔG]_i| ≤ ElementwiseBounds.uncertainty (5.116)/(5.118), and the
    residuals of Spong's and Dawson's closed loops are below ρ(‖x‖), for random states with
    |q̇_d,i| ≤ 1, |q̈_d,i| ≤ 1 (nominal M̂ = 6I, V̂_m = Ĝ = 0; Δ = true − nominal)."""
    ELEM = _bounds()[3]
    RHO_SPONG, RHO_DAWSON = _bounding_functions()
    q, qd = np.array([q1, q2]), np.array([w1, w2])
    m, g = inertia(ARM, q), gravity(ARM, q)
    vr, ar = np.array([r1, r2]), np.array([z1, z2])
    d = (m - 6 * np.eye(2)) @ ar + coriolis(ARM, q, qd) @ vr + g
    assert np.all(np.abs(d) <= ELEM.uncertainty(qd, vr, ar) + 1e-9)
    # Spong: w̃ = ΔM q̈_d + ΔV_m(q, q̇) q̇_d + ΔG with q̇ = q̇_d − ė, x = [e; ė]
    qdd_d, qd_d = np.array([a1, a2]), np.array([v1, v2])
    e, ed = np.array([z1, z2]) * 0.1, qd_d - qd
    w = (m - 6 * np.eye(2)) @ qdd_d + coriolis(ARM, q, qd) @ qd_d + g
    assert np.linalg.norm(w) <= RHO_SPONG(np.linalg.norm(np.r_[e, ed]))
    # Dawson: w̃ = ΔM q̈_r + ΔV_m(q, q̇) q̇_r + ΔG, q̇_r = q̇_d + Λe, q̈_r = q̈_d + Λė, x = [e; s]
    lam = 5.0
    s = ed + lam * e
    w = (m - 6 * np.eye(2)) @ (qdd_d + lam * ed) + coriolis(ARM, q, qd) @ (qd_d + lam * e) + g
    assert np.linalg.norm(w) <= RHO_DAWSON(np.linalg.norm(np.r_[e, s]))
