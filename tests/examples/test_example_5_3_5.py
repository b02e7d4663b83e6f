"""Ex. 5.3-5 (quick mode): Spong's saturation-type law; the book's statement, the derived
check and the own numbers, measured here from the runs against this file's thresholds.

The translation prints no numbers for this example; see the module docstring of
armcontrol.examples.ex_5_3_5 for the defaults.

* "ultimately bounded (long runs)" (book): the error's maximum over the last period 2π of q_d is
  at most 2 % (+1e-4 rad) above the one before, for every run;
* the bound shrinks as ε decreases (derived: v_r = ρ·(w = ė + ½e)/ε inside the layer is a gain ρ/ε):
  no v_r > ε = 1 > ε = 0.1 on both joints, and ε = 0.1 at least 2× better than ε = 1;
* ρ's β (own values, from the model-error bounds): β = [44.8, 2.57];
  β0 bounds ‖G(q)‖ at rest, so β0 ≥ max‖G‖ = √10·g = 31.0 N m (derived from (3.49),
  m = a = 1, g = 9.8, at q = 0).
"""

import re

import numpy as np
import pytest

from armcontrol.examples import run as run_example

pytestmark = [pytest.mark.book, pytest.mark.slow]

RUNS = ("no_vr", "eps_1", "eps_0_1")


@pytest.fixture(scope="module")
def outcome():
    return run_example("5.3-5", quick=True)


def _last_two_periods(result):
    end, period = float(result.t[-1]), 2 * np.pi
    e, t = np.abs(result.error), result.t
    return e[(t >= end - 2 * period) & (t < end - period)].max(axis=0), e[t >= end - period].max(
        axis=0
    )


def test_statements_reproduced(outcome):
    periods = {name: _last_two_periods(outcome.results[name]) for name in RUNS}
    for previous, last in periods.values():
        assert np.all(last <= 1.02 * previous + 1e-4)
    assert outcome.statement("ultimately_bounded").reproduced
    late = {name: p[1] for name, p in periods.items()}
    assert np.all(late["no_vr"] > late["eps_1"]) and np.all(late["eps_1"] > late["eps_0_1"])
    assert np.all(late["eps_0_1"] < 0.5 * late["eps_1"])
    assert outcome.statement("bound_shrinks_with_eps").reproduced
    s = outcome.statement("rho")
    betas = [float(b) for b in re.findall(r"β\d = ([-\d.e+]+)", s.measured)]
    expected, tolerance = np.array([44.8, 2.57]), np.array([0.5, 0.05])
    assert np.all(np.abs(np.array(betas[: expected.size]) - expected) <= tolerance)
    assert betas[0] >= np.sqrt(10) * 9.8
    assert s.reproduced
    failed = [s.text for s in outcome.statements if not s.reproduced]
    assert not failed, outcome.verdict


def test_verdict_and_table(outcome):
    assert outcome.example == "5.3-5"
    assert "Statements of the book" in outcome.verdict
    assert outcome.table().count("\n") >= 3
