"""Ex. 5.4-1, decoupled design (notes §4 item 24), on the Cartesian PP arm (no five-bar model).

Expected values and their sources:

* with constant diagonal M and exact G the law (5.154) leaves ë + 2ζω_n ė + ω_n² e = 0 on each
  joint (book): the exact solution is computed here with scipy from e(0) = q_d(0) − q(0) =
  (0, 1), ė(0) = q̇_d(0) = (1, 0) (q_d = [sin t, cos t], the arm at rest at 0); the runs (RK4,
  2 ms) must follow it to 1e-7 m;
* the ch. 5 two-link arm is not decoupled (derived): its closed-form M (3.46) at q = 0 is
  [[5, 2], [2, 1]], not diagonal.
"""

import numpy as np
import pytest
from scipy.linalg import expm

from armcontrol.examples import run as run_example

pytestmark = [pytest.mark.book, pytest.mark.slow]

GAINS = {"critical": (10.0, 1.0), "underdamped": (3.0, 0.3)}


@pytest.fixture(scope="module")
def outcome():
    return run_example("5.4-1", quick=True)


@pytest.mark.parametrize("name", list(GAINS))
def test_exact_linear_error_dynamics(outcome, name):
    wn, zeta = GAINS[name]
    res = outcome.results[name]
    A = np.array([[0.0, 1.0], [-(wn**2), -2 * zeta * wn]])
    for joint, x0 in enumerate(([0.0, 1.0], [1.0, 0.0])):
        exact = np.array([(expm(A * t) @ x0)[0] for t in res.t])
        assert np.abs(res.error[:, joint] - exact).max() < 1e-7
    assert outcome.statement("exact_error_dynamics").reproduced


def test_two_link_arm_is_not_decoupled(outcome):
    c2 = np.cos(0.0)
    M = np.array([[3 + 2 * c2, 1 + c2], [1 + c2, 1.0]])
    assert M[0, 1] != 0.0
    s = outcome.statement("two_link_not_decoupled")
    assert s.reproduced and str(M.tolist()) in s.measured
    assert outcome.all_reproduced
