"""Sliding-mode controllers (thm 5.3-2, 5.3-3, Young): reaching, sliding, boundary layer.

Sign variants run in digital mode (zero-order hold, T = 10⁻⁴ s): the ideal sliding mode becomes
a chatter of width O(k T/μ_min) about s = 0, which the checks allow for explicitly.
"""

import math

import numpy as np
import pytest

from armcontrol.control.base import Measurement
from armcontrol.control.robust.bounds import (
    ReferenceBounds,
    elementwise_bounds,
    inertia_eigenvalue_bounds,
)
from armcontrol.control.robust.nominal_model import ConstantInertiaNominal
from armcontrol.control.robust.sliding_mode import (
    ChenSlidingMode,
    SlotineSlidingMode,
    YoungSetPointVSS,
    design_switching_gain,
    reaching_time_bound,
    sliding_lyapunov,
    sliding_variables,
)
from armcontrol.model import inertia, two_velocity
from armcontrol.model.arms.two_link import two_link_planar
from armcontrol.sim import RigidArm, simulate
from armcontrol.sim.metrics import control_total_variation
from armcontrol.trajectory import Sinusoid

ARM = two_link_planar("ex5.2-1")
NOMINAL_ARM = ARM.replace_link(1, mass=1.2)  # the controller believes m2 = 1.2 kg
REF = Sinusoid.create([0.0, 0.0], 1.0, 2 * math.pi, phase=[0.0, math.pi / 2])
LAM = 5.0
Q0 = np.array([0.0, 1.0])
QD0 = np.array([1.5, -0.5])  # ė(0) = (−0.5, 0.5): s(0) ≠ 0, e(0) = 0
BOUNDS = elementwise_bounds(ARM, NOMINAL_ARM, samples=1024)
MU_MIN, MU_MAX = inertia_eigenvalue_bounds(ARM, samples=1024)
BETA = 2.0
E_BOX, ED_BOX = 0.2, 1.0
K = design_switching_gain(
    BOUNDS, ReferenceBounds.create(1.0, 1.0, 2), LAM, BETA, error_bound=E_BOX, rate_bound=ED_BOX
)


def _s(res):
    return res.error_rate + LAM * res.error


@pytest.mark.slow
def test_sign_convention_and_law():
    """s = ė + Λe = q̇_r − q̇; with the exact model τ = Mq̈_r + V_m q̇_r + G + K sgn(s)."""
    c = SlotineSlidingMode.create(ARM, LAM, [3.0, 4.0])
    rng = np.random.default_rng(0)
    q, qd = rng.normal(size=2), rng.normal(size=2)
    ref = REF(0.7)
    v = sliding_variables(Measurement(q, qd), ref, c.lam)
    assert np.allclose(v.s, v.qr_dot - qd)
    assert np.allclose(v.qr_ddot, ref.qdd + LAM * (ref.qd - qd))
    tau = c.torque(0.7, Measurement(q, qd), ref, np.zeros(0))
    expect = two_velocity(ARM, q, qd, v.qr_dot, v.qr_ddot) + np.array([3.0, 4.0]) * np.sign(v.s)
    assert np.allclose(tau, expect)


def test_bad_gains_are_refused():
    with pytest.raises(ValueError, match=r"gain lam = \[1.0, -1.0\]: must be > 0"):
        SlotineSlidingMode.create(ARM, [1.0, -1.0], 1.0)
    with pytest.raises(ValueError, match="diagonal"):
        SlotineSlidingMode.create(ARM, LAM, [[1.0, 0.1], [0.1, 1.0]])
    with pytest.raises(ValueError, match="width"):
        SlotineSlidingMode.create(ARM, LAM, 1.0, "saturation")
    with pytest.raises(ValueError, match="τ⁺ > τ⁻"):
        YoungSetPointVSS.create([1.0, 1.0], [2.0, 0.0], LAM)


@pytest.fixture(scope="module")
def sign_run():
    c = SlotineSlidingMode.create(NOMINAL_ARM, LAM, K, "sign")
    return simulate(RigidArm(ARM), c, REF, 1.2, q0=Q0, qd0=QD0, period=1e-4, substeps=1)


@pytest.mark.slow
def test_reaching_time_and_exponential_sliding(sign_run):
    """Thm 5.3-2: with k_i from (5.116), s reaches 0 by √(2λmax V(0))/min β, then e ~ e^{−λt}."""
    res, T = sign_run, 1e-4
    s = _s(res)
    # the motion stays in the design box, so (5.116) holds along it
    assert np.abs(res.error).max() <= E_BOX and np.abs(res.error_rate).max() <= ED_BOX
    band = 2.0 * float(K.max()) * T / MU_MIN  # digital chatter width of s
    v0 = sliding_lyapunov(inertia(ARM, Q0), s[0])
    t_bound = reaching_time_bound(MU_MAX, v0, BETA)
    inside = np.all(np.abs(s) <= band, axis=1)
    k_r = int(np.argmax(inside))
    assert inside[k_r] and res.t[k_r] <= t_bound
    assert res.t[k_r] > 0.01  # a real reaching phase
    assert np.all(np.abs(s[k_r:]) <= band)  # stays on the (digital) surface
    dt = res.t[k_r:] - res.t[k_r]
    envelope = np.abs(res.error[k_r]) * np.exp(-LAM * dt)[:, None] + band / LAM
    assert np.all(np.abs(res.error[k_r:]) <= envelope + 1e-9)
    assert np.abs(res.error[-1]).max() < 0.1 * np.abs(res.error[k_r]).max() + band / LAM


