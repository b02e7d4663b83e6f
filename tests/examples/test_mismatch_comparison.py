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

from armcontrol.examples import EXAMPLES, get

pytestmark = [pytest.mark.book, pytest.mark.slow]


@pytest.fixture(scope="module")
def outcome():
    return get("ch5-6-mismatch").run(quick=True, workers=2)


def test_registered():
    assert "ch5-6-mismatch" in EXAMPLES


def test_robust_and_adaptive_beat_fixed_computed_torque(outcome):
    assert outcome.statement("SMC-BL tracks better").reproduced
    assert outcome.statement("Slotine–Li tracks better").reproduced
    assert outcome.statement("fixed computed torque degrades").reproduced
    assert outcome.statement("the adaptive law's mass estimates").reproduced
    assert "one batch: 12 runs on 2 processes" in outcome.notes[0]


def _late_error(outcome, controller, payload) -> float:
    r = outcome.results[f"{controller}, payload {payload:g} kg"]
    return float(np.abs(r.error[r.t >= r.t[-1] - 4.0]).max())


def test_the_magnitudes_the_readme_states(outcome):
    ct = {p: _late_error(outcome, "CT", p) for p in (0.5, 1.0, 2.0)}
    assert ct[0.5] == pytest.approx(0.035, rel=0.1) and ct[2.0] == pytest.approx(0.14, rel=0.1)
    for p, e in ct.items():
        assert 2.0 <= e / _late_error(outcome, "SMC-BL", p) <= 4.5  # ~3×, within 1.5×
        assert e / _late_error(outcome, "Slotine–Li", p) > 300
    assert 333 <= ct[2.0] / _late_error(outcome, "Slotine–Li", 2.0) <= 3000  # ~1000×, within 3×


def test_one_run_of_the_batch_equals_the_same_run_alone(outcome):
    """A worker process's run is bitwise the run made here, alone."""
    from armcontrol.examples import mismatch_comparison as m

    scenario = m.scenarios(m.QUICK_DURATION)[-1]  # Slotine–Li, 2 kg
    alone = m.run_scenario(scenario)
    batch = outcome.results["Slotine–Li, payload 2 kg"]
    np.testing.assert_array_equal(batch.error, alone.error)
    np.testing.assert_array_equal(batch.controller_state, alone.controller_state)
