"""Ex. 9.5-1 (quick run): the constraints of the incline and the ellipse, the reduced model,
and the reduced-state controller on the constrained plant (digital, with its K_f limit)."""

import pytest

from armcontrol.examples import ex_9_5_1 as example

pytestmark = pytest.mark.book


@pytest.fixture(scope="module")
def outcome():
    return example.run(quick=True)


@pytest.mark.slow
def test_every_statement_reproduced(outcome):
    failed = [s.text for s in outcome.statements if not s.reproduced]
    assert not failed, outcome.verdict
    assert sum(s.source == "book" for s in outcome.statements) == 3


@pytest.mark.slow
def test_numbers(outcome):
    m = {(run, q): v for run, q, v in outcome.metrics}
    # λ_d = 4 N at the end; the ellipse's normal force |∇ψ|λ = √(1 + 3x²)·4 (problem 9.5-2)
    assert float(m[("incline, K_f = 0.5", "λ final [N]")]) == pytest.approx(4.0, abs=1e-3)
    assert float(m[("incline, K_f = 0.5", "f₁ final [N]")]) == pytest.approx(4.0, abs=1e-3)
    x = outcome.results["ellipse, K_f = 0.5"].q[-1, 1]
    assert float(m[("ellipse, K_f = 0.5", "f₁ final [N]")]) == pytest.approx(
        (1 + 3 * x * x) ** 0.5 * 4.0, abs=1e-3
    )
    assert m[("ellipse, K_f = 3 (unstable)", "stopped at [s]")] != "no"
