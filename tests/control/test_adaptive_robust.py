"""The adaptive robust controller (表 7.3.1, book §7.3).

Proven here: the kernel is (7.72)–(7.78) (both forms); ‖v_R‖ ≤ ρ̂ and rᵀv_R ≥ ρ̂‖r‖ − ε, the
two facts the proof uses; the corrected error system (7.81) and V̇ ≤ −rᵀK_v r (7.90) with the
corrected V (7.82) at random states of an arm with friction and a disturbance whenever
‖w‖ ≤ Sθ (while the printed ε²/(2k_ε) term does not give it); ε(t) = ε(0)e^{−k_ε t}; θ̂ never
decreases; the refusals; the law on the PUMA 560. Ex. 7.3-1 (V along the run, the residual set)
is tests/examples/test_example_7_3_1.py; the loop equality tests/sim/test_every_law_in_both_loops.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from armcontrol.control.base import Measurement
from armcontrol.control.robust import AdaptiveRobust
from armcontrol.model import coriolis, friction, gravity, inertia
from armcontrol.model.arms import get
from armcontrol.model.arms.puma560 import nominal_configuration
from armcontrol.model.arms.two_link import two_link_planar
from armcontrol.sim import RigidArm, simulate
from armcontrol.sim.loop_parts import SimulationError
from armcontrol.trajectory import Reference, Sinusoid

ARM = two_link_planar("ex7.3-1")  # F_d q̇ = 3q̇ (7.93)


def random_state(rng, n=2):
    q, qd = rng.uniform(-2, 2, n), rng.uniform(-2, 2, n)
    ref = Reference(q=rng.uniform(-2, 2, n), qd=rng.uniform(-2, 2, n), qdd=rng.uniform(-3, 3, n))
    return Measurement(q=q, qd=qd), ref


def arc(**kw):
    kw = dict(dict(kv=[30.0, 20.0], gamma=4.0, k_eps=0.3, eps0=0.7, lam=2.0), **kw)
    return AdaptiveRobust.create(2, kw.pop("kv"), kw.pop("gamma"), kw.pop("k_eps"),
                                 kw.pop("eps0"), **kw)  # fmt: skip


@pytest.mark.slow
@pytest.mark.parametrize("per_joint", [False, True])
@pytest.mark.parametrize("weights", [None, [2.0, 0.1]])
def test_kernel_is_the_table(per_joint, weights):
    c = arc(per_joint=per_joint, weights=weights)
    d = np.ones(2) if weights is None else np.array(weights)
    rng = np.random.default_rng(0)
    for _ in range(20):
        meas, ref = random_state(rng)
        z = np.array([*rng.uniform(0, 5, 3), rng.uniform(0, 1)])
        e, ed = ref.q - meas.q, ref.qd - meas.qd
        r = ed + c.lam @ e
        ne, nr = np.linalg.norm(e), math.sqrt(r @ (d * r))  # ‖r‖_D, ‖r‖ for D = I (book)
        rho = z[0] + z[1] * ne + z[2] * nr  # ρ̂ = Sθ̂ (7.75)
        size = np.sqrt(d) * np.abs(r) if per_joint else nr
        v = d * r * rho**2 / (rho * size + z[3])  # (7.73), (7.95)
        np.testing.assert_allclose(c.torque(0.0, meas, ref, z), c.kv @ r + v, atol=1e-12)
        rate = c.state_rate(0.0, meas, ref, z)
        np.testing.assert_allclose(rate, [c.gamma * nr, c.gamma * ne * nr, c.gamma * nr**2,
                                          -c.k_eps * z[3]], atol=1e-12)  # fmt: skip
        assert c.bound_estimate(meas, ref, z) == pytest.approx(rho)


def test_the_auxiliary_term_facts_the_proof_uses():
    """‖v_R‖ ≤ ρ̂ and rᵀv_R ≥ ρ̂‖r‖ − ε (so ‖r‖ρ̂ − rᵀv_R ≤ ε in (7.87)–(7.88))."""
    c = arc()
    rng = np.random.default_rng(1)
    for _ in range(200):
        meas, ref = random_state(rng)
        z = np.array([*rng.uniform(0, 20, 3), 10.0 ** rng.uniform(-6, 1)])
        e, ed = ref.q - meas.q, ref.qd - meas.qd
        r = ed + c.lam @ e
        v = c.torque(0.0, meas, ref, z) - c.kv @ r
        rho = c.bound_estimate(meas, ref, z)
        assert np.linalg.norm(v) <= rho * (1 + 1e-12)
        assert r @ v >= rho * np.linalg.norm(r) - z[3] - 1e-12


def test_zero_bound_estimate_and_zero_error_give_no_auxiliary_torque():
    c = arc()
    meas = Measurement(q=np.array([0.1, 0.2]), qd=np.zeros(2))
    ref = Reference(q=np.array([0.1, 0.2]), qd=np.zeros(2), qdd=np.zeros(2))
    assert np.all(c.torque(0.0, meas, ref, [3.0, 1.0, 1.0, 0.0]) == 0.0)  # ε = 0, r = 0
    meas2 = Measurement(q=np.zeros(2), qd=np.zeros(2))
    np.testing.assert_allclose(c.torque(0.0, meas2, ref, [0.0, 0.0, 0.0, 0.0]),
                               c.kv @ (c.lam @ ref.q))  # fmt: skip


def test_error_system_and_lyapunov_derivative_as_corrected():
    robot = ARM
    c = arc()
    rng = np.random.default_rng(2)
    checked = 0
    for _ in range(40):
        meas, ref = random_state(rng)
        z = np.array([*rng.uniform(0, 40, 3), rng.uniform(0.01, 1)])
        td = rng.uniform(-1, 1, 2)
        tau = c.torque(0.0, meas, ref, z)
        rest = coriolis(robot, meas.q, meas.qd) @ meas.qd + gravity(robot, meas.q)
        M = inertia(robot, meas.q)
        qdd = np.linalg.solve(M, tau - rest - friction(robot, meas.qd) - td)
        e, r, qdr, qddr = c.signals(meas, ref)
        ed = ref.qd - meas.qd
        rdot = (ref.qdd - qdd) + c.lam @ ed
        w = c.uncertainty(robot, meas, ref, td)  # (7.68)
        Vm = coriolis(robot, meas.q, meas.qd)
        v_R = tau - c.kv @ r
        dF = friction(robot, qdr) - friction(robot, meas.qd)
        np.testing.assert_allclose(M @ rdot, -Vm @ r - c.kv @ r - v_R + w - dF, atol=1e-9)
        assert r @ dF >= 0  # the dissipative term (7.81) drops
        # V̇ with θ a bound of ‖w‖ here: θ = (‖w‖, 0, 0), and also θ with slack
        for slack in (0.0, 5.0):
            theta = np.array([np.linalg.norm(w) + slack, 0.0, 0.0])
            rate = c.state_rate(0.0, meas, ref, z)
            h = 1e-6
            Mdot = inertia(robot, meas.q + h * meas.qd) - inertia(robot, meas.q - h * meas.qd)
            Mdot /= 2 * h
            tt = theta - z[:3]
            Vdot = (r @ M @ rdot + 0.5 * r @ Mdot @ r - tt @ rate[:3] / c.gamma
                    + rate[3] / c.k_eps)  # fmt: skip
            assert Vdot <= -r @ c.kv @ r + 1e-6 * (1 + abs(Vdot))
            checked += 1
    assert checked == 80


def test_epsilon_decays_exactly_and_estimates_never_decrease():
    c = arc(k_eps=0.5, eps0=2.0)
    ref = Sinusoid.create([0.0, 0.0], 1.0, 2 * math.pi, phase=[0.0, 0.5 * math.pi])
    res = simulate(RigidArm(ARM), c, ref, 4.0, q0=[0, 0], qd0=[0, 0], output_interval=1e-2,
                   substeps=20)  # fmt: skip
    z = res.controller_state
    np.testing.assert_allclose(z[:, 3], 2.0 * np.exp(-0.5 * res.t), rtol=1e-10)
    assert np.all(np.diff(z[:, :3], axis=0) >= 0) and z[-1, 0] > 0


@pytest.mark.parametrize(
    "kw, match",
    [(dict(gamma=0.0), "gain gamma = 0.0: must be > 0"),
     (dict(k_eps=-1.0), "gain k_eps = -1.0: must be > 0"),
     (dict(eps0=math.nan), "gain eps0 = nan: must be a finite number > 0"),
     (dict(kv=[1.0, -1.0]), "gain kv"),
     (dict(theta0=[1.0, -1.0, 0.0]), r"gain theta0 = \[1.0, -1.0, 0.0\]: every entry must be >= 0"),
     (dict(lam=[[1, 2], [0, 1]]), "gain lam"),
     (dict(weights=[1.0, 0.0]), r"gain weights = \[1.0, 0.0\]: every entry must be > 0")],
)  # fmt: skip
def test_refuses_bad_input_naming_the_field(kw, match):
    with pytest.raises(ValueError, match=match):
        arc(**kw)


def test_runs_on_the_puma_without_a_model():
    """With joint weights D = diag M(q_n) (the wrist is 7e4 times lighter than the shoulder);
    the unweighted law (D = I) destabilises the wrist at T = 1 ms as soon as ρ̂ grows."""
    robot = get("puma560", friction=False)
    m = np.diag(inertia(robot, nominal_configuration()))
    ref = Sinusoid.create(nominal_configuration(), 0.2, 1.0)
    plant = RigidArm(robot.with_payload(2.0))
    kw = dict(period=1e-3, substeps=2, q0=ref(0.0).q, qd0=ref(0.0).qd)
    c = AdaptiveRobust.create(6, 20.0 * m, 10.0, 0.1, 1.0, lam=10.0, weights=m)
    res = simulate(plant, c, ref, 3.0, **kw)
    assert res.completed and res.info["loop"] == "compiled"
    e = np.abs(res.error)
    assert e[res.t >= 2].max() < 0.6 * e[res.t <= 1].max()
    assert np.all(np.diff(res.controller_state[:, :3], axis=0) >= 0)
    unweighted = AdaptiveRobust.create(6, 20.0 * m, 10.0, 0.1, 1.0, lam=10.0)
    with pytest.raises(SimulationError, match="simulation stopped"):
        simulate(plant, unweighted, ref, 3.0, **kw)
