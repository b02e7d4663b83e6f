"""Ex. 7.3-1: the adaptive robust controller on the two-link arm, 60 s.

Expected values: the notes' independent simulation (notes-ch7-8 §2, dt = 5e-4, ‖r‖ form): max
|e| on [15, 20] s 0.14, on [50, 60] s 0.048; θ̂(20) = (43.8, 18.6, 19.0), θ̂(60) = (64.0, 19.7,
20.4); |τ| ≤ 63; the per-joint form gives 0.13 on [15, 20] s.
"""

import numpy as np
import pytest

from armcontrol.examples import ex_7_3_1 as example

pytestmark = pytest.mark.book


@pytest.fixture(scope="module")
def outcome():
    return example.run(quick=True)


@pytest.mark.slow
def test_every_statement_reproduced(outcome):
    failed = [s.text for s in outcome.statements if not s.reproduced]
    assert not failed, outcome.verdict
    assert sum(s.source == "book" for s in outcome.statements) == 3


def window(res, a, b):
    return np.abs(res.error[(res.t >= a) & (res.t <= b)]).max()


@pytest.mark.slow
def test_numbers_of_the_notes(outcome):
    res = outcome.results["ARC (‖r‖)"]
    assert window(res, 15, 20) == pytest.approx(0.14, abs=5e-3)
    assert window(res, 50, 60) == pytest.approx(0.048, abs=2e-3)
    z = res.controller_state
    assert z[np.argmin(abs(res.t - 20)), :3] == pytest.approx([43.8, 18.6, 19.0], abs=0.1)
    assert z[-1, :3] == pytest.approx([64.0, 19.7, 20.4], abs=0.1)
    assert np.abs(res.torque).max() == pytest.approx(63, abs=0.5)
    assert window(outcome.results["ARC (|r_i|, (7.95))"], 15, 20) == pytest.approx(0.13, abs=5e-3)


def test_error_ends_in_the_residual_set(outcome):
    s = outcome.statement("once ρ̂ ≥ ‖w‖")
    assert s.reproduced, s.measured
    assert "the run ends first" not in s.measured
