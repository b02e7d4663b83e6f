"""Ex. 5.3-3 (quick mode): the book's statements, the derived checks and the own numbers.

The translation prints no numbers for this example; see the module docstring of
armcontrol.examples.ex_5_3_3 for the defaults. Every statement the example generates must hold,
and the numbers behind them are measured here against this file's thresholds:

* "the same chattering problem" with sgn(s), K = 50 (book): the control's total variation per
  second more than 100× the boundary-layer run's, on each joint;
* sat(s/φ) "keeps a small error" (book): below 1e-3 rad;
* sgn, K = 50: the torque chatters with amplitude K about the model torque, so its peak is near
  55 N m (within 8 N m), and the error stays below 3e-3 rad (own values);
* Chen's online gain from (5.118), φ = 0.01: |s_i| ≤ φ, hence |e_i| ≤ φ/λ = 0.002 rad
  (derived: e is s filtered by 1/(s + λ), started at e(0) = 0).
"""

import numpy as np
import pytest

from armcontrol.examples import run as run_example

pytestmark = [pytest.mark.book, pytest.mark.slow]

SIGN, LAYER, ONLINE = "sign", "layer", "online"
K, LAMBDA, PHI_ONLINE = 50.0, 5.0, 1e-2


@pytest.fixture(scope="module")
def outcome():
    return run_example("5.3-3", quick=True)


def _tv_per_second(result) -> np.ndarray:
    return np.abs(np.diff(result.torque, axis=0)).sum(axis=0) / (result.t[-1] - result.t[0])


def _max_error(result) -> np.ndarray:
    return np.abs(result.error).max(axis=0)


def test_statements_reproduced(outcome):
    sign, layer, online = (outcome.results[k] for k in (SIGN, LAYER, ONLINE))
    assert np.all(_tv_per_second(sign) > 100 * _tv_per_second(layer))
    assert outcome.statement("sign_chatters").reproduced
    assert np.all(_max_error(layer) < 1e-3)
    assert outcome.statement("layer_removes_chattering").reproduced
    assert np.all(_max_error(sign) < 3e-3)
    assert abs(np.abs(sign.torque).max() - 55.0) < 8.0
    assert outcome.statement("sign_numbers").reproduced
    s = online.error_rate + LAMBDA * online.error
    assert np.abs(s).max() <= PHI_ONLINE and np.all(_max_error(online) <= PHI_ONLINE / LAMBDA)
    assert outcome.statement("online_gain").reproduced
    failed = [s.text for s in outcome.statements if not s.reproduced]
    assert not failed, outcome.verdict


def test_verdict_and_table(outcome):
    assert outcome.example == "5.3-3"
    assert "Statements of the book" in outcome.verdict
    assert outcome.table().count("\n") >= 3
