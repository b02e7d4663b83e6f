"""Ex. 6.6-1: torque filtering, W_f φ = f*τ (corrected (6.143) and the initial-condition term),
and the printed (6.133) failing on the two-link arm (notes §5 items 43–44).

Recomputed here from the single-link record (τ = m q̈ + b q̇, m = b = 1, q̇(0) = 0.5 rad/s) with
scipy's lsim (linear interpolation between samples) for f = 1/(s + 1), independently of the
example's filter: f*τ = m(q̇ − f*q̇) + b f*q̇ − m q̇(0)e^{−t} (derived: s f(s) = 1 − f(s), and
the initial condition of q̇), so

* the corrected W_f = [q̇ − f*q̇, f*q̇] reproduces f*τ up to the term m q̇(0)e^{−t}, to 1e-4 N m
  (the sampling of a 1 ms record);
* the printed (6.143) W_f = [f*q̇, f*q̇] misses it by more than 0.1 N m.
"""

import numpy as np
import pytest
from scipy.signal import lsim

from armcontrol.examples import run as run_example

pytestmark = [pytest.mark.book, pytest.mark.slow]


@pytest.fixture(scope="module")
def outcome(tmp_path_factory):
    return run_example("6.6-1", out_dir=tmp_path_factory.mktemp("ex_6_6_1"), quick=True)


M, B = 1.0, 1.0  # the single link's m and b (ex. 6.5-2's (6.125))


def _filtered(t, x):
    return lsim(([1.0], [1.0, 1.0]), x, t)[1]


def test_filtered_torque_identity(outcome):
    res = outcome.results["single_link"]
    t, qd, tau = res.t, res.qd[:, 0], res.torque[:, 0]
    tau_f, f_qd = _filtered(t, tau), _filtered(t, qd)
    corrected = M * (qd - f_qd) + B * f_qd
    assert np.abs(corrected - M * qd[0] * np.exp(-t) - tau_f).max() < 1e-4
    printed = M * f_qd + B * f_qd
    assert np.abs(printed - tau_f).max() > 0.1
    assert outcome.statement("filtered_torque").reproduced


def test_misprints_and_initial_condition_term(outcome):
    assert outcome.statement("printed_6_143").reproduced
    assert outcome.statement("initial_condition_term").reproduced
    assert outcome.statement("two_link").reproduced
    assert outcome.all_reproduced


def test_figures(outcome):
    files = outcome.files
    assert [f.name for f in files] == ["filtered_torque.png"] and files[0].stat().st_size > 0
