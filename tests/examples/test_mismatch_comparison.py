"""Robust and adaptive control beat fixed computed torque on the same mismatched plant, in one
batch run (issue #5); the batch on 2 processes equals the serial one.

The README states the magnitudes: "CT's error grows 0.035 → 0.14 rad with 0.5 → 2 kg, sliding
mode ~3× smaller, Slotine–Li ~1000× smaller". Measured here from the runs (max |e| over the
last 4 s), they are held to: CT at 0.5 and 2 kg within 10 % of 0.035 and 0.14 rad; the CT /
SMC-BL ratio within 1.5× of 3 at every unknown payload; the CT / Slotine–Li ratio above 300 at
every unknown payload and within 3× of 1000 at 2 kg (the quick 8 s run: the adaptive error is
still falling, so the ratio grows with the payload).
"""

import numpy as np
import pytest

from armcontrol.examples import EXAMPLES
from armcontrol.examples import mismatch_comparison as mc
from armcontrol.examples.declaration import run_example

pytestmark = [pytest.mark.book, pytest.mark.slow]


@pytest.fixture(scope="module")
def outcome():
    return run_example(mc.example(workers=2), quick=True)


def test_registered():
    assert "ch5-6-mismatch" in EXAMPLES


def test_robust_and_adaptive_beat_fixed_computed_torque(outcome):
    for key in ("smc_bl_beats_ct", "slotine_li_beats_ct", "ct_degrades", "adaptive_error_flat"):
        assert outcome.statement(key).reproduced
    assert "one batch: 12 runs on 2 processes" in outcome.notes[0]


KEYS = {"CT": "ct", "SMC-BL": "smc_bl", "Slotine–Li": "slotine_li"}
PAYLOAD_KEYS = {0.0: "0kg", 0.5: "0_5kg", 1.0: "1kg", 2.0: "2kg"}


def _late_error(outcome, controller, payload) -> float:
    r = outcome.results[f"{KEYS[controller]}_{PAYLOAD_KEYS[payload]}"]
    return float(np.abs(r.error[r.t >= r.t[-1] - 4.0]).max())


def test_the_adaptive_law_learns_the_payload(outcome):
    """θ* = (m₁, m₂ + payload) = (0.8, 2.3 + p) (the payload is a point mass where m₂ sits): m̂₂
    within 5 % of the heaviest true m₂ (the claim's threshold), and the error hardly grows:
    the largest within 10× of the smallest (the claim's threshold; the README's ~1000× gain
    over CT is asserted below)."""
    for p, key in PAYLOAD_KEYS.items():
        theta = outcome.results[f"slotine_li_{key}"].controller_state[-1]
        assert abs(theta[1] - (2.3 + p)) < 0.05 * (2.3 + 2.0)
    errors = [_late_error(outcome, "Slotine–Li", p) for p in PAYLOAD_KEYS]
    assert max(errors) < 10 * min(errors)
    assert outcome.statement("mass_estimates").reproduced


def test_the_magnitudes_the_readme_states(outcome):
    """The README's numbers (the source of each expected value), with this file's tolerances."""
    ct = {p: _late_error(outcome, "CT", p) for p in (0.5, 1.0, 2.0)}
    assert ct[0.5] == pytest.approx(0.035, rel=0.1) and ct[2.0] == pytest.approx(0.14, rel=0.1)
    for p, e in ct.items():
        assert 2.0 <= e / _late_error(outcome, "SMC-BL", p) <= 4.5  # ~3×, within 1.5×
        assert e / _late_error(outcome, "Slotine–Li", p) > 300
    assert 333 <= ct[2.0] / _late_error(outcome, "Slotine–Li", 2.0) <= 3000  # ~1000×, within 3×


def test_one_run_of_the_batch_equals_the_same_run_alone(outcome):
    """A worker process's run is bitwise the run made here, alone (the declared run)."""
    (run,) = [r for r in mc.EXAMPLE.runs if r.key == "slotine_li_2kg"]
    alone = run.simulate(True)
    batch = outcome.results["slotine_li_2kg"]
    np.testing.assert_array_equal(batch.error, alone.error)
    np.testing.assert_array_equal(batch.controller_state, alone.controller_state)
