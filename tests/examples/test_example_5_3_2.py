"""Ex. 5.3-2 (quick mode): the book's statements, the derived checks and the own numbers.

The translation prints no numbers for this example; see the module docstring of
armcontrol.examples.ex_5_3_2 for the defaults. Every statement the example generates must hold.
"""

import pytest

from armcontrol.examples import ex_5_3_2

pytestmark = pytest.mark.book


@pytest.fixture(scope="module")
def outcome():
    return ex_5_3_2.run(quick=True)


def test_statements_reproduced(outcome):
    failed = [s.text for s in outcome.statements if not s.reproduced]
    assert not failed, outcome.verdict


def test_verdict_and_table(outcome):
    assert outcome.example == "5.3-2"
    assert "Statements of the book" in outcome.verdict
    assert outcome.table().count("\n") >= 3


def test_numbers(outcome):
    """Own numbers: K = 10 sgn cannot hold gravity; K = 75, φ = 0.001 tracks to ≈ 1e-4 rad."""
    import numpy as np

    sign, layer = outcome.results["sgn K=10"], outcome.results["sat K=75 phi=0.001"]
    assert np.abs(sign.error[:, 0]).max() == pytest.approx(1.32, abs=0.03)
    assert np.abs(layer.error).max() < 2e-4


def test_figures(tmp_path):
    """save_figures writes the errors and torques figures of every run."""
    from armcontrol.control.robust.sliding_mode import SlotineSlidingMode
    from armcontrol.examples import chapter5_vss_setup as setup

    law = SlotineSlidingMode.create(setup.nominal(), 5.0, 75.0, "tanh", gain=3.0)
    files = setup.save_figures({"tanh run": setup.run(law, 0.1, "rk4")}, tmp_path, setup.arm())
    assert [f.name for f in files] == ["tanh_run_errors.png", "tanh_run_torques.png"]
    assert all(f.stat().st_size > 0 for f in files)
