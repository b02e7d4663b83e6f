"""The triple-step paper's §4 reproduction (issue #6): quick runs of ts-4.1, ts-4.2, ts-4.3.

The paper prints figures only, no numbers. Expected values and their sources:

* the paper's claims (book): steady joint error within 1e-5 rad, settling within 1 s, no clear
  difference between payloads, triple-step more accurate and smoother than sliding mode;
* derived here: with the exact model the joint error obeys e⃛ + 53ë + 576ė + 190e = 0
  (notes-triple-step §2: K_p = 1 + k₀ + k₁k₂, K_i = k₀k₂, K_d = k₁ + k₂ with table 1's
  k = (5, 15, 38)), solved in this file from each run's initial error (:func:`_analytic`), which
  gives the settling times and the steady error of the quick 8 s run (last 3 s); d = 3 sin 2t
  enters the error through −s/(s³ + 53s² + 576s + 190)·M⁻¹; the boundary layer bounds |e| by φ/λ;
* thresholds of this file: simulated settling within 0.1 s of the derived one, steady error
  within 10 % of it (the rest is the 1 ms sampling); "no clear difference" read as within 3×
  (the example's own reading); chattering "less" than sign switching asserted with a margin of
  100× (own: the quick runs give several hundred times and more).
"""

import numpy as np
import pytest

from armcontrol.examples import EXAMPLES
from armcontrol.examples import run as run_example

pytestmark = [pytest.mark.book, pytest.mark.slow]

KP, KI, KD = 576.0, 190.0, 53.0  # notes-triple-step §2, from table 1's gains
WINDOW = 3.0  # the quick run's steady window (s): its last 3 of 8 s


@pytest.fixture(scope="module")
def lemniscate():
    return run_example("ts-4.1", quick=True)


@pytest.fixture(scope="module")
def circle():
    return run_example("ts-4.3", quick=True)


def _analytic(result) -> np.ndarray:
    """e(t) per joint of χ⃛ + K_d χ̈ + K_p χ̇ + K_i χ = 0, χ(0) = 0, χ̇(0) = e(0), χ̈(0) = ė(0)
    (e = χ̇), by the eigen-decomposition of the companion matrix."""
    A = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [-KI, -KP, -KD]])
    lam, V = np.linalg.eig(A)
    e0 = result.q_ref[0] - result.q[0]
    ed0 = result.qd_ref[0] - result.qd[0]
    x0 = np.stack([np.zeros(3), e0, ed0])  # (3 states, 3 joints)
    c = np.linalg.solve(V, x0)
    modes = np.exp(np.outer(result.t, lam))  # (N, 3 modes)
    return np.real(modes @ (V[1][:, None] * c))


def _settling(t, e, tol=1e-3) -> np.ndarray:
    """Per joint, the last instant with |e_i| > tol (inf if still outside at the end)."""
    out = np.empty(e.shape[1])
    for i in range(e.shape[1]):
        k = np.flatnonzero(np.abs(e[:, i]) > tol)
        out[i] = t[0] if k.size == 0 else (np.inf if k[-1] == t.size - 1 else t[k[-1]])
    return out


def _steady(result) -> float:
    return float(np.abs(result.error[result.t >= result.t[-1] - WINDOW]).max())


def _total_variation(result) -> float:
    return float(np.abs(np.diff(result.torque, axis=0)).sum())


def test_registered():
    assert {"ts-4.1", "ts-4.2", "ts-4.3"} <= set(EXAMPLES)


def test_settling_is_the_slow_poles_not_one_second(lemniscate):
    """Claim: settling within 1 s. Derived: the slow pole −0.340 makes it take seconds."""
    r = lemniscate.results["fig2_0kg"]
    predicted = _settling(r.t, _analytic(r))
    simulated = _settling(r.t, r.error)
    assert np.all(predicted > 3.0)  # derived: e^{−0.34 t} from a 0.25 rad initial error
    np.testing.assert_allclose(simulated, predicted, atol=0.1)
    assert not lemniscate.statement("settle_1s").reproduced
    poles = lemniscate.statement("poles_settling")
    assert poles.reproduced and poles.source == "derived"


