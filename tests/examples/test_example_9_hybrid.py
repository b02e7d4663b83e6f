"""Example 9-hybrid (quick run): hybrid position/force and hybrid impedance control of the
two-link arm against a wall, on armcontrol's environment and on MuJoCo.

Expected values and their sources (the book prints no simulation for §9.3–9.4):

* position tracking (book (9.76): ë_T + K_Tv ė_T + K_Tp e_T = 0, the error decays): max |y_d − y|
  for t ≥ 1 s below 1e-4 m on both engines (the own bound of the example's claim);
* force regulation (book (9.83)): max |f_d − f| in the steady windows below 0.05 N (armcontrol)
  and 0.25 N (MuJoCo, whose soft cone adds normal force while sliding);
* the approach speed out of contact (derived in the test, problem 9.3-3): the force row's
  command a_N = (K_Np f_d − K_Nv k_e ẋ)/k_e → 0 gives ẋ = K_Np f_d/(K_Nv k_e) = 400·10/(40·5000)
  = 0.02 m/s; the tool starts 5 mm off the wall, so it touches after about 0.005/0.02 = 0.25 s
  plus the speed-up;
* duality (book (9.93)): the capacitive wall Z_e = B_e + K_e/s with Z_fm = s + 100 has the step
  error lim_{s→0} Z_m/(Z_e + Z_m) = 0 (derived in the test);
* the impedance row yields to friction by e ≈ f_t/K_p (derived): |f_t| ≤ μ f_n = 0.1·15 N,
  so |e| ≤ 1.5/100 = 0.015 m;
* the biased sensor (derived): the true force settles at f_d − b_x + k_e(JM⁻¹Jᵀb)_x/K_Np, not at
  f_d − b_x (the example's prediction, recomputed here at the run's last sample).
"""

import numpy as np
import pytest

from armcontrol.examples import ex_9_hybrid as example
from armcontrol.examples import run as run_example
from armcontrol.model import inertia

pytestmark = pytest.mark.book

KNP, KNV, K_E, F_D = 400.0, 40.0, 5000.0, 10.0


@pytest.fixture(scope="module")
def outcome():
    return run_example("9-hybrid", quick=True)


def test_the_approach_speed_and_the_step_error_by_hand():
    assert example.KNP * F_D / (example.KNV * example.K_E) == pytest.approx(0.02)
    assert KNP * F_D / (KNV * K_E) == pytest.approx(0.02)
    # Z_m/(Z_e + Z_m) at s → 0 with Z_m = s + 100, Z_e = 20 + 5000/s: s(s + 100)/(s² + 120s + 5000)
    s = 1e-9
    assert s * (s + 100) / (s * s + 120 * s + 5000) == pytest.approx(0.0, abs=1e-9)
    z = example.step_error(example.Impedance(damping=20.0, stiffness=K_E), example.Z_FORCE, "force")
    assert z == 0.0


@pytest.mark.slow
def test_every_statement_reproduced(outcome):
    assert outcome.all_reproduced, outcome.verdict
    book = [s.key for s in outcome.statements if s.source == "book"]
    assert book == ["position_tracking", "force_regulation", "duality"]


@pytest.mark.slow
def test_both_engines_ran_the_same_law(outcome):
    a, m = outcome.results["pf"], outcome.results["mj_pf"]
    assert (a.info["loop"], m.info["loop"]) == ("compiled", "mujoco")
    # the tool's y from each run's joint angles tracks y_d = 0.3 sin(2πt/4) after 1 s (9.76)
    from armcontrol.model.kinematics import fkine_path

    arm = example.setup.two_link_arm()
    y_d = 0.3 * np.sin(2 * np.pi * a.t / 4.0)
    late = a.t >= 1.0
    for r in (a, m):
        y = fkine_path(arm, r.q)[:, 1, 3]
        assert np.abs(y[late] - y_d[late]).max() < 1e-4


@pytest.mark.slow
def test_force_and_approach(outcome):
    for key, bound in (("pf", 0.05), ("mj_pf", 0.25), ("impedance", 0.05), ("mj_impedance", 0.25)):
        r = outcome.results[key]
        w = example.windows(r.t, 4.0)
        assert np.abs(r.q_ref[w, 0] - r.contact.force[w, 0]).max() < bound, key
    r = outcome.results["pf"]
    first = r.t[np.argmax(r.contact.in_contact[:, 0])]
    before = (r.t > 0.1) & (r.t < first - 0.01)
    speed = np.median(np.gradient(r.contact.tool[:, 0], r.t)[before])
    assert speed == pytest.approx(KNP * F_D / (KNV * K_E), abs=2e-3)
    assert 0.25 < first < 0.35  # 5 mm at 0.02 m/s after the speed-up


@pytest.mark.slow
def test_impedance_yields_to_friction(outcome):
    r = outcome.results["impedance"]
    late = r.t >= 1.0
    e = np.abs(r.q_ref[late, 1] - r.contact.tool[late, 1])
    assert 0.005 < e.max() <= 0.1 * 15.0 / 100.0 + 1e-3  # e ≈ f_t/K_p ≤ μ f_n/K_p


@pytest.mark.slow
def test_the_biased_sensor(outcome):
    r = outcome.results["pf_sensor"]
    arm, task = example.setup.two_link_arm(), example.setup.wall_task()
    late = r.t >= 2.0
    J = task.state(arm, r.q[-1])["J"]
    lam_inv = J @ np.linalg.solve(inertia(arm, r.q[-1]), J.T)
    b = np.array([0.3, 0.3])
    predicted = F_D - 0.3 + K_E * (lam_inv @ b)[0] / KNP
    f = r.contact.force[late, 0].mean()
    assert f == pytest.approx(predicted, abs=0.03)  # the amplified bias (derived)
    assert abs(f - (F_D - 0.3)) > 1.0  # not f_d − b_x


@pytest.mark.slow
def test_leaving_and_mujoco_contact_mass(outcome):
    r = outcome.results["pf_leave"]
    off = ~r.contact.in_contact[:, 0] & (r.t > 1.0)
    assert off.any() and r.contact.penetration[:, 0].min() < 0  # left the wall
    back = r.t > 3.5
    assert np.abs(r.q_ref[back, 0] - r.contact.force[back, 0]).max() < 0.5  # and came back
    # MuJoCo's contact mass d/(1 − d)-scaled: d = 0.9 vs 0.01 is 9/(0.01/0.99) ≈ 891 × larger
    d9, d01 = outcome.results["mj_pf_d09"].contact_mass, outcome.results["mj_pf"].contact_mass
    assert d9 / d01 == pytest.approx(0.9 / 0.1 / (0.01 / 0.99), rel=1e-6)
