"""ts-variants: the triple-step verdicts do not hinge on the choices the paper leaves open.

Expected values and their sources: the paper's 1 s and 1e-5 rad claims (book); derived here,
the exact-model loop is the linear error dynamics e⃛ + 53ë + 576ė + 190e = 0 whatever the arm
reading (notes-triple-step §2), so P0 and P2 give the same error to sampling accuracy (2 % of
the peak, this file's threshold); the settling time to 1e-3 rad of that dynamics from
Fig. 2's start is several seconds on every variant (the slow pole −0.340); and from the laws
(issue #11) the sampled sign law's chattering band grows with its gain K (∝ K T) and the
boundary layer's torque variation with φ ∝ K, so the notes' stronger gain flips some of
ts-4.3's lines and not others. Thresholds are those of the example's claims unless stated.
"""

import numpy as np
import pytest

from armcontrol.examples import run as run_example

pytestmark = [pytest.mark.book, pytest.mark.slow]

WINDOW = 3.0  # the quick run's steady window (s)


@pytest.fixture(scope="module")
def outcome():
    return run_example("ts-variants", quick=True)


def _steady(result, window=WINDOW) -> float:
    late = result.t >= result.t[-1] - window
    return float(np.abs(result.error[late]).max())


def _settle(result, tol=1e-3) -> float:
    """The last instant any joint's |e| exceeds ``tol`` (inf if at the end)."""
    k = np.flatnonzero((np.abs(result.error) > tol).any(axis=1))
    return float(result.t[0] if k.size == 0 else np.inf if k[-1] == result.t.size - 1 else
                 result.t[k[-1]])  # fmt: skip


def _total_variation(result) -> float:
    """Σ_i Σ_k |τ_i(t_k+1) − τ_i(t_k)|, computed here from the logged torques."""
    return float(np.abs(np.diff(result.torque, axis=0)).sum())


EXACT = ("p0", "p2", "com_3l4", "joint_inertia_0", "branch_2")  # the quick run's variants


def test_no_alternative_rescues_the_settling_and_accuracy_claims(outcome):
    for key in EXACT:
        r = outcome.results[key]
        assert _settle(r) > 1.0  # the paper's 1 s, judged at 1e-3 rad
        assert _steady(r) > 1e-5  # the paper's 1e-5 rad
    assert not outcome.statement("settle_1s_any").reproduced
    assert not outcome.statement("steady_1e5_any").reproduced


def test_no_reading_makes_an_unknown_payload_harmless(outcome):
    """The claim's reading: within 3× of the 0 kg steady error (own margin here: 5×)."""
    reference = _steady(outcome.results["p0"])
    for key in ("p0_10kg_unknown", "p2_10kg_unknown"):
        assert _steady(outcome.results[key]) > 5 * reference
    assert not outcome.statement("payload_harmless_any").reproduced


def test_the_arm_reading_does_not_move_the_error_poles(outcome):
    assert outcome.statement("poles_settling_p2").reproduced
    r0, r2 = outcome.results["p0"], outcome.results["p2"]
    # the exact-model loop is linear whatever the inertias: the same error to sampling accuracy
    assert abs(r0.error - r2.error).max() < 0.02 * abs(r0.error).max()


def test_quick_run_leaves_out_the_expensive_variants(outcome):
    assert "control_10khz" not in outcome.results and "continuous" not in outcome.results
    assert "branch_2" in outcome.results
    keys = [s.key for s in outcome.statements]
    assert "poles_settling_control_10khz" not in keys and "poles_settling_continuous" not in keys


def test_d_on_the_torque_and_on_qdd_push_the_same_way(outcome):
    """Both disturbance runs add +d (eq. (19)); M(q) is of order 1 kg m², so their forced
    responses (the error minus the undisturbed circle's, over the last 3 s) nearly coincide:
    correlation above 0.9 on every joint (with opposite signs it would be about −1), and their
    steady errors lie within 3× of each other (the claim's threshold)."""
    clean = outcome.results["circle_ts_0kg"]
    late = clean.t >= clean.t[-1] - WINDOW
    forced = {key: outcome.results[key].error[late] - clean.error[late]
              for key in ("d_on_torque", "d_on_qdd")}  # fmt: skip
    for i in range(3):
        assert np.corrcoef(forced["d_on_torque"][:, i], forced["d_on_qdd"][:, i])[0, 1] > 0.9
    ratio = _steady(outcome.results["d_on_qdd"]) / _steady(outcome.results["d_on_torque"])
    assert 1 / 3 < ratio < 3
    assert outcome.statement("disturbance_entry").reproduced


def test_the_baseline_runs_under_both_documented_gain_choices(outcome):
    """baseline.py: the notes' gain is stronger on every joint; ts-4.3's 14 comparison lines
    are each judged under both choices."""
    from armcontrol.examples.triple_step.baseline import design_gain

    (k_a, phi_a), (k_b, phi_b) = design_gain("5.116"), design_gain("notes")
    assert np.all(k_b > k_a) and phi_b > phi_a
    lines = [s for s in outcome.statements if s.key.startswith("gains_")]
    assert len(lines) == 14  # (3 claims × 2 situations + 1 disturbance claim) × 2 baselines
    assert all("K from (5.116)" in s.measured and "K from the notes" in s.measured for s in lines)


def test_which_ts_4_3_lines_depend_on_the_gain_choice(outcome):
    """Expected from the laws (module docstring): "TS tracks faster than SMC-sign" and "TS
    chatters less than SMC-BL" flip with the stronger gain, "TS chatters less than SMC-sign"
    holds under both. Measured here from the runs, the statements must agree."""
    R = outcome.results
    ts = {s: R[f"circle_ts_{s}"] for s in ("0kg", "10kg")}
    sign = {g: R[f"circle_smc_sign_0kg_{g}"] for g in ("k5116", "knotes")}
    assert _steady(sign["knotes"]) > 2 * _steady(sign["k5116"])
    # TS at 0 kg settles to 1e-3 rad within the quick run; the stronger sign law never does
    assert _steady(ts["0kg"]) < 1e-3 < _steady(sign["knotes"])
    assert _settle(ts["0kg"]) < np.inf and _settle(sign["k5116"]) < _settle(ts["0kg"])
    for s in ("0kg", "10kg"):
        bl = {g: R[f"circle_smc_bl_{s}_{g}"] for g in ("k5116", "knotes")}
        tv_ts = _total_variation(ts[s])
        assert _total_variation(bl["k5116"]) < tv_ts < _total_variation(bl["knotes"])
        assert not outcome.statement(f"gains_tv_{s}_smc_bl").reproduced  # depends on the choice
        for g in ("k5116", "knotes"):
            assert 100 * tv_ts < _total_variation(R[f"circle_smc_sign_{s}_{g}"])
        assert outcome.statement(f"gains_tv_{s}_smc_sign").reproduced  # holds under both
    assert not outcome.statement("gains_settle_0kg_smc_sign").reproduced
