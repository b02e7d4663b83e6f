"""ts-variants: the triple-step verdicts do not hinge on the choices the paper leaves open."""

import pytest

from armcontrol.examples import get

pytestmark = pytest.mark.book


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
