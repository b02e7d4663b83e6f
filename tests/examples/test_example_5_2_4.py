"""Ex. 5.2-4: compensating the quadratic velocity terms changes little on this trajectory.

"Not significantly different" (book) is read here as: max |e| changes by less than 20 % on
each joint when N̂ = V_m(q, q̇)q̇ is added (this file's threshold, measured from the runs).
The compensation must also act: it changes the torque (a run that ignored N̂ would give the
same torques).
"""

import numpy as np
import pytest

from armcontrol.examples import run as run_example

pytestmark = [pytest.mark.book, pytest.mark.slow]

PAIRS = {
    "k150_no_difference": ("k150_compensated", "k150"),
    "own_no_difference": ("own_compensated", "own"),
}


@pytest.fixture(scope="module")
def outcome():
    return run_example("5.2-4", quick=True)


@pytest.mark.parametrize("label", list(PAIRS))
def test_velocity_compensation_makes_no_significant_difference(outcome, label):
    with_v, without = (outcome.results[name] for name in PAIRS[label])
    e_with, e_without = np.abs(with_v.error).max(axis=0), np.abs(without.error).max(axis=0)
    assert np.all(np.abs(e_with - e_without) / e_without < 0.2)
    assert np.abs(with_v.torque - without.torque).max() > 0.1  # N m: N̂ is applied
    assert outcome.statement(label).reproduced
