"""Example 9-hybrid (quick run): hybrid position/force and hybrid impedance control of the
two-link arm against a wall, on armcontrol's environment and on MuJoCo."""

import numpy as np
import pytest

from armcontrol.examples import ex_9_hybrid as example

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
def test_both_engines_ran_the_same_law(outcome):
    a = outcome.results["hybrid P/F, armcontrol"]
    m = outcome.results["hybrid P/F, MuJoCo"]
    assert (a.info["loop"], m.info["loop"]) == ("compiled", "mujoco")
    # the tool's y from each run's joint angles tracks y_d = 0.3 sin(2πt/4) after 1 s (9.76)
    from armcontrol.model.kinematics import fkine_path

    arm = example.setup.two_link_arm()
    y_d = 0.3 * np.sin(2 * np.pi * a.t / 4.0)
    late = a.t >= 1.0
    for r in (a, m):
        y = fkine_path(arm, r.q)[:, 1, 3]
        assert np.abs(y[late] - y_d[late]).max() < 1e-4


def test_the_approach_speed_by_hand():
    """Out of contact a_N = (K_Np f_d − K_Nv k_e ẋ)/k_e → ẋ = K_Np f_d/(K_Nv k_e) = 0.02 m/s."""
    assert example.KNP * 10.0 / (example.KNV * example.K_E) == pytest.approx(0.02)