@pytest.fixture(scope="module")
def layer_runs():
    out = {}
    for phi in (0.1, 0.03, 0.01):
        c = SlotineSlidingMode.create(NOMINAL_ARM, LAM, K, "saturation", width=phi)
        out[phi] = simulate(
            RigidArm(ARM), c, REF, 1.5, q0=Q0, qd0=QD0, output_interval=1e-3, substeps=4
        )
    return out


def test_boundary_layer_ultimate_bound_shrinks_with_phi(layer_runs):
    """sat(s/φ): ultimately |s_i| ≤ φ ⇒ |e_i| ≤ φ/λ_i + a decaying term; the bound ↓ with φ."""
    finals = []
    for phi, res in layer_runs.items():
        s = _s(res)
        inside = np.all(np.abs(s) <= phi, axis=1)
        k_r = int(np.argmax(inside))
        assert inside[k_r] and np.all(inside[k_r:])
        dt = res.t[k_r:] - res.t[k_r]
        envelope = np.abs(res.error[k_r]) * np.exp(-LAM * dt)[:, None] + phi / LAM
        assert np.all(np.abs(res.error[k_r:]) <= envelope + 1e-9)
        finals.append(np.abs(res.error[res.t >= 1.0]).max())
    assert finals[0] > finals[1] > finals[2]


def test_sign_chatters_orders_of_magnitude_more_than_both_smooth_laws():
    """Same job, same K and period T = 10⁻⁴ s: the total variation of sgn is orders of magnitude
    above sat(s/0.05) and tanh(3s). Between sat and tanh the gap is only a factor (ex. 5.3-4 test,
    book parameters φ = 0.001 vs g = 3); a layer thinner than ≈ kTλmax(M⁻¹) chatters in
    digital mode like sgn itself, so φ = 0.05 here."""
    nom = ConstantInertiaNominal.create(6.0, n=2)
    tv = {}
    for name, kw in (("sign", {}), ("saturation", {"width": 0.05}), ("tanh", {"gain": 3.0})):
        c = SlotineSlidingMode.create(nom, LAM, 75.0, name, **kw)
        res = simulate(RigidArm(ARM), c, REF, 0.6, q0=Q0, qd0=[1.0, 0.0], period=1e-4, substeps=1)
        tv[name] = control_total_variation(res).sum()
    assert tv["sign"] > 1000 * tv["saturation"] and tv["sign"] > 1000 * tv["tanh"]


def test_chen_online_gain_from_elementwise_bounds():
    """Thm 5.3-3 with the gain of (5.118): V̇ ≤ −Σβ|s| everywhere, so s reaches the layer and
    stays (no design box needed)."""
    c = ChenSlidingMode.create(NOMINAL_ARM, LAM, BETA, "saturation", width=0.02, bounds=BOUNDS)
    m = Measurement(Q0, QD0)
    v = sliding_variables(m, REF(0.0), c.lam)
    assert np.allclose(c.switching_gain(m, v), BETA + BOUNDS.uncertainty(QD0, v.qr_dot, v.qr_ddot))
    res = simulate(RigidArm(ARM), c, REF, 1.0, q0=Q0, qd0=QD0, output_interval=1e-3, substeps=4)
    s = _s(res)
    assert np.all(np.abs(s[res.t >= 0.5]) <= 0.02)


@pytest.mark.slow
def test_young_set_point_regulation():
    """(5.102)–(5.103): constant levels τ± = ±60 N·m dominate gravity; q → q_d (set point)."""
    from armcontrol.trajectory.reference import Reference

    target = np.array([0.5, 0.3])

    def setpoint(t, order=0):
        return Reference(q=target, qd=np.zeros(2), qdd=np.zeros(2))

    c = YoungSetPointVSS.create([60.0, 60.0], [-60.0, -60.0], 2.0, "saturation", width=0.05)
    res = simulate(
        RigidArm(ARM),
        c,
        setpoint,
        4.0,
        q0=[0.0, 0.0],
        qd0=[0.0, 0.0],
        output_interval=1e-3,
        substeps=4,
    )
    assert np.abs(res.error[-1]).max() < 0.02


def test_chattering_is_set_by_the_layer_slope_not_the_function():
    """The issue's ordering sign ≫ saturation ≫ tanh holds for the book's parameters (ex. 5.3-2
    and 5.3-4: sat(s/0.001) against tanh(3s), K = 75): the thin layer chatters at T = 10⁻⁴ s
    almost like sgn. At the same slope (φ = 1/g) sat and tanh chatter alike."""
    nom = ConstantInertiaNominal.create(6.0, n=2)

    def tv(name, **kw):
        c = SlotineSlidingMode.create(nom, LAM, 75.0, name, **kw)
        res = simulate(RigidArm(ARM), c, REF, 0.6, q0=Q0, qd0=[1.0, 0.0], period=1e-4, substeps=1)
        return control_total_variation(res).sum()

    sign, sat_book, tanh_book = tv("sign"), tv("saturation", width=1e-3), tv("tanh", gain=3.0)
    assert sign >= sat_book > 1000 * tanh_book
    sat_wide, tanh_same = tv("saturation", width=0.05), tv("tanh", gain=20.0)
    assert 0.5 < sat_wide / tanh_same < 2.0
