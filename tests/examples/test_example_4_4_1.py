"""Ex. 4.4-1, PD computed torque on the two-link arm (continuous).

The translation prints no result for this example, so these tests check what a correct
implementation gives from the book's law, gains and reference (the exact closed loop), with the
documented default initial state q(0) = q̇(0) = 0; one checks a property the book states (4.67).
"""

import math

import numpy as np
import pytest

from armcontrol.examples import EXAMPLES, get, run
from armcontrol.examples import chapter4_setup as setup

pytestmark = pytest.mark.book


@pytest.fixture(scope="module")
def outcome():
    return run("4.4-1", quick=True)


def test_registered():
    assert "4.4-1" in EXAMPLES and get("4.4-1").EXAMPLE.id == "4.4-1"


def test_book_statement_critical_damping_without_overshoot(outcome):
    """Book (4.67): time constant 0.1 s, critically damped, so no error sign change."""
    e = outcome.results["continuous"].error
    t = outcome.results["continuous"].t
    assert e.min() > -1e-9
    assert np.abs(e[t >= 1.0]).max() < 1e-3
    assert outcome.statement("critically_damped").reproduced


def test_correct_implementation_matches_the_analytic_error(outcome):
    """Derived: ë + 20ė + 100e = 0 from e(0) = (0, 0.1), ė(0) = (0.1π, 0)."""
    res = outcome.results["continuous"]
    assert np.max(np.abs(res.error - setup.analytic_error(res.t))) < 1e-8
    i = int(np.argmax(res.error[:, 0]))
    assert res.t[i] == pytest.approx(0.1, abs=1e-3)
    assert res.error[i, 0] == pytest.approx(0.01 * math.pi / math.e, abs=1e-6)


def test_correct_implementation_torques(outcome):
    """Own numbers (the book prints none): τ(0) and the steady tracking torque peaks."""
    res = outcome.results["continuous"]
    assert res.torque[0] == pytest.approx([78.842, 31.379], abs=1e-3)
    late = res.t >= res.t[-1] - 2.0
    assert np.abs(res.torque[late]).max(axis=0) == pytest.approx([34.55, 11.92], abs=0.02)


def test_verdict_separates_book_from_own_numbers(outcome):
    text = outcome.verdict
    assert "Statements of the book" in text and "own numbers" in text
    assert "NOT REPRODUCED" not in text
    assert outcome.all_reproduced
