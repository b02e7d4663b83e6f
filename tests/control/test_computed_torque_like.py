"""Computed-torque-like laws of table 4.4.1 (rebuilt, notes-ch4 §3): τ = M̂(q̈_d + K_vė + K_pe) + N̂.

* each law's torque equals M̂(q̈_d + u) + N̂ with its (M̂, N̂) built from the model's separate terms;
* the error dynamics ë = (I − Δ)u + Δq̈_d − δ + w (C4 form A) equal the plant's forward dynamics
  for every law, a mismatched plant and a disturbance;
* on the ex. 4.4-1 arm and sinusoid every law tracks with bounded error, in the order the notes
  predict (computed torque ≺ PD-gravity ≺ classical PD), shrinking with ω_n; PD-gravity and
  classical PD reproduce the notes' [computed here] ex. 4.4-3 / 4.4-4 numbers and the classical
  loop's gravity DC offset.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from armcontrol.control import ComputedTorqueLike, Measurement, PDGravity, Reference
from armcontrol.control.computed_torque_like import LAWS
from armcontrol.model import coriolis, forward_dynamics, friction, gravity, inertia
from armcontrol.model.arms import get
from armcontrol.sim import RigidArm, simulate
from armcontrol.trajectory import Sinusoid

from arms_for_tests import random_arm, random_state

ROBOT = get("two_link", parameter_set="ex4.4-1")
# ex. 4.4-1: θ_d = 0.1 (sin πt, cos πt)
REFERENCE = Sinusoid.create([0.0, 0.0], amplitude=0.1, period=2.0, phase=[0.0, np.pi / 2])
ARM = random_arm(5, n=3, friction=True)


def make(model, law, kp, kv):
    extra = dict(at=np.zeros(model.n)) if law == "fixed_inertia" else {}
    return ComputedTorqueLike.create(model, kp, kv, law, **extra)


def expected_terms(model, law, q, qd, ref):
    """(M̂, N̂) of each row, from the model's separate M, V_m, G, F (independent of the class)."""

    def nonlinear(qq, vv):
        return coriolis(model, qq, vv) @ vv + gravity(model, qq) + friction(model, vv)

    eye = np.eye(model.n)
    return {
        "computed_torque": (inertia(model, q), nonlinear(q, qd)),
        "desired_computed_torque": (inertia(model, ref.q), nonlinear(ref.q, ref.qd)),
        "pd_feedforward": (
            eye,
            inertia(model, ref.q) @ ref.qdd + nonlinear(ref.q, ref.qd) - ref.qdd,
        ),
        "fixed_inertia": (inertia(model, np.zeros(model.n)), nonlinear(q, qd)),
        "pd_gravity_acceleration": (eye, gravity(model, q)),
        "pd_gravity": (eye, gravity(model, q) - ref.qdd),
        "pd_acceleration": (eye, np.zeros(model.n)),
        "pd": (eye, -ref.qdd),
    }[law]


def random_reference(seed, n):
    rng = np.random.default_rng(seed + 77)
    return Reference(rng.uniform(-2, 2, n), rng.uniform(-2, 2, n), rng.uniform(-3, 3, n))


@pytest.mark.slow
@pytest.mark.parametrize("law", LAWS)
@given(seed=st.integers(0, 10_000))
def test_torque_is_the_tables_inverse_dynamics_form(law, seed):
    q, qd, _ = random_state(ARM, seed)
    ref = random_reference(seed, ARM.n)
    kp, kv = np.diag([100.0, 60.0, 30.0]), np.array([20.0, 15.0, 10.0])
    ctl = make(ARM, law, kp, kv)
    meas = Measurement(q, qd)
    m_hat, n_hat = expected_terms(ARM, law, q, qd, ref)
    a = ref.qdd + kv * (ref.qd - qd) + kp @ (ref.q - q)
    tau = ctl.torque(0.0, meas, ref, np.zeros(0))
    np.testing.assert_allclose(tau, m_hat @ a + n_hat, rtol=1e-10, atol=1e-9)
    got_m, got_n = ctl.model_terms(meas, ref)
    np.testing.assert_allclose(got_m, m_hat, rtol=1e-10, atol=1e-10)
    np.testing.assert_allclose(got_n, n_hat, rtol=1e-10, atol=1e-9)


@pytest.mark.slow
@pytest.mark.parametrize("law", LAWS)
@given(seed=st.integers(0, 10_000))
def test_error_dynamics_form_a_equals_the_plant(law, seed):
    """ë = (I − Δ)u + Δq̈_d − δ + w against q̈ from the plant's forward dynamics, the plant a
    perturbed copy of the model and τ_d entering as M q̈ + N = τ − τ_d (4.28)."""
    plant = ARM.perturbed(0.3, seed)
    q, qd, _ = random_state(ARM, seed)
    ref = random_reference(seed, ARM.n)
    tau_d = np.random.default_rng(seed).uniform(-5, 5, ARM.n)
    ctl = make(ARM, law, 50.0, 12.0)
    meas = Measurement(q, qd)
    tau = ctl.torque(0.0, meas, ref, np.zeros(0))
    edd = ref.qdd - forward_dynamics(plant, q, qd, tau - tau_d)
    np.testing.assert_allclose(
        ctl.error_acceleration(plant, meas, ref, tau_d), edd, rtol=1e-8, atol=1e-7
    )


