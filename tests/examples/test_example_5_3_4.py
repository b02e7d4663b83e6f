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

from armcontrol.examples import ex_5_3_4

pytestmark = [pytest.mark.book, pytest.mark.slow]


@pytest.fixture(scope="module")
def outcome():
    return ex_5_3_4.run(quick=True)


def _max_error(outcome, name) -> np.ndarray:
    return np.abs(outcome.results[name].error).max(axis=0)


def _tv_per_second(result, window=None) -> np.ndarray:
    keep = slice(None) if window is None else result.t <= window
    span = (result.t[-1] - result.t[0]) if window is None else window
    return np.abs(np.diff(result.torque[keep], axis=0)).sum(axis=0) / span


def test_statements_reproduced(outcome):
    R = outcome.results
    for name in ("tanh K=75 g=3", "tanh K=50 g=3"):
        assert np.abs(np.diff(R[name].torque, axis=0)).max() < 5.0
    assert np.all(_tv_per_second(R["tanh K=75 g=3"]) < 50.0)
    assert outcome.statement("tanh(g s) is continuous").reproduced
    e75, e50 = _max_error(outcome, "tanh K=75 g=3"), _max_error(outcome, "tanh K=50 g=3")
    assert np.all(e75 < 0.05) and np.all(e50 < 0.06)
    assert np.all((1.2 < e50 / e75) & (e50 / e75 < 1.9))
    assert outcome.statement("tanh(g s) gives a uniformly").reproduced
    sat = _max_error(outcome, "sat K=75 phi=0.001")
    assert np.all(_max_error(outcome, "tanh K=75 g=1000") < 3 * sat.max() + 1e-5)
    assert outcome.statement("by tuning g").reproduced
    tv = {n: _tv_per_second(R[n], 0.5).sum() for n in ("sgn K=75", "sat K=75 phi=0.001")}
    tanh = _tv_per_second(R["tanh K=75 g=3"], 0.5).sum()
    assert tv["sgn K=75"] > 1000 * tv["sat K=75 phi=0.001"] and tv["sat K=75 phi=0.001"] >= tanh
    assert outcome.statement("on the same job").reproduced
    np.testing.assert_allclose(e75, [0.0186, 0.0066], atol=1.5e-3)
    np.testing.assert_allclose(e50, [0.0288, 0.0099], atol=1.5e-3)
    failed = [s.text for s in outcome.statements if not s.reproduced]
    assert not failed, outcome.verdict


def test_verdict_and_table(outcome):
    assert outcome.example == "5.3-4"
    assert "Statements of the book" in outcome.verdict
    assert outcome.table().count("\n") >= 3
