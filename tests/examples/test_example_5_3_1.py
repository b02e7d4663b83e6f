"""Ex. 5.3-1, direct passive controller with u2 = q̇_d (λ, K_p, K_v are documented defaults).

Expected values and their sources:

* "good tracking" (book) of the unit-amplitude sinusoid: max |e| < 0.05 rad on both joints
  (this file's reading: 5 % of |q_d|);
* with u2 = 0 and e(0) = ė(0) = 0 the exact loop M ë + (V_m + K_v)ė + K_p e = −u2 keeps e ≡ 0
  (derived): max |e| below 1e-8 rad (integration round-off);
* with u2 = q̇_d (‖u2‖ = 1 rad/s) the forced error is of order ‖u2‖/K_p = 0.01 rad (derived,
  K_p = λK_v = 100): between 0.3 and 3 times that on both joints.
"""

import numpy as np
import pytest

from armcontrol.examples import run as run_example

pytestmark = pytest.mark.book

LAMBDA, KV = 5.0, 20.0


@pytest.fixture(scope="module")
def outcome():
    return run_example("5.3-1", quick=True)


def _max_error(outcome, name):
    return np.abs(outcome.results[name].error).max(axis=0)


def test_good_tracking_although_u2_not_in_l2(outcome):
    e = _max_error(outcome, "u2_desired_velocity")
    order = 1.0 / (LAMBDA * KV)
    assert np.all(e < 0.05) and np.all((0.3 * order < e) & (e < 3 * order))
    assert outcome.statement("good_tracking").reproduced
    assert outcome.statement("error_order").reproduced


def test_exact_loop_keeps_zero_error_without_u2(outcome):
    assert np.all(_max_error(outcome, "u2_zero") < 1e-8)
    assert outcome.statement("zero_error_without_u2").reproduced
    assert outcome.all_reproduced