def test_steady_error_is_the_slow_poles_tail_not_1e5(lemniscate):
    r = lemniscate.results["fig2_0kg"]
    analytic = _analytic(r)
    late = r.t >= r.t[-1] - WINDOW
    expected = float(np.abs(analytic[late]).max())
    assert expected > 1e-4  # derived: the tail still ≫ the paper's 1e-5 rad after 8 s
    assert _steady(r) == pytest.approx(expected, rel=0.1)
    assert not lemniscate.statement("steady_1e5").reproduced
    # the whole error follows the analytic one to 1 % of the initial error (the claim's bound)
    assert np.abs(r.error - analytic).max() <= 0.01 * np.abs(r.error[0]).max()
    assert lemniscate.statement("analytic_error").reproduced


def test_a_payload_known_to_the_controller_changes_nothing(lemniscate):
    """Derived: with the payload in the model the loop is the same linear error dynamics."""
    r0 = lemniscate.results["fig2_0kg"]
    r10 = lemniscate.results["fig2_10kg_known"]
    assert np.abs(r0.error - r10.error).max() < 1e-3 * np.abs(r0.error).max()
    assert lemniscate.statement("same_payload_known").reproduced


def test_an_unknown_payload_is_not_rejected(lemniscate):
    """The integral removes constant errors only: the unknown payload's error persists (own
    margin 5×; the runs give over 10×)."""
    unknown = lemniscate.results["fig2_10kg_unknown"]
    known = lemniscate.results["fig2_10kg_known"]
    assert _steady(unknown) > 5 * _steady(known)
    assert not lemniscate.statement("same_payload_unknown").reproduced


def test_the_steady_error_hardly_depends_on_the_start(lemniscate):
    """Figs. 3–4: from each start the steady errors lie within 3× (the example's reading of
    "independent of the initial value"), for the payload unknown and known."""
    for kind in ("unknown", "known"):
        errors = [_steady(lemniscate.results[f"fig{k}_10kg_{kind}"]) for k in (2, 3, 4)]
        assert max(errors) <= 3.0 * min(errors)
        assert lemniscate.statement(f"start_independent_{kind}").reproduced


def test_the_verdict_table_is_generated(lemniscate):
    text = lemniscate.verdict
    assert "REPRODUCED" in text and "NOT REPRODUCED" in text
    table = lemniscate.table()
    for quantity in ("steady max |e_i|", "settling time to 1e-05", "peak |τ_i|", "total variation"):
        assert quantity in table


def test_triple_step_chatters_far_less_than_sign_sliding_mode(circle):
    for situation in ("0kg", "10kg"):
        tv_ts = _total_variation(circle.results[f"ts_{situation}"])
        assert 100 * tv_ts < _total_variation(circle.results[f"smc_sign_{situation}"])
        assert circle.statement(f"tv_{situation}_smc_sign").reproduced


def test_every_comparison_line_agrees_with_the_runs(circle):
    """Each line of §4.3 (TS better than a baseline: smaller settling time to 1e-3 rad, steady
    error or control total variation) recomputed here from the logged errors and torques."""
    from armcontrol.examples.triple_step.circle import lines

    measures = {
        "settle": lambda r: float(_settling(r.t, r.error).max()),
        "steady": _steady,
        "reject": _steady,
        "tv": _total_variation,
    }
    checked = 0
    for line in lines():
        f = measures[line.key.split("_")[0]]
        ts = f(circle.results[f"ts_{line.situation}"])
        other = f(circle.results[f"{line.baseline}_{line.situation}"])
        assert circle.statement(line.key).reproduced == (ts < other), line.key
        checked += 1
    assert checked == 14  # (3 claims × 2 situations + the disturbance claim) × 2 baselines


