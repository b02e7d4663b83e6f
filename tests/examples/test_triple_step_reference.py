"""The triple-step paper's joint reference: IK with the paper's rule, q̇* = J⁻¹ṗ*, q̈*."""

import numpy as np
import pytest

from armcontrol.examples.triple_step import setup as S
from armcontrol.examples.triple_step.reference import PaperReference
from armcontrol.model.arms.triple_step import triple_step_position
from armcontrol.model.inverse_kinematics.triple_step import triple_step_ik_solutions

pytestmark = [pytest.mark.book, pytest.mark.slow]


@pytest.fixture(scope="module", params=["lemniscate", "helix", "circle"])
def reference(request):
    case = S.Case("t", "t", request.param, "fig5" if request.param != "lemniscate" else "fig2")
    return request.param, *S.reference_for(case, 7.0)


def test_reference_reaches_the_path(reference):
    name, ref, _ = reference
    p = triple_step_position(ref.table[:, 0])
    expected = np.array([S.PATHS[name].derivative(t, 0) for t in ref.times])
    assert np.abs(p - expected).max() < 1e-12


def test_rates_match_numerical_differentiation(reference):
    _, ref, _ = reference
    h = 1e-6
    for t in (0.4005, 3.2, 6.1234):
        numeric_qd = (ref(t + h).q - ref(t - h).q) / (2 * h)
        numeric_qdd = (ref(t + h).qd - ref(t - h).qd) / (2 * h)
        np.testing.assert_allclose(ref(t).qd, numeric_qd, atol=1e-7)
        np.testing.assert_allclose(ref(t).qdd, numeric_qdd, atol=1e-6)


def test_branch_is_kept_and_starts_nearest_the_initial_joints(reference):
    _, ref, q0 = reference
    steps = np.abs(np.diff(ref.table[:, 0], axis=0)).max()
    assert steps < 0.01  # 1 ms steps: no jump to another IK branch
    candidates = triple_step_ik_solutions(S.PATHS[reference[0]].derivative(0.0, 0))
    cost = np.abs(candidates - q0).sum(axis=1)
    np.testing.assert_allclose(ref.table[0, 0], candidates[np.argmin(cost)], atol=1e-12)


def test_off_grid_evaluation_is_exact():
    ref, _ = S.reference_for(S.Case("t", "t", "circle", "fig5"), 2.0)
    t = 1.23456
    p = triple_step_position(ref(t).q)
    np.testing.assert_allclose(p, S.CIRCLE.derivative(t, 0), atol=1e-12)


def test_printed_start_maps_to_round_joint_values():
    """Notes §3: branch θ'_1 maps (0.373, 0.384, 0.4987) to ≈ (0.8, 0, 1.5)."""
    np.testing.assert_allclose(S.initial_joints(S.STARTS["fig5"]), [0.8, 0.0, 1.5], atol=2e-3)


def test_a_singular_path_is_refused_naming_the_time():
    from armcontrol.trajectory.trigonometric_path import TrigonometricPath

    through_axis = TrigonometricPath.create(
        [0.0, 0.0, 0.5], terms=[(np.pi / 2, [0.3, 0, 0], [0, 0, 0])]
    )  # crosses the base axis x = y = 0 at t = 1 s
    with pytest.raises(ValueError, match="singular configuration at t = 1 s"):
        PaperReference.create(through_axis, [0.0, 0.9, 0.5], 3.0, 1e-3)