def steady_error(law, omega_n, duration=6.0, settle=4.0):
    ctl = make(ROBOT, law, omega_n**2, 2.0 * omega_n)
    r = simulate(
        RigidArm(ROBOT),
        ctl,
        REFERENCE,
        duration,
        q0=np.zeros(2),
        qd0=np.zeros(2),
        output_interval=0.01,
    )
    assert np.all(np.isfinite(r.error))
    e = r.error[r.t >= settle]
    return np.max(np.abs(e), axis=0), np.mean(e, axis=0), np.max(np.abs(r.error), axis=0)


@pytest.fixture(scope="module")
def runs():
    return {(law, w): steady_error(law, w) for law in LAWS for w in (10.0, 20.0)}


@pytest.mark.parametrize("law", LAWS)
def test_each_law_tracks_the_sinusoid_with_bounded_error(runs, law):
    for w in (10.0, 20.0):
        steady, _, whole = runs[law, w]
        # bounded: far below the 0.1 rad amplitude except the classical PD's gravity offset
        limit = 0.5 if law in ("pd", "pd_acceleration") else 0.08
        assert np.all(whole < 0.2 + limit) and np.all(steady < limit), (law, w, steady)


def test_model_based_laws_track_exactly_or_nearly(runs):
    """Exact model: computed torque and its desired-trajectory form converge to e = 0 (Δ = δ = 0
    on the trajectory); the PD + inverse-dynamics feedforward and a constant M̂ leave ~1e-4 rad."""
    for law in ("computed_torque", "desired_computed_torque"):
        assert np.all(runs[law, 10.0][0] < 1e-5)
    for law in ("pd_feedforward", "fixed_inertia"):
        assert np.all(runs[law, 10.0][0] < 5e-4)


def test_ordering_computed_torque_then_pd_gravity_then_classical_pd(runs):
    """Ex. 4.4-3 vs 4.4-4 (and 'still worse than PD-gravity with the same gains'): at equal gains
    model-based ≺ PD-gravity(+acceleration) ≺ classical PD, and each shrinks as ω_n grows."""
    for w in (10.0, 20.0):
        model_based = max(
            runs[law, w][0].max()
            for law in (
                "computed_torque",
                "desired_computed_torque",
                "pd_feedforward",
                "fixed_inertia",
            )
        )
        gravity_laws = [runs[law, w][0] for law in ("pd_gravity_acceleration", "pd_gravity")]
        classical = [runs[law, w][0] for law in ("pd_acceleration", "pd")]
        assert model_based < 0.1 * min(g.min() for g in gravity_laws)
        for g in gravity_laws:
            for c in classical:
                assert np.all(g < 0.5 * c)
        # acceleration feed-forward helps each family
        assert np.all(gravity_laws[0] < gravity_laws[1])
        assert np.all(classical[0] < classical[1])
    for law in LAWS[4:]:
        assert np.all(runs[law, 20.0][0] < 0.5 * runs[law, 10.0][0])


def test_gravity_offset_of_classical_pd_and_the_notes_numbers(runs):
    """Classical PD has a DC (gravity) error, PD-gravity's mean is ≈ 0 (ex. 4.4-3/4.4-4 text).
    The values match notes-ch4's [computed here] runs (10 s there, 6 s here; same last-2-s
    statistics): PD-gravity ω_n = 10 max|e| (0.0702, 0.0285); PD (0.330, 0.112), mean
    (0.278, 0.091) — an independent simulation, not a book value."""
    steady, mean, _ = runs["pd_gravity", 10.0]
    np.testing.assert_allclose(steady, [0.0702, 0.0285], rtol=0.03)
    assert np.all(np.abs(mean) < 0.01 * steady)
    steady, mean, _ = runs["pd", 10.0]
    np.testing.assert_allclose(steady, [0.330, 0.112], rtol=0.03)
    np.testing.assert_allclose(mean, [0.278, 0.091], rtol=0.03)
    assert np.all(runs["pd", 20.0][1] < 0.5 * mean)  # offset ∝ 1/k_p roughly (4.97)


@pytest.mark.slow
def test_pd_gravity_row_is_the_pd_gravity_controller():
    ctl, ref = make(ROBOT, "pd_gravity", 100.0, 20.0), REFERENCE(0.3)
    meas = Measurement(np.array([0.2, -0.1]), np.array([0.5, 0.3]))
    np.testing.assert_allclose(
        ctl.torque(0.0, meas, ref, np.zeros(0)),
        PDGravity.create(ROBOT, 100.0, 20.0).torque(0.0, meas, ref, np.zeros(0)),
        rtol=1e-12,
    )


def test_bad_inputs_are_refused_with_the_field_named():
    with pytest.raises(ValueError, match="law must be one of"):
        ComputedTorqueLike.create(ROBOT, 100, 20, "pid")
    with pytest.raises(ValueError, match="exactly one of inertia_estimate"):
        ComputedTorqueLike.create(ROBOT, 100, 20, "fixed_inertia")
    with pytest.raises(ValueError, match="symmetric positive definite"):
        ComputedTorqueLike.create(ROBOT, 100, 20, "fixed_inertia", inertia_estimate=-np.eye(2))
    with pytest.raises(ValueError, match="only used by law 'fixed_inertia'"):
        ComputedTorqueLike.create(ROBOT, 100, 20, "pd", at=[0.0, 0.0])
    with pytest.raises(ValueError, match="at must be 2"):
        ComputedTorqueLike.create(ROBOT, 100, 20, "fixed_inertia", at=[0.0])
    with pytest.raises(ValueError, match="gain kp"):
        ComputedTorqueLike.create(ROBOT, [1, 2, 3], 20)