def test_boundary_layer_baseline_holds_its_ultimate_bound(circle):
    """Sliding mode with sat(s/φ): |s_i| ≤ φ ⇒ |e_i| ≤ φ/λ ultimately (10 kg unknown)."""
    from armcontrol.examples.triple_step.baseline import LAMBDA, design_gain

    _, phi = design_gain()
    assert _steady(circle.results["smc_bl_10kg"]) <= phi / LAMBDA


def test_disturbance_error_of_triple_step_is_the_linear_prediction(circle):
    """d = 3 sin 2t enters as M⁻¹d; the error's amplitude is |H(2j)|·|M⁻¹d| with
    H(s) = s/(s³ + 53s² + 576s + 190) — within a factor 2 (M varies along the path)."""
    from armcontrol.model import inertia
    from armcontrol.model.arms.triple_step import triple_step_arm

    r = circle.results["ts_0kg_d"]
    clean = circle.results["ts_0kg"]
    late = r.t >= r.t[-1] - WINDOW
    forced = np.abs(r.error[late] - clean.error[late]).max(axis=0)
    s = 2j
    gain = abs(s / (s**3 + KD * s**2 + KP * s + KI))
    arm = triple_step_arm()
    Minv_d = np.array([np.abs(np.linalg.solve(inertia(arm, q), 3 * np.ones(3))) for q in r.q[late]])
    predicted = gain * Minv_d.max(axis=0)
    assert np.all(forced <= 2 * predicted) and np.all(forced >= 0.3 * predicted)


def test_disturbance_error_has_the_sign_of_eq_19(circle):
    """d adds to the torque (eq. (19)): with an exact model the error χ = ∫e obeys
    χ⃛ + 53χ̈ + 576χ̇ + 190χ = −M⁻¹d, so e = −H(s)M⁻¹d, H(s) = s/(s³ + 53s² + 576s + 190).
    At 2 rad/s: e_i(t) ≈ −|H(2j)|·(M⁻¹(q(t))·3·1)_i·sin(2t + ∠H(2j)). The forced error (minus
    the undisturbed run's) correlates with this prediction, not with its negative (a
    disturbance of the opposite sign, τ = u − d, gives correlation ≈ −1)."""
    from armcontrol.model import inertia
    from armcontrol.model.arms.triple_step import triple_step_arm

    r = circle.results["ts_0kg_d"]
    clean = circle.results["ts_0kg"]
    late = r.t >= r.t[-1] - WINDOW
    forced = r.error[late] - clean.error[late]
    H = 2j / ((2j) ** 3 + KD * (2j) ** 2 + KP * 2j + KI)
    arm = triple_step_arm()
    amplitude = np.array([np.linalg.solve(inertia(arm, q), 3 * np.ones(3)) for q in r.q[late]])
    predicted = -abs(H) * amplitude * np.sin(2 * r.t[late] + np.angle(H))[:, None]
    for i in range(3):
        assert np.corrcoef(forced[:, i], predicted[:, i])[0, 1] > 0.9


def test_the_circle_run_follows_the_analytic_error_too(circle):
    r = circle.results["ts_0kg"]
    assert np.abs(r.error - _analytic(r)).max() <= 0.01 * np.abs(r.error[0]).max()
    assert circle.statement("analytic_error").reproduced


def test_the_verdict_says_the_comparisons_depend_on_the_baseline_gains(circle):
    assert any(
        "depend on its law and gains" in note and "ts-variants" in note for note in circle.notes
    )


def test_figures_are_written(tmp_path):
    out = run_example("ts-4.2", out_dir=tmp_path, quick=True)
    assert len(out.files) == 4
    for path in out.files:
        assert path.stat().st_size > 5000 and path.read_bytes()[:4] == b"\x89PNG"
    # the helix from the same start settles with the same slow pole: not within 1 s
    r = out.results["helix_0kg"]
    assert np.all(_settling(r.t, r.error) > 1.0)
    assert not out.statement("settle_1s").reproduced
