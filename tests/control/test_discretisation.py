"""Euler and bilinear digital versions of a continuous compensator (book §4.5.1, (4.110)–(4.111)).

Proves: discretise() matches scipy and the closed forms (Φ = I + TA, …; Tustin with
W = (I − TA/2)⁻¹) on random systems; K_d(z) = K(s(z)) with s = (z − 1)/T (Euler) and
s = (2/T)(z − 1)/(z + 1) (Tustin) at random z; Tustin maps stable poles into the unit disc;
and a PD-lead outer loop of computed torque, discretised either way and run digitally on the
ex. 4.4-1 two-link arm, reproduces the continuous closed-loop error (analytic, by expm) with an
error that is O(T) (halving T halves it).
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.linalg import expm
from scipy.signal import cont2discrete

from armcontrol.control import DigitalLTIController, StateSpace, discretise, pd_lead
from armcontrol.model.arms import get
from armcontrol.sim import RigidArm, simulate
from armcontrol.trajectory import Reference

ROBOT = get("two_link", parameter_set="ex4.4-1")


def random_system(seed, nx=3, nu=2, ny=2, stable=False) -> StateSpace:
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(nx, nx))
    if stable:
        A -= (np.max(np.linalg.eigvals(A).real) + 0.5) * np.eye(nx)
    return StateSpace.create(A, rng.normal(size=(nx, nu)), rng.normal(size=(ny, nx)),
                             rng.normal(size=(ny, nu)))  # fmt: skip


@pytest.mark.slow
@settings(max_examples=30)
@given(
    seed=st.integers(0, 10_000),
    T=st.floats(1e-3, 0.2),
    method=st.sampled_from(["euler", "bilinear"]),
)
def test_matches_scipy_and_closed_forms(seed, T, method):
    c = random_system(seed)
    d = discretise(c, T, method)
    ref = cont2discrete((c.A, c.B, c.C, c.D), T, method=method)
    for mine, theirs in zip((d.A, d.B, d.C, d.D), ref[:4], strict=True):
        assert np.allclose(mine, theirs, rtol=1e-12, atol=1e-12)
    eye = np.eye(c.states)
    if method == "euler":
        closed = (eye + T * c.A, T * c.B, c.C, c.D)
    else:
        W = np.linalg.inv(eye - T * c.A / 2)
        closed = (W @ (eye + T * c.A / 2), T * W @ c.B, c.C @ W, c.D + T / 2 * c.C @ W @ c.B)
    for mine, expected in zip((d.A, d.B, d.C, d.D), closed, strict=True):
        assert np.allclose(mine, expected, rtol=1e-9, atol=1e-9)
    assert d.period == T


@settings(max_examples=30)
@given(
    seed=st.integers(0, 10_000),
    T=st.floats(1e-3, 0.2),
    method=st.sampled_from(["euler", "bilinear"]),
)
def test_discrete_transfer_is_continuous_at_substituted_s(seed, T, method):
    c = random_system(seed)
    d = discretise(c, T, method)
    rng = np.random.default_rng(seed + 1)
    z = complex(*rng.normal(size=2)) + 1.5  # a generic point away from z = −1
    s = (z - 1) / T if method == "euler" else 2 / T * (z - 1) / (z + 1)
    assert np.allclose(d.frequency_response(z), c.frequency_response(s), rtol=1e-7, atol=1e-9)


@pytest.mark.slow
@settings(max_examples=20)
@given(seed=st.integers(0, 10_000), T=st.floats(1e-3, 2.0))
def test_bilinear_maps_stable_poles_into_unit_disc(seed, T):
    d = discretise(random_system(seed, stable=True), T, "bilinear")
    assert np.max(np.abs(np.linalg.eigvals(d.A))) < 1.0


KP, KD, POLE = 100.0, 20.0, 50.0
E0 = np.array([0.1, -0.05])  # q_d − q(0), set point, arm at rest


def continuous_error(t: np.ndarray) -> np.ndarray:
    """Analytic e(t) of ë = −v, v = K(s) e with the continuous PD-lead (exact CT, per joint)."""
    c = pd_lead(KP, KD, POLE)
    a, b, cc, dd = c.A[0, 0], c.B[0, 0], c.C[0, 0], c.D[0, 0]
    # state [e, ė, x]: ẋ = a x + b e, ë = −v = −(cc x + dd e)
    Acl = np.array([[0.0, 1.0, 0.0], [-dd, 0.0, -cc], [b, 0.0, a]])
    step = expm(Acl * (t[1] - t[0]))  # t is a uniform grid from 0
    X = np.empty((t.size, 3, 2))
    X[0] = np.vstack([E0, np.zeros(2), np.zeros(2)])
    for k in range(1, t.size):
        X[k] = step @ X[k - 1]
    return X[:, 0, :]


def digital_error(T: float, method: str):
    comp = discretise(pd_lead(KP, KD, POLE, n=2), T, method)
    ctl = DigitalLTIController.create(comp, 2, model=ROBOT)
    qd_ = np.array([0.3, 0.4])

    def ref(t, order=0):
        return Reference(qd_, np.zeros(2), np.zeros(2))

    res = simulate(RigidArm(ROBOT), ctl, ref, 1.0, q0=qd_ - E0, period=T, substeps=4)
    return res.t, res.error


@pytest.mark.slow
@pytest.mark.parametrize("method", ["euler", "bilinear"])
def test_digital_pd_lead_converges_to_continuous_response(method):
    errs = []
    for T in (4e-3, 2e-3, 1e-3):
        t, e = digital_error(T, method)
        errs.append(np.max(np.abs(e - continuous_error(t))))
    peak = np.max(np.abs(E0))
    assert errs[-1] < 0.02 * peak  # close to the continuous design
    # O(T): each halving of T about halves the error
    for coarse, fine in zip(errs[:-1], errs[1:], strict=True):
        assert 1.6 < coarse / fine < 2.5


@pytest.mark.slow
def test_sign_gives_the_continuous_design_and_not_its_mirror():
    """Sanity of the oracle: the error decays (stable), and the digital run follows it."""
    t, e = digital_error(1e-3, "bilinear")
    assert np.max(np.abs(e[t > 0.8])) < 0.05 * np.max(np.abs(E0))


def test_pd_lead_tends_to_pd():
    c = pd_lead(KP, KD, 1e6)
    w = 3.0j
    assert np.isclose(c.frequency_response(w)[0, 0], KP + KD * w, rtol=1e-4)


def test_refuses_bad_input():
    c = pd_lead(KP, KD, POLE)
    with pytest.raises(ValueError, match="method"):
        discretise(c, 1e-3, "zoh-ish")
    with pytest.raises(ValueError, match="period"):
        discretise(c, 0.0)
    with pytest.raises(ValueError, match="continuous"):
        DigitalLTIController.create(c, 1)
    with pytest.raises(ValueError, match="inputs"):
        DigitalLTIController.create(discretise(c, 1e-3), 2)
    with pytest.raises(ValueError, match="pole"):
        pd_lead(KP, KD, -1.0)
    with pytest.raises(ValueError, match="square"):
        StateSpace.create(np.ones((2, 3)), np.ones((2, 1)), np.ones((1, 2)), np.ones((1, 1)))
    ctl = DigitalLTIController.create(discretise(c, 1e-3), 1)
    assert ctl.continuous is False


def test_takes_python_control_systems():
    """A python-control system goes in as it is: discretise(ct.ss(...)) equals discretise of
    the same matrices, a transfer function is converted, and a discrete python-control system
    drives DigitalLTIController (the interface python-control users have)."""
    import control as ct

    c = pd_lead(KP, KD, POLE)
    mine = discretise(c, 1e-3, "bilinear")
    theirs = discretise(ct.ss(c.A, c.B, c.C, c.D), 1e-3, "bilinear")
    for a, b in zip((mine.A, mine.B, mine.C, mine.D), (theirs.A, theirs.B, theirs.C, theirs.D),
                    strict=True):  # fmt: skip
        np.testing.assert_array_equal(a, b)
    # the PD-lead as a transfer function: same frequency response, k_p + k_d N s/(s + N)
    tf = ct.tf([KP + KD * POLE, KP * POLE], [1.0, POLE])
    from_tf = discretise(tf, 1e-3, "bilinear")
    z = 0.7 + 0.2j
    np.testing.assert_allclose(from_tf.frequency_response(z), mine.frequency_response(z),
                               rtol=1e-12)  # fmt: skip
    ctl = DigitalLTIController.create(mine.to_control(), 1)
    assert ctl.compensator.period == 1e-3
    with pytest.raises(TypeError, match="StateSpace"):
        discretise("not a system", 1e-3)
