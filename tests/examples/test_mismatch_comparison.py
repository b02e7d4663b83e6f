"""Robust and adaptive control beat fixed computed torque on the same mismatched plant, in one
batch run (issue #5); the batch on 2 processes equals the serial one."""

import numpy as np
import pytest

from armcontrol.examples import EXAMPLES, get

pytestmark = pytest.mark.book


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


def test_one_run_of_the_batch_equals_the_same_run_alone(outcome):
    """A worker process's run is bitwise the run made here, alone."""
    from armcontrol.examples import mismatch_comparison as m

    scenario = m.scenarios(m.QUICK_DURATION)[-1]  # Slotine–Li, 2 kg
    alone = m.run_scenario(scenario)
    batch = outcome.results["Slotine–Li, payload 2 kg"]
    np.testing.assert_array_equal(batch.error, alone.error)
    np.testing.assert_array_equal(batch.controller_state, alone.controller_state)
