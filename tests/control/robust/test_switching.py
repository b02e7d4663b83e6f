"""Switching functions sgn, sat(s/φ), tanh(g s) of book §5.3.2."""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from armcontrol.control.robust.switching import Saturation, Sign, Tanh, switching

finite = st.floats(-1e3, 1e3, allow_nan=False)


def test_selected_by_name_with_validated_parameters():
    assert isinstance(switching("sign"), Sign)
    assert isinstance(switching("saturation", width=0.1), Saturation)
    assert isinstance(switching("tanh", gain=3), Tanh)
    for bad in (
        lambda: switching("saturation"),
        lambda: switching("saturation", width=-1),
        lambda: switching("tanh", gain=0),
        lambda: switching("sign", width=1),
        lambda: switching("relay"),
    ):
        with pytest.raises(ValueError):
            bad()


@pytest.mark.slow
@given(finite)
def test_sign_like_and_bounded(s):
    for sw in (Sign(), Saturation.create(0.01), Tanh.create(3.0)):
        v = float(sw(np.array([s]))[0])
        assert abs(v) <= 1.0 and s * v >= 0.0


def test_values():
    s = np.array([-2.0, -0.05, 0.0, 0.05, 2.0])
    assert np.array_equal(Sign()(s), [-1, -1, 0, 1, 1])
    assert np.allclose(Saturation.create(0.1)(s), [-1, -0.5, 0, 0.5, 1])
    assert np.allclose(Tanh.create(3.0)(s), np.tanh(3 * s))
    # per-joint parameters
    assert np.allclose(Saturation.create([0.1, 1.0])(np.array([0.05, 0.05])), [0.5, 0.05])


def test_width_at_is_where_the_level_is_reached():
    sat, th = Saturation.create(0.2), Tanh.create(4.0)
    assert float(sat.width_at(0.5)) == pytest.approx(0.1)
    w = float(th.width_at(0.9))
    assert math.tanh(4.0 * w) == pytest.approx(0.9)
    assert Sign().width_at(0.99) == 0.0
    with pytest.raises(ValueError):
        sat.width_at(1.0)
