"""Ex. 5.3-4 (quick mode): the book's statements, the derived checks and the own numbers.

The translation prints no numbers for this example; see the module docstring of
armcontrol.examples.ex_5_3_4 for the defaults. Every statement the example generates must hold,
and the numbers behind them are measured here against this file's thresholds:

* "tanh(g s) is continuous: no chattering" (book): no torque step above 5 N m between 1 ms
  samples, and a total variation below 50 N m/s per joint (K = 75, g = 3);
* "uniformly ultimately bounded" (book): max |e| < 0.05 rad (K = 75), < 0.06 rad (K = 50);
  inside the soft layer the law acts as the linear gain K·g on s, so the error scales as 1/K
  (derived): the K = 50 run's error is 75/50 = 1.5 times the K = 75 run's (between 1.2 and 1.9);
* "by tuning g, performance similar to sgn/sat" (book): g = 1000 = 1/φ gives at most 3× the
  boundary layer's (φ = 0.001) error;
* chattering ordered sgn ≫ sat ≥ tanh(3s) on the same job (derived): sgn's total variation over
  the first 0.5 s more than 1000× sat's, sat's at least tanh's;
* K = 75: (0.0186, 0.0066) rad and K = 50: (0.0288, 0.0099) rad within 2 s (own regression
  values of the quick run; notes-ch5-6 §2 gives the 10 s ones), to 1.5e-3 rad.
"""

import numpy as np
import pytest

from armcontrol.examples import run as run_example

pytestmark = [pytest.mark.book, pytest.mark.slow]


@pytest.fixture(scope="module")
def outcome():
    return run_example("5.3-4", quick=True)


def _max_error(outcome, name) -> np.ndarray:
    return np.abs(outcome.results[name].error).max(axis=0)


def _tv_per_second(result, window=None) -> np.ndarray:
    keep = slice(None) if window is None else result.t <= window
    span = (result.t[-1] - result.t[0]) if window is None else window
    return np.abs(np.diff(result.torque[keep], axis=0)).sum(axis=0) / span


def test_statements_reproduced(outcome):
    R = outcome.results
    for name in ("tanh_k75_g3", "tanh_k50_g3"):
        assert np.abs(np.diff(R[name].torque, axis=0)).max() < 5.0
    assert np.all(_tv_per_second(R["tanh_k75_g3"]) < 50.0)
    assert outcome.statement("tanh_no_chattering").reproduced
    e75, e50 = _max_error(outcome, "tanh_k75_g3"), _max_error(outcome, "tanh_k50_g3")
    assert np.all(e75 < 0.05) and np.all(e50 < 0.06)
    assert np.all((1.2 < e50 / e75) & (e50 / e75 < 1.9))
    assert outcome.statement("tanh_bounded").reproduced
    sat = _max_error(outcome, "sat_k75")
    assert np.all(_max_error(outcome, "tanh_k75_g1000") < 3 * sat.max() + 1e-5)
    assert outcome.statement("tuning_g").reproduced
    tv = {n: _tv_per_second(R[n], 0.5).sum() for n in ("sign_k75", "sat_k75")}
    tanh = _tv_per_second(R["tanh_k75_g3"], 0.5).sum()
    assert tv["sign_k75"] > 1000 * tv["sat_k75"] and tv["sat_k75"] >= tanh
    assert outcome.statement("chattering_order").reproduced
    np.testing.assert_allclose(e75, [0.0186, 0.0066], atol=1.5e-3)
    np.testing.assert_allclose(e50, [0.0288, 0.0099], atol=1.5e-3)
    failed = [s.text for s in outcome.statements if not s.reproduced]
    assert not failed, outcome.verdict


def test_verdict_and_table(outcome):
    assert outcome.example == "5.3-4"
    assert "Statements of the book" in outcome.verdict
    assert outcome.table().count("\n") >= 3
