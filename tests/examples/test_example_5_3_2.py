"""Ex. 5.3-2 (quick mode): the book's statements, the derived checks and the own numbers.

The translation prints no numbers for this example; see the module docstring of
armcontrol.examples.ex_5_3_2 for the defaults. Every statement the example generates must hold,
and the numbers behind them are measured here from the runs against this file's thresholds:

* "chattering is evident" with sgn(s), K = 10 (book): the control's total variation per second
  more than 100× that of the boundary-layer run;
* "a much smaller error" with sat(s/φ), K = 75 (book): below 1 % of the sign run's largest error;
* |s_i| ≤ φ = 0.001 for the boundary-layer run started on the layer (derived: the layer is
  invariant when K dominates the uncertainty);
* max |e₁| = 1.32 rad in the quick 3 s sign run (notes-ch5-6 §2's value is 1.80 rad for 10 s):
  K = 10 is below joint 1's gravity load; K = 75, φ = 0.001 tracks to < 2e-4 rad (own values).
"""

from types import SimpleNamespace

import numpy as np
import pytest

from armcontrol.examples import run as run_example

pytestmark = [pytest.mark.book, pytest.mark.slow]


@pytest.fixture(scope="module")
def outcome():
    return run_example("5.3-2", quick=True)


SIGN, LAYER, LAMBDA, PHI = "sign", "layer", 5.0, 1e-3


def _tv_per_second(result) -> np.ndarray:
    return np.abs(np.diff(result.torque, axis=0)).sum(axis=0) / (result.t[-1] - result.t[0])


def test_statements_reproduced(outcome):
    sign, layer = outcome.results[SIGN], outcome.results[LAYER]
    assert _tv_per_second(sign).sum() > 100 * _tv_per_second(layer).sum()
    assert outcome.statement("sign_chatters").reproduced
    assert np.all(np.abs(layer.error).max(axis=0) < 0.01 * np.abs(sign.error).max())
    assert outcome.statement("layer_smaller_error").reproduced
    assert np.abs(layer.error_rate + LAMBDA * layer.error).max() <= PHI
    assert outcome.statement("layer_keeps_s").reproduced
    failed = [s.text for s in outcome.statements if not s.reproduced]
    assert not failed, outcome.verdict


def test_verdict_and_table(outcome):
    assert outcome.example == "5.3-2"
    assert "Statements of the book" in outcome.verdict
    assert outcome.table().count("\n") >= 3


def test_numbers(outcome):
    """Own numbers: K = 10 sgn cannot hold gravity; K = 75, φ = 0.001 tracks to ≈ 1e-4 rad."""
    sign, layer = outcome.results[SIGN], outcome.results[LAYER]
    assert np.abs(sign.error[:, 0]).max() == pytest.approx(1.32, abs=0.03)
    assert np.abs(layer.error).max() < 2e-4


def test_figures(tmp_path):
    """The figures: errors and torques of every run, named after its label."""
    from armcontrol.control.robust.sliding_mode import SlotineSlidingMode
    from armcontrol.examples import chapter5_vss_setup as setup

    law = SlotineSlidingMode.create(setup.nominal(), 5.0, 75.0, "tanh", gain=3.0)
    m = SimpleNamespace(runs={"tanh": setup.run(law, 0.1, "rk4")}, labels={"tanh": "tanh run"})
    files = setup.figures(m, tmp_path)
    assert [f.name for f in files] == ["tanh_run_errors.png", "tanh_run_torques.png"]
    assert all(f.stat().st_size > 0 for f in files)
