"""Actuation: saturation and slew-rate limits of the torque a digital controller commands."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from armcontrol.sim import Actuation
from armcontrol.sim.actuation import is_trivial

torques = st.lists(st.floats(-1e3, 1e3, allow_nan=False), min_size=3, max_size=3).map(np.array)


@given(torques, torques)
def test_no_limits_pass_the_torque_unchanged(u, previous):
    np.testing.assert_array_equal(Actuation().apply(u, previous, 1e-3), u)


@given(torques)
def test_saturation_is_a_clip_to_the_limit(u):
    limit = np.array([10.0, 50.0, 200.0])
    out = Actuation(torque_limit=limit).apply(u, np.zeros(3), 1e-3)
    np.testing.assert_array_equal(out, np.clip(u, -limit, limit))
    assert np.all(np.abs(out) <= limit)


@given(torques, torques)
def test_rate_limit_bounds_the_change_from_the_previous_torque(u, previous):
    rate, T = np.array([100.0, 1e3, 1e4]), 1e-3
    out = Actuation(rate_limit=rate).apply(u, previous, T)
    assert np.all(np.abs(out - previous) <= rate * T * (1 + 1e-12) + 1e-12)
    small = np.abs(u - previous) <= rate * T
    np.testing.assert_allclose(out[small], u[small], rtol=1e-12, atol=1e-12)  # unchanged
    # beyond it: moved by exactly rate·T towards u
    big = ~small
    np.testing.assert_allclose(out[big], (previous + np.sign(u - previous) * rate * T)[big])


def test_rate_limit_then_saturation():
    act = Actuation(torque_limit=1.0, rate_limit=1000.0)
    np.testing.assert_allclose(act.apply(np.array([5.0]), np.array([0.5]), 1e-3), [1.0])
    np.testing.assert_allclose(act.apply(np.array([5.0]), np.array([-0.5]), 1e-3), [0.5])


def test_rate_limit_needs_a_period():
    """Without a sample period (continuous mode) only saturation applies."""
    act = Actuation(torque_limit=3.0, rate_limit=1.0)
    np.testing.assert_array_equal(act.apply(np.array([5.0]), np.array([0.0]), None), [3.0])


def test_is_trivial():
    assert is_trivial(None) and is_trivial(Actuation())
    assert not is_trivial(Actuation(delay=1))
    assert not is_trivial(Actuation(torque_limit=1.0))
    assert not is_trivial(Actuation(rate_limit=1.0))


@pytest.mark.parametrize(
    "settings, message",
    [
        (dict(torque_limit=0.0), "torque_limit must be > 0"),
        (dict(torque_limit=[1.0, -1.0]), "torque_limit must be > 0"),
        (dict(torque_limit=math.nan), "torque_limit must be > 0"),
        (dict(rate_limit=-5.0), "rate_limit must be > 0"),
        (dict(delay=-1), "delay must be a whole number of samples"),
        (dict(delay=0.5), "delay must be a whole number of samples"),
    ],
)
def test_bad_actuation_settings_are_refused(settings, message):
    with pytest.raises(ValueError, match=message):
        Actuation(**settings)
