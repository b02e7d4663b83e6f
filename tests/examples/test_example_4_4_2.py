"""Ex. 4.4-2 (PID computed torque), rebuilt: the translation lost it, so every check is of what a
correct implementation gives (the book states nothing to compare with)."""

import numpy as np
import pytest

from armcontrol.examples import run

pytestmark = [pytest.mark.book, pytest.mark.slow]


@pytest.fixture(scope="module")
def outcome(tmp_path_factory):
    return run("4.4-2", out_dir=tmp_path_factory.mktemp("ex442"), quick=True)


def test_exact_model_error_is_the_third_order_closed_loop(outcome):
    """Correct implementation: e(t) equals expm of (4.72) applied to the initial error."""
    s = outcome.statement("third_order_error")
    assert s.reproduced, s.measured
    e = outcome.results["tracking"].error
    assert np.abs(e).max() > 1e-2  # a real transient, not a trivially zero error


def test_error_system_poles_are_the_cubic_roots_and_stable(outcome):
    assert outcome.statement("cubic_poles").reproduced


def test_integral_removes_the_set_point_error_of_an_unknown_payload(outcome):
    """Correct implementation: PD keeps a steady error under a payload it does not know, PID
    removes it (the integral state ends nonzero: it carries the missing gravity torque)."""
    s = outcome.statement("integral_removes_offset")
    assert s.reproduced, s.measured
    pid = outcome.results["setpoint_pid"]
    assert np.linalg.norm(pid.controller_state[-1]) > 1e-4
    assert pid.state_names and len(pid.state_names) == 2


def test_figures_are_written(outcome):
    assert len(outcome.files) == 4
    for path in outcome.files:
        assert path.stat().st_size > 10_000
