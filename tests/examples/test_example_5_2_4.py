"""Ex. 5.2-4: compensating the quadratic velocity terms changes little on this trajectory.

"Not significantly different" (book) is read here as: max |e| changes by less than 20 % on
each joint when N̂ = V_m(q, q̇)q̇ is added (this file's threshold, measured from the runs).
The compensation must also act: it changes the torque (a run that ignored N̂ would give the
same torques).
"""

import numpy as np
import pytest

from armcontrol.examples import ex_5_2_4

pytestmark = [pytest.mark.book, pytest.mark.slow]

PAIRS = {
    "k = 150, p = 1": ("k=150, N̂ = V_m q̇", "k=150, N̂ = 0"),
    "own p = 10": ("own p=10, k=50, N̂ = V_m q̇", "own p=10, k=50, N̂ = 0"),
}


@pytest.fixture(scope="module")
def outcome():
    return ex_5_2_4.run(quick=True)


@pytest.mark.parametrize("label", list(PAIRS))
def test_velocity_compensation_makes_no_significant_difference(outcome, label):
    with_v, without = (outcome.results[name] for name in PAIRS[label])
    e_with, e_without = np.abs(with_v.error).max(axis=0), np.abs(without.error).max(axis=0)
    assert np.all(np.abs(e_with - e_without) / e_without < 0.2)
    assert np.abs(with_v.torque - without.torque).max() > 0.1  # N m: N̂ is applied
    assert outcome.statement(label).reproduced
