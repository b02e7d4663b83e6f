"""TrigonometricPath: closed-form derivatives agree with numerical differentiation."""

import math

import numpy as np
import pytest

from armcontrol.trajectory.trigonometric_path import TrigonometricPath

HELIX = TrigonometricPath.create(
    [0.3, 0.3, 0.2], velocity=[0, 0, -0.033], terms=[(1.0, [0.1, 0, 0], [0, 0.1, 0])]
)
LEMNISCATE = TrigonometricPath.create(
    [0.4, 0.3, 0.0], terms=[(1.0, [0, 0, 0], [0.3, 0, 0]), (2.0, [0, 0, 0], [0, 0.2, 0])]
)


def test_values_are_the_printed_formulas():
    t = 1.7
    np.testing.assert_allclose(
        HELIX.derivative(t, 0), [0.3 + 0.1 * math.cos(t), 0.3 + 0.1 * math.sin(t), 0.2 - 0.033 * t]
    )
    np.testing.assert_allclose(
        LEMNISCATE.derivative(t, 0), [0.4 + 0.3 * math.sin(t), 0.3 + 0.2 * math.sin(2 * t), 0.0]
    )


@pytest.mark.parametrize("path", [HELIX, LEMNISCATE])
@pytest.mark.parametrize("k", [1, 2, 3])
def test_derivatives_match_central_differences(path, k):
    h = 1e-5
    for t in (0.3, 2.0, 7.5):
        numeric = (path.derivative(t + h, k - 1) - path.derivative(t - h, k - 1)) / (2 * h)
        np.testing.assert_allclose(path.derivative(t, k), numeric, atol=1e-8)


def test_held_outside_its_interval():
    p = TrigonometricPath.create([0.0, 0.0], terms=[(1.0, [1, 0], [0, 1])], tf=2.0)
    np.testing.assert_allclose(p.derivative(5.0, 0), p.derivative(2.0, 0))
    np.testing.assert_array_equal(p.derivative(5.0, 1), 0.0)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"center": [np.nan]}, "center must be a finite vector"),
        ({"center": [0, 0], "velocity": [1]}, "velocity must be 2 finite numbers"),
        ({"center": [0], "terms": [(-1.0, [1], [0])]}, r"terms\[0\]: frequency"),
        ({"center": [0], "terms": [(1.0, [1, 2], [0])]}, r"terms\[0\]: amplitudes"),
        ({"center": [0], "t0": 1.0, "tf": 1.0}, "t0 < tf"),
    ],
)
def test_bad_input_is_refused(kwargs, match):
    with pytest.raises(ValueError, match=match):
        TrigonometricPath.create(**kwargs)
