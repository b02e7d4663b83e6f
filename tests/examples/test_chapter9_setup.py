"""The chapter 9 examples' task profile r(t) = value + A sin(ωt + φ) + steps
(:class:`armcontrol.examples.chapter9_setup.TaskProfile`).

Expected values: the closed forms r = v + A sin(ωt), ṙ = Aω cos(ωt) (φ = 0, no steps), derived
by hand; the dataclass built directly (no ``create``) must mean the same profile (it failed with
a TypeError when ``phase`` defaulted to None, found by mypy).
"""

import math

import numpy as np
import pytest

from armcontrol.examples.chapter9_setup import TaskProfile


@pytest.mark.parametrize("direct", [True, False])
def test_profile_without_phase_is_the_closed_form(direct):
    v, a, period, t = np.array([1.0, 2.0]), np.array([0.5, 0.0]), math.pi, 0.3
    w = 2.0 * math.pi / period
    if direct:
        profile = TaskProfile(v, a, omega=w)
    else:
        profile = TaskProfile.create(v, a, period=period)
    assert np.allclose(profile.derivative(t, 0), v + a * math.sin(w * t), rtol=0, atol=1e-15)
    assert np.allclose(profile.derivative(t, 1), a * w * math.cos(w * t), rtol=0, atol=1e-15)
