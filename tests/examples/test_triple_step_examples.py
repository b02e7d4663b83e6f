"""The triple-step paper's §4 reproduction (issue #6): quick runs of ts-4.1, ts-4.2, ts-4.3.

The paper prints figures only, no numbers. These tests check what follows from its law, gains
and data under the documented assumptions (examples/triple_step/setup.py): the verdict is
generated from the runs, the exact-model runs follow the error poles, and the comparisons that
do not depend on the horizon (payload known vs unknown, chattering, the boundary layer's bound).
"""

import numpy as np
import pytest

from armcontrol.examples import EXAMPLES, get

pytestmark = [pytest.mark.book, pytest.mark.slow]


@pytest.fixture(scope="module")
def lemniscate():
    return get("ts-4.1").run(quick=True)


@pytest.fixture(scope="module")
def circle():
    return get("ts-4.3").run(quick=True)


def test_registered():
    assert {"ts-4.1", "ts-4.2", "ts-4.3"} <= set(EXAMPLES)


def test_settling_within_one_second_is_not_reproduced_and_the_slow_pole_says_why(lemniscate):
    """Claim: settling within 1 s. The pole −0.340 of the integral term makes it take 4–6 s."""
    assert not lemniscate.statement("Fig. 2 (payload 0 and 10 kg): settling").reproduced
    poles = lemniscate.statement("fig2 0 kg: the settling time")
    assert poles.reproduced and poles.source == "derived"
    assert lemniscate.statement("fig2 0 kg: with the exact model").reproduced


def test_a_payload_known_to_the_controller_changes_nothing(lemniscate):
    r0 = lemniscate.results["fig2 0 kg"]
    r10 = lemniscate.results["fig2 10 kg (known)"]
    assert np.abs(r0.error - r10.error).max() < 1e-3 * np.abs(r0.error).max()
    assert lemniscate.statement(
        "Fig. 2: no clear difference between payload 0 and 10 kg, payload known"
    ).reproduced


def test_an_unknown_payload_is_not_rejected(lemniscate):
    """The integral removes constant errors only: the unknown payload's error persists."""
    unknown = lemniscate.results["fig2 10 kg (plant only)"]
    known = lemniscate.results["fig2 10 kg (known)"]
    late = unknown.t >= unknown.t[-1] - 3.0
    assert np.abs(unknown.error[late]).max() > 5 * np.abs(known.error[late]).max()
    assert not lemniscate.statement(
        "Fig. 2: no clear difference between payload 0 and 10 kg, payload unknown"
    ).reproduced


def test_the_verdict_table_is_generated(lemniscate):
    text = lemniscate.verdict
    assert "REPRODUCED" in text and "NOT REPRODUCED" in text
    table = lemniscate.table()
    for quantity in ("steady max |e_i|", "settling time to 1e-05", "peak |τ_i|", "total variation"):
        assert quantity in table


def test_triple_step_chatters_far_less_than_sign_sliding_mode(circle):
    for label in ("0 kg", "10 kg"):
        assert circle.statement(
            f"{label}: triple-step chatters less (control total variation) than SMC-sign"
        ).reproduced


def test_boundary_layer_baseline_holds_its_ultimate_bound(circle):
    """Sliding mode with sat(s/φ): |s_i| ≤ φ ⇒ |e_i| ≤ φ/λ ultimately (10 kg unknown)."""
    from armcontrol.examples.triple_step.baseline import LAMBDA, design_gain

    _, phi = design_gain()
    r = circle.results["SMC-BL 10 kg"]
    late = r.t >= r.t[-1] - 3.0
    assert np.abs(r.error[late]).max() <= phi / LAMBDA


def test_disturbance_error_of_triple_step_is_the_linear_prediction(circle):
    """d = 3 sin 2t enters as M⁻¹d; the error's amplitude is |H(2j)|·|M⁻¹d| with
    H(s) = s/(s³ + 53s² + 576s + 190) — within a factor 2 (M varies along the path)."""
    from armcontrol.model import inertia
    from armcontrol.model.arms.triple_step import triple_step_arm

    r = circle.results["TS 0 kg + d"]
    clean = circle.results["TS 0 kg"]
    late = r.t >= r.t[-1] - 3.0
    forced = np.abs(r.error[late] - clean.error[late]).max(axis=0)
    s = 2j
    gain = abs(s / (s**3 + 53 * s**2 + 576 * s + 190))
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

    r = circle.results["TS 0 kg + d"]
    clean = circle.results["TS 0 kg"]
    late = r.t >= r.t[-1] - 3.0
    forced = r.error[late] - clean.error[late]
    H = 2j / ((2j) ** 3 + 53 * (2j) ** 2 + 576 * 2j + 190)
    arm = triple_step_arm()
    amplitude = np.array([np.linalg.solve(inertia(arm, q), 3 * np.ones(3)) for q in r.q[late]])
    predicted = -abs(H) * amplitude * np.sin(2 * r.t[late] + np.angle(H))[:, None]
    for i in range(3):
        assert np.corrcoef(forced[:, i], predicted[:, i])[0, 1] > 0.9


def test_the_verdict_says_the_comparisons_depend_on_the_baseline_gains(circle):
    assert any(
        "depend on its law and gains" in note and "ts-variants" in note for note in circle.notes
    )


def test_figures_are_written(tmp_path):
    out = get("ts-4.2").run(out_dir=tmp_path, quick=True)
    assert len(out.files) == 4
    for path in out.files:
        assert path.stat().st_size > 5000 and path.read_bytes()[:4] == b"\x89PNG"
