"""ts-variants: the triple-step verdicts do not hinge on the choices the paper leaves open."""

import numpy as np
import pytest

from armcontrol.examples import get

pytestmark = [pytest.mark.book, pytest.mark.slow]


@pytest.fixture(scope="module")
def outcome():
    return get("ts-variants").run(quick=True)


def test_no_alternative_rescues_the_settling_and_accuracy_claims(outcome):
    assert not outcome.statement("settling within 1 s").reproduced
    assert not outcome.statement("steady joint error within 1e-5 rad").reproduced
    assert not outcome.statement("a 10 kg payload unknown").reproduced


def test_the_arm_reading_does_not_move_the_error_poles(outcome):
    assert outcome.statement("P2 rigid rods: the settling time").reproduced
    r0, r2 = outcome.results["P0 (reference)"], outcome.results["P2 rigid rods"]
    # the exact-model loop is linear whatever the inertias: the same error to sampling accuracy
    assert abs(r0.error - r2.error).max() < 0.02 * abs(r0.error).max()


def test_quick_run_leaves_out_the_expensive_variants(outcome):
    assert "10 kHz control" not in outcome.results and "continuous control" not in outcome.results
    assert "start on branch θ'_2" in outcome.results


def _steady(result, window=3.0) -> float:
    late = result.t >= result.t[-1] - window
    return float(np.abs(result.error[late]).max())


def _total_variation(result) -> float:
    """Σ_i Σ_k |τ_i(t_k+1) − τ_i(t_k)|, computed here from the logged torques."""
    return float(np.abs(np.diff(result.torque, axis=0)).sum())


def test_d_on_the_torque_and_on_qdd_push_the_same_way(outcome):
    """Both disturbance runs add +d (eq. (19)); M(q) is of order 1 kg m², so their forced
    responses (the error minus the undisturbed circle's, over the last 3 s) nearly coincide:
    correlation above 0.9 on every joint (with opposite signs it would be about −1)."""
    clean = outcome.results["circle TS 0 kg"]
    late = clean.t >= clean.t[-1] - 3.0
    forced = {
        name: outcome.results[name].error[late] - clean.error[late]
        for name in ("circle, d on τ", "circle, d on q̈")
    }
    for i in range(3):
        assert (
            np.corrcoef(forced["circle, d on τ"][:, i], forced["circle, d on q̈"][:, i])[0, 1] > 0.9
        )


def test_the_baseline_runs_under_both_documented_gain_choices(outcome):
    """baseline.py: the notes' gain is stronger on every joint; ts-4.3's 14 comparison lines
    are each judged under both choices."""
    from armcontrol.examples.triple_step.baseline import design_gain

    (k_a, phi_a), (k_b, phi_b) = design_gain("5.116"), design_gain("notes")
    assert np.all(k_b > k_a) and phi_b > phi_a
    lines = [s for s in outcome.statements if s.text.startswith("ts-4.3 ")]
    assert len(lines) == 14  # (3 claims × 2 situations + 1 disturbance claim) × 2 baselines
    assert all("K from (5.116)" in s.measured and "K from the notes" in s.measured for s in lines)


def test_which_ts_4_3_lines_depend_on_the_gain_choice(outcome):
    """Expected from the laws (issue #11): a stronger switching gain widens the sampled sign
    law's chattering band (∝ K T, so its steady error grows) and raises the boundary-layer
    law's torque variation (φ ∝ K); so "TS tracks faster than SMC-sign" and "TS chatters less
    than SMC-BL" flip, while "TS chatters less than SMC-sign" holds under both. Measured here
    from the runs, the statements must agree."""
    R = outcome.results
    ts = {label: R[f"circle TS {label}"] for label in ("0 kg", "10 kg")}
    sign = {g: R[f"circle SMC-sign 0 kg [{g}]"] for g in ("5.116", "notes")}
    assert _steady(sign["notes"]) > 2 * _steady(sign["5.116"])
    # TS at 0 kg settles to 1e-3 rad within the quick run; the stronger sign law never does
    assert _steady(ts["0 kg"]) < 1e-3 < _steady(sign["notes"])
    for label in ("0 kg", "10 kg"):
        bl = {g: R[f"circle SMC-BL {label} [{g}]"] for g in ("5.116", "notes")}
        tv_ts = _total_variation(ts[label])
        assert _total_variation(bl["5.116"]) < tv_ts < _total_variation(bl["notes"])
        line = f'ts-4.3 "{label}: triple-step chatters less (control total variation) than SMC-BL"'
        assert not outcome.statement(line).reproduced  # depends on the choice
        sign_line = f'ts-4.3 "{label}: triple-step chatters less (control total variation) than '
        assert outcome.statement(sign_line + 'SMC-sign"').reproduced  # holds under both
    faster = 'ts-4.3 "0 kg: triple-step tracks faster (settling to 1e-3 rad) than SMC-sign"'
    assert not outcome.statement(faster).reproduced
